"""The 1 kHz ticks between two 30 Hz steps in one compiled call (numba + libmujoco).

:meth:`sctkit.sim.runner.ControlLoop.step` is the statement of one tick in Python: the frame
interpolator, the impedance controller (pinocchio for the kinematics, the compiled algebra of
:mod:`sctkit.control._kernel`), the hand's synergy loop, the platform and ``mj_step``, then the
divergence guard. Run 1000 times a second from Python, the calls between them (~20 pybind
calls, attribute access, small arrays) cost more than the physics. :func:`run_ticks` runs the
same tick in a compiled loop, for all the ticks up to the next 30 Hz step:

1. the interpolator's :func:`~sctkit.control.interpolator._advance` (the same Python function,
   compiled through numba's ``register_jitable``) gives the controller's target;
2. the values the Python tick reads *before* ``mj_step`` are read (the wheel velocity sensors,
   the grasp tendon's velocity, the EE and the manipulator base W: MuJoCo's last forward pass);
3. ``mj_step1`` (kinematics, ``M``, sensors at the current state), then the controller's terms
   straight from MuJoCo: the EE and elbow Jacobians (``mj_jacSite``), the arm's block of ``M``
   (read from MuJoCo's sparse ``M`` at the addresses of ``M_rowadr``/``M_colind``), the
   gravity torques ``τ_g = −m_s J_cᵀ g`` of the arm's subtree (mass ``m_s``, centre-of-mass
   Jacobian ``J_c``, ``mj_jacSubtreeCom``: the generalized gravity of every arm joint, whose
   downstream bodies are exactly that subtree's below it); the algebra is
   :func:`~sctkit.control._kernel.impedance_tick`;
4. the torque limits, the hand's and the platform's commands (the platform's steps are the same
   functions as :class:`~sctkit.control.platform.PlatformController`'s), then ``mj_step2``;
5. the guard's cheap tests: the clock (``mj_getState``) went back (MuJoCo reset the data), a
   dot product for finiteness, the kinetic energy's bound and jump.

It stops early, with a code, where the Python tick must decide: a non-finite state or torque
before the step (the tick is then left to Python, which faults and holds), or a guard test
after it (Python's :meth:`~sctkit.sim.runner.ControlLoop._check` then judges and reports).
``tests/sim/test_fastloop.py`` holds one compiled tick equal to the numpy statement of the law
to 1e-9 (these terms included) and whole runs equal to the Python ticks.

libmujoco is called through ctypes with the addresses of the bindings' ``MjModel``/``MjData``
(``_address``); the functions are passed as arguments, so numba can cache the compiled loop.
The cache lives in a folder named by a hash of the sources the loop compiles (this file, the
kernel, the interpolator and the platform): numba itself only notices changes to this file.
"""

from __future__ import annotations

import ctypes
import glob
import hashlib
import importlib
import math
import os
import sys
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from sctkit.control import _kernel, interpolator, platform
from sctkit.sim import _tick, layout
from sctkit.sim.layout import Ctl, Guard, Hand, Ints, ParkFields, PParams, PState

__all__ = ["AVAILABLE", "Mujoco", "run_ticks"]

OK, NOT_DONE, CHECK = 0, 1, 2
"""Codes of :func:`run_ticks`: all ticks done; the last tick not done (non-finite state or
torque: Python runs it); the last tick done but the guard must look at it."""

_SOURCES = (
    *(Path(m.__file__ or "") for m in (_kernel, interpolator, platform, _tick, layout)),
    Path(__file__),
)


def _library() -> Any:
    """libmujoco as loaded by the Python bindings (the same file, so the same handle)."""
    here = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(glob.glob(os.path.join(here, pattern)))
        if found:
            return ctypes.CDLL(found[0])
    return None


class Mujoco:
    """The addresses of the libmujoco functions the loop calls (:data:`FUNCTIONS` order), then
    of the C library's ``clock_gettime`` (0 where there is none: the loop then times nothing)."""

    FUNCTIONS = (
        "mj_step1",
        "mj_step2",
        "mj_jacSite",
        "mj_jacSubtreeCom",
        "mj_getState",
    )

    def __init__(self, lib: Any) -> None:
        addresses = [ctypes.cast(getattr(lib, n), ctypes.c_void_p).value for n in self.FUNCTIONS]
        self.addresses = np.array([*addresses, _clock_address()], dtype=np.int64)


