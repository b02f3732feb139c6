"""``sct bench full_task``'s cost per component: every part there, none negative but ``other``'s
rounding, and together no more than the whole (no timings asserted)."""

from __future__ import annotations

from typing import Any

import pytest

from sctkit.sim import _fastloop

COMPONENTS = (
    "physics",
    "compiled_tick",
    "tick_python",
    "sct_step",
    "user",
    "inference",
    "world_sync",
    "recording",
    "other",
)


@pytest.mark.skipif(not _fastloop.AVAILABLE, reason="numba is not installed")
def test_full_task_breaks_its_time_down_into_parts_that_sum_to_the_total(lib: Any) -> None:
    from sctkit import bench

    out = bench.full_task(lib, bench.Target("kitchen", "pick", "red_mug", "kitchen"))
    parts = out["components_ms_per_s"]
    assert tuple(parts) == COMPONENTS  # perception only when it is on
    assert all(v >= 0.0 for k, v in parts.items() if k != "other")
    assert parts["physics"] > 0.0 and parts["compiled_tick"] > 0.0 and parts["sct_step"] > 0.0
    measured = sum(v for k, v in parts.items() if k != "other")
    assert measured <= out["total_ms_per_s"] + 0.01  # rounding: 3 decimals each
    assert abs(measured + parts["other"] - out["total_ms_per_s"]) < 0.02


def test_without_the_loop_clock_the_ticks_are_one_part(lib: Any) -> None:
    import mujoco

    from sctkit.run.simulation import Simulation
    from sctkit.runtime.world_state import WorldState

    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    sim.data.qpos[sim.loop.arm_qpos_index[0]] += 0.2  # off the start posture: parking moves
    mujoco.mj_forward(sim.model, sim.data)
    sim.park(0.2, back_out=False)  # timed into wall, as the tasks' phases are
    assert sim.time > 0.2
    parts = sim.components_ms_per_s()
    assert "physics" not in parts and parts["ticks"] > 0.0
    assert sum(v for k, v in parts.items() if k != "other") <= sim.wall / sim.time * 1e3 + 0.01
