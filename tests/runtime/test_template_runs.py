"""Every bundled template, stepped with a scripted user, reaches its end state, and the world
state afterwards carries the template's effects (no physics)."""

from __future__ import annotations

import numpy as np
import pytest

from sctkit.runtime import se3
from sctkit.runtime.events import Readings
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.scripted import ScriptedUser
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.testing import start_scripted

LIB = RuntimeLibrary.bundled()
MAX_STEPS = 3000  # 100 s at 30 Hz


def _setup(template: str, obj: str) -> tuple[WorldState, TaskRun, np.ndarray]:
    world = WorldState.from_world(LIB, "kitchen")
    run = start_scripted(LIB, template, obj, world)
    return world, run, run.interpreter.x.copy()


PAIRS = sorted(LIB.fsms)


@pytest.mark.parametrize(("template", "obj"), PAIRS, ids=[f"{t}-{o}" for t, o in PAIRS])
def test_scripted_run_reaches_the_end_with_the_effects(template: str, obj: str) -> None:
    world, run, _ = _setup(template, obj)
    user = ScriptedUser(run.interpreter)
    visited = [run.interpreter.state]
    for _ in range(MAX_STEPS):
        u, readings = user.command()
        step = run.step(u, readings)
        assert not step.problems, step.problems
        assert se3.is_rigid(step.x)
        if step.entered:
            visited.append(step.entered)
        if step.finished:
            break
    assert run.finished, f"stuck in {run.interpreter.state} after {visited}"
    args = {"object": obj, **{k: v for k, v in run.bindings.items() if k != "object"}}
    for lit in LIB.templates[template].effect:
        fact = (lit.predicate, *(args[a] for a in lit.args))
        assert world.holds(*fact) == lit.positive, (lit, sorted(world.facts))


def test_a_scripted_pick_ends_with_grasped_and_the_mug_moves_with_the_hand() -> None:
    world, run, _ = _setup("pick", "red_mug")
    user = ScriptedUser(run.interpreter)
    while not run.finished:
        run.step(*user.command())
    assert world.holds("grasped", "red_mug", "edan_hand")
    assert not world.holds("free", "edan_hand")
    before = world.pose_in_base("red_mug", run.interpreter.x)
    assert world.object("red_mug").held_by == "edan_hand"
    moved = run.interpreter.x.copy()
    moved[2, 3] += 0.1
    after = world.pose_in_base("red_mug", moved)
    np.testing.assert_allclose(after[:3, 3] - before[:3, 3], [0, 0, 0.1], atol=1e-12)


@pytest.mark.parametrize("bad", [None, [np.nan, 0, 0], [0, 0], [np.inf, 0, 0]])
def test_bad_input_holds_the_pose_and_says_why(bad: object) -> None:
    _, run, x0 = _setup("pick", "red_mug")
    start = run.start(x0)  # again, to have the start step
    step = run.step(bad)  # type: ignore[arg-type]
    assert step.problems and step.state == start.state
    np.testing.assert_array_equal(step.x, start.x)
    good = run.step([1.0, 0.0, 0.0])
    assert not good.problems


def test_non_finite_reading_holds_and_fires_nothing() -> None:
    _, run, _ = _setup("pick", "red_mug")
    step = run.step([0.0, 0.0, 0.0], Readings(sensors={"tof": float("nan")}, trigger=True))
    assert step.problems and step.entered is None


@pytest.mark.parametrize("template", ["open_fridge", "open_door"])
def test_the_hand_turns_with_the_door(template: str) -> None:
    """In the swing state, input x turns the EE about the hinge: position and orientation
    rotate by the same angle, and the distance to the hinge axis stays."""
    obj = {"open_fridge": "fridge", "open_door": "room_door"}[template]
    _, run, _ = _setup(template, obj)
    it = run.interpreter
    swing = next(
        name
        for name, s in it.states.items()
        if any(m.feature is not None and m.feature.get("frame") == "hinge" for m in s.mappings)
    )
    hinge = run.ctx.resolve({"object": "object", "frame": "hinge"}, it.x)
    # put the EE on the handle's circle, as after grasping the handle
    handle = run.ctx.resolve({"object": "object", "frame": "handle"}, it.x)
    it.x = handle.copy()
    it.state = swing
    before = run.step([0.0, 0.0, 0.0]).x  # onto the arc's circle (the handle radius, rounded)
    for _ in range(10):
        step = run.step([1.0, 0.0, 0.0])
        assert not step.problems
    after = step.x
    axis = hinge[:3, 2]
    rel = se3.inverse(hinge)

    def radius(x: np.ndarray) -> float:
        p = (rel @ x)[:3, 3]
        return float(np.hypot(p[0], p[1]))

    assert radius(after) == pytest.approx(radius(before), abs=1e-9)
    turn = after[:3, :3] @ before[:3, :3].T  # the rotation the hand made, in base axes
    angle = se3.rotation_angle(turn)
    assert angle > 0.05
    # it is a rotation about the hinge axis
    np.testing.assert_allclose(turn @ axis, axis, atol=1e-9)
    p0 = (rel @ before)[:3, 3]
    p1 = (rel @ after)[:3, 3]
    swept = abs(np.arctan2(p1[1], p1[0]) - np.arctan2(p0[1], p0[0]))
    assert swept == pytest.approx(angle, abs=1e-9)


HINGED = [("open_door", "room_door", "push_open", 0.10)]
"""The states that push a door on its hinge with a ``max_lead``, and theirs (the fridge's swing
has none: see ``templates/open_fridge.yaml``)."""