CLOCK_MONOTONIC = 1
"""Linux's id of the clock ``time.perf_counter`` reads."""


def _clock_address() -> int:
    """Where libc's ``clock_gettime`` is (Linux only; 0 elsewhere: no timing in the loop)."""
    if not sys.platform.startswith("linux"):
        return 0
    try:
        fn = ctypes.CDLL(None).clock_gettime
    except (OSError, AttributeError):  # pragma: no cover - glibc and musl have it
        return 0
    return int(ctypes.cast(fn, ctypes.c_void_p).value or 0)


def _load() -> tuple[Any, Mujoco | None]:
    if not _kernel.AVAILABLE or not hasattr(mujoco.MjData, "_address"):
        return None, None
    lib = _library()
    if lib is None:  # pragma: no cover - the bindings ship the library
        return None, None
    return _kernel._NUMBA, Mujoco(lib)


_NUMBA, MJ = _load()
AVAILABLE = MJ is not None
"""Whether the compiled ticks run (numba and libmujoco found, ``SCTKIT_NO_JIT`` unset)."""


def _codegen(last_is_int: bool, first_is_int: bool = False) -> Any:
    """LLVM for ``f(p_1, ..., p_n)``, ``f`` a C function at a run-time address (the first
    value) whose result is dropped, ``p_i`` pointers (64-bit integers) but an ``int`` last one
    if ``last_is_int``, an ``int`` first one if ``first_is_int``."""
    ir: Any = importlib.import_module("llvmlite.ir")  # numba's own dependency

    def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
        i64 = ir.IntType(64)
        params = [i64] * (len(values) - 1)
        if last_is_int:
            params[-1] = ir.IntType(32)
        if first_is_int:
            params[0] = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), params)
        fptr = builder.inttoptr(values[0], fnty.as_pointer())
        args = [
            builder.trunc(v, t) if t.width < v.type.width else v
            for v, t in zip(values[1:], params, strict=True)
        ]
        builder.call(fptr, args)
        return context.get_dummy_value()

    return codegen


# Foreign calls at an address passed as a number. A ctypes function in the code is a constant
# numba cannot cache; as an argument, numba types it in Python (~5 ms a call); a number is
# neither.
if _NUMBA is not None:
    types: Any = _NUMBA.types
    intrinsic: Any = importlib.import_module("numba.extending").intrinsic

    @intrinsic  # type: ignore[untyped-decorator]
    def _call2(typingctx: Any, addr: Any, m: Any, d: Any) -> Any:
        return types.void(addr, m, d), _codegen(False)

    @intrinsic  # type: ignore[untyped-decorator]
    def _call4i(typingctx: Any, addr: Any, m: Any, d: Any, a: Any, i: Any) -> Any:
        return types.void(addr, m, d, a, i), _codegen(True)

    @intrinsic  # type: ignore[untyped-decorator]
    def _call_i1(typingctx: Any, addr: Any, i: Any, a: Any) -> Any:
        return types.void(addr, i, a), _codegen(False, True)

    @intrinsic  # type: ignore[untyped-decorator]
    def _call5i(typingctx: Any, addr: Any, m: Any, d: Any, a: Any, b: Any, i: Any) -> Any:
        return types.void(addr, m, d, a, b, i), _codegen(True)


def _cache_dir() -> str:
    digest = hashlib.sha1(b"".join(p.read_bytes() for p in _SOURCES)).hexdigest()[:16]
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path(__file__).parent / "__pycache__")
    return os.path.join(base, f"fastloop-{digest}")


def _compile(fn: Any) -> Any:
    """``fn`` compiled and cached in :func:`_cache_dir` (numba reads its cache folder when the
    dispatcher is made)."""
    if _NUMBA is None:
        return fn
    from numba.extending import register_jitable

    for f in (
        interpolator._qmul,
        interpolator._qconj,
        interpolator._qlog,
        interpolator._qexp,
        interpolator._scale,
        interpolator._add,
        interpolator._sub,
        interpolator._norm,
        interpolator._clamp,
        interpolator._filter_exact,
        interpolator._reference,
        interpolator._advance,
        platform.h1,
        platform.h2,
        platform.elbow_force,
        platform.admittance_step,
        platform.pi_step,
        platform.odometry_step,
        platform.wheel_speeds,
        platform.chair_twist,
        interpolator._pose_matrix,
        _tick.synergy_command,
        _tick.minimum_jerk,
        _tick.energy_tripped,
        _tick.zone_penetration,
        _tick.watch_contacts,
    ):
        register_jitable(f)
    register_jitable(_boundaries)
    register_jitable(_seconds)
    config = _NUMBA.config
    saved = config.CACHE_DIR
    config.CACHE_DIR = _cache_dir()
    try:
        return _NUMBA.njit(cache=True, fastmath=False)(fn)
    finally:
        config.CACHE_DIR = saved


