"""Cartesian impedance of the arm, §2.3.1 eq. (1)–(2) with §2.3.3's term (eq. 4):

    τ = τ_imp + τ_null + τ_d,VE + τ_g(q),      τ_imp = −Jᵀ (K_x x̃ + D_x ẋ),

over the seven arm joints ``a1..a7`` only (the wheelchair's wheels are driven by
:mod:`sctkit.control.platform`; the free base is not actuated).

- **Pose error on SE(3)** (world axes): ``x̃ = [p − p_d; e_o]`` with the orientation error
  ``e_o = 2 sgn(w) v`` where ``(w, v)`` is the unit quaternion of ``R R_dᵀ``: twice the vector
  part of the quaternion error, equal to the rotation vector (log map) to first order and
  bounded (``|e_o| ≤ 2``) for large errors, so the restoring torque saturates.
- ``ẋ = J q̇`` is the EE twist (world, linear first) with *all* robot dofs, the chair's
  included; ``J`` in ``τ_imp`` is the 6×7 block of the arm columns.
- **Damping design: factorization** (Albu-Schäffer et al., 2003): with the arm's Cartesian mass
  ``Λ = (J M⁻¹ Jᵀ)⁻¹`` (``M`` the 7×7 arm block of the joint-space mass matrix, rotor inertias
  included), ``Λ = A A`` and ``K_x = K₁ K₁`` (symmetric square roots),
  ``D_x = ζ (A K₁ + K₁ A)``. For commuting ``Λ``, ``K_x`` this is exactly ``2 ζ sqrt(K Λ)`` per
  eigen-direction: ζ = 1 is critically damped (no overshoot of a step, up to the coupling
  ``Λ`` and ``K_x`` do not share eigenvectors and the joints' own viscous friction).
  ``Λ`` is recomputed every tick (one 6×6 eigen-decomposition, eigenvalues of ``J M⁻¹ Jᵀ``
  floored near singularities).
- **Gravity compensation** ``τ_g(q)``: the arm rows of the generalized gravity vector of the
  whole robot (pinocchio, :meth:`RobotKinematics.gravity`; the base is free in the model, its
  six rows are not actuated and dropped), which includes the hand's weight.
- **Torque limits**: the arm motors' ``ctrlrange`` of the MJCF; the sum is clamped per joint.
- **Watchdog**: a target older than ``stale_after`` (0.1 s) or a non-finite target, state or
  torque *holds the current position*: the EE target is latched to the EE pose at that instant
  (the elbow task and boundaries stay active) and :attr:`ImpedanceController.status` reports
  it; a fresh finite target resumes. Non-finite state: the last finite gravity torque is sent.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import yaml
from numpy.typing import NDArray

from sctkit.control.gains import ControllerConfig, ImpedanceGains, load_controller_config
from sctkit.control.kinematics import RobotKinematics
from sctkit.control.null_space import NullSpaceElbow
from sctkit.control.workspace import WorkspaceBoundaries
from sctkit.dsl.library import bundled_root
from sctkit.runtime.se3 import matrix_to_quat
from sctkit.sim.model import RobotModelError

__all__ = [
    "ARM_JOINTS",
    "ControllerStatus",
    "ImpedanceController",
    "factorization_damping",
    "load_elbow_targets",
    "pose_error",
]

Array = NDArray[np.float64]

ARM_JOINTS = ("a1", "a2", "a3", "a4", "a5", "a6", "a7")
"""The arm joints the controller drives."""


def pose_error(pose: Array, target: Array) -> Array:
    """``x̃ = [p − p_d; 2 sgn(w) v]``, ``(w, v)`` the quaternion of ``R R_dᵀ`` (world axes)."""
    quat = matrix_to_quat(pose[:3, :3] @ target[:3, :3].T)  # w >= 0
    out = np.empty(6)
    out[:3] = pose[:3, 3] - target[:3, 3]
    out[3:] = 2.0 * quat[1:]
    return out


def _sym_sqrt(mat: Array) -> Array:
    w, v = np.linalg.eigh(mat)
    out: Array = (v * np.sqrt(np.maximum(w, 0.0))) @ v.T
    return out


def factorization_damping(lam: Array, k_sqrt: Array, zeta: float) -> Array:
    """``D = ζ (A K₁ + K₁ A)`` with ``A = sqrt(Λ)`` and ``K₁ = sqrt(K)`` (given)."""
    a = _sym_sqrt(lam)
    out: Array = zeta * (a @ k_sqrt + k_sqrt @ a)
    return out


def load_elbow_targets(path: Path | None = None) -> dict[str, Array]:
    """``elbow_targets`` of ``robot/edan.yaml`` (positions in the base frame C)."""
    path = bundled_root() / "robot" / "edan.yaml" if path is None else path
    data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    targets = data.get("elbow_targets", {}) or {}
    return {str(k): np.asarray(v["xyz"], dtype=float) for k, v in targets.items()}


@dataclass
class ControllerStatus:
    """What the watchdog reports. ``fault`` is ``None`` while a fresh finite target is tracked."""

    fault: str | None = "no target"
    message: str = "holding the current pose: no target received yet"
    since: float = 0.0
    saturated: bool = False
    faults: int = 0
    """How many faults were raised since construction."""

    @property
    def ok(self) -> bool:
        """Whether the controller tracks a fresh, finite target."""
        return self.fault is None


class ImpedanceController:
    """The arm's torque controller at 1 kHz: ``τ = τ_imp + τ_null + τ_d,VE + τ_g``."""

    def __init__(
        self,
        mj_model: Any,
        kin: RobotKinematics | None = None,
        config: ControllerConfig | None = None,
        *,
        null_space: NullSpaceElbow | None = None,
        workspace: WorkspaceBoundaries | None = None,
        prefix: str = "",
        ee_site: str = "ee",
        elbow_site: str = "elbow",
        base_body: str = "base",
    ) -> None:
        """Set up the controller.

        Args:
            mj_model: The MuJoCo model (the robot alone or a scene holding it).
            kin: Its kinematics; built from ``mj_model`` when ``None``.
            config: The controller parameters; ``robot/controller.yaml`` when ``None``.
            null_space: The elbow task; built from ``config`` and ``robot/edan.yaml``'s
                elbow targets when ``None``.
            workspace: Virtual boundaries; none when ``None`` (an empty set).
            prefix: The robot's name prefix in ``mj_model``.
        """
        self.config = load_controller_config() if config is None else config
        self.kin = RobotKinematics(mj_model, prefix=prefix) if kin is None else kin
        gains: ImpedanceGains = self.config.impedance
        self.stiffness = np.asarray(gains.stiffness, dtype=float)
        self._k_sqrt = _sym_sqrt(self.stiffness)
        self.damping_ratio = gains.damping_ratio
        self.stale_after = gains.stale_after
        self.null_space = (
            NullSpaceElbow(self.config.null_space, load_elbow_targets())
            if null_space is None
            else null_space
        )
        self.workspace = (
            WorkspaceBoundaries(self.config.workspace) if workspace is None else workspace
        )
        self.ee_site, self.elbow_site, self.base_body = ee_site, elbow_site, base_body
        self.arm = self.kin.joints.dofs(ARM_JOINTS)
        """Robot dofs of the arm joints."""
        self.dof_index = self.kin.joints.dof_index
        self._arm_block = np.ix_(self.arm, self.arm)
        self.actuators, self.tau_min, self.tau_max = _arm_actuators(mj_model, prefix)
        self.gear = np.asarray(mj_model.actuator_gear[self.actuators, 0], dtype=float)
        self.status = ControllerStatus()
        self.target: Array | None = None
        """The EE target (4×4 world) being tracked (the held pose under a fault)."""
        self.last_update = -np.inf
        self._last_gravity = np.zeros(len(ARM_JOINTS))
        self.last: dict[str, Array] = {}
        """Terms of the last :meth:`compute`: ``error``, ``imp``, ``null``, ``ve``, ``g``, ``tau``,
        ``ee_pose``, ``ee_vel``, ``damping``."""

    # ------------------------------------------------------------------ targets and faults
    def set_target(self, pose: Array, time: float) -> bool:
        """A new EE target (4×4 world) at ``time`` (s). Returns whether it was accepted."""
        pose = np.asarray(pose, dtype=float)
        if pose.shape != (4, 4) or not np.isfinite(pose).all():
            self._fault("non-finite target", "target rejected (non-finite); holding", time)
            return False
        self.target = pose.copy()
        self.last_update = time
        if self.status.fault is not None:
            self.status.fault, self.status.message, self.status.since = None, "tracking", time
        return True

    def hold(self, reason: str, time: float) -> None:
        """Hold the current EE pose (latched at the next :meth:`compute`) and report ``reason``."""
        self._fault(reason, f"holding the current pose: {reason}", time)

    def _fault(self, fault: str, message: str, time: float) -> None:
        if self.status.fault != fault:
            self.status.faults += 1
        self.status.fault, self.status.message, self.status.since = fault, message, time
        self.target = None  # latched to the current pose at the next compute

    # ------------------------------------------------------------------ the control law
    def compute(self, qpos: Array, qvel: Array, time: float) -> Array:
        """The arm torques (7, N m, clamped) for the model's full ``qpos``, ``qvel`` at ``time``."""
        if not (np.isfinite(qpos).all() and np.isfinite(qvel).all()):
            if self.status.fault != "non-finite state":
                self._fault("non-finite state", "non-finite state; sending gravity torques", time)
            return np.clip(self._last_gravity, self.tau_min, self.tau_max)
        if (
            self.status.fault is None
            and self.target is not None
            and time - self.last_update > self.stale_after
        ):
            age = time - self.last_update
            self._fault("stale target", f"target {age * 1e3:.0f} ms old; holding", time)
        kin = self.kin
        kin.update(qpos)
        v = np.asarray(qvel, dtype=float)[self.dof_index]
        arm = self.arm
        pose = kin.frame_pose(self.ee_site)
        jac_full = kin.frame_jacobian(self.ee_site)
        jac = jac_full[:, arm]
        xd = jac_full @ v
        if self.target is None:
            self.target = pose.copy()
        err = pose_error(pose, self.target)
        m_arm = kin.mass_matrix()[self._arm_block]
        m_inv: Array = np.asarray(np.linalg.inv(m_arm), dtype=np.float64)
        # One eigen-decomposition of Λ⁻¹ = J M⁻¹ Jᵀ = V S Vᵀ gives Λ = V S⁻¹ Vᵀ and its
        # square root A = V S^-1/2 Vᵀ; eigenvalues floored near singularities.
        w, vec = np.linalg.eigh(jac @ m_inv @ jac.T)
        w = np.maximum(w, 1e-6 * max(float(w[-1]), 1e-12))
        lam = (vec / w) @ vec.T
        a = (vec / np.sqrt(w)) @ vec.T
        ak = a @ self._k_sqrt
        damping = self.damping_ratio * (ak + ak.T)
        tau_imp = -jac.T @ (self.stiffness @ err + damping @ xd)
        g = kin.gravity()[arm]
        tau_null = np.zeros(len(arm))
        if self.null_space.target_in_base is not None:
            jac_e_full = kin.frame_jacobian(self.elbow_site)[:3]
            tau_null = self.null_space.torque(
                kin.frame_pose(self.base_body),
                kin.frame_pose(self.elbow_site)[:3, 3],
                jac_e_full @ v,
                jac_e_full[:, arm],
                jac,
                lam,
                m_inv,
            )
        tau_ve = np.zeros(len(arm))
        if self.workspace.boundaries:
            states: dict[str, tuple[Array, Array, Array]] = {}
            for name in self.workspace.points:
                jl = jac_full[:3] if name == self.ee_site else kin.frame_jacobian(name)[:3]
                x = pose[:3, 3] if name == self.ee_site else kin.frame_pose(name)[:3, 3]
                states[name] = (x, jl @ v, jl[:, arm])
            tau_ve = self.workspace.torque(states, len(arm), ee=self.ee_site)
        tau = tau_imp + tau_null + tau_ve + g
        if not np.isfinite(tau).all():
            self._fault("non-finite torque", "non-finite torque; sending gravity torques", time)
            return np.clip(self._last_gravity, self.tau_min, self.tau_max)
        self._last_gravity = g
        out: Array = np.clip(tau, self.tau_min, self.tau_max)
        self.status.saturated = bool((out != tau).any())
        self.last = {
            "error": err,
            "imp": tau_imp,
            "null": tau_null,
            "ve": tau_ve,
            "g": g,
            "tau": out,
            "ee_pose": pose,
            "ee_vel": xd,
            "damping": damping,
        }
        return out

    def apply(self, d: Any, time: float | None = None) -> Array:
        """:meth:`compute` on MuJoCo data ``d`` and write the arm motors' ``ctrl``."""
        tau = self.compute(d.qpos, d.qvel, d.time if time is None else time)
        d.ctrl[self.actuators] = tau / self.gear
        return tau


def _arm_actuators(mj_model: Any, prefix: str) -> tuple[NDArray[np.intp], Array, Array]:
    """The motor of each arm joint and its joint-torque limits (``ctrlrange`` × gear)."""
    ids: list[int] = []
    lo: list[float] = []
    hi: list[float] = []
    for name in ARM_JOINTS:
        jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name)
        found = [
            a
            for a in range(mj_model.nu)
            if mj_model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
            and mj_model.actuator_trnid[a, 0] == jid
        ]
        if jid < 0 or not found:
            raise RobotModelError(f"no motor drives the arm joint {prefix + name!r}")
        a = found[0]
        ids.append(a)
        gear = float(mj_model.actuator_gear[a, 0])
        if mj_model.actuator_ctrllimited[a]:
            lo.append(float(mj_model.actuator_ctrlrange[a, 0]) * gear)
            hi.append(float(mj_model.actuator_ctrlrange[a, 1]) * gear)
        else:
            lo.append(-np.inf)
            hi.append(np.inf)
    return np.array(ids, dtype=np.intp), np.array(lo), np.array(hi)
