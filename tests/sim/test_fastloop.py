"""The compiled 1 kHz ticks (sctkit/sim/_fastloop.py) against the Python tick they compile.

:meth:`ControlLoop.advance` runs the ticks between two 30 Hz steps in one compiled call; the
statement of record is :meth:`ControlLoop.step` (the interpolator, pinocchio and the kernel, the
platform and the hand in Python). Both are run here from the same state and compared: the state
of the plant, the commands, and the state each Python object keeps (interpolator, platform,
controller). The compiled ticks take the kinematics from MuJoCo instead of pinocchio (equal to
1e-12, tests/sim/test_model.py), so the two agree to rounding, not bit for bit.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.run.simulation import Simulation
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim import _fastloop
from sctkit.sim.runner import ELBOW_INDEX, ControlLoop, SimulationDiverged

pytestmark = pytest.mark.skipif(
    not _fastloop.AVAILABLE, reason="numba is not installed (or SCTKIT_NO_JIT is set)"
)


@pytest.fixture(scope="module")
def lib() -> RuntimeLibrary:
    return RuntimeLibrary.bundled()


def _pair(lib: RuntimeLibrary) -> tuple[Simulation, Simulation]:
    sims = []
    for fast in (False, True):
        sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
        sim.loop.fast = fast
        sims.append(sim)
    return sims[0], sims[1]


def _drive_both(sims: tuple[Simulation, Simulation], target: Any, seconds: float) -> None:
    for sim in sims:
        t0 = sim.time
        sim.interpolator.set_target(target, t0)
        k = 0
        while sim.time < t0 + seconds - 1e-9:  # 30 Hz chunks, as the session runs them
            k += 1
            sim.advance(t0 + k / 30.0)


def _assert_same(py: Simulation, fast: Simulation, tol: float) -> None:
    dp, df = py.data, fast.data
    assert df.time == dp.time
    assert fast.loop.ticks == py.loop.ticks
    assert py.loop.compiled_ticks == 0 and fast.loop.compiled_ticks == fast.loop.ticks
    np.testing.assert_allclose(df.qpos, dp.qpos, rtol=0, atol=tol)
    np.testing.assert_allclose(df.qvel, dp.qvel, rtol=0, atol=100 * tol)
    np.testing.assert_allclose(df.ctrl, dp.ctrl, rtol=0, atol=1000 * tol)
    np.testing.assert_allclose(
        fast.interpolator.export_state(), py.interpolator.export_state(), rtol=0, atol=1e-12
    )
    for key in ("error", "imp", "null", "g", "tau", "ee_pose", "ee_vel", "damping"):
        a, b = fast.controller.last[key], py.controller.last[key]
        np.testing.assert_allclose(a, b, rtol=0, atol=1000 * tol, err_msg=key)
    np.testing.assert_allclose(fast.controller.target, py.controller.target, atol=1e-12)
    assert fast.controller.last_update == py.controller.last_update
    assert fast.loop.energy == pytest.approx(py.loop.energy, rel=1e-6, abs=1e-9)


def test_compiled_ticks_equal_the_python_ticks_in_a_reach_with_the_elbow_task(
    lib: RuntimeLibrary,
) -> None:
    py, fast = _pair(lib)
    for sim in (py, fast):
        sim.controller.null_space.set_named_target("outward")
        sim.hand_command = "close"
    start = py.ee_pose()
    # 8 cm forward and 5 cm down, turned 0.3 rad about z: the interpolator's limits act
    turn = np.eye(4)
    turn[:3, :3] = se3.axis_angle(np.array([0.0, 0.0, 1.0]), 0.3)
    target = start @ se3.make([0.08, 0.0, -0.05]) @ turn
    began = time.perf_counter()
    _drive_both((py, fast), target, 0.5)
    print(f"\n0.5 s each way: {time.perf_counter() - began:.2f} s wall for both")
    assert py.loop.ticks == 500
    assert np.linalg.norm(py.ee_pose()[:3, 3] - start[:3, 3]) > 0.02  # it moved
    assert py.controller.null_space.last_error is not None
    np.testing.assert_allclose(
        fast.controller.null_space.last_error, py.controller.null_space.last_error, atol=1e-6
    )
    _assert_same(py, fast, 1e-7)


def test_the_controllers_last_terms_are_not_overwritten_by_the_next_compiled_ticks(
    lib: RuntimeLibrary,
) -> None:
    """The compiled ticks hand their output arrays to the controller's ``last`` without copies
    (``_FastTicks.store_controller``): the next call must write into new ones."""
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    sim.controller.null_space.set_named_target("outward")
    sim.interpolator.set_target(sim.ee_pose() @ se3.make([0.05, 0.0, -0.03]), sim.time)
    sim.advance(1 / 30)
    last = sim.controller.last
    kept = {key: np.array(value) for key, value in last.items()}
    elbow = sim.controller.null_space.last_error
    elbow_then = np.array(elbow)
    sim.advance(2 / 30)
    np.testing.assert_array_equal(elbow, elbow_then)
    assert sim.loop.compiled_ticks == sim.loop.ticks > 33
    assert sim.controller.last is not last
    for key, value in kept.items():
        np.testing.assert_array_equal(last[key], value, err_msg=key)  # untouched
        assert sim.controller.last[key] is not last[key]
    assert not np.array_equal(sim.controller.last["tau"], kept["tau"])  # the arm moved on


def _assert_same_platform(py: Simulation, fast: Simulation) -> None:
    """The platform's state after the Python ticks and after the compiled ones."""
    for a, b in (
        (fast.platform.eta, py.platform.eta),
        (fast.platform.tau_b, py.platform.tau_b),
        (fast.platform.pi.integral, py.platform.pi.integral),
    ):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-6)
    po, fo = py.platform.odometry, fast.platform.odometry
    np.testing.assert_allclose(
        (fo.x, fo.y, fo.theta, fo.v, fo.omega), (po.x, po.y, po.theta, po.v, po.omega), atol=1e-7
    )


