"""Kinematics and rigid-body dynamics terms of the robot, with pinocchio, in MuJoCo's coordinates.

pinocchio's model is built from the very MJCF that MuJoCo simulates (``robot/edan.xml``,
:func:`sctkit.sim.model.robot_model_path`): there is no second, hand-kept description. This
module maps between the two libraries' vectors and gives what the controller of §2.3 needs:
frame poses ``f(q)``, frame Jacobians ``J(q)`` (EE and elbow), gravity torques ``τ_g(q)`` and
the joint-space mass matrix ``M(q)``.

Conventions (every input and output of :class:`RobotKinematics`):

- **Configurations are MuJoCo's** ``qpos`` (the model's full vector, so a scene's ``d.qpos``
  can be passed as it is): a free joint is ``x y z qw qx qy qz``. pinocchio's free flyer stores
  ``x y z qx qy qz qw``; :attr:`JointMap.qpos_of_q` reorders.
- **Velocities and generalized forces are MuJoCo's** ``qvel`` / ``qfrc``, over the robot's
  degrees of freedom only, in MuJoCo's dof order (:attr:`JointMap.dof_index` gives their
  addresses in the model's ``nv``; for ``robot/edan.xml`` alone that is ``0 .. nv-1``). For the
  free joint MuJoCo's velocity is the base origin's linear velocity *in world axes*, then the
  angular velocity in base axes; pinocchio's free flyer has both in base axes. With ``R`` the
  base orientation, ``v_pin = T v_mj``, ``T = diag(Rᵀ, I, I, ...)`` on the free joint's linear
  block; hence ``J_mj = J_pin T``, ``M_mj = Tᵀ M_pin T``, ``τ_mj = Tᵀ τ_pin``.
- **Poses** are 4×4 homogeneous matrices in the world frame.
- **Jacobians** are 6×nv, ``LOCAL_WORLD_ALIGNED``: rows 0–2 the linear velocity of the frame's
  origin, rows 3–5 its angular velocity, both in world axes. This is MuJoCo's ``mj_jacSite``
  (``jacp`` stacked over ``jacr``).

Known pitfall (pinocchio 4.1): ``buildModelFromMJCF`` drops the pose of a first *jointless*
body under ``<worldbody>``. The robot's top body carries the free joint at the identity pose,
so it does not apply, and :class:`RobotKinematics` checks every shared body and site pose
against MuJoCo when it is built, so a parser that reads the file differently is caught at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from sctkit.sim.model import RobotModelError, load_robot_model, robot_model_path

__all__ = ["CHECK_TOLERANCE", "JointMap", "RobotKinematics", "build_joint_map"]

Array = NDArray[np.float64]
Index = NDArray[np.intp]

CHECK_TOLERANCE = 1e-9
"""Largest difference (m, or rotation-matrix entry) allowed between pinocchio's and MuJoCo's
body and site poses when :class:`RobotKinematics` is built."""

# (nq, nv) of pinocchio's joint for each MuJoCo joint type.
_SIZES = {
    mujoco.mjtJoint.mjJNT_FREE: (7, 6),
    mujoco.mjtJoint.mjJNT_HINGE: (1, 1),
    mujoco.mjtJoint.mjJNT_SLIDE: (1, 1),
}


@dataclass(frozen=True)
class JointMap:
    """Where each robot joint sits in MuJoCo's and in pinocchio's vectors."""

    names: tuple[str, ...]
    """The robot's joints (pinocchio's names, without the MuJoCo prefix), in MuJoCo dof order."""
    qpos_of_q: Index
    """``q_pin = qpos[qpos_of_q]``: the ``qpos`` address of each of pinocchio's ``nq`` entries."""
    dof_index: Index
    """The MuJoCo dof addresses of the robot's dofs, ascending: robot dof ``k`` is model dof
    ``dof_index[k]``."""
    v_of_dof: Index
    """pinocchio's velocity index of robot dof ``k``."""
    free_joint: int | None
    """pinocchio's id of the free joint (the wheelchair), if any."""
    free_linear: Index
    """The robot dofs of the free joint's linear velocity (empty without a free joint)."""
    blocks: tuple[tuple[int, int], ...]
    """``(first robot dof, number of dofs)`` of each joint of :attr:`names`."""
    free_qpos: int | None
    """The ``qpos`` address of the free joint (its ``x y z qw qx qy qz``), if any."""

    @property
    def nv(self) -> int:
        """Number of robot dofs."""
        return len(self.dof_index)

    def dofs(self, joints: Sequence[str]) -> Index:
        """The robot dofs (indices into the robot's velocity vector) of some joints.

        Args:
            joints: Joint names, in the order wanted.

        Returns:
            The indices, joint by joint (six for a free joint).

        Raises:
            RobotModelError: A name is not a robot joint (the message lists them).
        """
        blocks = dict(zip(self.names, self.blocks, strict=True))
        out: list[int] = []
        for name in joints:
            if name not in blocks:
                raise RobotModelError(
                    f"unknown robot joint {name!r}; robot joints: {', '.join(self.names)}"
                )
            start, size = blocks[name]
            out.extend(range(start, start + size))
        return np.array(out, dtype=np.intp)

    def base_rotation(self, qpos: Array) -> Array:
        """The free joint's rotation matrix (world from base) in ``qpos``; identity without one."""
        if self.free_qpos is None:
            return np.eye(3)
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, np.asarray(qpos[self.free_qpos + 3 : self.free_qpos + 7]))
        return mat.reshape(3, 3)


