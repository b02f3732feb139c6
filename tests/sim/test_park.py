"""The arm's way back to its start posture between tasks (``Simulation.park``) leaves alone
the objects the tasks put down.

The park used to be one joint-space move from wherever a task left the arm. After a place (the
hand 8 cm back from the object along the grasp) it swept the fingers through the object just
put down, and after drinking (the hand in front of the face, turned half round) it swung the
wrist down through the bottle standing on the table: on kitchen seeds 0 and 1 the bottle was
knocked over and off the table (rolling on across the floor for 100 m) and the mug knocked
over. No task's criterion saw it: each judges its own object, when the task ends.

After drinking the arm is on the other elbow branch (the bring to the mouth takes a4 through
0 as a6 reaches its 120 degree limit), and the joint-space move back across swung the hand
~40 cm to the right, through the bottle, on 13 of 20 kitchen seeds. The park now checks each
joint-space leg against the free objects on the kinematics and lifts the hand first where the
leg would pass too near (``PARK_CLEARANCE``, ``PARK_LIFTS``).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sctkit.dsl.library import bundled_root
from sctkit.run import park as session
from sctkit.run.park import PARK_CLEARANCE, PARK_RAISE
from sctkit.run.person import USER_MODELS
from sctkit.run.scenario import load_scenario, run_tasks
from sctkit.run.simulation import Simulation
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.testing import put_in_hand


def test_the_raised_start_posture_holds_the_hand_higher_by_park_raise() -> None:
    """The via posture of the park (damped least squares on MuJoCo's kinematics) puts the EE
    site PARK_RAISE straight above the start posture's, turned the same, within the joint
    ranges; checked by MuJoCo's forward kinematics of the joints alone."""
    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    m, home = sim.model, sim.data
    d = mujoco.MjData(m)
    d.qpos[:] = home.qpos
    d.qpos[sim.loop.arm_qpos_index] = sim.parking._raised_q
    mujoco.mj_kinematics(m, d)
    ee = m.site(sim.controller.ee_site).id
    rise = d.site_xpos[ee] - home.site_xpos[ee]
    np.testing.assert_allclose(rise, [0.0, 0.0, PARK_RAISE], atol=1e-4)
    turn = d.site_xmat[ee].reshape(3, 3).T @ home.site_xmat[ee].reshape(3, 3)
    assert math.degrees(se3.rotation_angle(turn)) < 0.1
    joints = [int(j) for j in m.dof_jntid[sim.loop.arm_dof_index]]
    lo, hi = m.jnt_range[joints].T
    assert np.all(sim.parking._raised_q >= lo) and np.all(sim.parking._raised_q <= hi)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_the_park_after_a_place_leaves_the_object_standing(seed: int) -> None:
    """The kitchen up to opening the drawer: the bottle put back, the park, the mug picked, drunk
    from (the park after drinking passes the bottle) and put back, the park before the drawer:
    the bottle and the mug stand where they were put."""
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
        ("lab_bottle", "place(lab_bottle)", "open_drawer(kitchen_drawer)"),
        ("red_mug", "place(red_mug)", "open_drawer(kitchen_drawer)"),
    ):
        (p0, up0), (p1, up1) = seen[f"{put} {obj}"], seen[f"{after} {obj}"]
        assert up0 > upright and up1 > upright, f"{obj} knocked over before {after} ended"
        assert float(np.linalg.norm(p1 - p0)) < 0.01, f"{obj} moved {p1 - p0} by {after}'s end"


DRINK_END = (-7.8, 71.7, 85.8, 93.9, 12.1, 102.6, 87.6)
"""The arm's joints (deg) where a drink from the mug ended, kitchen seed 2: the mug in front of
the face, turned half round, the elbow on its other branch."""
BOTTLE_PUT = (0.933, -0.513)
"""Where place(lab_bottle) put the bottle down on that seed (x, y in the world, m): 2 cm from
its start, into the straight joint path back (1.2 cm from it at the start)."""


