"""The 1 kHz closed loop: interpolator → impedance controller (+ platform) → ``mj_step``.

One :meth:`ControlLoop.step` is one control tick at the model's ``timestep``:

1. the desired EE pose: the :class:`~sctkit.control.interpolator.FrameInterpolator`'s output
   at the current time when one is given (feed it with its ``set_target`` at 30 Hz), else the
   pose last given to :meth:`ControlLoop.set_target` (re-sent every tick, so the controller's
   stale-target watchdog only fires when nobody drives the loop); with neither, the
   controller holds the current pose;
2. the arm torques (:meth:`ImpedanceController.apply`);
3. with a :class:`~sctkit.control.platform.PlatformController`: the EE position in the
   manipulator base W (body ``arm_base``) and the measured wheel velocities (sensors
   ``wheel_l_vel``, ``wheel_r_vel``) give the wheel motor torques (``wheel_l``, ``wheel_r``);
4. ``mj_step``, then the **divergence guard**.

**Divergence guard.** After every step the loop raises :class:`SimulationDiverged` when

- an entry of ``qpos``, ``qvel`` or ``qacc`` is not finite, or MuJoCo's own check fired
  (``mjWARN_BADQPOS``/``BADQVEL``/``BADQACC``: MuJoCo then *resets* the data silently, which
  would otherwise hide the blow-up and restart the clock at 0);
- the kinetic energy (``d.energy[1]``, MuJoCo's ``mj_energyVel``; the loop enables
  ``mjENBL_ENERGY`` in the model's ``opt.enableflags``) exceeds ``max_energy`` (1e4 J; the
  chair at full speed has ~15 J), or grows by more than ``energy_jump`` (×100) in one tick
  above ``energy_floor`` (1 J).

The message is one line: the simulated time and where, the joint (by name, with the
component for a free joint) of the first non-finite entry or of the largest velocity.
:meth:`ControlLoop.run` takes a bounded number of ticks (``ceil(seconds / timestep)``) and
never waits on anything else, so a loop cannot hang.
"""

from __future__ import annotations

import math
import time
from typing import Any, NamedTuple

import mujoco
import numpy as np
from numpy.typing import NDArray

from sctkit.control.gains import WorkspaceGains
from sctkit.control.impedance import ARM_JOINTS, ELBOW_JOINT, ImpedanceController
from sctkit.control.interpolator import FrameInterpolator
from sctkit.control.platform import PlatformController
from sctkit.control.workspace import (
    Boundary,
    Capsule,
    Cylinder,
    Plane,
    Sphere,
    WorkspaceBoundaries,
)
from sctkit.errors import SctError
from sctkit.sim import _fastloop
from sctkit.sim._tick import (
    CAPSULE,
    CYLINDER,
    PLANE,
    SPHERE,
    energy_tripped,
    minimum_jerk,
    synergy_command,
    watch_contacts,
)
from sctkit.sim.layout import Ctl, Guard, Hand, Ints, ParkFields, PParams, PState, pack, size
from sctkit.sim.model import RobotModelError

__all__ = [
    "ControlLoop",
    "HandDrive",
    "Park",
    "Ride",
    "SimulationDiverged",
    "dof_name",
    "qpos_name",
]

Array = NDArray[np.float64]

JOINT_KP = np.array([400.0, 400.0, 250.0, 250.0, 100.0, 60.0, 40.0])
"""Parking: joint stiffness (N m/rad), a1 ... a7."""
JOINT_KD = 2.0 * np.sqrt(JOINT_KP * 0.5)
"""Parking: joint damping (N m s/rad), near critical for ~0.5 kg m² of reflected inertia."""
MAX_KINETIC_ENERGY = 1e4
"""Kinetic energy (J) above which the simulation counts as diverged."""

ENERGY_JUMP = 100.0
"""Growth factor of the kinetic energy within one tick that counts as a blow-up."""

ENERGY_FLOOR = 1.0
"""Energy (J) below which no jump is judged (starting from rest every growth is large)."""

_FREE_QPOS = ("x", "y", "z", "qw", "qx", "qy", "qz")
_FREE_DOF = ("vx", "vy", "vz", "wx", "wy", "wz")
_BALL_QPOS = ("qw", "qx", "qy", "qz")
_BALL_DOF = ("wx", "wy", "wz")


ELBOW_INDEX = ARM_JOINTS.index(ELBOW_JOINT)
"""The elbow among the arm's joints (the platform's ``elbow_margin`` watches its limits)."""


class SimulationDiverged(SctError):
    """The simulation blew up (non-finite state or energy); the message says when and where."""

    def __init__(self, message: str, time: float, where: str) -> None:
        super().__init__(message)
        self.time = time
        """Simulated time (s) of the tick that diverged."""
        self.where = where
        """The joint (and component) named in the report."""


def _joint_label(m: Any, jid: int, offset: int, names: tuple[str, ...]) -> str:
    name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, jid) or f"joint {jid}"
    jtype = int(m.jnt_type[jid])
    if jtype == mujoco.mjtJoint.mjJNT_FREE:
        return f"{name}.{names[offset]}"
    if jtype == mujoco.mjtJoint.mjJNT_BALL:
        return f"{name}.{(_BALL_QPOS if len(names) == 7 else _BALL_DOF)[offset]}"
    return name


