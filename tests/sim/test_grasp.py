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

from sctkit.run.simulation import Simulation
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim.plant import HELD_CONTACT_BITS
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
