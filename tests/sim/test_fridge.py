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

from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim.run import TaskSpec, run_tasks
from sctkit.sim.user import USER_MODELS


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