def build_joint_map(mj_model: Any, model: Any, prefix: str = "") -> JointMap:
    """Match pinocchio's joints with MuJoCo's by name.

    Args:
        mj_model: The MuJoCo model (the robot alone, or a scene holding it).
        model: pinocchio's model of the robot's MJCF.
        prefix: What the scene prefixed the robot's joint names with (``""`` for the robot
            alone).

    Returns:
        The map. Robot joints are ordered by their MuJoCo dof address.

    Raises:
        RobotModelError: A pinocchio joint has no MuJoCo joint of that name and type, the free
            joint is not the robot's root or is not at the identity pose, or a joint type is
            not supported (ball joints).
    """
    qpos_of_q = np.zeros(model.nq, dtype=np.intp)
    dof_to_v: dict[int, int] = {}
    joints: list[tuple[int, str, int]] = []
    free_joint: int | None = None
    free_qpos: int | None = None
    free_dofs: list[int] = []
    for jid in range(1, model.njoints):
        name = str(model.names[jid])
        joint = model.joints[jid]
        mid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, prefix + name)
        if mid < 0:
            raise RobotModelError(f"pinocchio joint {name!r} has no MuJoCo joint {prefix + name!r}")
        jtype = mujoco.mjtJoint(int(mj_model.jnt_type[mid]))
        if jtype not in _SIZES:
            raise RobotModelError(f"joint {name!r}: MuJoCo joint type {jtype.name} not supported")
        if (joint.nq, joint.nv) != _SIZES[jtype]:
            raise RobotModelError(
                f"joint {name!r}: pinocchio reads it as {joint.shortname()} "
                f"(nq={joint.nq}, nv={joint.nv}), MuJoCo as {jtype.name}"
            )
        qadr, vadr = int(mj_model.jnt_qposadr[mid]), int(mj_model.jnt_dofadr[mid])
        if jtype == mujoco.mjtJoint.mjJNT_FREE:
            if free_joint is not None or int(model.parents[jid]) != 0:
                raise RobotModelError(f"joint {name!r}: a free joint must be the robot's root")
            if not model.jointPlacements[jid].isIdentity(CHECK_TOLERANCE):
                raise RobotModelError(
                    f"joint {name!r}: the free joint's body must be at the identity pose in the "
                    "file (MuJoCo's qpos is the world pose, pinocchio's is relative to the body)"
                )
            free_joint, free_qpos = jid, qadr
            free_dofs = [vadr, vadr + 1, vadr + 2]
            # x y z | qw qx qy qz  ->  x y z | qx qy qz qw
            order = [0, 1, 2, 4, 5, 6, 3]
            qpos_of_q[joint.idx_q : joint.idx_q + 7] = [qadr + k for k in order]
        else:
            qpos_of_q[joint.idx_q] = qadr
        for k in range(joint.nv):
            dof_to_v[vadr + k] = joint.idx_v + k
        joints.append((vadr, name, joint.nv))
    dof_index = np.array(sorted(dof_to_v), dtype=np.intp)
    position = {int(d): k for k, d in enumerate(dof_index)}
    joints.sort()
    return JointMap(
        names=tuple(name for _, name, _ in joints),
        qpos_of_q=qpos_of_q,
        dof_index=dof_index,
        v_of_dof=np.array([dof_to_v[int(d)] for d in dof_index], dtype=np.intp),
        free_joint=free_joint,
        free_linear=np.array([position[d] for d in free_dofs], dtype=np.intp),
        blocks=tuple((position[vadr], nv) for vadr, _, nv in joints),
        free_qpos=free_qpos,
    )