def _stalled(
    template: str, obj: str, state: str, lead: bool
) -> tuple[TaskRun, np.ndarray, np.ndarray, float]:
    """``state`` stepped with input x held at 1 for 2 s while the door does not give: the
    measured EE stays at the handle (with a reading) or is not measured."""
    _, run, _ = _setup(template, obj)
    it = run.interpreter
    hinge = run.ctx.resolve({"object": "object", "frame": "hinge"}, it.x)
    handle = run.ctx.resolve({"object": "object", "frame": "handle"}, it.x)
    it.x = handle.copy()
    it.state = state
    readings = Readings(ee=handle) if lead else None
    xs = [run.step([1.0, 0.0, 0.0], readings).x for _ in range(60)]
    radius = float(np.hypot(*(se3.inverse(hinge) @ handle)[:2, 3]))
    return run, np.array(xs), handle, radius


@pytest.mark.parametrize(("template", "obj", "state", "max_lead"), HINGED)
def test_max_lead_keeps_the_command_within_reach_of_the_stalled_hand_and_on_the_arc(
    template: str, obj: str, state: str, max_lead: float
) -> None:
    """A door pushed on its hinge: against a door that does not give, X_sct stops
    ``max_lead`` (up to the arc's curvature) ahead of the measured hand and stays on the
    handle's arc, turned by no more than the lead allows, where without the measured pose it
    swings on by 0.3 rad/s x 2 s."""
    run, xs, handle, radius = _stalled(template, obj, state, lead=True)
    assert run.interpreter.states[state].max_lead == pytest.approx(max_lead)
    hinge = run.ctx.resolve({"object": "object", "frame": "hinge"}, run.interpreter.x)
    lead = np.linalg.norm(xs[:, :3, 3] - handle[:3, 3], axis=1)
    # the leash pulls back to L, the arc's projection after it moves the point by at most
    # that much again on a circle of radius R (chord vs. secant): L R / (R - L)
    bound = max_lead * radius / (radius - max_lead)
    assert lead.max() <= bound + 1e-9
    assert lead[-1] > 0.9 * max_lead  # it does push, up to the bound
    rel = se3.inverse(hinge) @ xs
    np.testing.assert_allclose(np.hypot(rel[:, 0, 3], rel[:, 1, 3]), radius, atol=2e-3)
    # the hand turns with the door: no further than the lead's angle on the arc
    turn = max(se3.rotation_angle(handle[:3, :3].T @ x[:3, :3]) for x in xs)
    assert turn <= 2 * np.arcsin(min(1.0, bound / (2 * radius))) + 1e-6
    _, free, handle, _ = _stalled(template, obj, state, lead=False)
    assert np.linalg.norm(free[-1, :3, 3] - handle[:3, 3]) > 0.3


def test_the_leash_shortens_position_and_orientation_by_the_same_fraction() -> None:
    """A command 0.5 m and 90 degrees about z ahead of the measured pose, leashed to 0.1 m:
    the position at a fifth of the way, the orientation a fifth of the turn (18 degrees about
    the same axis, by the rotation's own angle and axis, not the slerp); within reach it is
    the command itself."""
    from sctkit.runtime.interpreter import leash

    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    x = se3.make([0.3, 0.4, 0.0], [c, 0.0, 0.0, s])  # 90 degrees about z
    q = se3.make([0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])
    out = leash(x, q, 0.1)
    np.testing.assert_allclose(out[:3, 3], [0.06, 0.08, 0.0], atol=1e-15)
    r = out[:3, :3]
    assert se3.rotation_angle(r) == pytest.approx(np.radians(18.0), abs=1e-12)
    np.testing.assert_allclose(r[:, 2], [0.0, 0.0, 1.0], atol=1e-12)  # still about z
    assert np.arctan2(r[1, 0], r[0, 0]) == pytest.approx(np.radians(18.0), abs=1e-12)
    assert leash(x, q, 0.6) is x


def test_line_up_waits_for_the_measured_hand_on_the_centre_line() -> None:
    """open_door's line_up moves the commanded pose onto the opening's centre line at once;
    the chair may follow the hand (pass) only once the measured hand is there too: the
    sensor ``ee_lag`` is the measured EE's distance from this step's ``X_sct``, whatever the
    last step's was. Without a measured pose the state does not leave on its own."""
    _, run, _ = _setup("open_door", "room_door")
    it = run.interpreter
    passage = run.ctx.resolve({"object": "object", "frame": "passage"}, it.x)
    # the hand where release_handle leaves it: 0.7 m through the opening, 0.55 m to the side
    hand = passage @ se3.make([0.7, -0.55, 0.0], [1.0, 0.0, 0.0, 0.0])
    it.x, it.state = hand.copy(), "line_up"
    step = run.step([0.0, 0.0, 0.0], Readings(hand="open", ee=hand))
    on_line = se3.inverse(passage) @ step.x
    np.testing.assert_allclose(on_line[1:3, 3], 0.0, atol=1e-9)  # the command is on the line
    assert step.entered is None  # the hand, which was where the last command was, is not
    # the hand on its way: 2 cm short of the line, still in line_up
    short = step.x.copy()
    short[:3, 3] += passage[:3, :3] @ [0.0, -0.02, 0.0]
    assert run.step([0.0, 0.0, 0.0], Readings(hand="open", ee=short)).entered is None
    assert run.step([0.0, 0.0, 0.0], Readings(hand="open")).entered is None
    # there: the chair may follow
    assert run.step([0.0, 0.0, 0.0], Readings(hand="open", ee=step.x)).entered == "pass"
