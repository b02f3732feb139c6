"""The ``distance`` event's measures: position, angle, and the signed offset along an axis of
``to`` (``axis``), checked against poses built independently (scipy's rotations)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sctkit.runtime.events import EventInput, Readings, compile_event, distance
from sctkit.runtime.frames import FrameContext

EE = {"robot": "ee"}
BAR = {"object": "object", "frame": "bar"}


def _pose(rotvec: list[float], xyz: list[float]) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    t[:3, 3] = xyz
    return t


@pytest.fixture
def ctx() -> FrameContext:
    # the bar's frame turned 90° about base x: its z is the base's -y, its y the base's z
    obj = _pose([0.0, 0.0, 0.3], [0.5, 0.1, 0.7])
    return FrameContext(
        robot={},
        objects={"object": obj},
        frames={"object": {"bar": _pose([np.pi / 2, 0, 0], [0.05, 0, 0])}},
    )


def test_the_offset_along_an_axis_of_to_is_signed_and_in_to_s_frame(ctx: FrameContext) -> None:
    bar = ctx.resolve(BAR, np.eye(4))
    z_bar = bar[:3, :3] @ np.array([0.0, 0.0, 1.0])
    x = np.eye(4)
    x[:3, 3] = bar[:3, 3] - 0.06 * z_bar + 0.03 * bar[:3, 0]  # 6 cm below it, 3 cm in front
    assert distance({"from": EE, "to": BAR, "axis": "-z"}, ctx, x) == pytest.approx(0.06)
    assert distance({"from": EE, "to": BAR, "axis": "z"}, ctx, x) == pytest.approx(-0.06)
    assert distance({"from": EE, "to": BAR, "axis": "x"}, ctx, x) == pytest.approx(0.03)
    # without an axis: the Euclidean distance, and it ignores the orientation
    assert distance({"from": EE, "to": BAR}, ctx, x) == pytest.approx(np.hypot(0.06, 0.03))
    angle = distance({"from": EE, "to": BAR, "measure": "angle"}, ctx, x)
    expected = (
        Rotation.from_matrix(x[:3, :3]).inv() * Rotation.from_matrix(bar[:3, :3])
    ).magnitude()
    assert angle == pytest.approx(expected)


def test_a_compiled_distance_event_with_an_axis_fires_past_its_threshold(
    ctx: FrameContext,
) -> None:
    below = compile_event(
        {"distance": {"from": EE, "to": BAR, "measure": "position", "axis": "-z", "above": 0.06}}
    )
    bar = ctx.resolve(BAR, np.eye(4))
    z_bar = bar[:3, :3][:, 2]
    fired = []
    for down in (0.0, 0.05, 0.07, -0.07):
        x = np.eye(4)
        x[:3, 3] = bar[:3, 3] - down * z_bar
        fired.append(below(EventInput(x, ctx, Readings(), 0.0)))
    # 7 cm *above* is 7 cm from the bar too, but not below it
    assert fired == [False, False, True, False]
