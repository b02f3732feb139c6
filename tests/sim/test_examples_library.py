"""The example library ``examples/light_switch`` runs like the bundled one (issue 21).

It adds, in YAML only, the wall switch (class ``_switch``: a spring-loaded push button on a
plate), the template ``press_switch`` and a tall narrow cup of class ``_mug``. The fast tests
check the scene the builder makes of them; the slow ones run the tasks and judge from physics,
at every 1 kHz tick: the button went in past ``pressed_travel`` for long enough and nothing of
the robot but the hand touched the switch, and only its button; the cup stands upright on the
table after ``place``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.dsl.check import check
from sctkit.run.person import USER_MODELS
from sctkit.run.scenario import TaskSpec, run_tasks
from sctkit.run.simulation import Simulation, TaskResult
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim.scene import HAND_BODY, ROBOT_BASE_BODY, build_scene

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "light_switch"
SWITCH = "wall_switch"
CUP = "blue_cup"
PRESSED_HOLD = 0.3
"""How long (s, accumulated) the button must be in past its travel: the template's success."""


@pytest.fixture(scope="module")
def lib() -> RuntimeLibrary:
    result = check([EXAMPLE])
    assert result.ok, [d.format() for d in result.report]
    return RuntimeLibrary.from_resolved(result.resolved)


def pressed_travel(lib: RuntimeLibrary) -> float:
    """``press_switch``'s ``pressed_travel`` (m): the template's, not a copy of it."""
    fsm = lib.fsm("press_switch", SWITCH)
    for t in fsm["states"]["push"]["transitions"]:
        for part in t["when"].get("any", []):
            if "joint" in part:
                return float(part["joint"]["above"])
    raise AssertionError("press_switch's push has no joint event")


@dataclass
class Probe:
    """What happened at every tick: the switch's joint, who touched it, where the cup is."""

    sim: Simulation
    dt: float
    travel: float
    pressed_time: float = 0.0
    max_travel: float = 0.0
    touches: set[tuple[str, str]] = field(default_factory=set)
    """(robot body, switch body) pairs seen in contact."""
    _robot: int = -1
    _hand: set[int] = field(default_factory=set)

    def __post_init__(self) -> None:
        m = self.sim.model
        self._robot = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ROBOT_BASE_BODY))
        hand = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, HAND_BODY))
        self._hand = {b for b in range(m.nbody) if _descends(m, b, hand)}

    def __call__(self) -> None:
        sim, m, d = self.sim, self.sim.model, self.sim.data
        so = sim.scene.objects.get(SWITCH)
        if so is None:
            return
        q = sim.scene.joint_position(d, SWITCH)
        self.max_travel = max(self.max_travel, q)
        if q > self.travel:
            self.pressed_time += self.dt
        mine = {so.body_id, so.moving_body_id}
        for c in d.contact[: d.ncon]:
            b1, b2 = (int(m.geom_bodyid[g]) for g in (c.geom1, c.geom2))
            for rb, ob in ((b1, b2), (b2, b1)):
                if ob in mine and int(m.body_rootid[rb]) == self._robot:
                    self.touches.add((_name(m, rb), _name(m, ob)))

    def foreign_touches(self) -> set[tuple[str, str]]:
        """Contacts other than the hand's on the button (the switch's moving part)."""
        m = self.sim.model
        hand = {_name(m, b) for b in self._hand}
        return {(r, o) for r, o in self.touches if r not in hand or o != f"{SWITCH}/moving"}


def _descends(m: Any, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(m.body_parentid[body])
    return False


def _name(m: Any, body: int) -> str:
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or str(body)


def run_probed(
    lib: RuntimeLibrary, specs: Sequence[TaskSpec], seed: int
) -> tuple[Simulation, list[TaskResult], Probe]:
    """The tasks on the example's kitchen with the default user, probed at every tick."""
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    probe = Probe(sim, float(sim.model.opt.timestep), pressed_travel(lib))
    # every tick in Python (the compiled ticks give the same result, tests/sim/test_fastloop.py)
    sim.loop.fast = False
    step = sim.loop.step

    def probed_step() -> None:
        step()
        probe()

    sim.loop.step = probed_step  # type: ignore[method-assign]
    sim, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=seed, sim=sim)
    return sim, results, probe


