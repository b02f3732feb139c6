"""Task inference (§2.5): applicability equals unified-planning's on random world states;
distances, residuals, why-nots, autostart, manual start, re-grounding and the 2 ms budget."""

from __future__ import annotations

import math
import random
from collections.abc import Iterator
from itertools import product
from typing import Any

import numpy as np
import pytest

import sctkit
from sctkit.bench import fifty_objects
from sctkit.compile.artefacts import problem_spec
from sctkit.compile.pddl import build_problem
from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.inference import InferenceResult, TaskInference, TaskNotOfferedError
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import Fact, WorldState

PICK_MUG = "pick(red_mug, table, edan_hand)"
PICK_BOTTLE = "pick(lab_bottle, table, edan_hand)"
PLACE_MUG = "place(red_mug, table, edan_hand)"
RELEASE_MUG = "release(red_mug, table, edan_hand)"


@pytest.fixture
def ti(lib: RuntimeLibrary, ws: WorldState) -> Iterator[TaskInference]:
    inference = TaskInference(lib, ws)
    yield inference
    inference.close()


def possible_facts(ws: WorldState) -> list[Fact]:
    """Every ground atom of the vocabulary over the world's objects, classes fitting."""
    out: list[Fact] = []
    for predicate, params in sorted(ws.lib.predicates.items()):
        choices = [[o.name for o in ws.objects_of(cls)] for _, cls in params]
        out.extend((predicate, *args) for args in product(*choices))
    return out


def set_facts(ws: WorldState, facts: set[Fact]) -> None:
    for fact in ws.facts - facts:
        ws.remove_fact(fact)
    for fact in facts - ws.facts:
        ws.add_fact(fact)


def applicable(result: InferenceResult) -> set[tuple[str, tuple[str, ...]]]:
    return {
        (t.template, t.args)
        for t, ok in zip(result.tasks, result.applicable.tolist(), strict=True)
        if ok
    }


class UpOracle:
    """unified-planning's view: one problem and ONE SequentialSimulator, states built by hand."""

    def __init__(self, ws: WorldState, spec: Any = None) -> None:
        from unified_planning.shortcuts import SequentialSimulator, get_environment

        env = get_environment()
        env.credits_stream = None
        self.problem = build_problem(ws.lib.domain, spec or ws.to_problem())
        self.simulator = SequentialSimulator(problem=self.problem)
        self.initial = self.simulator.get_initial_state()
        self.em = env.expression_manager
        self.atoms = {
            fact: self.problem.fluent(fact[0])(*(self.problem.object(a) for a in fact[1:]))
            for fact in possible_facts(ws)
        }

    def applicable(self, facts: set[Fact]) -> set[tuple[str, tuple[str, ...]]]:
        values = {atom: self.em.Bool(fact in facts) for fact, atom in self.atoms.items()}
        state = self.initial.make_child(values)
        return {
            (action.name, tuple(str(p.object().name) for p in params))
            for action, params in self.simulator.get_applicable_actions(state)
        }


# --- equivalence with unified-planning ------------------------------------------------


def test_applicability_equals_unified_planning_on_random_kitchen_states(
    ws: WorldState, ti: TaskInference, bundled: sctkit.CheckResult
) -> None:
    oracle = UpOracle(ws, problem_spec(bundled.resolved, "kitchen"))
    facts = possible_facts(ws)
    assert len(facts) == 13
    # the groundings are the same, applicable or not
    assert {(t.template, t.args) for t in ti.tasks} == {
        (a.name, tuple(str(p.object().name) for p in params))
        for a, params, _ in oracle.simulator._grounder.get_grounded_actions()
    }
    rng = random.Random(2025)
    x = se3.make([0.5, -0.2, 0.9])
    seen: set[frozenset[tuple[str, tuple[str, ...]]]] = set()
    for _ in range(150):
        p = rng.choice([0.2, 0.5, 0.8])
        state = {f for f in facts if rng.random() < p}
        set_facts(ws, state)  # through the change events
        ours = applicable(ti.cycle(x))
        assert ours == oracle.applicable(state), sorted(state)
        seen.add(frozenset(ours))
    assert len(seen) > 20  # the states were varied enough to mean something
    # a fresh inference (no events followed) agrees with the incrementally updated one
    fresh = TaskInference(ws.lib, ws)
    assert applicable(fresh.cycle(x)) == applicable(ti.cycle(x))