class RobotKinematics:
    """pinocchio's model of the robot, fed and read in MuJoCo's coordinates.

    Call :meth:`update` with a configuration, then read poses, Jacobians, gravity and the mass
    matrix for it. Not thread-safe: it owns one ``pinocchio.Data``.

    Example::

        kin = RobotKinematics()              # robot/edan.xml of the bundled library
        kin.update(d.qpos)                   # MuJoCo's qpos
        X_ee = kin.frame_pose("ee")          # 4×4, world
        J_ee = kin.frame_jacobian("ee")      # 6×nv, LOCAL_WORLD_ALIGNED, linear first
        tau_g = kin.gravity()[kin.joints.dofs(["a1", "a2", "a3", "a4", "a5", "a6", "a7"])]
    """

    def __init__(self, mj_model: Any = None, *, path: Path | None = None, prefix: str = "") -> None:
        """Build pinocchio's model from the MJCF and check it against MuJoCo's.

        Args:
            mj_model: The MuJoCo model the configurations come from (the robot alone or a
                scene holding it); compiled from ``path`` when ``None``.
            path: The robot's MJCF; the bundled ``robot/edan.xml`` when ``None``.
            prefix: The prefix of the robot's joint, body and site names in ``mj_model``.

        Raises:
            RobotModelError: The file cannot be read, the joints do not match, or pinocchio
                places a body or site differently from MuJoCo (beyond :data:`CHECK_TOLERANCE`).
        """
        self.path = robot_model_path() if path is None else path
        """The MJCF both models come from."""
        if mj_model is None:
            mj_model = load_robot_model(self.path)
        try:
            self.model = pin.buildModelFromMJCF(str(self.path))
            """pinocchio's model (its own joint order and velocity conventions)."""
        except (RuntimeError, ValueError) as exc:
            raise RobotModelError(f"{self.path}: pinocchio cannot read it: {exc}") from exc
        self.data = self.model.createData()
        """pinocchio's workspace for the last :meth:`update`."""
        self.joints = build_joint_map(mj_model, self.model, prefix)
        """The joint map between the two libraries."""
        self._prefix = prefix
        self._frame_ids: dict[str, int] = {}
        # Fast paths: pinocchio's dof order is usually MuJoCo's, and the free joint's linear
        # dofs are consecutive.
        order = self.joints.v_of_dof
        self._order: Index | None = None if np.array_equal(order, np.arange(len(order))) else order
        lin = self.joints.free_linear
        self._lin: slice | None = slice(int(lin[0]), int(lin[0]) + 3) if len(lin) else None
        self._lower = np.tril_indices(self.model.nv, -1)
        self._q = pin.neutral(self.model)
        self._rotation: Array | None = np.eye(3)
        self._check_against(mj_model)

    @property
    def nv(self) -> int:
        """Number of robot dofs (columns of the Jacobians)."""
        return self.joints.nv

    @property
    def q(self) -> Array:
        """pinocchio's configuration of the last :meth:`update`."""
        out: Array = self._q
        return out

    @property
    def base_rotation(self) -> Array:
        """World orientation ``R`` of the free joint's body at the last :meth:`update`
        (identity without a free joint); read from pinocchio's data on first use."""
        rot = self._rotation
        if rot is None:
            fj = self.joints.free_joint
            rot = np.eye(3) if fj is None else self.data.oMi[fj].rotation.copy()
            self._rotation = rot
        return rot

    def pin_configuration(self, qpos: Array) -> Array:
        """pinocchio's ``q`` for MuJoCo's ``qpos`` (the model's full vector)."""
        return np.asarray(qpos, dtype=float)[self.joints.qpos_of_q]

    def pin_velocity(self, qpos: Array, qvel: Array) -> Array:
        """pinocchio's ``v`` for MuJoCo's ``qvel`` (both the model's full vectors)."""
        v_dof = np.asarray(qvel, dtype=float)[self.joints.dof_index]
        lin = self.joints.free_linear
        if len(lin):
            v_dof[lin] = self.joints.base_rotation(qpos).T @ v_dof[lin]
        v = np.zeros(self.model.nv)
        v[self.joints.v_of_dof] = v_dof
        return v

    def update(self, qpos: Array) -> None:
        """Set the configuration: forward kinematics of every frame and the joint Jacobians.

        Args:
            qpos: MuJoCo's ``qpos`` of the model given at construction (its full ``nq``).
        """
        self._q = self.pin_configuration(qpos)
        pin.computeJointJacobians(self.model, self.data, self._q)
        pin.updateFramePlacements(self.model, self.data)
        self._rotation = None  # base_rotation reads it when needed

    def frame_id(self, name: str) -> int:
        """pinocchio's frame of a site (preferred) or body of the MJCF.

        Raises:
            RobotModelError: No site or body has that name (the message lists the sites).
        """
        fid = self._frame_ids.get(name)
        if fid is None:
            for kind in (pin.FrameType.OP_FRAME, pin.FrameType.BODY):
                if self.model.existFrame(name, kind):
                    fid = int(self.model.getFrameId(name, kind))
                    break
            else:
                sites = sorted(f.name for f in self.model.frames if f.type == pin.OP_FRAME)
                raise RobotModelError(
                    f"no site or body {name!r} in {self.path.name}; sites: {', '.join(sites)}"
                )
            self._frame_ids[name] = fid
        return fid

    def frame_pose(self, name: str) -> Array:
        """World pose (4×4) of a site or body at the last :meth:`update`: ``f(q)`` of §2.3.1."""
        return np.array(self.data.oMf[self.frame_id(name)].homogeneous)

    def frame_jacobian(self, name: str) -> Array:
        """Jacobian of a site or body at the last :meth:`update`: ``ẋ = J(q) q̇`` of §2.3.1.

        Returns:
            6×nv, LOCAL_WORLD_ALIGNED (rows: linear velocity of the frame's origin, then
            angular velocity, world axes) over the robot dofs in MuJoCo's velocity convention.
        """
        jac = pin.getFrameJacobian(
            self.model, self.data, self.frame_id(name), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        out = np.array(jac) if self._order is None else jac[:, self._order]
        if self._lin is not None:
            out[:, self._lin] = out[:, self._lin] @ self.base_rotation.T
        return out

    def gravity(self) -> Array:
        """Gravity torques ``τ_g(q)`` at the last :meth:`update` (§2.3.1, eq. 1).

        Returns:
            nv generalized forces in MuJoCo's convention: what ``qfrc_bias`` is at zero
            velocity; applying them holds the robot against gravity.
        """
        g = pin.computeGeneralizedGravity(self.model, self.data, self._q)
        out = np.array(g) if self._order is None else g[self._order]
        if self._lin is not None:
            out[self._lin] = self.base_rotation @ out[self._lin]
        return out

    def mass_matrix(self) -> Array:
        """Joint-space mass matrix ``M(q)`` (rotor inertias included) at the last :meth:`update`.

        Returns:
            nv×nv, symmetric, in MuJoCo's velocity convention: what ``mj_fullM`` gives.
        """
        out = np.array(pin.crba(self.model, self.data, self._q))
        out[self._lower] = out.T[self._lower]  # crba fills the upper triangle only
        if self._order is not None:
            out = out[np.ix_(self._order, self._order)]
        if self._lin is not None:
            rot, lin = self.base_rotation, self._lin
            out[lin, :] = rot @ out[lin, :]
            out[:, lin] = out[:, lin] @ rot.T
        return out

    def _check_against(self, mj_model: Any) -> None:
        """Compare body and site poses with MuJoCo at a configuration that moves every joint."""
        d = mujoco.MjData(mj_model)
        qpos = mj_model.qpos0.copy()
        for jid in range(1, self.model.njoints):
            mid = mujoco.mj_name2id(
                mj_model, mujoco.mjtObj.mjOBJ_JOINT, self._prefix + str(self.model.names[jid])
            )
            adr = int(mj_model.jnt_qposadr[mid])
            if mj_model.jnt_type[mid] == mujoco.mjtJoint.mjJNT_FREE:
                qpos[adr : adr + 7] = [0.3, -0.2, 0.1, 0.9, 0.1, -0.3, 0.2]
                qpos[adr + 3 : adr + 7] /= np.linalg.norm(qpos[adr + 3 : adr + 7])
            elif mj_model.jnt_limited[mid]:
                lo, hi = mj_model.jnt_range[mid]
                qpos[adr] = lo + (0.37 + 0.05 * (jid % 5)) * (hi - lo)
            else:
                qpos[adr] = 0.7 + 0.1 * jid
        d.qpos[:] = qpos
        mujoco.mj_kinematics(mj_model, d)
        self.update(qpos)
        worst, where = 0.0, ""
        for frame in self.model.frames:
            if frame.type == pin.OP_FRAME:
                obj, xpos, xmat = mujoco.mjtObj.mjOBJ_SITE, d.site_xpos, d.site_xmat
            elif frame.type == pin.BODY:
                obj, xpos, xmat = mujoco.mjtObj.mjOBJ_BODY, d.xpos, d.xmat
            else:
                continue
            mid = mujoco.mj_name2id(mj_model, obj, self._prefix + frame.name)
            if mid < 0:
                continue
            placement = self.data.oMf[self.model.getFrameId(frame.name, frame.type)]
            err = max(
                float(np.abs(placement.translation - xpos[mid]).max()),
                float(np.abs(placement.rotation - xmat[mid].reshape(3, 3)).max()),
            )
            if err > worst:
                worst, where = err, frame.name
        if worst > CHECK_TOLERANCE:
            raise RobotModelError(
                f"{self.path}: pinocchio places {where!r} {worst:.3g} away from MuJoCo "
                "(a parser difference; see sctkit.control.kinematics)"
            )