def cup_on_table(sim: Simulation) -> tuple[float, float]:
    """The cup's tilt from upright (rad) and the height of its bottom over the table top (m)."""
    T = sim.scene.object_pose(sim.data, CUP)
    tilt = math.acos(max(-1.0, min(1.0, float(T[2, 2]))))
    return tilt, float(T[2, 3]) - 0.75


# -- the scene (fast) ---------------------------------------------------------------------


def test_the_switch_is_a_sprung_button_proud_of_its_plate(lib: RuntimeLibrary) -> None:
    scene = build_scene(lib, WorldState.from_world(lib, "kitchen"))
    m = scene.model
    so = scene.objects[SWITCH]
    assert so.kind == "articulated" and so.joint_id is not None and so.moving_body_id is not None
    assert m.jnt_stiffness[so.joint_id] == pytest.approx(300.0)
    assert so.joint_range == (0.0, 0.01)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
    assert not any(n.startswith(f"{SWITCH}/handle") for n in names)  # handle_length 0: no bar
    d = scene.make_data()
    leaf = m.geom(f"{SWITCH}/leaf")
    np.testing.assert_allclose(leaf.size, [0.025, 0.01, 0.01])  # not trimmed: a metre up
    # the cap's face (world -y) stands 3 cm proud of the plate's front
    face = d.geom_xpos[leaf.id][1] - 0.025
    plate = min(
        d.geom_xpos[g][1] - m.geom_size[g][0]
        for g in range(m.ngeom)
        if names[g].startswith(f"{SWITCH}/carcass")
    )
    assert plate - face == pytest.approx(0.03, abs=1e-6)
    # pushed in and let go, it springs back
    for _ in range(200):
        d.qfrc_applied[so.dof_adr] = 5.0
        mujoco.mj_step(m, d)
    assert scene.joint_position(d, SWITCH) > 0.009
    for _ in range(500):
        d.qfrc_applied[so.dof_adr] = 0.0
        mujoco.mj_step(m, d)
    assert abs(scene.joint_position(d, SWITCH)) < 5e-4


def test_the_cup_frames_follow_its_geometry(lib: RuntimeLibrary) -> None:
    cup = lib.objects[CUP]
    assert cup["geometry"] == {"type": "cylinder", "radius": 0.03, "height": 0.14}
    assert cup["frames"]["opening"]["xyz"] == [0.0, 0.0, 0.14]
    assert cup["frames"]["grasp_side"]["xyz"][0] == pytest.approx(-(0.03 + 0.02))


# -- the tasks (slow) ---------------------------------------------------------------------


@pytest.mark.slow
def test_press_switch_presses_the_button_with_the_palm_only(lib: RuntimeLibrary) -> None:
    _, results, probe = run_probed(lib, [TaskSpec("press_switch", SWITCH)], seed=0)
    assert [r.success for r in results] == [True], [r.reason for r in results]
    assert results[0].states[-1][1] == "done"
    assert probe.pressed_time >= PRESSED_HOLD, (probe.pressed_time, probe.max_travel)
    assert probe.touches, "the hand never touched the button"
    assert not probe.foreign_touches(), probe.foreign_touches()


@pytest.mark.slow
def test_the_blue_cup_is_picked_drunk_from_and_put_back_upright() -> None:
    result = check([EXAMPLE])
    lib = RuntimeLibrary.from_resolved(result.resolved)
    specs = [
        TaskSpec("pick", CUP),
        TaskSpec("drink_from_mug", CUP),
        TaskSpec("place", CUP, {"surface": "table"}),
    ]
    sim, results, _ = run_probed(lib, specs, seed=0)
    assert [r.success for r in results] == [True] * 3, [r.reason for r in results]
    tilt, height = cup_on_table(sim)
    assert math.degrees(tilt) < 5.0 and abs(height) < 0.01, (math.degrees(tilt), height)
    assert sim.held is None