def test_applicability_equals_unified_planning_with_fifty_objects(lib: RuntimeLibrary) -> None:
    ws = fifty_objects(lib, "kitchen")
    ti = TaskInference(lib, ws)
    oracle = UpOracle(ws)
    facts = possible_facts(ws)
    rng = random.Random(7)
    x = se3.make([0.5, -0.2, 0.9])
    for p in (0.05, 0.3, 0.6, 0.9):
        state = {f for f in facts if rng.random() < p} | {("free", "edan_hand")}
        set_facts(ws, state)
        ours = applicable(ti.cycle(x))
        assert ours == oracle.applicable(state)


# --- why not ----------------------------------------------------------------------------


def test_why_not_says_what_the_world_holds_instead_of_each_failing_literal(
    ws: WorldState, ti: TaskInference
) -> None:
    far = se3.make([0.0, -0.3, 0.9])
    r = ti.cycle(far)
    assert r.status("drink_from_mug(red_mug, edan_hand)").why_not == (
        "not grasped red_mug edan_hand",
        "not filled red_mug",
    )
    # 'not filled target' fails because the bottle is filled
    assert "filled lab_bottle" in r.status("pour(lab_bottle, lab_bottle, edan_hand)").why_not
    # an applicable task far from its target: the constraints are not checked, and it says so
    door = r.status("open_door(room_door, edan_hand)")
    assert door.applicable and door.residual is None
    assert door.why_not == (
        f"{door.distance:.3f} m from its target, beyond 2 × the autostart distance 0.150 m: "
        "constraints not checked",
    )
    ws.apply("not free edan_hand")
    r = ti.cycle(far)
    pick = r.status(PICK_MUG)
    assert (pick.applicable, pick.why_not, pick.residual) == (
        False,
        ("not free edan_hand",),
        None,
    )
    assert PICK_MUG not in {t.id for t in r.offered}
    assert [s.task for s in r.statuses] == list(r.tasks)
    with pytest.raises(TaskNotOfferedError, match=r"did you mean 'pick\(red_mug"):
        r.status("pick(red_mugg, table, edan_hand)")


# --- distances ----------------------------------------------------------------------------


def test_distances_are_to_each_task_target_in_the_base_frame(
    ws: WorldState, ti: TaskInference, lib: RuntimeLibrary
) -> None:
    x = se3.make([0.4, -0.2, 0.9])
    r = ti.cycle(x)
    grasp = lib.objects["red_mug"]["frames"]["grasp_side"]["xyz"]
    mug_target = np.array([0.92, -0.10, 0.75]) + grasp  # the mug is not rotated
    assert r.status(PICK_MUG).distance == pytest.approx(np.linalg.norm(mug_target - x[:3, 3]))
    table_top = np.array([1.10, 0, 0.75])  # place's target: surface.top (an argument's frame)
    assert r.status(PLACE_MUG).distance == pytest.approx(np.linalg.norm(table_top - x[:3, 3]))
    mouth = lib.robot_frames["mouth"][:3, 3]  # drink's target: a robot frame
    assert r.status("drink_from_mug(red_mug, edan_hand)").distance == pytest.approx(
        np.linalg.norm(mouth - x[:3, 3])
    )
    # the wheelchair drives 0.5 m forward: the same EE pose is 0.5 m nearer the table
    ws.move_base(se3.make([0.5, 0, 0]))
    r = ti.cycle(x)
    assert r.status(PLACE_MUG).distance == pytest.approx(
        np.linalg.norm(table_top - [0.5, 0, 0] - x[:3, 3])
    )
    assert r.status("drink_from_mug(red_mug, edan_hand)").distance == pytest.approx(
        np.linalg.norm(mouth - x[:3, 3])  # the mouth moves with the wheelchair
    )
    # a detection moves the mug: its targets follow
    ws.move("red_mug", se3.make([1.0, -0.10, 0.75]))
    r = ti.cycle(x)
    assert r.status(PICK_MUG).distance == pytest.approx(
        np.linalg.norm(mug_target + np.array([0.08 - 0.5, 0, 0]) - x[:3, 3])
    )
    # a held mug moves with the EE: its grasp frame stays where the hand is
    ws.attach("red_mug", "edan_hand", se3.inverse(se3.make(grasp)))
    for xyz in ([0.3, 0, 1], [0.6, -0.4, 0.8]):
        assert ti.cycle(se3.make(xyz)).status(PICK_MUG).distance == pytest.approx(0, abs=1e-12)
    # an object without a pose is infinitely far
    ws.anchor("red_mug", name="lost_mug")
    ws.add_fact(("on", "lost_mug", "table"))
    lost = ti.cycle(x).status("pick(lost_mug, table, edan_hand)")
    assert lost.applicable and math.isinf(lost.distance)
    assert lost.why_not == ("its target has no position: constraints not checked",)