def _after_drinking() -> tuple[Simulation, np.ndarray]:
    """The kitchen with the mug in the hand at the end of a drink, the bottle put back."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    sim.data.qpos[sim.loop.arm_qpos_index] = np.radians(DRINK_END)
    bottle = sim.scene.objects["lab_bottle"].qpos_adr
    assert bottle is not None
    sim.data.qpos[bottle : bottle + 2] = BOTTLE_PUT
    mujoco.mj_forward(sim.model, sim.data)
    put_in_hand(lib, world, "red_mug", "edan_hand")
    t_ee_obj = world.object("red_mug").T_ee_obj
    assert t_ee_obj is not None
    sim.put_in_hand("red_mug", t_ee_obj)
    pose = sim.ee_pose()
    sim.interpolator.reset(pose, sim.time)
    sim.controller.set_target(pose, sim.time)
    return sim, sim.data.qpos[sim.loop.arm_qpos_index].copy()


def test_clearance_is_the_distance_mujoco_finds_and_contacts_below_zero() -> None:
    """``_clearance`` of the straight path from the drink's end to the raised start posture:
    positive where MuJoCo's collision finds no contact between the arm or the held mug and the
    bottle, negative (penetration) where it finds one, in postures set in a separate data."""
    sim, q0 = _after_drinking()
    m = sim.model
    bottle = {int(g) for g in np.flatnonzero(m.geom_bodyid == m.body("lab_bottle").id)}
    table = {int(g) for g in np.flatnonzero(m.geom_bodyid == m.body("table").id)}
    signs = []
    for s in np.linspace(0.0, 1.0, 41):
        q = q0 + s * (sim.parking._raised_q - q0)
        clear = sim.parking._clearance(q, q, samples=1)
        d = mujoco.MjData(m)
        d.qpos[:] = sim.parking._scratch(
            q, sim.parking._held_offset()
        ).qpos  # the mug moved with the hand
        mujoco.mj_forward(m, d)
        touching = any(
            {int(c.geom1), int(c.geom2)} & bottle
            and not {int(c.geom1), int(c.geom2)} <= bottle | table  # resting on the table
            for c in d.contact[: d.ncon]
        )
        assert touching == (clear < 0.0), (s, clear)
        signs.append(clear < 0.0)
    assert any(signs) and not all(signs)  # the straight path passes through the bottle


def test_the_park_after_drinking_lifts_the_hand_over_the_bottle(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """From the drink's end the straight joint path passes the hand through the bottle: the
    park lifts it first (on its own elbow branch), every leg clear of the bottle, and the bottle
    stands where it was through the park. With the lift disabled the same park knocks the
    bottle over (what the park did before)."""
    sim, q0 = _after_drinking()
    assert sim.parking._clearance(q0, sim.parking._raised_q) < PARK_CLEARANCE
    legs = sim.parking._lifted(q0, sim.parking._raised_q, 3.0)
    assert len(legs) == 2
    up = legs[0][1]
    assert np.sign(up[3]) == np.sign(q0[3])  # the elbow stays on its branch while lifting
    assert all(sim.parking._clearance(a, b) >= PARK_CLEARANCE for a, b, _ in legs)
    d = sim.parking._scratch(up)
    lifted = d.site_xpos[sim._ee].copy()
    d = sim.parking._scratch(q0)
    assert lifted[2] - d.site_xpos[sim._ee][2] >= session.PARK_LIFTS[0] - 1e-4

    def bottle_after_park(sim: Simulation) -> tuple[float, float]:
        before = sim.scene.object_pose(sim.data, "lab_bottle")
        sim.park()
        after = sim.scene.object_pose(sim.data, "lab_bottle")
        return float(np.linalg.norm(after[:3, 3] - before[:3, 3])), float(after[2, 2])

    moved, up_z = bottle_after_park(sim)
    assert moved < 0.01 and up_z > math.cos(math.radians(5)), (moved, up_z)
    assert np.abs(sim.data.qpos[sim.loop.arm_qpos_index] - sim._home_q).max() < 0.05
    monkeypatch.setattr(session, "PARK_CLEARANCE", -1.0)  # every straight leg is taken
    moved, up_z = bottle_after_park(_after_drinking()[0])
    assert moved > 0.05 or up_z < math.cos(math.radians(5)), (moved, up_z)


def test_a_park_with_no_clear_leg_leaves_the_arm_short_of_home(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Where no lift clears the bottle (here: none to try), the park makes no joint-space move:
    the arm ends where the drink left it, the bottle standing, instead of the straight swing
    that knocks it over (the previous test)."""
    monkeypatch.setattr(session, "PARK_LIFTS", ())
    sim, q0 = _after_drinking()
    assert sim.parking._lifted(q0, sim.parking._raised_q, 3.0) == []
    before = sim.scene.object_pose(sim.data, "lab_bottle")
    sim.park()
    after = sim.scene.object_pose(sim.data, "lab_bottle")
    assert float(np.linalg.norm(after[:3, 3] - before[:3, 3])) < 0.01
    assert float(after[2, 2]) > math.cos(math.radians(5))
    assert np.abs(sim.data.qpos[sim.loop.arm_qpos_index] - q0).max() < math.radians(2.0)