def dof_name(m: Any, dof: int) -> str:
    """The joint of velocity index ``dof`` by name (``floating_base.vx`` for a free joint)."""
    jid = int(m.dof_jntid[dof])
    return _joint_label(m, jid, dof - int(m.jnt_dofadr[jid]), _FREE_DOF)


def qpos_name(m: Any, index: int) -> str:
    """The joint of position index ``index`` by name (``floating_base.qw`` for a free joint)."""
    adr = np.asarray(m.jnt_qposadr)
    jid = int(np.searchsorted(adr, index, side="right") - 1)
    return _joint_label(m, jid, index - int(adr[jid]), _FREE_QPOS)


def _id(m: Any, kind: Any, name: str) -> int:
    i = int(mujoco.mj_name2id(m, kind, name))
    if i < 0:
        raise RobotModelError(f"the control loop needs {name!r} in the model")
    return i


class HandDrive(NamedTuple):
    """The hand's synergy loop, run before every tick of :meth:`ControlLoop.advance`:
    ``ctrl = clip(gain (velocity − v), ±effort)`` with ``v`` the grasp tendon's velocity."""

    tendon: int
    actuator: int
    velocity: float
    gain: float
    effort: float

    def tick(self, d: Any) -> None:
        v = float(d.ten_velocity[self.tendon])
        d.ctrl[self.actuator] = synergy_command(self.velocity, v, self.gain, self.effort)


class Park(NamedTuple):
    """Parking: the arm's joints from ``start`` to ``goal`` in joint space, minimum-jerk over
    ``seconds`` from time ``t0`` (``q_d = q₀ + (10 s³ − 15 s⁴ + 6 s⁵)(q_g − q₀)``, ``s`` the
    elapsed fraction, at most 1), held by :meth:`ControlLoop._hold_joints`."""

    t0: float
    seconds: float
    start: Array
    goal: Array

    def target(self, t: float) -> Array:
        """``q_d`` at time ``t``."""
        out: Array = self.start + minimum_jerk(t, self.t0, self.seconds) * (self.goal - self.start)
        return out


class Ride(NamedTuple):
    """Riding with the chair: the interpolator reset at every tick to ``pose``, a pose in the
    frame of body ``body`` (the chair), so the hand moves with the chair instead of lagging
    behind it in the world (:meth:`sctkit.run.simulation.Simulation._ride`)."""

    body: int
    pose: Array

    def target(self, d: Any) -> Array:
        """The pose in the world at the data's last forward pass."""
        frame = np.eye(4)
        frame[:3, :3] = d.xmat[self.body].reshape(3, 3)
        frame[:3, 3] = d.xpos[self.body]
        out: Array = frame @ self.pose
        return out


def _mass_index(m: Any, dofs: NDArray[np.int64]) -> NDArray[np.int64]:
    """Where ``M[a, b]`` of each pair of ``dofs`` is in MuJoCo's sparse ``M`` (``d.M``: the
    lower triangle by rows, ``M_rowadr``, ``M_rownnz``, ``M_colind``)."""
    n = len(dofs)
    out = np.zeros((n, n), dtype=np.int64)
    for i, a in enumerate(dofs.tolist()):
        for j, b in enumerate(dofs.tolist()):
            row, col = max(a, b), min(a, b)
            start = int(m.M_rowadr[row])
            cols = np.asarray(m.M_colind[start : start + int(m.M_rownnz[row])])
            where = np.flatnonzero(cols == col)
            if where.size != 1:
                raise RobotModelError(f"M[{row}, {col}] of two arm dofs is not in the sparse M")
            out[i, j] = start + int(where[0])
    return out


def _pack_zones(
    zones: list[Boundary], sites: dict[str, int], gains: WorkspaceGains | None = None
) -> tuple[Any, Any, Any, Any, Any]:
    """Boundaries as :func:`sctkit.sim._tick.zone_penetration` reads them: kinds, geometry rows (and
    each zone's stiffness and damping, ``gains``' where it has none), the clearance of each
    zone for each site (NaN: it does not keep that site out), the sites; and the output row
    of :func:`sctkit.sim._fastloop._boundaries` (the EE's force, the deepest depth now and
    since it was last read)."""
    names = sorted(sites)
    kind = np.zeros(len(zones), dtype=np.int64)
    geo = np.zeros((len(zones), 10))
    clear = np.full((len(zones), len(names)), np.nan)
    for i, b in enumerate(zones):
        if isinstance(b, Plane):
            kind[i], geo[i, :3], geo[i, 3:6] = PLANE, b.point, b.normal
        elif isinstance(b, Sphere):
            kind[i], geo[i, :3], geo[i, 6] = SPHERE, b.center, b.radius
        elif isinstance(b, Capsule):
            kind[i], geo[i, :3], geo[i, 3:6], geo[i, 6] = CAPSULE, b.start, b.end, b.radius
        elif isinstance(b, Cylinder):
            kind[i], geo[i, :3], geo[i, 3:6], geo[i, 6] = CYLINDER, b.center, b.axis, b.radius
            geo[i, 7] = math.inf if b.half_length is None else b.half_length
        else:
            raise TypeError(f"the compiled ticks cannot test a {type(b).__name__}")
        if gains is not None:
            geo[i, 8] = gains.stiffness if b.stiffness is None else b.stiffness
            geo[i, 9] = gains.damping if b.damping is None else b.damping
        for j, n in enumerate(names):
            if n in b.points:
                clear[i, j] = b.clearance.get(n, 0.0)
    ids = np.array([sites[n] for n in names], dtype=np.int64)
    return kind, geo, clear, ids, np.zeros(5)


