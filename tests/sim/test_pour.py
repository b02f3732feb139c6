"""``pour``: the stream's landing, which way the simulated user tilts the bottle, and a pour
started with the bottle already in the hand at the arm's home pose.

From home the bottle's tip reaches the pour sphere 5 cm beyond the mug's opening (seen from the
chair) and 12 cm beside it. The user used to tilt by an unsigned angle, which rose whichever way
the bottle leant, and tilted it away from the mug: the hand swung out over the table beyond
the arm's reach and ``sct run pour --object lab_bottle`` timed out in 'tilt' on every seed.
The user also lowered the tip as the bottle swung up, as though it could be brought in over the
rim, which 'tilt' (a turn about the tip and its height) does not allow: the stream then fell
3.5-4.3 cm from the axis of a 4 cm rim, after a pick as well (a pass by 5 mm there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.run import stream
from sctkit.run.person import IntentModel
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.testing import start_scripted


@pytest.mark.parametrize(("dist", "drop"), [(0.13, 0.16), (0.10, 0.20), (0.02, 0.05)])
def test_the_stream_lands_where_a_drop_thrown_from_the_tip_does(dist: float, drop: float) -> None:
    """:func:`stream.miss` (closed form) against a drop integrated in 10 µs steps from the tip,
    thrown horizontally towards the opening at ``POUR_SPEED``."""
    offset = np.array([-dist * 0.6, dist * 0.8, drop])  # tip - opening
    p = offset.copy()
    v = -stream.POUR_SPEED * np.array([offset[0], offset[1], 0.0]) / dist
    dt = 1e-5
    while p[2] > 0.0:
        v[2] -= stream.GRAVITY * dt
        p += v * dt
    landed = math.hypot(p[0], p[1])
    assert stream.miss(offset) == pytest.approx(landed, abs=1e-4)
    assert stream.miss(np.array([0.1, 0.0, -0.01])) is None  # the tip below the rim


def _lean(run: TaskRun, x: np.ndarray) -> float:
    """The angle (rad) the bottle leans towards the opening (negative: away from it), in the
    vertical plane through the opening and the bottle's tip."""
    z = run.ctx.object_pose("object", x)[:3, 2]
    tip = run.ctx.resolve({"object": "object", "frame": "tip"}, x)[:3, 3]
    opening = run.ctx.resolve({"object": "target", "frame": "opening"}, x)[:3, 3]
    d = opening[:2] - tip[:2]
    d /= np.linalg.norm(d)
    return math.atan2(float(z[:2] @ d), float(z[2]))


def _in_tilt(lib: RuntimeLibrary, beside: np.ndarray, high: float, lean_deg: float) -> TaskRun:
    """A pour run in 'tilt': the bottle's tip ``beside`` (horizontal, m) from the opening's axis
    and ``high`` above it, the bottle leaning ``lean_deg`` about its tip towards the opening."""
    run = start_scripted(lib, "pour", "lab_bottle", WorldState.from_world(lib, "kitchen"))
    x = run.interpreter.x
    tip_in_obj = se3.from_json(lib.objects["lab_bottle"]["frames"]["tip"])
    obj = run.ctx.object_pose("object", x).copy()
    opening = run.ctx.resolve({"object": "target", "frame": "opening"}, x)[:3, 3]
    toward = -np.array([beside[0], beside[1], 0.0]) / np.linalg.norm(beside)
    turn = se3.axis_angle(np.cross([0.0, 0.0, 1.0], toward), math.radians(lean_deg))[:3, :3]
    obj[:3, :3] = turn @ obj[:3, :3]
    tip = opening + np.array([beside[0], beside[1], high])
    obj[:3, 3] = tip - obj[:3, :3] @ tip_in_obj[:3, 3]
    run.start(obj @ se3.inverse(run.ctx.held["object"]))
    run.step(np.zeros(run.interpreter.n_inputs))  # approach: within pour_distance -> tilt
    assert run.interpreter.state == "tilt"
    assert _lean(run, run.interpreter.x) == pytest.approx(math.radians(lean_deg), abs=1e-6)
    return run


def _intend(run: TaskRun, seconds: float) -> None:
    it = run.interpreter
    intent = IntentModel(it)  # its hold timer restarts: the goal is not reached here
    for _ in range(round(seconds * 30)):  # the ideal user's intent at the SCT's 30 Hz
        it.step(intent.intent(it.time).u)
    assert it.state == "tilt"


# where the arm's home pose brings the tip (beyond the opening, seen from the chair, and to
# the right), and where a pick brings it (to the right)
FROM_HOME = np.array([0.048, -0.123])
AFTER_PICK = np.array([0.0, -0.13])


@pytest.mark.parametrize("beside", [FROM_HOME, AFTER_PICK], ids=["from_home", "after_pick"])
@pytest.mark.parametrize("lean_deg", [-1.0, 0.0, 1.0])
def test_the_user_tilts_the_bottle_towards_the_opening(beside: np.ndarray, lean_deg: float) -> None:
    """Whichever way the upright bottle leans a little when tilting is offered, the user tilts
    its top towards the mug."""
    run = _in_tilt(RuntimeLibrary.bundled(), beside, 0.20, lean_deg)
    _intend(run, 1.5)
    assert _lean(run, run.interpreter.x) > math.radians(lean_deg + 10)


def test_the_user_raises_the_tip_when_the_stream_would_fall_short() -> None:
    """With the tip 16 cm above the rim and 13 cm beside the axis, the stream would land 4 cm
    short (at the rim): the user raises the tip while tilting, and keeps it up as the bottle
    swings over (the user lowering it towards the rim is what made the stream fall short)."""
    run = _in_tilt(RuntimeLibrary.bundled(), AFTER_PICK, 0.16, 0.0)
    it = run.interpreter

    def tip_and_miss() -> tuple[float, float]:
        opening = run.ctx.resolve({"object": "target", "frame": "opening"}, it.x)[:3, 3]
        tip = run.ctx.resolve({"object": "object", "frame": "tip"}, it.x)[:3, 3]
        miss = stream.miss(tip - opening)
        assert miss is not None
        return float(tip[2]), miss

    z0, miss0 = tip_and_miss()
    for _ in range(4):  # 4 s: the bottle leans past 60 degrees
        _intend(run, 1.0)
        z, miss = tip_and_miss()
        assert z > z0 + 0.002 and miss < miss0 - 0.001
    assert _lean(run, it.x) > math.radians(60)


def test_pour_runs_from_home_with_the_bottle_in_the_hand() -> None:
    """``sct run pour --object lab_bottle``: the bottle starts in the hand at the arm's home
    pose; the user pours into the mug (the only container in reach) from there."""
    result = CliRunner().invoke(
        cli, ["run", "pour", "--object", "lab_bottle"], catch_exceptions=False
    )
    assert result.exit_code == 0, result.stdout + result.stderr
    assert "poured into 'red_mug'" in result.stdout