_advance = interpolator._advance
_reference = interpolator._reference
_h1, _h2 = platform.h1, platform.h2
_elbow_force = platform.elbow_force
_admittance_step, _pi_step = platform.admittance_step, platform.pi_step
_odometry_step = platform.odometry_step
_wheel_speeds, _chair_twist = platform.wheel_speeds, platform.chair_twist
_pose_matrix = interpolator._pose_matrix
_synergy_command, _minimum_jerk = _tick.synergy_command, _tick.minimum_jerk
_energy_tripped = _tick.energy_tripped
_zone_penetration = _tick.zone_penetration
_watch_contacts = _tick.watch_contacts
_impedance_tick = _kernel.impedance_tick


def _seconds(addr: int, ts: Any) -> float:
    """``clock_gettime(CLOCK_MONOTONIC)`` in seconds, ``ts`` a ``struct timespec`` (2 int64)."""
    _call_i1(addr, CLOCK_MONOTONIC, ts.ctypes.data)
    return float(ts[0]) + 1e-9 * float(ts[1])


def _boundaries(
    kind: Any,
    geo: Any,
    clear: Any,
    sites: Any,
    site_xpos: Any,
    xpos: Any,
    xmat: Any,
    body: int,
    qvel: Any,
    arm: Any,
    ee: int,
    fns: Any,
    mp: int,
    dp: int,
    jp: Any,
    jr: Any,
    tau_extra: Any,
    out: Any,
) -> None:
    """``τ_d,VE`` into ``tau_extra`` (WorkspaceBoundaries.torque): each site in a zone grown
    by its clearance (``clear[zone, site]``, NaN: the zone does not keep that site out) is
    pushed out with ``max(K p − D ẋ·n, 0) n``; the zones in the frame of ``body``, stiffness and
    damping in ``geo[:, 8:10]``. ``out``: the force on the EE site (3), the deepest depth."""
    for i in range(tau_extra.shape[0]):
        tau_extra[i] = 0.0
    out[0] = out[1] = out[2] = out[3] = 0.0
    nv = qvel.shape[0]
    for j in range(sites.shape[0]):
        site = sites[j]
        rx = site_xpos[site, 0] - xpos[body, 0]
        ry = site_xpos[site, 1] - xpos[body, 1]
        rz = site_xpos[site, 2] - xpos[body, 2]
        x = xmat[body, 0] * rx + xmat[body, 3] * ry + xmat[body, 6] * rz
        y = xmat[body, 1] * rx + xmat[body, 4] * ry + xmat[body, 7] * rz
        z = xmat[body, 2] * rx + xmat[body, 5] * ry + xmat[body, 8] * rz
        jacobian = False
        vx = vy = vz = 0.0
        for i in range(kind.shape[0]):
            c = clear[i, j]
            if c != c:
                continue
            depth, lx, ly, lz = _zone_penetration(kind[i], geo[i], x, y, z)
            depth += c
            if depth <= 0.0:
                continue
            if not jacobian:  # the site's linear Jacobian and velocity, once
                _call5i(fns[2], mp, dp, jp.ctypes.data, jr.ctypes.data, site)
                for col in range(nv):
                    vx += jp[0, col] * qvel[col]
                    vy += jp[1, col] * qvel[col]
                    vz += jp[2, col] * qvel[col]
                jacobian = True
            nx = xmat[body, 0] * lx + xmat[body, 1] * ly + xmat[body, 2] * lz
            ny = xmat[body, 3] * lx + xmat[body, 4] * ly + xmat[body, 5] * lz
            nz = xmat[body, 6] * lx + xmat[body, 7] * ly + xmat[body, 8] * lz
            mag = max(geo[i, 8] * depth - geo[i, 9] * (vx * nx + vy * ny + vz * nz), 0.0)
            fx, fy, fz = mag * nx, mag * ny, mag * nz
            for a in range(arm.shape[0]):
                col = arm[a]
                tau_extra[a] += jp[0, col] * fx + jp[1, col] * fy + jp[2, col] * fz
            if site == ee:
                out[0] += fx
                out[1] += fy
                out[2] += fz
            if depth > out[3]:
                out[3] = depth