def test_compiled_ticks_equal_the_python_ticks_with_the_platform_driving(
    lib: RuntimeLibrary,
) -> None:
    py, fast = _pair(lib)
    for sim in (py, fast):
        sim.platform.enabled = True
        sim.platform.set_boundaries(r_x=0.3, y_max=0.0)  # the EE is beyond both: h1, h2 > 0
    target = se3.make([0.1, 0.0, 0.0]) @ py.ee_pose()
    _drive_both((py, fast), target, 0.4)
    assert abs(py.platform.eta[0]) > 1e-3  # the admittance is driving
    assert abs(py.data.ctrl[py.loop._wheels]).max() > 0.1
    _assert_same(py, fast, 1e-7)
    _assert_same_platform(py, fast)


def test_compiled_ticks_equal_the_python_ticks_with_the_elbow_backing_the_chair(
    lib: RuntimeLibrary,
) -> None:
    """The hand inside every boundary and an elbow margin that the home posture's elbow is
    within: the elbow's joint limit alone drives the chair back, alike in both loops."""
    py, fast = _pair(lib)
    q4 = float(py.data.qpos[py.loop.arm_qpos_index[ELBOW_INDEX]])
    lo, hi = py.loop.elbow_limits
    margin = min(q4 - lo, hi - q4) + math.radians(10.0)
    for sim in (py, fast):
        sim.platform.enabled = True
        sim.platform.set_boundaries(x_min=-1.0, r_x=2.0, y_min=-1.0, y_max=1.0)
        sim.platform.set_boundaries(elbow_margin=margin)
    _drive_both((py, fast), py.ee_pose(), 0.4)
    assert py.platform.tau_b[0] < -1.0 and py.platform.tau_b[1] == 0.0
    assert py.platform.eta[0] < -1e-3  # backing
    _assert_same(py, fast, 1e-7)
    _assert_same_platform(py, fast)


def test_compiled_ticks_equal_the_python_ticks_riding_with_the_driven_chair(
    lib: RuntimeLibrary,
) -> None:
    from sctkit.sim.runner import Ride

    py, fast = _pair(lib)
    base = py._base
    x_cmd = se3.inverse(py.base_pose()) @ py.ee_pose() @ se3.make([0.0, 0.0, 0.05])
    for sim in (py, fast):
        sim.platform.command = np.array([0.3, 0.4])  # the joystick: forward and turning
    t0 = py.time
    for sim in (py, fast):
        k = 0
        while sim.time < t0 + 0.4 - 1e-9:
            k += 1
            if sim is py:  # the statement: Simulation._ride, tick by tick
                while sim.time < t0 + k / 30.0 - 1e-9:
                    sim.driving._ride(x_cmd, ["drive"])
            else:
                sim.advance(t0 + k / 30.0, ride=Ride(base, x_cmd))
    assert np.linalg.norm(py.base_pose()[:2, 3] - fast.base_pose()[:2, 3]) < 1e-6
    assert abs(py.platform.odometry.theta) > 0.01  # the chair turned
    _assert_same(py, fast, 1e-7)


def test_compiled_ticks_equal_the_python_ticks_when_parking(lib: RuntimeLibrary) -> None:
    py, fast = _pair(lib)
    for sim in (py, fast):
        arm = sim.loop.arm_qpos_index
        sim.data.qpos[arm[[1, 3, 5]]] += (0.15, -0.2, 0.3)  # away from home
        mujoco.mj_forward(sim.model, sim.data)
        sim.park(seconds=0.4, back_out=False)  # the joint-space move (the Park ticks)
    assert py.loop.ticks == 900  # 0.4 s and the settling 0.5 s
    home = py._home_q
    assert np.abs(py.data.qpos[py.loop.arm_qpos_index] - home).max() < 0.02
    np.testing.assert_allclose(fast.data.qpos, py.data.qpos, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fast.data.qvel, py.data.qvel, rtol=0, atol=1e-5)
    np.testing.assert_allclose(fast.data.ctrl, py.data.ctrl, rtol=0, atol=1e-4)
    assert len(fast.samples) == len(py.samples)
    assert py.loop.compiled_ticks == 0 and fast.loop.compiled_ticks == 900