class _FastTicks:
    """The arrays of :func:`sctkit.sim._fastloop.run_ticks` for one loop, and the exchange of
    the platform's and the controller's state with it. Their layouts:

    - ``ints``: sites ``ee``, ``elbow``; bodies: the controller's base, the first arm link
      (whose subtree's gravity the arm carries), ``arm_base`` (W); the grasp tendon and the
      hand's actuator; the wheel actuators (l, r) and the wheel velocity sensors' addresses
      (l, r); the body a ride is in; the elbow joint's ``qpos`` address.
    - ``ctl``: elbow task on, its damping ratio, the arm subtree's mass; out: the last target
      (3×4, row-major); riding, parking; ``settled``.
    - ``hand``: on, the velocity, gain and effort of :class:`HandDrive`.
    - ``park``: ``t0``, seconds, start (7), goal (7), ``JOINT_KP``, ``JOINT_KD``.
    - ``pstate``: ``η_d`` (2), ``τ_b`` (2), the PI's integrals (2), odometry x, y, θ, v, ω.
    - ``pparams``: on, command on, enabled; ``D_adm`` (2), limits (2), ``K_WB`` (2),
      ``x_min, r_x, y_min, y_max``, ``M_adm`` (2), wheel radius, track, ``k_p, k_i``, the left
      wheel's torque range, the command (2), the right wheel's torque range; the elbow's
      margin and ``K_e``, the elbow joint's range (2).
    - ``guard``: ``max_energy``, ``energy_jump``, ``energy_floor``; in/out the last energy;
      out: whether the last torque saturated.
    """

    def __init__(self, loop: ControlLoop) -> None:
        m, ctl = loop.model, loop.controller
        prefix = loop.prefix

        def ident(kind: Any, name: str) -> int:
            return _id(m, kind, prefix + name)

        site, body = mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_BODY
        first_link = int(m.jnt_bodyid[_id(m, mujoco.mjtObj.mjOBJ_JOINT, prefix + ARM_JOINTS[0])])
        self.ints = np.zeros(size(Ints), dtype=np.int64)
        self.ints[Ints.EE_SITE] = ident(site, ctl.ee_site)
        self.ints[Ints.ELBOW_SITE] = ident(site, ctl.elbow_site)
        self.ints[Ints.BASE_BODY] = ident(body, ctl.base_body)
        self.ints[Ints.SUBTREE] = first_link
        self.ints[Ints.ARM_BASE] = ident(body, "arm_base")
        if loop.platform is not None:
            self.ints[Ints.WHEEL_LEFT], self.ints[Ints.WHEEL_RIGHT] = loop._wheels
            self.ints[Ints.SENSOR_LEFT], self.ints[Ints.SENSOR_RIGHT] = loop._wheel_sensors
        self.ints[Ints.ELBOW_QPOS] = loop.arm_qpos_index[ELBOW_INDEX]
        self.elbow_limits = loop.elbow_limits
        self.gravity = np.array(m.opt.gravity, dtype=float)
        self.ctl = np.zeros(size(Ctl))
        self.ride = np.eye(4)
        n = len(ARM_JOINTS)
        self.park = np.zeros(ParkFields.JOINTS + 4 * n)
        self.park[ParkFields.JOINTS + 2 * n : ParkFields.JOINTS + 3 * n] = JOINT_KP
        self.park[ParkFields.JOINTS + 3 * n :] = JOINT_KD
        self.parked: Park | None = None
        """The :class:`Park` whose path ``park`` holds."""
        self.ctl[Ctl.SUBTREE_MASS] = float(m.body_subtreemass[first_link])
        self.zero3 = np.zeros(3)
        self.actuators = np.ascontiguousarray(ctl.actuators, dtype=np.int64)
        self.arm = np.ascontiguousarray(loop.arm_dof_index, dtype=np.int64)
        self.arm_q = np.ascontiguousarray(loop.arm_qpos_index, dtype=np.int64)
        if not (np.diff(self.arm) > 0).all():
            raise RobotModelError("the arm joints must come in MuJoCo's dof order")
        self.hand = np.zeros(size(Hand))
        self.pstate = np.zeros(size(PState))
        self.pparams = np.zeros(size(PParams))
        self.guard = np.zeros(size(Guard))
        self.guard[Guard.MAX_ENERGY] = loop.max_energy
        self.guard[Guard.ENERGY_JUMP] = loop.energy_jump
        self.guard[Guard.ENERGY_FLOOR] = loop.energy_floor
        d = self.data = loop.data
        mj = _fastloop.MJ
        assert mj is not None
        # the libmujoco functions, the model and data and the data's arrays (views of buffers
        # MuJoCo allocates once per MjData: each attribute access is a pybind call)
        self.mujoco: tuple[Any, ...] = (mj.addresses, m._address, d._address, d.qpos, d.qvel)
        self.mujoco += (d.qacc, d.ctrl)
        self.mujoco += (d.site_xpos, d.site_xmat, d.xpos, d.xmat, d.sensordata, d.ten_velocity)
        self.mujoco += (d.energy, d.M, _mass_index(m, self.arm))
        self.qfrc_bias = d.qfrc_bias
        self.renew()

    def renew(self) -> None:
        """New arrays for the ticks' outputs (the EE pose, the controller's terms): the last
        ones went to the controller's ``last`` as they are (no copies, :meth:`store_controller`),
        so the next ticks must not write into them."""
        n = len(ARM_JOINTS)
        self.pose = np.empty((4, 4))  # the ticks write its top 3x4
        self.pose[3] = (0.0, 0.0, 0.0, 1.0)
        self.err, self.xd, self.damping = np.zeros(6), np.zeros(6), np.zeros((6, 6))
        self.tau_imp, self.tau_null, self.g = np.zeros(n), np.zeros(n), np.zeros(n)
        self.elbow_err, self.tau = np.zeros(3), np.zeros(n)

    def load_platform(self, pc: PlatformController) -> None:
        """The platform's parameters and state into ``pparams`` and ``pstate``, each in one
        write in their layouts' order (30 a second: :func:`~sctkit.sim.layout.pack`'s checks
        by name cost 20 µs; :meth:`platform_fields` is the same by name, for the tests)."""
        self.pparams[:], self.pstate[:] = self.platform_values(pc)

    def platform_values(self, pc: PlatformController) -> tuple[list[float], list[float]]:
        """``pparams`` and ``pstate`` of :meth:`load_platform`, as lists in layout order."""
        gains, odo, pi = pc.gains, pc.odometry, pc.pi
        cmd = (0.0, 0.0) if pc.command is None else tuple(float(c) for c in pc.command)
        lo, hi = pi.lo.tolist(), pi.hi.tolist()
        params = [
            1.0,
            float(pc.command is not None),
            float(pc.enabled),
            *np.asarray(pc.damping, float).tolist(),
            *np.asarray(pc.limits, float).tolist(),
            *(float(k) for k in gains.stiffness),
            gains.x_min,
            gains.r_x,
            gains.y_min,
            gains.y_max,
            *np.asarray(pc.mass, float).tolist(),
            pc.drive.radius,
            pc.drive.track,
            pi.kp,
            pi.ki,
            lo[0],
            hi[0],
            *cmd,
            lo[1],
            hi[1],
            gains.elbow_margin,
            gains.elbow_stiffness,
            self.elbow_limits[0],
            self.elbow_limits[1],
            *np.asarray(pc.tau_ext, float).tolist(),
        ]
        state = [
            *np.asarray(pc.eta, float).tolist(),
            *np.asarray(pc.tau_b, float).tolist(),
            *np.asarray(pi.integral, float).tolist(),
            odo.x,
            odo.y,
            odo.theta,
            odo.v,
            odo.omega,
        ]
        return params, state

    def platform_fields(self, pc: PlatformController) -> tuple[Array, Array]:
        """``pparams`` and ``pstate`` of :meth:`load_platform` written field by field by name."""
        gains, odo = pc.gains, pc.odometry
        params, state = np.zeros(size(PParams)), np.zeros(size(PState))
        cmd = (0.0, 0.0) if pc.command is None else tuple(float(c) for c in pc.command)
        lo, hi = pc.pi.lo.tolist(), pc.pi.hi.tolist()
        pack(
            PParams,
            params,
            on=1.0,
            command_on=float(pc.command is not None),
            enabled=float(pc.enabled),
            damping=pc.damping,
            limits=pc.limits,
            k_wb=[float(k) for k in gains.stiffness],
            x_min=gains.x_min,
            r_x=gains.r_x,
            y_min=gains.y_min,
            y_max=gains.y_max,
            mass=pc.mass,
            wheel_radius=pc.drive.radius,
            track=pc.drive.track,
            kp=pc.pi.kp,
            ki=pc.pi.ki,
            left_lo=lo[0],
            left_hi=hi[0],
            command=cmd,
            right_lo=lo[1],
            right_hi=hi[1],
            elbow_margin=gains.elbow_margin,
            elbow_stiffness=gains.elbow_stiffness,
            elbow_lo=self.elbow_limits[0],
            elbow_hi=self.elbow_limits[1],
            tau_ext=pc.tau_ext,
        )
        pack(
            PState,
            state,
            eta=pc.eta,
            tau_b=pc.tau_b,
            integral=pc.pi.integral,
            odo_x=odo.x,
            odo_y=odo.y,
            odo_theta=odo.theta,
            odo_v=odo.v,
            odo_omega=odo.omega,
        )
        return params, state

    def store_platform(self, pc: PlatformController) -> None:
        x = self.pstate.tolist()
        pc.eta = np.array(x[PState.ETA : PState.ETA + 2])
        pc.tau_b = np.array(x[PState.TAU_B : PState.TAU_B + 2])
        pc.pi.integral = np.array(x[PState.INTEGRAL : PState.INTEGRAL + 2])
        odo = pc.odometry
        odo.x, odo.y, odo.theta = x[PState.ODO_X], x[PState.ODO_Y], x[PState.ODO_THETA]
        odo.v, odo.omega = x[PState.ODO_V], x[PState.ODO_OMEGA]

    def store_controller(self, ctl: ImpedanceController, t: float, elbow: bool) -> None:
        """The controller as the last compiled tick left it (as ``ImpedanceController._finish``
        does). The output arrays themselves go to the controller, and new ones are made for the
        next ticks (:meth:`renew`)."""
        target = np.empty((4, 4))
        target[:3] = self.ctl[Ctl.TARGET : Ctl.TARGET + 12].reshape(3, 4)
        target[3] = (0.0, 0.0, 0.0, 1.0)
        ctl.target, ctl.last_update = target, t
        ctl.status.saturated = bool(self.guard[Guard.SATURATED])
        if elbow:
            ctl.null_space.last_error = self.elbow_err
        ctl._record(
            self.err,
            self.tau_imp,
            self.tau_null,
            np.zeros(len(self.g)),
            self.g,
            self.tau,
            self.pose,
            self.xd,
            self.damping,
        )
        self.renew()


