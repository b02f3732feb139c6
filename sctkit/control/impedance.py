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

import importlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
import yaml
from numpy.typing import NDArray

from sctkit.control import _kernel
from sctkit.control._kernel import impedance_tick
from sctkit.control.gains import ControllerConfig, ImpedanceGains, load_controller_config
from sctkit.control.kinematics import RobotKinematics
from sctkit.control.null_space import NullSpaceElbow
from sctkit.control.workspace import WorkspaceBoundaries
from sctkit.dsl.library import bundled_root
from sctkit.sim.model import RobotModelError

__all__ = [
    "ARM_JOINTS",
    "ELBOW_JOINT",
    "ControllerStatus",
    "ImpedanceController",
    "factorization_damping",
    "load_elbow_targets",
    "pose_error",
]

Array = NDArray[np.float64]

ARM_JOINTS = ("a1", "a2", "a3", "a4", "a5", "a6", "a7")
"""The arm joints the controller drives."""
ELBOW_JOINT = "a4"
"""The arm's elbow joint (the ``elbow`` site lies on its axis)."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _scipy_lapack() -> tuple[Any, Any, Any]:
    """LAPACK's drivers without numpy.linalg's per-call overhead (~5 µs on a 6×6), when scipy
    is installed; ``None`` otherwise and numpy.linalg runs the same factorizations."""
    try:
        lapack: Any = importlib.import_module("scipy.linalg.lapack")
    except ImportError:  # pragma: no cover - scipy is optional
        return None, None, None
    return lapack.dpotrf, lapack.dtrtrs, lapack.dsyev


_dpotrf, _dtrtrs, _dsyev = _scipy_lapack()


def pose_error(pose: Array, target: Array) -> Array:
    """``x̃ = [p − p_d; 2 sgn(w) v]``, ``(w, v)`` the quaternion of ``R R_dᵀ`` (world axes).

    The quaternion is :func:`sctkit.runtime.se3.matrix_to_quat`'s (Shepperd's method, unit,
    ``w ≥ 0``), here on Python floats: on a 3×3 matrix numpy's per-call overhead dominates.
    """
    (a00, a01, a02, ax), (a10, a11, a12, ay), (a20, a21, a22, az), _ = pose.tolist()
    (b00, b01, b02, bx), (b10, b11, b12, by), (b20, b21, b22, bz), _ = target.tolist()
    # R R_dᵀ
    r00 = a00 * b00 + a01 * b01 + a02 * b02
    r01 = a00 * b10 + a01 * b11 + a02 * b12
    r02 = a00 * b20 + a01 * b21 + a02 * b22
    r10 = a10 * b00 + a11 * b01 + a12 * b02
    r11 = a10 * b10 + a11 * b11 + a12 * b12
    r12 = a10 * b20 + a11 * b21 + a12 * b22
    r20 = a20 * b00 + a21 * b01 + a22 * b02
    r21 = a20 * b10 + a21 * b11 + a22 * b12
    r22 = a20 * b20 + a21 * b21 + a22 * b22
    tr = r00 + r11 + r22
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(1.0 + r00 - r11 - r22)
        w, x, y, z = (r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s
    elif r11 > r22:
        s = 2.0 * math.sqrt(1.0 + r11 - r00 - r22)
        w, x, y, z = (r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s
    else:
        s = 2.0 * math.sqrt(1.0 + r22 - r00 - r11)
        w, x, y, z = (r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s
    k = 2.0 / math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0:
        k = -k
    return np.array((ax - bx, ay - by, az - bz, k * x, k * y, k * z))


def _all_finite(x: Array) -> bool:
    """Whether every entry is finite."""
    return bool(np.isfinite(x).all())


def _inverse_product(mat: Array, jac: Array) -> Array:
    """``J M⁻¹ Jᵀ`` for a symmetric positive definite ``M`` given by its upper triangle.

    With the Cholesky factor ``M = Uᵀ U`` and ``X = U⁻ᵀ Jᵀ`` (one triangular solve),
    ``J M⁻¹ Jᵀ = Xᵀ X``.
    """
    if _dpotrf is not None and _dtrtrs is not None:
        chol, info = _dpotrf(mat, lower=0, clean=0)
        if info == 0:
            x, info = _dtrtrs(chol, jac.T, lower=0, trans=1)
            if info == 0:
                out: Array = x.T @ x
                return out
    sym = np.triu(mat) + np.triu(mat, 1).T
    out = jac @ np.linalg.solve(sym, jac.T)
    return out


def _eigh(mat: Array) -> tuple[Array, Array]:
    """Eigenvalues (ascending) and eigenvectors of a symmetric matrix (its lower triangle)."""
    if _dsyev is not None:
        w, v, info = _dsyev(mat, lower=1)
        if info == 0:
            return w, v
    w, v = np.linalg.eigh(mat)
    return w, v


def _as_slice(index: NDArray[np.intp]) -> slice | NDArray[np.intp]:
    """``index`` as a slice when it is a run of consecutive integers (a view, not a copy)."""
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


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
        # -- the tick's precomputed indices and constants (pinocchio's vectors) --
        joints = self.kin.joints
        pin_arm = joints.v_of_dof[self.arm]
        self._pin_arm: slice | NDArray[np.intp] = _as_slice(pin_arm)
        """Pinocchio's velocity indices of the arm joints."""
        if isinstance(self._pin_arm, slice):
            self._m_block: Any = (self._pin_arm, self._pin_arm)
        else:  # keep the upper triangle of M the upper one of the block: ascending indices
            if not (np.diff(pin_arm) > 0).all():
                raise RobotModelError("the arm joints must come in pinocchio's dof order")
            self._m_block = np.ix_(pin_arm, pin_arm)
        self._v_src = np.empty(self.kin.model.nv, dtype=np.intp)
        self._v_src[joints.v_of_dof] = joints.dof_index
        lin = joints.v_of_dof[joints.free_linear]
        self._pin_lin: slice | NDArray[np.intp] | None = _as_slice(lin) if len(lin) else None
        self._fid_ee = self.kin.frame_id(ee_site)
        self._fid_elbow = self.kin.frame_id(elbow_site)
        self._fid_base = self.kin.frame_id(base_body)
        self._jst = np.zeros((9, len(ARM_JOINTS)))
        self._gain_terms: tuple[Array, float, Array, Array] = (
            self.stiffness,
            self.damping_ratio,
            -self.stiffness,
            self.damping_ratio * self._k_sqrt,
        )
        """``K_x`` and ζ they were made from, ``−K_x`` and ``ζ K₁``."""
        self._f_null = np.zeros(9)
        self._free_columns = np.eye(6, 3)
        self._free_columns_linear = np.eye(3)
        self._limits = list(zip(self.tau_min.tolist(), self.tau_max.tolist(), strict=True))
        self.jit = _kernel.AVAILABLE
        """Whether :meth:`compute` runs the compiled algebra (numba installed and
        ``SCTKIT_NO_JIT`` unset); ``False`` runs the numpy statement of the same law."""
        self._arm_index = np.ascontiguousarray(pin_arm, dtype=np.int64)
        self._lin_index = np.ascontiguousarray(lin, dtype=np.int64)
        nv_pin = self.kin.model.nv
        self._no_elbow = (np.zeros((6, nv_pin)), np.eye(4), np.zeros(3), np.zeros(3))
        self._zero_torque = np.zeros(len(ARM_JOINTS))
        self._eigenbasis = np.eye(6)
        """The eigenvectors of the last tick's ``Λ⁻¹``: the compiled eigen-solver's start."""
        self.last: dict[str, Array] = {}
        """Terms of the last :meth:`compute`: ``error``, ``imp``, ``null``, ``ve``, ``g``, ``tau``,
        ``ee_pose``, ``ee_vel``, ``damping``."""

    # ------------------------------------------------------------------ targets and faults
    def set_target(self, pose: Array, time: float) -> bool:
        """A new EE target (4×4 world) at ``time`` (s). Returns whether it was accepted."""
        pose = np.asarray(pose, dtype=float)
        if pose.shape != (4, 4) or not _all_finite(pose):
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
        """The arm torques (7, N m, clamped) for the model's full ``qpos``, ``qvel`` at ``time``.

        One tick costs a handful of pinocchio passes (joint Jacobians and frame placements, CRBA,
        gravity) and the algebra: the arm block of ``M`` is factored once (Cholesky), ``J M⁻¹``
        of the EE and the elbow are formed once and shared by ``Λ``, the elbow's Cartesian mass
        and the null-space projector. With numba the algebra is one compiled call
        (:mod:`sctkit.control._kernel`, ~10× faster); while a point penetrates a workspace
        boundary, or with :attr:`jit` off, :meth:`_compute_numpy` states it with numpy.
        """
        qpos = np.asarray(qpos, dtype=float)
        qvel = np.asarray(qvel, dtype=float)
        # one dot product each: NaN and ±inf propagate (and a state so large that its square
        # overflows counts as non-finite too); np.isfinite(...).all() costs 3 µs a vector
        if not math.isfinite(float(qpos @ qpos) + float(qvel @ qvel)):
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
        data = kin.data
        kin.update(qpos)
        pose: Array = data.oMf[self._fid_ee].homogeneous  # a copy
        if self.target is None:
            self.target = pose.copy()
        if self.jit and not self._penetrating(pose):
            return self._compute_compiled(qvel, pose, time)
        return self._compute_numpy(qvel, pose, time)

    def _penetrating(self, pose: Array) -> bool:
        """Whether a point penetrates a workspace boundary (``τ_d,VE ≠ 0``); it then takes the
        numpy path, which computes the boundaries' points and Jacobians."""
        ws = self.workspace
        if not ws.boundaries:
            return False
        positions = {
            name: pose[:3, 3] if name == self.ee_site else self.kin.frame_pose(name)[:3, 3]
            for name in ws.points
        }
        if ws.any_penetration(positions):
            return True
        ws.total_force = np.zeros(3)
        ws.contacts, ws.deepest = [], 0.0
        return False

    def _compute_compiled(self, qvel: Array, pose: Array, time: float) -> Array:
        """:func:`sctkit.control._kernel.impedance_tick`: the algebra of :meth:`_compute_numpy`
        (no boundary penetrated) in one compiled call."""
        kin = self.kin
        model, data = kin.model, kin.data
        elbow = self.null_space.target_in_base is not None
        jee = pin.getFrameJacobian(model, data, self._fid_ee, _LWA)
        if elbow:
            je = pin.getFrameJacobian(model, data, self._fid_elbow, _LWA)
            base = data.oMf[self._fid_base].homogeneous
            elbow_pos = data.oMf[self._fid_elbow].translation
            elbow_target = self.null_space.target_in_base
        else:
            je, base, elbow_pos, elbow_target = self._no_elbow
        k_neg, k_sqrt_zeta = self._gains()
        n = len(self.arm)
        err, xd, damping = np.empty(6), np.empty(6), np.empty((6, 6))
        tau_imp, tau_null, g, tau = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        elbow_err = np.zeros(3)
        impedance_tick(
            jee,
            je,
            qvel[self._v_src],
            self._lin_index,
            self._arm_index,
            pin.crba(model, data, kin.q),
            pin.computeGeneralizedGravity(model, data, kin.q),
            pose,
            self.target,
            k_neg,
            k_sqrt_zeta,
            elbow,
            base,
            elbow_pos,
            elbow_target,
            self.null_space.stiffness,
            self.null_space.damping_ratio,
            self._zero_torque,
            self._eigenbasis,
            err,
            xd,
            damping,
            tau_imp,
            tau_null,
            g,
            elbow_err,
            tau,
        )
        if elbow:
            self.null_space.last_error = elbow_err
        return self._finish(tau, err, tau_imp, tau_null, np.zeros(n), g, pose, xd, damping, time)

    def _compute_numpy(self, qvel: Array, pose: Array, time: float) -> Array:
        """The control law with numpy (the statement of record; the compiled path must agree)."""
        kin = self.kin
        model, data = kin.model, kin.data
        # MuJoCo's velocities in pinocchio's order. The chair's linear dofs are world
        # translations in MuJoCo: their Jacobian columns are [I; 0] for every frame
        # (J_mj = J_pin T, and pinocchio's LOCAL_WORLD_ALIGNED columns are [R; 0], R Rᵀ = I)
        v = qvel[self._v_src]
        lin = self._pin_lin
        sa = self._pin_arm
        # stacked arm Jacobians: rows 0-5 the EE's, rows 6-8 the elbow's linear ones
        jst = self._jst
        jee = pin.getFrameJacobian(model, data, self._fid_ee, _LWA)
        if lin is not None:
            jee[:, lin] = self._free_columns
        xd = jee @ v
        jst[:6] = jee[:, sa]
        jac = jst[:6]
        assert self.target is not None  # compute latched it
        err = pose_error(pose, self.target)
        elbow = self.null_space.target_in_base is not None
        if elbow:
            je = pin.getFrameJacobian(model, data, self._fid_elbow, _LWA)[:3]
            if lin is not None:
                je[:, lin] = self._free_columns_linear
            ve = je @ v
            jst[6:] = je[:, sa]
            js = jst
        else:
            js = jac
        # [J; J_e] M⁻¹ [J; J_e]ᵀ (Λ⁻¹, J M⁻¹ J_eᵀ, J_e M⁻¹ J_eᵀ) by a Cholesky factorization
        # of the arm block of M (its upper triangle, which CRBA fills)
        jmj = _inverse_product(pin.crba(model, data, kin.q)[self._m_block], js)
        # One eigen-decomposition of Λ⁻¹ = J M⁻¹ Jᵀ = V S Vᵀ gives Λ = V S⁻¹ Vᵀ and its
        # square root A = V S^-1/2 Vᵀ; eigenvalues floored near singularities.
        w, vec = _eigh(jmj[:6, :6])
        floor = 1e-6 * max(float(w[-1]), 1e-12)
        if w[0] < floor:
            w = np.maximum(w, floor)
        vs = vec / np.sqrt(w)  # V S^-1/2
        a = vs @ vec.T
        lam = vs @ vs.T
        k_neg, k_sqrt_zeta = self._gains()
        ak = a @ k_sqrt_zeta  # ζ A K₁;  (ζ A K₁)ᵀ = ζ K₁ A
        damping = ak + ak.T
        tau_imp: Array = jac.T @ (k_neg @ err - damping @ xd)
        g = pin.computeGeneralizedGravity(model, data, kin.q)[sa]
        if elbow:
            # τ_null = −N J_eᵀ f_e = −(τ₀ − Jᵀ Λ J M⁻¹ τ₀), τ₀ = J_eᵀ f_e, with
            # J M⁻¹ τ₀ = (J M⁻¹ J_eᵀ) f_e: τ_null = [J; J_e]ᵀ [Λ (J M⁻¹ J_eᵀ) f_e; −f_e]
            f_e = self.null_space.elbow_force(
                data.oMf[self._fid_base],
                data.oMf[self._fid_elbow].translation,
                ve,
                jmj.diagonal()[6:],
            )
            fn = self._f_null
            fn[:6] = lam @ (jmj[:6, 6:] @ f_e)
            fn[6:] = f_e
            fn[6:] *= -1.0
            tau_null: Array = jst.T @ fn
            tau = tau_imp + tau_null
        else:
            tau_null = np.zeros(len(self.arm))
            tau = tau_imp.copy()
        tau_ve = self._workspace_torque(pose, xd, jee, qvel)
        if tau_ve is not None:
            tau += tau_ve
        else:
            tau_ve = np.zeros(len(self.arm))
        tau += g
        return self._finish(tau, err, tau_imp, tau_null, tau_ve, g, pose, xd, damping, time)

    def _finish(
        self,
        tau: Array,
        err: Array,
        tau_imp: Array,
        tau_null: Array,
        tau_ve: Array,
        g: Array,
        pose: Array,
        xd: Array,
        damping: Array,
        time: float,
    ) -> Array:
        """The finiteness check and the torque limits of the summed ``tau``; records
        :attr:`last`."""
        # on floats: np.clip and np.isfinite cost more than the loop on seven values
        saturated = False
        clamped = tau.tolist()
        for i, (lo, hi) in enumerate(self._limits):
            x = clamped[i]
            if not -math.inf < x < math.inf:  # NaN or ±inf
                self._fault("non-finite torque", "non-finite torque; sending gravity torques", time)
                return np.clip(self._last_gravity, self.tau_min, self.tau_max)
            if x < lo:
                clamped[i], saturated = lo, True
            elif x > hi:
                clamped[i], saturated = hi, True
        out = np.array(clamped) if saturated else tau
        self.status.saturated = saturated
        self._record(err, tau_imp, tau_null, tau_ve, g, out, pose, xd, damping)
        return out

    def _record(
        self,
        err: Array,
        tau_imp: Array,
        tau_null: Array,
        tau_ve: Array,
        g: Array,
        tau: Array,
        pose: Array,
        xd: Array,
        damping: Array,
    ) -> None:
        """Keep a tick's terms in :attr:`last` (and ``g`` for a fault's gravity torques)."""
        self._last_gravity = g
        self.last = {
            "error": err,
            "imp": tau_imp,
            "null": tau_null,
            "ve": tau_ve,
            "g": g,
            "tau": tau,
            "ee_pose": pose,
            "ee_vel": xd,
            "damping": damping,
        }

    def _gains(self) -> tuple[Array, Array]:
        """``−K_x`` and ``ζ K₁``, remade if :attr:`stiffness` or :attr:`damping_ratio` changed."""
        k, zeta, k_neg, k_sqrt_zeta = self._gain_terms
        if k is not self.stiffness or zeta != self.damping_ratio:
            if k is not self.stiffness:
                self._k_sqrt = _sym_sqrt(self.stiffness)
            k, zeta = self.stiffness, self.damping_ratio
            k_neg, k_sqrt_zeta = -k, zeta * self._k_sqrt
            self._gain_terms = (k, zeta, k_neg, k_sqrt_zeta)
        return k_neg, k_sqrt_zeta

    def _workspace_torque(self, pose: Array, xd: Array, jee: Array, qvel: Array) -> Array | None:
        """``τ_d,VE``, or ``None`` when no point penetrates any boundary (the sum is then 0).

        The early-out is exact: a boundary acts only on a penetrating point (depth > 0), so
        when none does, only the positions are needed (no Jacobian) and the term is zero.
        """
        ws = self.workspace
        if not ws.boundaries:
            return None
        kin = self.kin
        ee = self.ee_site
        positions = {
            name: pose[:3, 3] if name == ee else kin.frame_pose(name)[:3, 3] for name in ws.points
        }
        if not ws.any_penetration(positions):
            ws.total_force = np.zeros(3)
            ws.contacts, ws.deepest = [], 0.0
            return None
        arm = self.arm
        v = qvel[self.dof_index]
        states: dict[str, tuple[Array, Array, Array]] = {}
        for name, x in positions.items():
            if name == ee:
                states[name] = (x, xd[:3], jee[:3, self._pin_arm])
            else:
                jl = kin.frame_jacobian(name)[:3]
                states[name] = (x, jl @ v, jl[:, arm])
        return ws.torque(states, len(arm), ee=ee)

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
