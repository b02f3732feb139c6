"""``FrameContext.steady``: the object frames kept for the one-step predictions of an SCT step
(a person's gradient, a scripted user's candidates) are the frames resolved without it."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numpy as np
import pytest

from sctkit.runtime import se3
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.scripted import ScriptedUser
from sctkit.runtime.world_state import WorldState
from sctkit.testing import start_scripted

LIB = RuntimeLibrary.bundled()
TIP = {"object": "object", "frame": "tip"}
OPENING = {"object": "target", "frame": "opening"}


def _ctx() -> FrameContext:
    return FrameContext(
        robot={"base": np.eye(4)},
        objects={"target": se3.make([0.8, -0.2, 0.7])},
        frames={
            "object": {"tip": se3.make([0.0, 0.0, 0.1])},
            "target": {"opening": se3.make([0.0, 0.0, 0.05])},
        },
        held={"object": se3.make([0.05, 0.0, 0.0])},
    )


def test_steady_keeps_frames_of_objects_not_held_and_only_those() -> None:
    ctx, x = _ctx(), se3.make([0.5, 0.0, 0.9])
    plain = ctx.resolve(OPENING, x)
    with ctx.steady():
        a, b = ctx.resolve(OPENING, x), ctx.resolve(OPENING, se3.make([0.1, 0.2, 0.3]))
        assert a is b  # kept: it does not depend on X
        np.testing.assert_array_equal(a, plain)
        assert not a.flags.writeable
        tip1, tip2 = ctx.resolve(TIP, x), ctx.resolve(TIP, se3.make([0.1, 0.2, 0.3]))
        assert tip1 is not tip2  # held: moves with X
        np.testing.assert_array_equal(tip1, _ctx().resolve(TIP, x))
        ctx.objects["target"] = se3.make([0.9, -0.2, 0.7])  # a replaced pose is not matched
        moved = ctx.resolve(OPENING, x)
        assert moved is not a
        np.testing.assert_array_equal(
            moved, ctx.objects["target"] @ ctx.frames["target"]["opening"]
        )
    assert ctx._memo is None
    assert ctx.resolve(OPENING, x) is not ctx.resolve(OPENING, x)  # nothing kept outside


@contextlib.contextmanager
def _not_steady(self: FrameContext) -> Iterator[FrameContext]:
    yield self


PAIRS = sorted(LIB.fsms)


@pytest.mark.parametrize(("template", "obj"), PAIRS, ids=[f"{t}-{o}" for t, o in PAIRS])
def test_a_scripted_run_is_the_same_with_and_without_the_kept_frames(
    template: str, obj: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The scripted user's 19 candidate predictions a step run within ``steady``: the whole run
    is bit for bit the one without it."""
    runs = []
    for steady in (True, False):
        with monkeypatch.context() as mp:
            if not steady:
                mp.setattr(FrameContext, "steady", _not_steady)
            run = start_scripted(LIB, template, obj, WorldState.from_world(LIB, "kitchen"))
            user = ScriptedUser(run.interpreter)
            poses, states = [], []
            for _ in range(3000):
                step = run.step(*user.command())
                poses.append(step.x)
                states.append(step.state)
                if step.finished:
                    break
            runs.append((np.array(poses), states))
    assert runs[0][1] == runs[1][1]
    np.testing.assert_array_equal(runs[0][0], runs[1][0])


@pytest.mark.parametrize(
    ("template", "obj"),
    [("pick", "red_mug"), ("pour", "lab_bottle"), ("open_drawer", "kitchen_drawer")],
)
def test_the_simulated_persons_gradient_is_the_same_with_and_without_the_kept_frames(
    template: str, obj: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    from sctkit.run.person import IntentModel

    run = start_scripted(LIB, template, obj, WorldState.from_world(LIB, "kitchen"))
    user = ScriptedUser(run.interpreter)
    intent = IntentModel(run.interpreter)
    compared = 0
    for k in range(3000):
        with_kept = intent.intent(k / 30.0).u
        with monkeypatch.context() as mp:
            mp.setattr(FrameContext, "steady", _not_steady)
            without = intent.intent(k / 30.0).u
        np.testing.assert_array_equal(with_kept, without)
        compared += bool(np.any(with_kept))
        if run.step(*user.command()).finished:
            break
    assert compared > 10
