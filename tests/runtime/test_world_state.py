"""The world state representation (§2.4.5): loading a world, queries, effects, objects,
change events, PDDL export, and the errors of bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import sctkit
from sctkit.compile.artefacts import problem_spec
from sctkit.compile.pddl import Literal, build_problem
from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary, UnknownTaskError, UnknownWorldError
from sctkit.runtime.world_state import (
    ArgumentError,
    Change,
    ChangeKind,
    UnknownClassError,
    UnknownObjectError,
    UnknownPredicateError,
    WorldState,
    WorldStateError,
)


def recorder(ws: WorldState) -> list[Change]:
    changes: list[Change] = []
    ws.subscribe(changes.append)
    return changes


# --- the runtime library --------------------------------------------------------------


def test_runtime_library_holds_every_compiled_pair_and_the_fixed_robot_frames(
    lib: RuntimeLibrary, bundled: sctkit.CheckResult
) -> None:
    files = sctkit.compile_library(bundled.resolved)
    expected = {tuple(k[4:-5].split("/")) for k in files if k.startswith("fsm/")}
    assert set(lib.fsms) == expected
    assert lib.fsm("pick", "red_mug")["target"]["frame"] == "grasp_side"
    assert lib.objects["red_mug"]["class"] == "_mug"
    assert lib.parents["_mug"] == "_container" and lib.parents["_object"] is None
    assert [p for p, _ in lib.templates["pick"].parameters] == ["object", "surface", "hand"]
    np.testing.assert_array_equal(lib.robot_frames["base"], np.eye(4))
    assert lib.robot_frames["mouth"][:3, 3] == pytest.approx([0.14, 0, 1.12])
    camera = lib.robot_frames["camera"]
    assert camera[:3, :3] == pytest.approx(se3.rpy_matrix(0, math.radians(35), 0))
    assert {"ee", "elbow", "world"}.isdisjoint(lib.robot_frames)  # they move
    assert RuntimeLibrary.bundled() is lib


def test_an_unknown_task_names_the_valid_pairs(lib: RuntimeLibrary) -> None:
    with pytest.raises(UnknownTaskError, match=r"did you mean 'pick/red_mug'\?") as err:
        lib.fsm("pick", "red_mugg")
    assert isinstance(err.value, UsageError)
    assert "'pick' is compiled for: lab_bottle, red_mug" in str(err.value)
    with pytest.raises(UnknownTaskError, match="valid: close_drawer/kitchen_drawer"):
        lib.fsm("fly", "carpet")
    with pytest.raises(UnknownWorldError, match="did you mean 'kitchen'"):
        lib.world("kitchn")


# --- loading a world ------------------------------------------------------------------


def test_a_world_loads_its_instances_poses_and_facts(
    ws: WorldState, bundled: sctkit.CheckResult
) -> None:
    assert set(ws.objects) == {
        "table",
        "red_mug",
        "lab_bottle",
        "kitchen_drawer",
        "fridge",
        "room_door",
        "edan_hand",
    }
    mug = ws.objects["red_mug"]
    assert (mug.object, mug.cls, mug.lineage[-1], mug.belief) == ("red_mug", "_mug", "_object", 1)
    assert mug.pose is not None and mug.pose[:3, 3] == pytest.approx([0.92, -0.10, 0.75])
    fridge = ws.objects["fridge"].pose
    assert fridge is not None and fridge[:3, 0] == pytest.approx([0, -1, 0], abs=1e-9)  # yaw -90deg
    assert ws.objects["edan_hand"].pose is None
    assert ws.facts == {
        ("on", "red_mug", "table"),
        ("on", "lab_bottle", "table"),
        ("free", "edan_hand"),
        ("filled", "lab_bottle"),  # the object's state; red_mug's instance says not filled
    }
    # the same problem the compiler writes for the world
    assert ws.to_problem(ws.lib, ws.goal) == problem_spec(bundled.resolved, "kitchen")


def test_a_world_document_with_repeated_objects_and_state_overrides(lib: RuntimeLibrary) -> None:
    doc = {
        "world": "two_mugs",
        "instances": {
            "red_mug": {"pose": {"xyz": [1, 0, "75cm"]}},
            "mug_2": {
                "object": "red_mug",
                "pose": {"xyz": [1, 0.2, 0.75]},
                "state": {"filled": True},
            },
            "table": {"pose": {"xyz": [1.1, 0, 0]}},
            "edan_hand": {},
        },
        "facts": ["on mug_2 table"],
        "goal": ["not filled mug_2"],
    }
    ws = WorldState.from_world(lib, doc)
    assert ws.name == "two_mugs"
    assert ws.objects["mug_2"].object == "red_mug"
    assert ws.objects["red_mug"].pose is not None
    assert ws.objects["red_mug"].pose[2, 3] == pytest.approx(0.75)
    assert ws.holds("filled", "mug_2") and not ws.holds("filled", "red_mug")
    assert ws.goal == (Literal("filled", ("mug_2",), False),)
    with pytest.raises(WorldStateError, match="negative"):
        WorldState.from_world(lib, {**doc, "facts": ["not on mug_2 table"]})
    with pytest.raises(UnknownObjectError, match="unknown database object 'blue_mug'"):
        WorldState.from_world(lib, {"world": "w", "instances": {"blue_mug": {}}})


# --- queries --------------------------------------------------------------------------


def test_queries(ws: WorldState) -> None:
    assert ws.holds("on", "red_mug", "table")
    assert not ws.holds("grasped", "red_mug", "edan_hand")
    assert [o.name for o in ws.objects_of("_graspable")] == ["lab_bottle", "red_mug"]
    assert [o.name for o in ws.objects_of("_articulated")] == [
        "fridge",
        "kitchen_drawer",
        "room_door",
    ]
    assert [o.name for o in ws.objects_of("_object")] == sorted(ws.objects)
    assert ws.facts_about("red_mug") == (("on", "red_mug", "table"),)
    assert ws.facts_about("table") == (("on", "lab_bottle", "table"), ("on", "red_mug", "table"))
    assert ws.facts_about("fridge") == ()


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda w: w.holds("grasp", "red_mug", "edan_hand"), UnknownPredicateError,
         "unknown predicate 'grasp' in 'grasp red_mug edan_hand'; did you mean 'grasped'?"),
        (lambda w: w.holds("grasped", "red_mug"), ArgumentError,
         "'grasped red_mug': predicate 'grasped' takes 2 arguments "
         "(grasped obj:_graspable hand:_hand), got 1"),
        (lambda w: w.holds("grasped", "table", "edan_hand"), ArgumentError,
         "'grasped table edan_hand': 'table' is a _table, but parameter 'obj' of 'grasped' "
         "takes a _graspable (lab_bottle, red_mug)"),
        (lambda w: w.holds("free", "edan_hnd"), UnknownObjectError,
         "'free edan_hnd': unknown object 'edan_hnd'; did you mean 'edan_hand'?"),
        (lambda w: w.objects_of("_mugg"), UnknownClassError,
         "unknown class '_mugg'; did you mean '_mug'?"),
        (lambda w: w.facts_about("red_mugs"), UnknownObjectError,
         "unknown object 'red_mugs'; did you mean 'red_mug'?"),
        (lambda w: w.apply("not free hand", {"object": "red_mug"}), ArgumentError,
         "'not free hand': 'hand' is not bound; bindings: object"),
        (lambda w: w.anchor("red_mugg"), UnknownObjectError,
         "unknown database object 'red_mugg'; did you mean 'red_mug'?"),
        (lambda w: w.anchor("red_mug", name="table"), WorldStateError,
         "an object named 'table' is anchored already"),
        (lambda w: w.anchor("red_mug", name="Mug-1"), WorldStateError,
         "'Mug-1' cannot name an object"),
        (lambda w: w.anchor("red_mug", name="mug_3", state={"drunkk": True}),
         UnknownPredicateError, "unknown predicate 'drunkk' in the state of 'mug_3'"),
        (lambda w: w.anchor("red_mug", name="mug_3", pose=np.zeros((4, 4))), WorldStateError,
         "pose of 'mug_3' must be a 4x4 rigid transform"),
        (lambda w: w.set_belief("red_mug", 1.5), WorldStateError,
         "belief must be between 0 and 1, got 1.5"),
        (lambda w: w.move_frame("kitchen_drawer", "handel", np.eye(4)), WorldStateError,
         "unknown frame 'handel' of 'kitchen_drawer'; did you mean 'handle'?"),
        (lambda w: w.move_frame("kitchen_drawer", "handle", np.zeros((4, 4))), WorldStateError,
         "pose of frame 'handle' of 'kitchen_drawer' must be a 4x4 rigid transform"),
        (lambda w: w.move_frame("drawer", "handle", np.eye(4)), UnknownObjectError,
         "unknown object 'drawer'"),
    ],
)  # fmt: skip
def test_bad_input_raises_one_clear_line(
    ws: WorldState, call: object, error: type[Exception], message: str
) -> None:
    before = (ws.facts, dict(ws.objects))
    with pytest.raises(error) as err:
        call(ws)  # type: ignore[operator]
    assert isinstance(err.value, UsageError)
    text = str(err.value)
    assert text.startswith(message) and "\n" not in text
    assert (ws.facts, dict(ws.objects)) == before  # nothing changed


# --- effects and events ---------------------------------------------------------------


def test_effects_add_and_remove_facts_and_publish_each_change(
    ws: WorldState, lib: RuntimeLibrary
) -> None:
    changes = recorder(ws)
    bindings = {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
    # the effects of pick's lift state, as compiled (what the interpreter passes on)
    for lit in lib.fsm("pick", "red_mug")["states"]["lift"]["effects"]:
        ws.apply(lit, bindings)
    assert ws.holds("grasped", "red_mug", "edan_hand")
    assert not ws.holds("free", "edan_hand") and not ws.holds("on", "red_mug", "table")
    assert changes == [
        Change(ChangeKind.FACT_ADDED, ("grasped", "red_mug", "edan_hand")),
        Change(ChangeKind.FACT_REMOVED, ("free", "edan_hand")),
        Change(ChangeKind.FACT_REMOVED, ("on", "red_mug", "table")),
    ]
    version = ws.version
    ws.apply("not free edan_hand")  # already false: no change, no event
    ws.apply(Literal("grasped", ("object", "hand")), bindings)  # already true
    assert ws.version == version and len(changes) == 3
    ws.apply(Literal("free", ("edan_hand",)))
    assert changes[-1] == Change(ChangeKind.FACT_ADDED, ("free", "edan_hand"))
    assert ws.add_fact(("drunk", "red_mug")) and not ws.add_fact(("drunk", "red_mug"))
    assert ws.remove_fact(("drunk", "red_mug")) and not ws.remove_fact(("drunk", "red_mug"))


def test_anchoring_a_new_object_gives_it_a_unique_name_and_its_state(ws: WorldState) -> None:
    changes = recorder(ws)
    pose = se3.make([0.9, 0.3, 0.75])
    bottle = ws.anchor("lab_bottle", pose=pose, belief=0.6)
    assert bottle.name == "lab_bottle_2" and bottle.cls == "_bottle" and bottle.belief == 0.6
    assert ws.anchor("lab_bottle").name == "lab_bottle_3"
    assert ws.holds("filled", "lab_bottle_2")  # the object's state comes along
    assert changes[:2] == [
        Change(ChangeKind.ANCHORED, bottle),
        Change(ChangeKind.FACT_ADDED, ("filled", "lab_bottle_2")),
    ]
    empty = ws.anchor("lab_bottle", name="empty_bottle", state={"filled": False})
    assert ws.facts_about(empty.name) == ()
    assert bottle.pose is not None and not bottle.pose.flags.writeable
    pose[0, 3] = 5.0  # the world state keeps its own copy
    assert ws.objects["lab_bottle_2"].pose is not None
    assert ws.objects["lab_bottle_2"].pose[0, 3] == pytest.approx(0.9)


def test_poses_beliefs_grasps_and_the_base_publish_updates(ws: WorldState) -> None:
    changes = recorder(ws)
    before = ws.objects["red_mug"]
    moved = ws.move("red_mug", se3.make([0.8, 0.0, 0.75]), belief=0.9)
    assert changes[-1] == Change(ChangeKind.UPDATED, moved, before)
    assert moved.belief == 0.9 and moved.pose is not None and moved.pose[1, 3] == 0.0
    assert ws.set_belief("red_mug", 0.5).belief == 0.5
    t_ee_obj = se3.make([0.06, 0, -0.05])
    held = ws.attach("red_mug", "edan_hand", t_ee_obj)
    assert held.held_by == "edan_hand" and held.T_ee_obj is not None
    assert changes[-1].kind is ChangeKind.UPDATED
    x = se3.make([0.5, -0.3, 0.9], [0.7071068, 0, 0, 0.7071068])
    pose = ws.pose_in_base("red_mug", x)
    assert pose is not None
    np.testing.assert_allclose(pose, x @ t_ee_obj)  # moves with the EE
    dropped = ws.detach("red_mug", se3.make([1.0, 0.1, 0.75]))
    assert dropped.held_by is None and dropped.T_ee_obj is None
    # the base moves: object poses in the base frame follow
    base = se3.make([0.5, 0.0, 0.0], [0.7071068, 0, 0, 0.7071068])  # yaw 90deg
    ws.move_base(base)
    last = changes[-1]
    assert last.kind is ChangeKind.BASE_MOVED
    np.testing.assert_allclose(last.subject, base, atol=1e-7)  # type: ignore[arg-type]
    np.testing.assert_array_equal(last.previous, np.eye(4))
    in_base = ws.pose_in_base("red_mug")
    assert in_base is not None and in_base[:3, 3] == pytest.approx([0.1, -0.5, 0.75], abs=1e-6)
    assert ws.pose_in_base("edan_hand") is None
    with pytest.raises(UnknownObjectError):
        ws.attach("red_mug", "left_hand", t_ee_obj)


def test_a_frame_seen_elsewhere_is_kept_with_its_object_and_published(ws: WorldState) -> None:
    """A drawer's handle pulled out 20 cm: the object keeps where its frame is now (in its
    own frame), the change is published, and copies and comparisons see it."""
    changes = recorder(ws)
    before = ws.objects["kitchen_drawer"]
    assert dict(before.frames) == {}
    pulled = se3.make([0.485, 0.0, 0.12], [0.0, 0.0, 0.0, 1.0])
    moved = ws.move_frame("kitchen_drawer", "handle", pulled)
    assert changes[-1] == Change(ChangeKind.UPDATED, moved, before)
    np.testing.assert_array_equal(moved.frames["handle"], pulled)
    assert moved != before and moved.pose is before.pose
    assert ws.copy().objects["kitchen_drawer"] == moved
    again = ws.move_frame("kitchen_drawer", "push", np.eye(4))  # a second frame joins the first
    assert set(again.frames) == {"handle", "push"}
    with pytest.raises(TypeError):
        again.frames["handle"] = np.eye(4)  # type: ignore[index]  # read-only


def test_removing_an_object_removes_its_facts_first(ws: WorldState) -> None:
    changes = recorder(ws)
    mug = ws.remove("red_mug")
    assert [c.kind for c in changes] == [ChangeKind.FACT_REMOVED, ChangeKind.REMOVED]
    assert changes[-1].subject == mug
    assert "red_mug" not in ws.objects and ("on", "red_mug", "table") not in ws.facts
    with pytest.raises(UnknownObjectError):
        ws.holds("filled", "red_mug")


def test_unsubscribe_and_copy(ws: WorldState) -> None:
    changes: list[Change] = []
    unsubscribe = ws.subscribe(changes.append)
    copy = ws.copy()
    ws.apply("drunk red_mug")
    unsubscribe()
    unsubscribe()  # twice is harmless
    ws.apply("not drunk red_mug")
    assert len(changes) == 1
    copy.apply("not free edan_hand")
    assert ws.holds("free", "edan_hand") and not copy.holds("free", "edan_hand")


# --- PDDL -----------------------------------------------------------------------------


def test_the_exported_problem_is_read_by_unified_planning(ws: WorldState) -> None:
    ws.apply("grasped red_mug edan_hand")
    ws.apply("not free edan_hand")
    ws.anchor("red_mug", name="mug_2", pose=se3.make([1, 0, 0.75]))
    spec = ws.to_problem(goal=["drunk red_mug", "not filled mug_2"])
    assert ("mug_2", "_mug") in spec.objects
    assert Literal("grasped", ("red_mug", "edan_hand")) in spec.init
    assert spec.goal[1] == Literal("filled", ("mug_2",), False)
    problem = build_problem(ws.lib.domain, spec)
    assert {o.name for o in problem.all_objects} == set(ws.objects)
    true = {str(f) for f, v in problem.initial_values.items() if v.is_true()}
    assert true == {f"{f[0]}({', '.join(f[1:])})" for f in ws.facts}
    with pytest.raises(ArgumentError, match="'drunk table'"):
        ws.to_problem(goal=["drunk table"])


def test_anchored_objects_compare_by_value(ws: WorldState) -> None:
    mug = ws.objects["red_mug"]
    again = ws.move("red_mug", mug.pose if mug.pose is not None else np.eye(4))
    assert again == mug and again is not mug and hash(again) == hash(mug)
    assert ws.move("red_mug", se3.make([0, 0, 1])) != mug
    assert {mug, again} == {mug}