def _ticks(  # one compiled loop, its arguments flat for numba
    fns: Any,
    mp: int,
    dp: int,
    qpos: Any,
    qvel: Any,
    qacc: Any,
    ctrl: Any,
    site_xpos: Any,
    site_xmat: Any,
    xpos: Any,
    xmat: Any,
    sensordata: Any,
    ten_velocity: Any,
    energy: Any,
    mass_sparse: Any,
    mass_index: Any,
    t_end: float,
    dt: float,
    gravity: Any,
    istate: Any,
    ints: Any,
    ctl: Any,
    k_neg: Any,
    k_sqrt_zeta: Any,
    elbow_target: Any,
    k_elbow: Any,
    basis: Any,
    tau_lo: Any,
    tau_hi: Any,
    gear: Any,
    actuators: Any,
    arm: Any,
    arm_q: Any,
    hand: Any,
    ride: Any,
    park: Any,
    qfrc_bias: Any,
    pstate: Any,
    pparams: Any,
    guard: Any,
    qvel_before: Any,
    out_pose: Any,
    err: Any,
    xd: Any,
    damping: Any,
    tau_imp: Any,
    tau_null: Any,
    g: Any,
    elbow_err: Any,
    tau: Any,
    zone_kind: Any,
    zone_geo: Any,
    zone_clear: Any,
    zone_sites: Any,
    zone_out: Any,
    watch_adr: Any,
    watch_state: Any,
    timer: Any,
) -> tuple[int, int, float]:
    """The ticks until MuJoCo's clock reaches ``t_end``; returns ``(ticks done,
    code, the start time of the last tick)``. The layouts of the state and parameter vectors
    are :class:`sctkit.sim.runner._FastTicks`'s. With ``timer[0]`` set (and a clock,
    ``fns[5]``), the seconds in ``mj_step1`` and ``mj_step2`` are added to ``timer[1]``."""
    nv = qvel.shape[0]
    n = arm.shape[0]
    ee, elbow_site, base_body, subtree, arm_base, tendon, hand_act = (
        ints[Ints.EE_SITE],
        ints[Ints.ELBOW_SITE],
        ints[Ints.BASE_BODY],
        ints[Ints.SUBTREE],
        ints[Ints.ARM_BASE],
        ints[Ints.TENDON],
        ints[Ints.HAND_ACTUATOR],
    )
    wheel_l, wheel_r, sensor_l, sensor_r = (
        ints[Ints.WHEEL_LEFT],
        ints[Ints.WHEEL_RIGHT],
        ints[Ints.SENSOR_LEFT],
        ints[Ints.SENSOR_RIGHT],
    )
    ride_body = ints[Ints.RIDE_BODY]
    elbow_q = ints[Ints.ELBOW_QPOS]
    riding = ctl[Ctl.RIDING] != 0.0
    parking = ctl[Ctl.PARKING] != 0.0
    bias = np.zeros(n)
    elbow = ctl[Ctl.ELBOW_ON] != 0.0
    zeta_elbow, subtree_mass = ctl[Ctl.ELBOW_DAMPING], ctl[Ctl.SUBTREE_MASS]
    jp = np.zeros((3, nv))
    jr = np.zeros((3, nv))
    jee = np.zeros((6, nv))
    je = np.zeros((6, nv))
    mass = np.zeros((nv, nv))
    jc = np.zeros((3, nv))
    gvec = np.zeros(nv)
    lin = np.zeros(0, dtype=np.int64)
    pose = out_pose
    target = np.eye(4)
    base = np.eye(4)
    elbow_pos = np.zeros(3)
    tau_extra = np.zeros(n)
    # the interpolator's state as tuples (the types of interpolator._advance)
    p = (istate[1], istate[2], istate[3])
    q = (istate[4], istate[5], istate[6], istate[7])
    v = (istate[8], istate[9], istate[10])
    w = (istate[11], istate[12], istate[13])
    p_ref = (istate[14], istate[15], istate[16])
    q_ref = (istate[17], istate[18], istate[19], istate[20])
    t_a = istate[21]
    p_a = (istate[22], istate[23], istate[24])
    q_a = (istate[25], istate[26], istate[27], istate[28])
    dp_seg = (istate[29], istate[30], istate[31])
    phi = (istate[32], istate[33], istate[34])
    t_q, wn, v_max, w_max = istate[35], istate[36], istate[37], istate[38]
    t_interp = istate[0]
    energy_prev = guard[Guard.ENERGY]
    clock = np.zeros(1)
    _call4i(fns[4], mp, dp, clock.ctypes.data, 1)  # mj_getState(mjSTATE_TIME): d.time
    t = clock[0]
    done = 0
    code = OK
    settled = ctl[Ctl.SETTLED]
    timing = timer[0] != 0.0 and fns[5] != 0
    ts = np.zeros(2, dtype=np.int64)
    physics = 0.0
    while t < t_end - 1e-9:
        if settled > 0.0 and max(abs(pstate[PState.ETA]), abs(pstate[PState.ETA + 1])) <= settled:
            break  # the chair came to rest (ControlLoop.advance's settled)
        # 1. the interpolator (FrameInterpolator.step at time t), or, riding with the chair,
        # the pose x_cmd in the chair frame (Simulation._ride: the interpolator reset to it)
        if riding:
            for i in range(3):
                for j in range(4):
                    acc = xpos[ride_body, i] if j == 3 else 0.0
                    for k in range(3):
                        acc += xmat[ride_body, 3 * i + k] * ride[k, j]
                    target[i, j] = acc
            t_interp = t
        elif t - t_interp > 0.0:
            p, q, v, w, p_ref, q_ref = _advance(
                p,
                q,
                v,
                w,
                p_ref,
                q_ref,
                _reference(p_a, q_a, dp_seg, phi, t_a, t_q, t),
                t - t_interp,
                wn,
                v_max,
                w_max,
            )
            t_interp = t
        if not riding:
            _pose_matrix(p, q, target)
        # the controller's test of the state (ImpedanceController.compute)
        s = 0.0
        for i in range(qpos.shape[0]):
            s += qpos[i] * qpos[i]
        for i in range(nv):
            s += qvel[i] * qvel[i]
        if not math.isfinite(s):
            code = NOT_DONE
            break
        # 2. what the Python tick reads from the last forward pass
        hand_v = ten_velocity[tendon]
        wl, wr = sensordata[sensor_l], sensordata[sensor_r]
        rx = site_xpos[ee, 0] - xpos[arm_base, 0]
        ry = site_xpos[ee, 1] - xpos[arm_base, 1]
        rz = site_xpos[ee, 2] - xpos[arm_base, 2]
        # EE in W = Rᵀ (x_ee − x_W), R row-major in xmat
        ee_x = xmat[arm_base, 0] * rx + xmat[arm_base, 3] * ry + xmat[arm_base, 6] * rz
        ee_y = xmat[arm_base, 1] * rx + xmat[arm_base, 4] * ry + xmat[arm_base, 7] * rz
        # 3. kinematics and dynamics at this state, then the control law; parking: the
        # joint-space PD with the bias forces of the last forward pass (_hold_joints)
        for i in range(n):
            bias[i] = qfrc_bias[arm[i]]
        if timing:
            physics -= _seconds(fns[5], ts)
        _call2(fns[0], mp, dp)
        if timing:
            physics += _seconds(fns[5], ts)
        if parking:
            blend = _minimum_jerk(t, park[ParkFields.T0], park[ParkFields.SECONDS])
            for i in range(n):
                q_d = park[ParkFields.JOINTS + i] + blend * (
                    park[ParkFields.JOINTS + n + i] - park[ParkFields.JOINTS + i]
                )
                j = arm[i]
                tau[i] = (
                    park[ParkFields.JOINTS + 2 * n + i] * (q_d - qpos[arm_q[i]])
                    - park[ParkFields.JOINTS + 3 * n + i] * qvel[j]
                    + bias[i]
                )
        else:
            _call5i(fns[2], mp, dp, jp.ctypes.data, jr.ctypes.data, ee)
            for c in range(nv):
                for r in range(3):
                    jee[r, c] = jp[r, c]
                    jee[3 + r, c] = jr[r, c]
            if elbow:
                _call5i(fns[2], mp, dp, jp.ctypes.data, jr.ctypes.data, elbow_site)
                for c in range(nv):
                    for r in range(3):
                        je[r, c] = jp[r, c]
                for r in range(3):
                    elbow_pos[r] = site_xpos[elbow_site, r]
                    for c in range(3):
                        base[r, c] = xmat[base_body, 3 * r + c]
                    base[r, 3] = xpos[base_body, r]
            # the arm's block of M straight from MuJoCo's sparse M (what mj_fullM would
            # scatter into all nv x nv, of which the law reads only this block)
            for i in range(n):
                for j in range(n):
                    mass[arm[i], arm[j]] = mass_sparse[mass_index[i, j]]
            _call4i(fns[3], mp, dp, jc.ctypes.data, subtree)
            for c in range(n):
                col = arm[c]
                gvec[col] = -subtree_mass * (
                    gravity[0] * jc[0, col] + gravity[1] * jc[1, col] + gravity[2] * jc[2, col]
                )
            for r in range(3):
                for c in range(3):
                    pose[r, c] = site_xmat[ee, 3 * r + c]
                pose[r, 3] = site_xpos[ee, r]
            if zone_kind.shape[0]:  # the workspace boundaries at this state (§2.3.3)
                _boundaries(
                    zone_kind,
                    zone_geo,
                    zone_clear,
                    zone_sites,
                    site_xpos,
                    xpos,
                    xmat,
                    base_body,
                    qvel,
                    arm,
                    ee,
                    fns,
                    mp,
                    dp,
                    jp,
                    jr,
                    tau_extra,
                    zone_out,
                )
                if zone_out[3] > zone_out[4]:
                    zone_out[4] = zone_out[3]
            _impedance_tick(
                jee,
                je,
                qvel,
                lin,
                arm,
                mass,
                gvec,
                pose,
                target,
                k_neg,
                k_sqrt_zeta,
                elbow,
                base,
                elbow_pos,
                elbow_target,
                k_elbow,
                zeta_elbow,
                tau_extra,
                basis,
                err,
                xd,
                damping,
                tau_imp,
                tau_null,
                g,
                elbow_err,
                tau,
            )
        # 4. torque limits (ImpedanceController._finish), hand, platform
        saturated = False
        finite = True
        for i in range(n):
            x = tau[i]
            if not -math.inf < x < math.inf:
                finite = False
            elif x < tau_lo[i]:
                tau[i] = tau_lo[i]
                saturated = True
            elif x > tau_hi[i]:
                tau[i] = tau_hi[i]
                saturated = True
        if not finite:
            code = NOT_DONE
            break
        guard[Guard.SATURATED] = 1.0 if saturated else 0.0
        for i in range(n):
            ctrl[actuators[i]] = tau[i] / gear[i]
        if hand[Hand.ON] != 0.0:  # Simulation._hand_tick
            ctrl[hand_act] = _synergy_command(
                hand[Hand.VELOCITY], hand_v, hand[Hand.GAIN], hand[Hand.EFFORT]
            )
        if pparams[PParams.ON] != 0.0:  # PlatformController.step
            if pparams[PParams.COMMAND_ON] != 0.0:  # direct command (v, ω)
                tb0 = pparams[PParams.DAMPING] * min(
                    max(pparams[PParams.COMMAND], -pparams[PParams.LIMITS]), pparams[PParams.LIMITS]
                )
                tb1 = pparams[PParams.DAMPING + 1] * min(
                    max(pparams[PParams.COMMAND + 1], -pparams[PParams.LIMITS + 1]),
                    pparams[PParams.LIMITS + 1],
                )
            elif pparams[PParams.ENABLED] != 0.0:  # whole-body: τ_b = K_WB diag(h1, h2)
                tb0 = pparams[PParams.K_WB] * _h1(
                    ee_x, ee_y, pparams[PParams.X_MIN], pparams[PParams.R_X]
                )
                tb0 += _elbow_force(  # 0 without a margin
                    qpos[elbow_q],
                    pparams[PParams.ELBOW_LO],
                    pparams[PParams.ELBOW_HI],
                    pparams[PParams.ELBOW_MARGIN],
                    pparams[PParams.ELBOW_STIFFNESS],
                )
                tb1 = pparams[PParams.K_WB + 1] * _h2(
                    ee_y, pparams[PParams.Y_MIN], pparams[PParams.Y_MAX]
                )
            else:
                tb0 = 0.0
                tb1 = 0.0
            pstate[PState.TAU_B], pstate[PState.TAU_B + 1] = tb0, tb1
            if pparams[PParams.COMMAND_ON] == 0.0 and pparams[PParams.ENABLED] != 0.0:
                tb0 += pparams[PParams.TAU_EXT]
                tb1 += pparams[PParams.TAU_EXT + 1]
            eta0, eta1 = _admittance_step(
                pstate[PState.ETA],
                pstate[PState.ETA + 1],
                tb0,
                tb1,
                pparams[PParams.MASS],
                pparams[PParams.MASS + 1],
                pparams[PParams.DAMPING],
                pparams[PParams.DAMPING + 1],
                pparams[PParams.LIMITS],
                pparams[PParams.LIMITS + 1],
                dt,
            )
            pstate[PState.ETA], pstate[PState.ETA + 1] = eta0, eta1
            radius, track = pparams[PParams.WHEEL_RADIUS], pparams[PParams.TRACK]
            ov, om = _chair_twist(wl, wr, radius, track)
            pstate[PState.ODO_V], pstate[PState.ODO_OMEGA] = ov, om
            pstate[PState.ODO_X], pstate[PState.ODO_Y], pstate[PState.ODO_THETA] = _odometry_step(
                pstate[PState.ODO_X], pstate[PState.ODO_Y], pstate[PState.ODO_THETA], ov, om, dt
            )
            wl_d, wr_d = _wheel_speeds(eta0, eta1, radius, track)
            u0, pstate[PState.INTEGRAL] = _pi_step(
                wl_d - wl,
                pstate[PState.INTEGRAL],
                pparams[PParams.KP],
                pparams[PParams.KI],
                pparams[PParams.LEFT_LO],
                pparams[PParams.LEFT_HI],
                dt,
            )
            u1, pstate[PState.INTEGRAL + 1] = _pi_step(
                wr_d - wr,
                pstate[PState.INTEGRAL + 1],
                pparams[PParams.KP],
                pparams[PParams.KI],
                pparams[PParams.RIGHT_LO],
                pparams[PParams.RIGHT_HI],
                dt,
            )
            ctrl[wheel_l], ctrl[wheel_r] = u0, u1
        for i in range(nv):
            qvel_before[i] = qvel[i]
        if timing:
            physics -= _seconds(fns[5], ts)
        _call2(fns[1], mp, dp)
        if timing:
            physics += _seconds(fns[5], ts)
        _watch_contacts(sensordata, watch_adr, watch_state)
        done += 1
        t_last = t
        _call4i(fns[4], mp, dp, clock.ctypes.data, 1)
        t = clock[0]
        # 5. the guard's cheap tests (ControlLoop._check judges what they flag): MuJoCo's reset
        # (its clock went back), a non-finite entry, the kinetic energy
        s = 0.0
        for i in range(qpos.shape[0]):
            s += qpos[i] * qpos[i]
        for i in range(nv):
            s += qvel[i] * qvel[i] + qacc[i] * qacc[i]
        e = energy[1]
        blown, jumped = _energy_tripped(
            e,
            energy_prev,
            guard[Guard.MAX_ENERGY],
            guard[Guard.ENERGY_JUMP],
            guard[Guard.ENERGY_FLOOR],
        )
        if t <= t_last or blown or jumped or not math.isfinite(s):
            t = t_last
            code = CHECK
            break
        energy_prev = e
    guard[Guard.ENERGY] = energy_prev
    timer[1] += physics
    istate[0] = t_interp
    istate[1], istate[2], istate[3] = p
    istate[4], istate[5], istate[6], istate[7] = q
    istate[8], istate[9], istate[10] = v
    istate[11], istate[12], istate[13] = w
    istate[14], istate[15], istate[16] = p_ref
    istate[17], istate[18], istate[19], istate[20] = q_ref
    for i in range(3):
        for j in range(4):
            ctl[Ctl.TARGET + 4 * i + j] = target[i, j]
    return done, code, t


run_ticks = _compile(_ticks)
"""The compiled :func:`_ticks` (the plain function when numba is missing: never called)."""
