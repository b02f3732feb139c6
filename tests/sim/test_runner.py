"""The closed loop of sctkit/sim/runner.py: a healthy run, and a blow-up reported, never a hang."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.control.impedance import ImpedanceController
from sctkit.errors import SctError
from sctkit.sim.model import load_robot_model
from sctkit.sim.runner import ControlLoop, SimulationDiverged, dof_name, qpos_name


def _loop() -> tuple[Any, Any, ControlLoop]:
    m = load_robot_model()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return m, d, ControlLoop(m, d, ImpedanceController(m))


def test_a_healthy_loop_runs_one_second() -> None:
    m, d, loop = _loop()
    ee = m.site("ee").id
    start = d.site_xpos[ee].copy()
    loop.run(1.0)
    assert loop.ticks == 1000
    assert d.time == pytest.approx(1.0)
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
    assert 0.0 <= loop.energy < 1.0  # holding still: a few mJ
    assert np.linalg.norm(d.site_xpos[ee] - start) < 2e-3
    assert loop.controller.status.fault == "no target"  # held the pose, as documented


def test_names_of_positions_and_velocities() -> None:
    m = load_robot_model()
    assert qpos_name(m, 0) == "floating_base.x"
    assert qpos_name(m, 3) == "floating_base.qw"
    assert dof_name(m, 5) == "floating_base.wz"
    a3 = m.joint("a3")
    assert dof_name(m, int(a3.dofadr[0])) == "a3"
    assert qpos_name(m, int(a3.qposadr[0])) == "a3"


@pytest.mark.parametrize(
    ("value", "reason"),
    [(1e9, "MuJoCo found"), (float("nan"), "non-finite"), (1e4, "kinetic energy")],
)
def test_a_blow_up_stops_with_when_and_where(
    value: float, reason: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warning to ./MUJOCO_LOG.TXT
    m, d, loop = _loop()
    loop.run(0.25)
    d.qvel[int(m.joint("a3").dofadr[0])] = value
    began = time.perf_counter()
    with pytest.raises(SimulationDiverged) as info:
        loop.run(10.0)
    elapsed = time.perf_counter() - began
    err = info.value
    message = str(err)
    print(f"\n{value}: {message} ({elapsed * 1e3:.1f} ms)")
    assert isinstance(err, SctError)
    assert "\n" not in message
    assert err.where == "a3" and "'a3'" in message
    assert err.time == pytest.approx(0.25, abs=2e-3) and "t = 0.25" in message
    assert reason in message
    assert elapsed < 1.0  # at the first tick, not at the end of the 10 s


def test_a_huge_torque_without_actuator_limits_is_caught_by_the_energy_guard(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    m, _, loop = _loop()
    a6 = m.actuator("a6").id
    m.actuator_ctrllimited[a6] = 0

    class Kick(ImpedanceController):
        def apply(self, d: Any, time: float | None = None) -> Any:
            out = super().apply(d, time)
            d.ctrl[a6] = 1e7
            return out

    loop.controller = Kick(m)
    began = time.perf_counter()
    with pytest.raises(SimulationDiverged) as info:
        loop.run(10.0)
    print(f"\nkick: {info.value}")
    assert time.perf_counter() - began < 2.0
    assert info.value.where in {"a6", "a7"}  # the kicked joint or the link it flings
    assert info.value.time < 0.1


def test_run_rejects_unbounded_durations() -> None:
    _, _, loop = _loop()
    for bad in (float("inf"), float("nan"), -1.0):
        with pytest.raises(ValueError, match="seconds"):
            loop.run(bad)