def test_a_state_with_workspace_boundaries_runs_the_python_ticks(
    lib: RuntimeLibrary, monkeypatch: pytest.MonkeyPatch
) -> None:
    from sctkit.control.workspace import Plane

    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    calls = []
    real = _fastloop.run_ticks
    monkeypatch.setattr(_fastloop, "run_ticks", lambda *a: calls.append(1) or real(*a))
    sim.advance(sim.time + 0.05)
    assert calls, "no boundary: compiled"
    calls.clear()
    below = sim.ee_pose()[:3, 3] - [0.0, 0.0, 0.5]
    sim.controller.workspace.boundaries = [Plane(point=below, normal=[0.0, 0.0, 1.0])]
    sim.advance(sim.time + 0.05)
    assert not calls, "a boundary: the Python ticks (their τ_d,VE is not compiled)"


def _robot_loop() -> tuple[Any, Any, ControlLoop]:
    from sctkit.control.impedance import ImpedanceController
    from sctkit.control.interpolator import FrameInterpolator
    from sctkit.sim.model import load_robot_model

    m = load_robot_model()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    ctl = ImpedanceController(m)
    ctl.compute(d.qpos, d.qvel, 0.0)
    home = ctl.last["ee_pose"].copy()
    ctl.set_target(home, 0.0)
    return m, d, ControlLoop(m, d, ctl, interpolator=FrameInterpolator(home, t0=0.0))


def test_one_compiled_tick_equals_the_numpy_statement_of_the_law() -> None:
    """From random arm states: MuJoCo's Jacobians, mass matrix and subtree gravity in the
    compiled tick against pinocchio and the numpy path of ImpedanceController."""
    from sctkit.control.impedance import ImpedanceController

    rng = np.random.default_rng(7)
    for k in range(6):
        m, d, loop = _robot_loop()
        ctl = loop.controller
        if k % 2:
            ctl.null_space.set_named_target("outward")
        arm = loop.arm_qpos_index
        lo, hi = m.jnt_range[[m.dof_jntid[i] for i in loop.arm_dof_index]].T
        d.qpos[arm] = lo + (hi - lo) * rng.uniform(0.2, 0.8, len(arm))
        d.qvel[loop.arm_dof_index] = rng.normal(0.0, 0.3, len(arm))
        mujoco.mj_forward(m, d)
        pose = loop.interpolator.pose  # the interpolator at rest: this tick's target
        reference = ImpedanceController(m)
        reference.jit = False
        reference.null_space.target_in_base = ctl.null_space.target_in_base
        reference.set_target(pose, float(d.time))
        tau = reference.compute(d.qpos.copy(), d.qvel.copy(), float(d.time))
        loop.advance(float(d.time) + m.opt.timestep)
        assert loop.ticks == loop.compiled_ticks == 1
        for key in ("error", "imp", "null", "g", "ee_pose", "ee_vel", "damping"):
            np.testing.assert_allclose(
                ctl.last[key], reference.last[key], rtol=0, atol=1e-9, err_msg=key
            )
        np.testing.assert_allclose(ctl.last["tau"], tau, rtol=0, atol=1e-9)
        np.testing.assert_allclose(d.ctrl[ctl.actuators], tau / ctl.gear, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("value", "reason"),
    [(1e9, "MuJoCo found"), (float("nan"), "non-finite"), (1e4, "kinetic energy")],
)
def test_a_blow_up_in_the_compiled_ticks_is_reported_as_the_python_tick_reports_it(
    value: float, reason: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warning to ./MUJOCO_LOG.TXT
    m, d, loop = _robot_loop()
    loop.advance(0.25)
    assert loop.ticks == 250
    d.qvel[int(m.joint("a3").dofadr[0])] = value
    with pytest.raises(SimulationDiverged) as info:
        loop.advance(10.0)
    err = info.value
    assert err.where == "a3" and "'a3'" in str(err)
    assert err.time == pytest.approx(0.25, abs=2e-3)
    assert reason in str(err)


def test_advance_refuses_an_end_time_that_is_not_finite() -> None:
    _, _, loop = _robot_loop()
    with pytest.raises(ValueError, match="finite"):
        loop.advance(float("inf"))


def test_the_arms_block_of_m_read_from_the_sparse_m_is_mj_fullms(lib: RuntimeLibrary) -> None:
    """The compiled ticks read the arm's 7x7 block of M from MuJoCo's sparse M (``d.M``) at the
    addresses of ``_mass_index`` instead of scattering all of it with ``mj_fullM``."""
    from sctkit.sim.runner import _mass_index

    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    sim.advance(0.2)
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    arm = np.asarray(sim.loop.arm_dof_index, dtype=np.int64)
    index = _mass_index(m, arm)
    np.testing.assert_array_equal(np.asarray(d.M)[index], full[np.ix_(arm, arm)])