class ControlLoop:
    """The closed loop at the model's timestep (1 kHz for ``robot/edan.xml``).

    Args:
        model: The MuJoCo model (the robot or a scene holding it, names with ``prefix``).
        data: Its data, in the state to start from.
        controller: The arm's impedance controller.
        platform: Whole-body mode: the platform controller drives the wheels; ``None`` leaves
            the wheel motors' ``ctrl`` alone.
        workspace: Virtual boundaries, installed as the controller's ``workspace``.
        interpolator: The frame interpolator whose output is the controller's target.
        prefix: The robot's name prefix in ``model``.
        max_energy: Kinetic energy (J) that counts as divergence.
        energy_jump: Growth factor of the kinetic energy in one tick that counts as divergence.
        energy_floor: Energy (J) below which the growth is not judged.
    """

    def __init__(
        self,
        model: Any,
        data: Any,
        controller: ImpedanceController,
        *,
        platform: PlatformController | None = None,
        workspace: WorkspaceBoundaries | None = None,
        interpolator: FrameInterpolator | None = None,
        prefix: str = "",
        max_energy: float = MAX_KINETIC_ENERGY,
        energy_jump: float = ENERGY_JUMP,
        energy_floor: float = ENERGY_FLOOR,
    ) -> None:
        self.model, self.data, self.controller = model, data, controller
        self.prefix = prefix
        self.platform, self.interpolator = platform, interpolator
        if workspace is not None:
            controller.workspace = workspace
        self.workspace = controller.workspace
        self.max_energy, self.energy_jump, self.energy_floor = (
            float(max_energy),
            float(energy_jump),
            float(energy_floor),
        )
        self.dt = float(model.opt.timestep)
        model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
        self.target: Array | None = None
        """The pose re-sent to the controller every tick when there is no interpolator."""
        self.energy = 0.0
        """Kinetic energy (J) at the last tick."""
        self.ticks = 0
        self.joint_target: Array | None = None
        """Parking: while set, the arm holds these joint positions (joint-space PD with
        gravity compensation) instead of following the Cartesian impedance controller."""
        self.park: Park | None = None
        """Parking along a minimum-jerk joint path: while set, every tick sets
        :attr:`joint_target` from it."""
        joints = [_id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + n) for n in ARM_JOINTS]
        self.arm_qpos_index = np.array([int(model.jnt_qposadr[j]) for j in joints])
        self.arm_dof_index = np.array([int(model.jnt_dofadr[j]) for j in joints])
        elbow = joints[ELBOW_INDEX]
        self.elbow_limits = (float(model.jnt_range[elbow, 0]), float(model.jnt_range[elbow, 1]))
        """The elbow joint's range (rad): the platform's ``elbow_margin`` is measured from it."""
        self._warnings = (
            int(mujoco.mjtWarning.mjWARN_BADQPOS),
            int(mujoco.mjtWarning.mjWARN_BADQVEL),
            int(mujoco.mjtWarning.mjWARN_BADQACC),
        )
        self._warnings_seen = [int(data.warning[w].number) for w in self._warnings]
        if platform is not None:
            self._arm_base = _id(model, mujoco.mjtObj.mjOBJ_BODY, prefix + "arm_base")
            self._ee = _id(model, mujoco.mjtObj.mjOBJ_SITE, prefix + controller.ee_site)
            self._wheels = np.array(
                [
                    _id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + n)
                    for n in ("wheel_l", "wheel_r")
                ]
            )
            self._wheel_sensors = np.array(
                [
                    int(model.sensor_adr[_id(model, mujoco.mjtObj.mjOBJ_SENSOR, prefix + n)])
                    for n in ("wheel_l_vel", "wheel_r_vel")
                ]
            )

        self.fast = _fastloop.AVAILABLE
        """Whether :meth:`advance` runs the compiled ticks where it can."""
        self.compiled_ticks = 0
        """How many of the :attr:`ticks` ran compiled."""
        self.timer = np.zeros(4)
        """With ``timer[0]`` set (``sct bench``), the seconds spent in ``mj_step`` by the
        compiled ticks (``[1]``) and by the Python ticks (``[2]``), and in the compiled calls
        as a whole (``[3]``): cheap clocks, off by default."""
        self._fast: _FastTicks | None = None
        self._qvel_before = np.zeros(model.nv)
        self._t_last = 0.0
        self._zone_body: int | None = None
        """The body whose frame the workspace boundaries are written in (:meth:`set_zones`)."""
        self._zones: tuple[Any, ...] = _pack_zones([], {})
        """The boundaries packed for the compiled ticks: kinds, geometry, clearances, sites."""
        self._zones_of: list[Boundary] | None = None
        """The boundary list :attr:`_zones` was packed from."""
        self.watched: tuple[str, ...] = ()
        """The contact sensors :meth:`watch` follows, by name."""
        self._watch_adr = np.zeros(0, dtype=np.int64)
        self.watch_state = np.zeros((0, 3))
        """Per watched sensor, every tick: in contact now (1/0), contacts begun, the deepest
        penetration (m)."""

    def watch(self, sensors: list[str]) -> None:
        """Follow contact sensors (``found`` and ``dist``, as ``robot/edan.xml``'s person's)
        at every tick, compiled or not: :attr:`watch_state`."""
        ids = [_id(self.model, mujoco.mjtObj.mjOBJ_SENSOR, self.prefix + n) for n in sensors]
        self.watched = tuple(sensors)
        self._watch_adr = np.array([int(self.model.sensor_adr[i]) for i in ids], dtype=np.int64)
        self.watch_state = np.zeros((len(ids), 3))

    def set_zones(self, zones: list[Boundary]) -> None:
        """Workspace boundaries written in the frame of the controller's base body (the
        chair's: they move with it), for the Python and the compiled ticks alike."""
        ws = self.controller.workspace
        ws.boundaries = zones
        self._zone_body = _id(
            self.model, mujoco.mjtObj.mjOBJ_BODY, self.prefix + self.controller.base_body
        )
        self._zones = _pack_zones(zones, self._sites(zones), ws.gains)
        self._zones_of = zones
        self._frame_now()

    def _sites(self, zones: list[Boundary]) -> dict[str, int]:
        names = {p for b in zones for p in b.points}
        return {n: _id(self.model, mujoco.mjtObj.mjOBJ_SITE, self.prefix + n) for n in names}

    def _frame_now(self) -> None:
        """The boundaries' frame where its body is at the data's last forward pass."""
        if self._zone_body is None:
            return
        d, b = self.data, self._zone_body
        frame = np.eye(4)
        frame[:3, :3] = d.xmat[b].reshape(3, 3)
        frame[:3, 3] = d.xpos[b]
        self.controller.workspace.frame = frame

    # ------------------------------------------------------------------ parking
    def _hold_joints(self, d: Any) -> None:
        """Joint-space PD with gravity and Coriolis compensation towards :attr:`joint_target`:
        ``τ = K_q (q_d − q) − D_q q̇ + b(q, q̇)``, ``b`` MuJoCo's bias forces of the last
        forward pass, clamped to the motors' torque limits."""
        assert self.joint_target is not None
        ctl = self.controller
        q, v = d.qpos[self.arm_qpos_index], d.qvel[self.arm_dof_index]
        tau = JOINT_KP * (self.joint_target - q) - JOINT_KD * v + d.qfrc_bias[self.arm_dof_index]
        d.ctrl[ctl.actuators] = np.clip(tau, ctl.tau_min, ctl.tau_max) / ctl.gear

    # ------------------------------------------------------------------ inputs
    def set_target(self, pose: Array) -> None:
        """The EE target (4×4 world) sent every tick (used without an interpolator)."""
        self.target = np.array(pose, dtype=float)

    def ee_in_w(self) -> Array:
        """The EE position in the manipulator base W (body ``arm_base``), as in §2.3.2."""
        d = self.data
        rot = d.xmat[self._arm_base].reshape(3, 3)
        out: Array = rot.T @ (d.site_xpos[self._ee] - d.xpos[self._arm_base])
        return out

    # ------------------------------------------------------------------ the tick
    def step(self) -> None:
        """One control tick and ``mj_step``; raises :class:`SimulationDiverged` on a blow-up."""
        m, d = self.model, self.data
        t = float(d.time)
        if self.park is not None:
            self.joint_target = self.park.target(t)
        if self.interpolator is not None:
            pose, _ = self.interpolator.step(t)
            self.controller.set_target(pose, t)
        elif self.target is not None:
            self.controller.set_target(self.target, t)
        if self.joint_target is None:
            self._frame_now()
            self.controller.apply(d, t)
        else:
            self._hold_joints(d)
        if self.platform is not None:
            # site_xpos is from the last mj_step's forward pass: the state of this tick.
            wheel_vel = d.sensordata[self._wheel_sensors]
            elbow = (float(d.qpos[self.arm_qpos_index[ELBOW_INDEX]]), *self.elbow_limits)
            d.ctrl[self._wheels] = self.platform.step(
                self.ee_in_w(), wheel_vel, self.dt, elbow=elbow
            )
        qvel = d.qvel.copy()  # MuJoCo resets the data on a blow-up: keep the culprit
        if self.timer[0]:
            t0 = time.perf_counter()
            mujoco.mj_step(m, d)
            self.timer[2] += time.perf_counter() - t0
        else:
            mujoco.mj_step(m, d)
        if len(self._watch_adr):
            watch_contacts(d.sensordata, self._watch_adr, self.watch_state)
        self.ticks += 1
        self._check(t, qvel)

    def advance(
        self,
        until: float,
        hand: HandDrive | None = None,
        ride: Ride | None = None,
        *,
        settled: float = 0.0,
    ) -> None:
        """Ticks until the clock reaches ``until`` (s, within 1e-9): what :meth:`step` would
        do tick by tick, with ``hand`` (the hand's synergy loop) before each, and with ``ride``
        the interpolator reset to the ride's pose before each. With ``settled`` > 0 it stops
        early, before a tick, once the platform's desired twist is within it (``|η_d| ≤
        settled``, the chair come to rest). Where it can, one
        compiled call runs them all (:mod:`sctkit.sim._fastloop`): with an interpolator, the
        Cartesian controller (no parking), no workspace boundary and no controller fault. The
        compiled ticks stop where the Python tick must decide (a fault, the guard), which then
        runs that tick; the result is the same either way (``tests/sim/test_fastloop.py``)."""
        if not math.isfinite(until):
            raise ValueError(f"advance: the end time must be finite, got {until!r}")
        d = self.data
        pc = self.platform
        if settled > 0.0 and pc is None:
            raise ValueError("advance: settled needs the platform")
        while float(d.time) < until - 1e-9:
            if settled > 0.0 and pc is not None and float(np.abs(pc.eta).max()) <= settled:
                return
            if self.fast and self._compilable():
                code = self._fast_ticks(until, hand, ride, settled)
                if code == _fastloop.OK:
                    continue
                if code == _fastloop.CHECK:  # the tick from _t_last was done
                    self._check(self._t_last, self._qvel_before)
                    continue
            if ride is not None and self.interpolator is not None:
                self.interpolator.reset(ride.target(d), float(d.time))
            if hand is not None:
                hand.tick(d)
            self.step()

    def warm(self) -> None:
        """Load (or compile) the compiled ticks now, running none: a process's first call pays
        it (~45 ms from numba's cache), a cost of the setup rather than of the first step."""
        if self.fast and self._compilable():
            self._fast_ticks(float(self.data.time), None, None)

    def _compilable(self) -> bool:
        ctl = self.controller
        return (
            self.interpolator is not None
            and (self.joint_target is None or self.park is not None)
            and ctl.jit
            and ctl.status.fault is None
            and ctl.target is not None
            and (not ctl.workspace.boundaries or ctl.workspace.boundaries is self._zones_of)
        )

    def _fast_ticks(
        self, until: float, hand: HandDrive | None, ride: Ride | None, settled: float = 0.0
    ) -> int:
        """The compiled ticks up to ``until``; returns :func:`~sctkit.sim._fastloop.run_ticks`'s
        code after taking its state back into the Python objects."""
        d, ctl = self.data, self.controller
        fast = self._fast
        if fast is None or fast.data is not d:
            fast = self._fast = _FastTicks(self)
        interp = self.interpolator
        assert interp is not None
        istate = interp.export_state()
        k_neg, k_sqrt_zeta = ctl._gains()
        ns = ctl.null_space
        elbow = ns.target_in_base is not None
        fast.ctl[Ctl.ELBOW_ON], fast.ctl[Ctl.ELBOW_DAMPING] = float(elbow), float(ns.damping_ratio)
        elbow_target = ns.target_in_base if elbow else fast.zero3
        if hand is None:
            fast.hand[Hand.ON] = 0.0
        else:
            pack(
                Hand, fast.hand, on=1.0, velocity=hand.velocity, gain=hand.gain, effort=hand.effort
            )
            fast.ints[Ints.TENDON], fast.ints[Ints.HAND_ACTUATOR] = hand.tendon, hand.actuator
        park = self.park
        fast.ctl[Ctl.PARKING] = float(park is not None)
        if park is not None and park is not fast.parked:  # once per park, not per chunk
            n = len(ARM_JOINTS)
            fast.park[ParkFields.T0], fast.park[ParkFields.SECONDS] = park.t0, park.seconds
            fast.park[ParkFields.JOINTS : ParkFields.JOINTS + n] = park.start
            fast.park[ParkFields.JOINTS + n : ParkFields.JOINTS + 2 * n] = park.goal
            fast.parked = park
        if ride is None:
            fast.ctl[Ctl.RIDING] = 0.0
        else:
            fast.ctl[Ctl.RIDING], fast.ints[Ints.RIDE_BODY] = 1.0, ride.body
            fast.ride[:] = ride.pose
        if self.platform is not None:
            fast.load_platform(self.platform)
        fast.guard[Guard.ENERGY] = self.energy
        fast.ctl[Ctl.SETTLED] = settled
        timing = bool(self.timer[0])
        t0 = time.perf_counter() if timing else 0.0
        done, code, t_last = _fastloop.run_ticks(
            *fast.mujoco,
            float(until),
            self.dt,
            fast.gravity,
            istate,
            fast.ints,
            fast.ctl,
            k_neg,
            k_sqrt_zeta,
            elbow_target,
            ns.stiffness,
            ctl._eigenbasis,
            ctl.tau_min,
            ctl.tau_max,
            ctl.gear,
            fast.actuators,
            fast.arm,
            fast.arm_q,
            fast.hand,
            fast.ride,
            fast.park,
            fast.qfrc_bias,
            fast.pstate,
            fast.pparams,
            fast.guard,
            self._qvel_before,
            fast.pose,
            fast.err,
            fast.xd,
            fast.damping,
            fast.tau_imp,
            fast.tau_null,
            fast.g,
            fast.elbow_err,
            fast.tau,
            *self._zones,
            self._watch_adr,
            self.watch_state,
            self.timer,
        )
        if timing:
            self.timer[3] += time.perf_counter() - t0
        if ride is None:
            interp.import_state(istate)
        elif done:  # reset to the last tick's pose, at its time, as the Python ticks leave it
            last = fast.ctl[Ctl.TARGET : Ctl.TARGET + 12].reshape(3, 4)
            interp.reset(np.vstack((last, (0.0, 0.0, 0.0, 1.0))), istate[0])
        self.ticks += done
        self.compiled_ticks += done
        ws = ctl.workspace
        if done and ws.boundaries and park is None:  # the boundaries of the last tick
            out = self._zones[4]
            ws.total_force, ws.deepest = out[:3].copy(), float(out[3])
            ws.worst, out[4] = max(ws.worst, float(out[4])), 0.0
            if ws.deepest <= 0.0:
                ws.contacts = []
        self.energy = float(fast.guard[Guard.ENERGY])
        if self.platform is not None:
            fast.store_platform(self.platform)
        if done and park is not None:  # the controller only took the interpolator's target
            self.joint_target = park.target(float(t_last))
            ctl.target, ctl.last_update = interp.pose, float(istate[0])
        elif done:
            fast.store_controller(ctl, float(istate[0]), elbow)
        self._t_last = float(t_last)
        return int(code)

    def run(self, seconds: float) -> None:
        """``ceil(seconds / timestep)`` ticks (bounded: it never hangs)."""
        if not (math.isfinite(seconds) and seconds >= 0):
            raise ValueError(f"run: seconds must be finite and non-negative, got {seconds!r}")
        for _ in range(math.ceil(seconds / self.dt - 1e-9)):
            self.step()

    # ------------------------------------------------------------------ the guard
    def _fail(self, t: float, what: str, where: str) -> SimulationDiverged:
        return SimulationDiverged(f"simulation diverged at t = {t:.3f} s: {what}", t, where)

    def _fastest(self, qvel: Array) -> tuple[str, str]:
        """The joint of the first non-finite velocity, else of the largest; and a phrase."""
        bad = np.flatnonzero(~np.isfinite(qvel))
        dof = int(bad[0]) if bad.size else int(np.argmax(np.abs(qvel)))
        name = dof_name(self.model, dof)
        kind = "non-finite" if bad.size else "fastest"
        return name, f"{kind} joint {name!r} (qvel {float(qvel[dof]):.3g})"

    def _check(self, t: float, qvel_before: Array) -> None:
        """The guard after one ``mj_step`` from time ``t``, in its cheapest form first: MuJoCo's
        own check resets the data (its clock restarts at 0), non-finite entries make a dot
        product non-finite, and the energy is one number. Only a failed test looks further."""
        d = self.data
        if float(d.time) <= t:
            self._check_reset(t, qvel_before)
        if not math.isfinite(float(d.qpos @ d.qpos) + float(d.qvel @ d.qvel + d.qacc @ d.qacc)):
            self._check_finite(t)
        self._check_energy(t, qvel_before)

    def _check_reset(self, t: float, qvel_before: Array) -> None:
        """MuJoCo reset the data: which of its checks fired (``_warnings_seen`` holds the counts
        the data came with)."""
        m, d = self.model, self.data
        checks = zip(self._warnings, self._warnings_seen, ("qpos", "qvel", "qacc"), strict=True)
        for w, n0, what in checks:
            if int(d.warning[w].number) > n0:
                index = int(d.warning[w].lastinfo)
                name = qpos_name(m, index) if what == "qpos" else dof_name(m, index)
                culprit, phrase = self._fastest(qvel_before)
                raise self._fail(
                    t,
                    f"MuJoCo found a non-finite or huge {what} at joint {name!r} "
                    f"(index {index}) and reset the data; before the step: {phrase}",
                    culprit if what != "qpos" else name,
                )
        culprit, phrase = self._fastest(qvel_before)
        raise self._fail(t, f"MuJoCo reset the data; before the step: {phrase}", culprit)

    def _check_finite(self, t: float) -> None:
        m, d = self.model, self.data
        for what, arr in (("qpos", d.qpos), ("qvel", d.qvel), ("qacc", d.qacc)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                index = int(bad[0])
                name = qpos_name(m, index) if what == "qpos" else dof_name(m, index)
                raise self._fail(
                    t, f"non-finite {what} ({arr[index]}) at joint {name!r} (index {index})", name
                )

    def _check_energy(self, t: float, qvel_before: Array) -> None:
        d = self.data
        energy = float(d.energy[1])
        previous, self.energy = self.energy, energy
        blown, jumped = energy_tripped(
            energy, previous, self.max_energy, self.energy_jump, self.energy_floor
        )
        if blown or jumped:
            name, phrase = self._fastest(qvel_before)
            why = (
                f"kinetic energy {energy:.3g} J > {self.max_energy:.3g} J"
                if blown
                else f"kinetic energy jumped from {previous:.3g} J to {energy:.3g} J in one tick"
            )
            raise self._fail(t, f"{why}; {phrase}", name)