def test_likely_orders_the_offered_tasks_by_distance(ti: TaskInference) -> None:
    r = ti.cycle(se3.make([0.92, -0.40, 0.85]))  # nearer the bottle than the mug
    assert [t.id for t in r.likely][:2] == [PICK_BOTTLE, PICK_MUG]
    distances = [r.status(t.id).distance for t in r.likely]
    assert distances == sorted(distances)
    assert set(r.likely) == {t for t, ok in zip(r.tasks, r.applicable, strict=True) if ok}


# --- autostart ----------------------------------------------------------------------------


def at_pick_target(lib: RuntimeLibrary, back: float = 0.05, yaw: float = 0.0) -> se3.Array:
    """The EE ``back`` metres behind the mug's side grasp, on the cone's axis, x facing it."""
    grasp = np.array(lib.objects["red_mug"]["frames"]["grasp_side"]["xyz"])
    xyz = np.array([0.92, -0.10, 0.75]) + grasp - [back, 0, 0]
    return se3.make(xyz, [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])


def test_pick_starts_automatically_at_its_target_facing_the_grasp(
    ti: TaskInference, lib: RuntimeLibrary
) -> None:
    r = ti.cycle(at_pick_target(lib))
    assert r.autostart is not None and r.autostart.id == PICK_MUG
    status = r.status(PICK_MUG)
    assert status.distance == pytest.approx(0.05)
    assert status.residual == pytest.approx(0, abs=1e-9) and status.why_not == ()
    # the bottle's pick is 40 cm away: beyond twice the autostart distance, its constraints
    # are not even evaluated
    bottle = r.status(PICK_BOTTLE)
    assert bottle.distance is not None and bottle.distance > 0.40
    assert bottle.residual is None
    assert bottle.why_not == (
        f"{bottle.distance:.3f} m from its target, beyond 2 × the autostart distance 0.200 m: "
        "constraints not checked",
    )
    assert r.likely[0] is r.autostart
    assert ti.start(r.autostart) is r.autostart


def test_no_autostart_when_turned_away_or_far(ti: TaskInference, lib: RuntimeLibrary) -> None:
    turned = ti.cycle(at_pick_target(lib, yaw=math.pi))  # palm facing away from the mug
    assert turned.autostart is None
    pick = turned.status(PICK_MUG)
    assert pick.residual == pytest.approx(0.1 * math.pi)  # 0.1 m per radian
    assert pick.why_not == ("constraint residual 0.314 not below 0.050",)
    near = ti.cycle(at_pick_target(lib, back=0.3))  # within 2 × 0.20 m: checked, too far
    assert near.autostart is None
    assert near.status(PICK_MUG).residual == pytest.approx(0, abs=1e-9)
    assert near.status(PICK_MUG).why_not == ("0.300 m from its target, not below 0.200 m",)
    far = ti.cycle(se3.make([0.1, -0.3, 0.9]))
    assert far.autostart is None
    assert all(s.residual is None for s in far.statuses)


