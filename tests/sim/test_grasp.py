"""The grasp of a free object: held by its weld alone, the fingers locked where they closed.

While a mug or bottle is welded in the hand its geoms do not collide with the robot's (their
contacts only fought the weld, and cost a fifth of a tick), but still with the world; the
equality ``hand_lock`` holds the fingers at the closure of the grasp. Put into an open hand (a
task that starts with it held), the fingers are first closed on it. Letting go restores both.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sctkit.run.simulation import Simulation
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.sim.plant import FINGERTIP, HAND_EFFORT, HELD_CONTACT_BITS
from sctkit.testing import put_in_hand


def _robot_contacts(sim: Simulation, inst: str) -> int:
    m, d = sim.model, sim.data
    body = sim.scene.objects[inst].body_id
    robot = int(m.body("base").id)
    n = 0
    for c in d.contact[: d.ncon]:
        b1, b2 = (int(m.geom_bodyid[g]) for g in (c.geom1, c.geom2))
        if body in (b1, b2) and int(m.body_rootid[b1 if b2 == body else b2]) == robot:
            n += 1
    return n


def test_a_held_mug_touches_the_world_not_the_hand_and_the_fingers_stay_put() -> None:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    m, d = sim.model, sim.data
    geoms = np.flatnonzero(m.geom_bodyid == sim.scene.objects["red_mug"].body_id)
    before = (m.geom_contype[geoms].copy(), m.geom_conaffinity[geoms].copy())
    lock = m.equality("hand_lock").id
    thumb = m.joint("thumb").qposadr[0]
    assert sim.closure() < 0.01  # the hand open, as at the start of a task with the mug held
    put_in_hand(lib, world, "red_mug", "edan_hand")
    t_ee_obj = world.object("red_mug").T_ee_obj
    assert t_ee_obj is not None
    sim.put_in_hand("red_mug", t_ee_obj)

    closed = float(d.qpos[thumb])  # closed on the mug: the lock holds the fingers there
    assert closed > math.radians(5.0) and sim.closure() > 0.1
    assert d.eq_active[lock] and m.eq_data[lock, 0] == closed
    assert (m.geom_contype[geoms] == HELD_CONTACT_BITS[0]).all()
    assert (m.geom_conaffinity[geoms] == HELD_CONTACT_BITS[1]).all()
    # the mug overlaps the closed hand's fingers, yet no contact with any robot geom
    sim.advance(sim.time + 1.0)  # hand command "hold": the synergy rests while locked
    assert _robot_contacts(sim, "red_mug") == 0
    assert math.degrees(abs(d.qpos[thumb] - closed)) < 0.5
    # ... but it still collides with everything else: the floor, the table, the other objects
    robot = int(m.body("base").id)
    for g in range(m.ngeom):  # MuJoCo's rule: either's contype in the other's conaffinity
        meets = bool(HELD_CONTACT_BITS[0] & m.geom_conaffinity[g]) or bool(
            m.geom_contype[g] & HELD_CONTACT_BITS[1]
        )
        on_robot = int(m.body_rootid[m.geom_bodyid[g]]) == robot
        assert meets != on_robot or g in geoms, m.geom(g).name  # the world, not the robot

    sim.release()
    assert not d.eq_active[lock]
    assert (m.geom_contype[geoms] == before[0]).all()
    assert (m.geom_conaffinity[geoms] == before[1]).all()
    mujoco.mj_forward(m, d)
    assert _robot_contacts(sim, "red_mug") > 0  # the fingers round it touch it again


def _finger_moment(sim: Simulation, inst: str) -> float:
    """The torque the contact forces of ``inst`` exert on the finger joints, summed over the
    three fingers, against their closing direction (N m)."""
    m, d = sim.model, sim.data
    body = sim.scene.objects[inst].body_id
    wrench = np.zeros(6)
    total = 0.0
    for name in ("thumb", "finger_1", "finger_2"):
        j = m.joint(name).id
        link = int(m.jnt_bodyid[j])
        for i in range(d.ncon):
            b1, b2 = (int(m.geom_bodyid[g]) for g in d.contact.geom[i])
            if {b1, b2} != {link, body}:
                continue
            mujoco.mj_contactForce(m, d, i, wrench)
            f = d.contact.frame[i].reshape(3, 3).T @ wrench[:3]  # on geom2, world frame
            f_finger = f if b2 == link else -f
            r = d.contact.pos[i] - d.xanchor[j]
            total -= float(d.xaxis[j] @ np.cross(r, f_finger))  # closing is +q
    return total


@pytest.mark.parametrize("force", [6.0, 15.0])
def test_the_grasp_force_of_the_object_database_is_the_grip_at_each_fingertip(
    force: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Closed on the mug (the weld kept off, so the fingers go on pressing on it), the
    synergy's grip balances the contact forces: their moment about the three finger joints is
    ``force`` at each of the three fingertips (``3 × force × FINGERTIP``)."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    put_in_hand(lib, world, "red_mug", "edan_hand")
    t_ee_obj = world.object("red_mug").T_ee_obj
    assert t_ee_obj is not None
    sim.put_in_hand("red_mug", t_ee_obj)
    sim.release()  # the fingers round the mug, nothing welded, the lock off
    sim.hand_command = "open"
    monkeypatch.setattr(sim, "_weld", lambda inst: None)
    sim._apply_robot({"hand": {"command": "close", "grasp": {"closure": 1.0, "force": force}}})
    run = TaskRun(
        lib, world, "pick", {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
    )
    for _ in range(20):  # the 30 Hz samples see two fingers on the mug: the synergy grips
        sim.readings(run)
        sim.advance(sim.time + 1 / 30)
    effort = 3 * force * FINGERTIP
    assert sim.data.ctrl[sim.model.actuator("hand").id] == pytest.approx(effort)
    assert _finger_moment(sim, "red_mug") == pytest.approx(effort, rel=0.1)


def test_the_hand_closes_to_the_grasp_closure_and_finds_it_empty_there() -> None:
    """On nothing, the synergy comes to rest at the grasp's closure and the hand reports
    ``empty`` there; a close without a grasp goes all the way."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    rests = []
    for grasp in ({"closure": 0.5, "force": 10.0}, None):
        sim = Simulation(lib, world)
        hand = {"command": "close", **({"grasp": grasp} if grasp else {})}
        sim._apply_robot({"hand": hand})
        states = []
        for _ in range(30):
            sim.advance(sim.time + 1 / 30)
            states.append(sim._update_hand({}, sim.closure()))
        rests.append(sim.closure())
        assert "empty" in states
        assert sim.closure() > (0.5 if grasp else 1.0) - 0.05  # where the emptiness is seen
    assert rests[0] == pytest.approx(0.5, abs=0.03)
    assert rests[1] > 0.97


