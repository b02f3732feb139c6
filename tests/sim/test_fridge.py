"""``open_fridge``: letting go of the door does not swing it back.

The swing's command runs on the handle's arc about the hinge, ahead of the hand the door holds
back (by 0.4 m on kitchen seed 5). Letting go at 800 N/m with the whole body on, the hand sprang
to the command, the chair turned under it and the door swung back from 72° to 59° ("open 59°,
needs >= 60°"). The hand now opens at 200 N/m with the chair at rest. The test opens the fridge
from the kitchen's start and looks at the recorded steps: the hand's speed while it opens, the
chair's turn meanwhile, and the door's angle at the end against the angle at which it let go.
(A leash in the swing, ``max_lead: 10cm``, also kept the hand from springing, but slowed the
swing so that the chair turned under the door on another seed: 54°. Tried again with the
orientation's lead shortened as well: the swing timed out on 5 of 20 kitchen seeds.)
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sctkit.run.person import USER_MODELS
from sctkit.run.scenario import TaskSpec, run_tasks
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState


@pytest.mark.slow
def test_the_fridge_door_stays_open_when_the_hand_lets_go() -> None:
    lib = RuntimeLibrary.bundled()
    fsm = lib.fsms["open_fridge", "fridge"]
    (out,) = fsm["states"]["swing"]["transitions"]
    let_go = out["when"]["joint"]["above"]
    world = WorldState.from_world(lib, "kitchen")
    sim, (result,) = run_tasks(
        lib, world, [TaskSpec("open_fridge", "fridge")], model=USER_MODELS["default"], seed=5
    )
    assert result.success, result.reason
    rows = [s for s in sim.samples if s.task == 0]
    opening = [s for s in rows if s.state == "release_handle"]
    assert opening
    speeds = [
        np.linalg.norm(b.ee[:3, 3] - a.ee[:3, 3]) / (b.t - a.t)
        for a, b in itertools.pairwise(opening)
    ]
    assert max(speeds, default=0.0) < 0.5  # m/s
    turn = abs(np.angle(np.exp(1j * (opening[-1].base[2] - opening[0].base[2]))))
    assert turn < np.radians(5.0)  # the chair at rest
    angle = sim.scene.joint_position(sim.data, "fridge")
    assert angle >= let_go - np.radians(3.0)


@pytest.mark.slow
def test_the_swing_backs_the_chair_away_before_the_elbow_runs_out_of_room() -> None:
    """Kitchen seed 36 (on the machine of 2026-12-21), through open_fridge: as the door swung
    towards the chair the elbow folded to its limit with the hand 0.6 m out, inside every
    whole-body boundary; the door stalled at 15 degrees, the arm pulling at the handle spun
    the chair (yaw 94 -> 129 -> 28 degrees within 2 s) and the door was let shut. With the
    swing's ``elbow_margin`` the chair backs away as the elbow folds: the door opens and the
    chair turns by no more than the pull on the opening door turns it."""
    from sctkit.dsl.library import bundled_root
    from sctkit.run.scenario import load_scenario

    lib = RuntimeLibrary.bundled()
    assert lib.fsms["open_fridge", "fridge"]["states"]["swing"]["robot"]["whole_body"][
        "elbow_margin"
    ] == pytest.approx(np.radians(20.0))
    _, world_name, specs = load_scenario(bundled_root() / "scenarios" / "kitchen.yaml")
    (last,) = [k for k, s in enumerate(specs) if s.template == "open_fridge"]
    world = WorldState.from_world(lib, world_name)
    sim, results = run_tasks(lib, world, specs[: last + 1], model=USER_MODELS["default"], seed=36)
    assert all(r.success for r in results), [(r.task, r.reason) for r in results]
    yaws = np.unwrap([s.base[2] for s in sim.samples if s.task == last and s.state == "swing"])
    assert yaws.size and float(np.ptp(yaws)) < np.radians(20.0)