def test_a_pulled_out_handle_is_where_the_world_state_saw_it(
    lib: RuntimeLibrary, ws: WorldState
) -> None:
    """close_drawer's target is the drawer's handle: with the drawer 20 cm out and the world
    state told so (``move_frame``), the hand at the handle starts the task; before, inference
    measured to the closed handle (20 cm away, beyond the 15 cm autostart distance). The
    residual is measured on the moved frames too, and a TaskRun's frames follow."""
    from sctkit.runtime.task import TaskRun

    ws.apply("open kitchen_drawer")
    ti = TaskInference(lib, ws)
    close = "close_drawer(kitchen_drawer, edan_hand)"
    drawer = ws.object("kitchen_drawer")
    assert drawer.pose is not None
    frames = lib.objects[drawer.object]["frames"]
    out = se3.make([0.20, 0.0, 0.0])  # along the slide, the drawer's x
    handle, push = (out @ se3.from_json(frames[f]) for f in ("handle", "push"))
    x = se3.inverse(ws.T_world_base) @ drawer.pose @ handle
    x[:3, :3] = (se3.inverse(ws.T_world_base) @ drawer.pose @ push)[:3, :3]  # the open hand
    before = ti.cycle(x)
    assert before.status(close).distance == pytest.approx(0.20)
    assert before.autostart is None
    ws.move_frame("kitchen_drawer", "handle", handle)
    ws.move_frame("kitchen_drawer", "push", push)
    after = ti.cycle(x)
    assert after.status(close).distance == pytest.approx(0.0, abs=1e-9)
    assert after.status(close).residual == pytest.approx(0.0, abs=1e-9)
    assert after.autostart is not None and after.autostart.id == close
    run = TaskRun(lib, ws, "close_drawer", {"object": "kitchen_drawer", "hand": "edan_hand"})
    target = run.ctx.resolve(run.fsm["target"], x)
    np.testing.assert_allclose(target[:3, 3], x[:3, 3], atol=1e-12)
    ti.close()


def test_release_never_starts_automatically(
    ws: WorldState, ti: TaskInference, lib: RuntimeLibrary
) -> None:
    assert lib.fsm("release", "red_mug")["autostart"] is None
    for lit in ["grasped red_mug edan_hand", "not free edan_hand", "not on red_mug table"]:
        ws.apply(lit)
    grasp = se3.make(lib.objects["red_mug"]["frames"]["grasp_side"]["xyz"])
    ws.attach("red_mug", "edan_hand", se3.inverse(grasp))
    x = se3.make([1.10, 0, 0.75]) @ grasp  # the held mug stands on the table's top
    r = ti.cycle(x)
    release = r.status(RELEASE_MUG)
    assert release.applicable and release.distance < 0.15
    assert release.residual is None
    assert release.why_not == ("started by hand only (autostart is off)",)
    assert r.autostart is not None and r.autostart.id == PLACE_MUG  # upright: place starts
    # the mug tilted by 90deg in the hand: place's upright constraint is far from met
    tilted = se3.make([0, 0, 0], [math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0])
    ws.attach("red_mug", "edan_hand", se3.inverse(grasp) @ tilted)
    r = ti.cycle(x)
    assert r.autostart is None
    assert r.status(RELEASE_MUG).why_not == ("started by hand only (autostart is off)",)
    residual = r.status(PLACE_MUG).residual
    assert residual is not None and residual > 0.1
    # started by hand, it is offered all the same
    assert ti.start(RELEASE_MUG).template == "release"


# --- manual start and re-grounding ----------------------------------------------------------


