"""The arm's way back to its start posture between tasks (``Simulation.park``) leaves alone
the objects the tasks put down.

The park used to be one joint-space move from wherever a task left the arm. After a place (the
hand 8 cm back from the object along the grasp) it swept the fingers through the object just
put down, and after drinking (the hand in front of the face, turned half round) it swung the
wrist down through the bottle standing on the table: on kitchen seeds 0 and 1 the bottle was
knocked over and off the table (rolling on across the floor for 100 m) and the mug knocked
over. No task's criterion saw it: each judges its own object, when the task ends.

Left: after drinking the arm is on the other elbow branch (the bring to the mouth takes a4
through 0 as a6 reaches its 120 degree limit), and the park's joint-space move back across
swings the hand ~40 cm to the right, through the bottle on most seeds; via the raised start
posture (``PARK_RAISE``) it still does on 8 of 12 kitchen seeds.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sctkit.dsl.library import bundled_root
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim.run import load_scenario, run_tasks
from sctkit.sim.session import PARK_RAISE, Simulation
from sctkit.sim.user import USER_MODELS


def test_the_raised_start_posture_holds_the_hand_higher_by_park_raise() -> None:
    """The via posture of the park (damped least squares on MuJoCo's kinematics) puts the EE
    site PARK_RAISE straight above the start posture's, turned the same, within the joint
    ranges; checked by MuJoCo's forward kinematics of the joints alone."""
    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    m, home = sim.model, sim.data
    d = mujoco.MjData(m)
    d.qpos[:] = home.qpos
    d.qpos[sim.loop.arm_qpos_index] = sim._raised_q
    mujoco.mj_kinematics(m, d)
    ee = m.site(sim.controller.ee_site).id
    rise = d.site_xpos[ee] - home.site_xpos[ee]
    np.testing.assert_allclose(rise, [0.0, 0.0, PARK_RAISE], atol=1e-4)
    turn = d.site_xmat[ee].reshape(3, 3).T @ home.site_xmat[ee].reshape(3, 3)
    assert math.degrees(math.acos(min(1.0, (np.trace(turn) - 1) / 2))) < 0.1
    joints = [int(j) for j in m.dof_jntid[sim.loop.arm_dof_index]]
    lo, hi = m.jnt_range[joints].T
    assert np.all(sim._raised_q >= lo) and np.all(sim._raised_q <= hi)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_the_park_after_a_place_leaves_the_object_standing(seed: int) -> None:
    """The kitchen up to opening the drawer: the bottle put back, the park, the mug picked: the
    bottle stands where it was put. The mug drunk from, put back, the park before the drawer:
    the mug stands where it was put."""
    lib = RuntimeLibrary.bundled()
    _, world_name, specs = load_scenario(bundled_root() / "scenarios" / "kitchen.yaml")
    world = WorldState.from_world(lib, world_name)
    sim = Simulation(lib, world)
    seen: dict[str, tuple[np.ndarray, float]] = {}

    def progress(line: str, done: bool) -> None:
        if done:  # where the bottle and the mug are as each task ends
            for obj in ("lab_bottle", "red_mug"):
                pose = sim.scene.object_pose(sim.data, obj)
                seen[f"{line.split(':')[0]} {obj}"] = (pose[:3, 3].copy(), float(pose[2, 2]))

    _, results = run_tasks(
        lib, world, specs[:7], model=USER_MODELS["default"], seed=seed, sim=sim, progress=progress
    )
    assert all(r.success for r in results), [r.reason for r in results]
    assert [e[2] for e in sim.events].count("park") == 3
    upright = math.cos(math.radians(5))
    for obj, put, after in (
        ("lab_bottle", "place(lab_bottle)", "pick(red_mug)"),
        ("red_mug", "place(red_mug)", "open_drawer(kitchen_drawer)"),
    ):
        (p0, up0), (p1, up1) = seen[f"{put} {obj}"], seen[f"{after} {obj}"]
        assert up0 > upright and up1 > upright, f"{obj} knocked over before {after} ended"
        assert float(np.linalg.norm(p1 - p0)) < 0.01, f"{obj} moved {p1 - p0} by {after}'s end"
