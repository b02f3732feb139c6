"""The grasp of a free object: held by its weld alone, the fingers locked where they closed.

While a mug or bottle is welded in the hand its geoms do not collide with the robot's (their
contacts only fought the weld, and cost a fifth of ``mj_step``), but still with the world; the
equality ``hand_lock`` holds the fingers at the closure of the grasp. Letting go restores both.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim.session import HELD_CONTACT_BITS, Simulation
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
    d.qpos[thumb] = math.radians(25.0)  # where the fingers closed on it, say
    put_in_hand(lib, world, "red_mug", "edan_hand")
    t_ee_obj = world.object("red_mug").T_ee_obj
    assert t_ee_obj is not None
    sim.put_in_hand("red_mug", t_ee_obj)

    assert d.eq_active[lock] and m.eq_data[lock, 0] == math.radians(25.0)
    assert (m.geom_contype[geoms] == HELD_CONTACT_BITS[0]).all()
    assert (m.geom_conaffinity[geoms] == HELD_CONTACT_BITS[1]).all()
    # the mug overlaps the closed hand's fingers, yet no contact with any robot geom
    sim.advance(sim.time + 1.0)  # the synergy still closes at full effort
    assert _robot_contacts(sim, "red_mug") == 0
    assert math.degrees(abs(d.qpos[thumb] - math.radians(25.0))) < 0.5
    # ... but it still collides with the world: MuJoCo's rule, either's contype in the
    # other's conaffinity
    floor = m.geom("floor")
    table = m.geom("table/geom")
    for other in (floor, table):
        assert (HELD_CONTACT_BITS[0] & other.conaffinity[0]) or (
            other.contype[0] & HELD_CONTACT_BITS[1]
        ), other.name
    palm = m.geom("palm")
    assert not (HELD_CONTACT_BITS[0] & palm.conaffinity[0]) and not (
        palm.contype[0] & HELD_CONTACT_BITS[1]
    )

    sim.release()
    assert not d.eq_active[lock]
    assert (m.geom_contype[geoms] == before[0]).all()
    assert (m.geom_conaffinity[geoms] == before[1]).all()
    mujoco.mj_forward(m, d)
    assert _robot_contacts(sim, "red_mug") > 0  # the fingers round it touch it again