def test_manual_start_of_an_offered_task_and_why_another_cannot_start(ti: TaskInference) -> None:
    task = ti.start(PICK_BOTTLE)  # offered, though not the likeliest
    assert (task.template, task.object, dict(task.bindings)) == (
        "pick",
        "lab_bottle",
        {"object": "lab_bottle", "surface": "table", "hand": "edan_hand"},
    )
    assert task.fsm["start"] == "approach" and task.args == ("lab_bottle", "table", "edan_hand")
    with pytest.raises(TaskNotOfferedError) as err:
        ti.start(PLACE_MUG)
    assert str(err.value) == f"task '{PLACE_MUG}' is not offered: not grasped red_mug edan_hand"
    assert isinstance(err.value, UsageError)
    with pytest.raises(
        TaskNotOfferedError, match=r"unknown task 'pick\(mug\)'; valid: close_drawer"
    ):
        ti.start("pick(mug)")


def test_tasks_are_grounded_again_when_objects_come_and_go(
    ws: WorldState, ti: TaskInference
) -> None:
    before = {t.id for t in ti.tasks}
    ws.anchor("red_mug", name="mug_2", pose=se3.make([0.9, 0.1, 0.75]))
    added = {t.id for t in ti.tasks} - before
    assert added == {
        "pick(mug_2, table, edan_hand)",
        "place(mug_2, table, edan_hand)",
        "release(mug_2, table, edan_hand)",
        "drink_from_mug(mug_2, edan_hand)",
        "pour(lab_bottle, mug_2, edan_hand)",
    }
    x = se3.make([0.5, 0, 0.9])
    assert ti.cycle(x).status("pick(mug_2, table, edan_hand)").why_not == ("not on mug_2 table",)
    ws.apply("on mug_2 table")
    assert ti.cycle(x).status("pick(mug_2, table, edan_hand)").applicable
    ws.remove("mug_2")
    assert {t.id for t in ti.tasks} == before
    ti.close()
    ws.anchor("red_mug", name="mug_3")  # no longer followed
    assert {t.id for t in ti.tasks} == before


def test_constraints_that_cannot_be_evaluated_block_the_autostart_and_say_why(
    ws: WorldState, ti: TaskInference
) -> None:
    # a bottle known only symbolically (no pose, not attached) is said to be in the hand:
    # pour's cone constrains the bottle's tip, which has no position
    ws.anchor("lab_bottle", name="ghost_bottle")
    ws.apply("grasped ghost_bottle edan_hand")
    r = ti.cycle(se3.make([0.92, -0.10, 0.95]))  # above the mug's opening
    pour = r.status("pour(ghost_bottle, red_mug, edan_hand)")
    assert pour.applicable and pour.distance < 0.15
    assert pour.residual == math.inf and r.autostart is None
    assert len(pour.why_not) == 1
    assert pour.why_not[0].startswith("constraints cannot be evaluated: unknown object 'object'")


def test_a_bad_ee_pose_is_refused(ti: TaskInference) -> None:
    with pytest.raises(ValueError, match="4x4"):
        ti.cycle(np.eye(3))


# --- fifty objects ---------------------------------------------------------------------
# (the 2 ms budget of a cycle is measured by `sct bench`, not asserted here: timings in
# tests fail on a loaded machine and prove nothing on an idle one)


def test_fifty_objects_and_all_templates(lib: RuntimeLibrary) -> None:
    ws = fifty_objects(lib, "kitchen")
    assert len(ws.objects) == 50
    ti = TaskInference(lib, ws)
    assert {t.template for t in ti.tasks} == set(lib.templates)
    x = se3.make([0.75, -0.3, 0.8])  # among the mugs and bottles: residuals to compute
    result = ti.cycle(x)
    assert int(np.count_nonzero(~np.isnan(result.residual))) >= 5
    # a detection moves an object: its tasks' targets follow
    before = {t.id: d for t, d in zip(result.tasks, result.distance, strict=True)}
    ws.move("red_mug", se3.make([0.92, -0.10, 0.95]))
    after = ti.cycle(x)
    changed = {
        t.id
        for t, d in zip(after.tasks, after.distance, strict=True)
        if not np.isclose(d, before[t.id], equal_nan=True)
    }
    assert changed and all("red_mug" in task_id for task_id in changed)