def test_a_template_closing_on_a_grasp_sets_its_closure_and_force() -> None:
    """pick's close_hand names ``object.side``: the red mug's class (_mug) sets closure 0.8 and
    10 N; the open hand puts the defaults back."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    run = TaskRun(
        lib, world, "pick", {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
    )
    sim._apply_robot(run.fsm["states"]["close_hand"]["robot"])
    assert sim.grasp_closure == pytest.approx(0.8)
    assert sim.grasp_effort == pytest.approx(3 * 10.0 * FINGERTIP)
    sim._apply_robot(run.fsm["states"]["lift"]["robot"])  # hold: the same grasp
    assert sim.grasp_effort == pytest.approx(3 * 10.0 * FINGERTIP)
    sim._apply_robot(run.fsm["states"]["approach"]["robot"])
    assert (sim.grasp_closure, sim.grasp_effort) == (1.0, HAND_EFFORT)


def test_the_robot_files_max_force_is_the_grip_the_synergy_can_give() -> None:
    """``hand.max_force`` of robot/edan.yaml (what ``sct validate`` warns against) is the grip
    the plant clamps a grasp's force to: the synergy's actuator range over three fingertips."""
    import yaml

    from sctkit.dsl.library import bundled_root

    robot = yaml.safe_load((bundled_root() / "robot" / "edan.yaml").read_text())
    most = float(str(robot["hand"]["max_force"]).removesuffix("N"))
    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    sim._set_grasp({"force": 10 * most})
    assert sim.grasp_effort / (3 * FINGERTIP) == pytest.approx(most, abs=0.5)
    sim._set_grasp({"force": most - 1.0})  # below it: as asked
    assert sim.grasp_effort / (3 * FINGERTIP) == pytest.approx(most - 1.0)
