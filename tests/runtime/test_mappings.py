"""Input mappings (§2.6.1, Algorithm 1) and the frames they act on (docs/runtime.md)."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import sctkit
from sctkit.runtime import se3
from sctkit.runtime.frames import CompiledError, FrameContext, FrameError
from sctkit.runtime.mappings import (
    MAPPING_BY_TYPE,
    InputMapping,
    LinearMapping,
    TiltMapping,
    apply_dead_zone,
    mapping_from_json,
)
from tests.strategies import poses, unit

SETTINGS = settings(deadline=None, max_examples=40)
DT = 1 / 30
EE: dict[str, Any] = {"robot": "ee"}
TIP: dict[str, Any] = {"object": "object", "frame": "tip"}
OPENING: dict[str, Any] = {"object": "target", "frame": "opening"}
DYNAMIC: dict[str, Any] = {"dynamic": True, "frame": TIP, "point_at": OPENING, "axis": "x"}
IDENTITY_A = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0], [0, 0, 0], [0, 0, 0]]

inputs = st.lists(unit, min_size=3, max_size=3).map(np.array)


@st.composite
def contexts(draw: st.DrawFn) -> FrameContext:
    """An object held by the hand (with a ``tip``) and a target on a table (``opening``)."""
    return FrameContext(
        robot={"base": np.eye(4), "mouth": se3.make([0.1, 0.0, 0.85])},
        objects={"target": draw(poses())},
        frames={"object": {"tip": draw(poses(0.3))}, "target": {"opening": draw(poses(0.2))}},
        held={"object": draw(poses(0.2))},
    )


def linear(frame: str, feature: Any = None, matrix: Any = IDENTITY_A, **kw: Any) -> LinearMapping:
    kw = {"gain_translation": 0.08, "gain_rotation": 0.5, **kw}
    return LinearMapping(frame=frame, feature=feature, matrix=np.array(matrix, float), **kw)


def close(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    return bool(np.abs(a - b).max() <= tol)


# --- frames ----------------------------------------------------------------------------------


def test_resolve_robot_object_and_held_frames() -> None:
    x = se3.make([0.5, -0.2, 0.9], [0.9, 0.1, 0.3, 0.2])
    obj, tip, held = se3.make([1, 0, 0]), se3.make([0, 0, 0.2]), se3.make([0.05, 0, 0])
    ctx = FrameContext(
        robot={"mouth": se3.make([0.1, 0, 0.85])},
        objects={"object": obj, "table": se3.make([2, 0, 0])},
        frames={"object": {"tip": tip}},
    )
    assert ctx.resolve(EE, x) is x
    np.testing.assert_array_equal(ctx.resolve({"robot": "base"}, x), np.eye(4))
    np.testing.assert_array_equal(ctx.resolve({"robot": "mouth"}, x)[:3, 3], [0.1, 0, 0.85])
    np.testing.assert_allclose(ctx.resolve(TIP, x), obj @ tip)
    np.testing.assert_array_equal(ctx.resolve({"object": "table", "frame": None}, x)[0, 3], 2)
    ctx.held["object"] = held  # held: moves with the EE, T_base_obj = X T_ee_obj
    np.testing.assert_allclose(ctx.resolve(TIP, x), x @ held @ tip)
    np.testing.assert_allclose(ctx.object_pose("object", x), x @ held)
    assert ctx.feature(None, x) is x


def test_resolve_falls_back_to_the_compiled_pose() -> None:
    ctx = FrameContext(robot={}, objects={"object": se3.make([1, 0, 0])}, frames={})
    ref = {"object": "object", "frame": "rim", "pose": {"xyz": [0, 0, 0.1], "quat": [1, 0, 0, 0]}}
    np.testing.assert_allclose(ctx.resolve(ref, np.eye(4))[:3, 3], [1, 0, 0.1])


@pytest.mark.parametrize(
    ("ref", "names"),
    [
        ({"robot": "nose"}, ["nose", "mouth", "base", "ee"]),
        ({"object": "ghost", "frame": None}, ["ghost", "object"]),
        ({"object": "object", "frame": "spout"}, ["object.spout", "tip"]),
        ({"nothing": 1}, ["not a frame reference"]),
    ],
)
def test_unknown_frames_name_the_ref_and_the_known_ones(ref: Any, names: list[str]) -> None:
    ctx = FrameContext(
        robot={"mouth": np.eye(4)},
        objects={"object": np.eye(4)},
        frames={"object": {"tip": np.eye(4)}},
    )
    with pytest.raises(FrameError) as info:
        ctx.resolve(ref, np.eye(4))
    for name in names:
        assert name in str(info.value)
    assert isinstance(info.value, sctkit.SctError) and isinstance(info.value, LookupError)


@SETTINGS
@given(contexts(), poses(), st.sampled_from(["x", "y", "z", "-x", "-y", "-z"]))
def test_dynamic_feature_points_its_axis_at_the_target(
    ctx: FrameContext, x: np.ndarray, axis: str
) -> None:
    ref = {**DYNAMIC, "axis": axis}
    f = ctx.feature(ref, x)
    static = ctx.resolve(TIP, x)
    target = ctx.resolve(OPENING, x)[:3, 3]
    assume(np.linalg.norm(target - static[:3, 3]) > 1e-3)
    assert se3.is_rigid(f)
    np.testing.assert_array_equal(f[:3, 3], static[:3, 3])  # at the frame's origin
    d = (target - f[:3, 3]) / np.linalg.norm(target - f[:3, 3])
    np.testing.assert_allclose(f[:3, :3] @ se3.AXES[axis], d, atol=1e-9)
    # the smallest turn: by the angle between the axis and the direction
    w = static[:3, :3] @ se3.AXES[axis]
    turn = se3.rotation_angle(f[:3, :3] @ static[:3, :3].T)
    assert turn == pytest.approx(math.atan2(np.linalg.norm(np.cross(w, d)), w @ d), abs=1e-9)


def test_for_task_brings_objects_into_the_base_frame() -> None:
    t_base_world = se3.make([-1.0, 0.5, 0], [math.cos(0.3), 0, 0, math.sin(0.3)])
    mug_world = se3.make([0.85, -0.1, 0.75])
    objects_json = {
        "red_mug": {"frames": {"opening": {"xyz": [0, 0, 0.095], "quat": [1, 0, 0, 0]}}}
    }
    ctx = FrameContext.for_task(
        {"object": "red_mug", "hand": "edan_hand"},
        objects_json,
        {"red_mug": mug_world},
        t_base_world,
        {"mouth": se3.make([0.1, 0, 0.85]), "ee": np.eye(4)},
    )
    x = np.eye(4)
    np.testing.assert_allclose(
        ctx.resolve({"object": "object", "frame": None}, x), t_base_world @ mug_world
    )
    np.testing.assert_allclose(
        ctx.resolve({"object": "object", "frame": "opening"}, x)[:3, 3],
        (t_base_world @ mug_world @ se3.make([0, 0, 0.095]))[:3, 3],
    )
    np.testing.assert_allclose(ctx.resolve({"robot": "world"}, x), t_base_world)
    assert "ee" not in ctx.robot and "hand" not in ctx.objects
    with pytest.raises(FrameError, match="hand"):
        ctx.resolve({"object": "hand", "frame": None}, x)


# --- dead zone and zero input ----------------------------------------------------------------


def test_dead_zone() -> None:
    u = np.array([0.05, -0.1, 0.55, -1.0, 1.0, 0.0])
    np.testing.assert_allclose(apply_dead_zone(u, 0.1), [0, 0, 0.5, -1, 1, 0])
    np.testing.assert_array_equal(apply_dead_zone(u, 0.0), u)
    with pytest.raises(ValueError, match="dead zone"):
        apply_dead_zone(u, 1.0)


@SETTINGS
@given(unit, st.floats(0.0, 0.9))
def test_dead_zone_is_continuous_odd_and_monotone(v: float, d: float) -> None:
    out = float(apply_dead_zone(np.array([v]), d)[0])
    assert float(apply_dead_zone(np.array([-v]), d)[0]) == -out
    assert abs(out) <= abs(v) + 1e-12 and (out == 0) == (abs(v) <= d)
    bigger = float(apply_dead_zone(np.array([min(1.0, abs(v) + 1e-3)]), d)[0])
    assert bigger >= abs(out)
    edge = float(apply_dead_zone(np.array([d + 1e-9]), d)[0])
    assert edge < 1e-8  # continuous at the threshold


def every_mapping() -> list[InputMapping]:
    out: list[InputMapping] = []
    for frame in ("local", "base"):
        for feature in (None, EE, TIP, DYNAMIC):
            out.append(linear(frame, feature))
            out.append(linear(frame, feature, np.eye(6)[:, :3] + np.eye(6)[:, 3:]))
            out.append(
                TiltMapping(
                    frame=frame,
                    feature=feature,
                    inputs=(0, 1),
                    axis="y",
                    gain_rotation=0.3,
                    toward=OPENING,
                    dead_zone=0.1,
                )
            )
            out.append(
                TiltMapping(
                    frame=frame,
                    feature=feature,
                    inputs=(2, 0),
                    axis="-z",
                    gain_rotation=0.3,
                    direction=(0.3, -0.4),
                )
            )
    return out


@SETTINGS
@given(contexts(), poses(), st.floats(0.0, 0.099))
def test_zero_input_leaves_the_pose_exactly(ctx: FrameContext, x: np.ndarray, small: float) -> None:
    for m in every_mapping():
        assert m.apply(np.zeros(3), x, ctx, DT) is x
        if m.dead_zone:  # below the dead zone is zero too
            assert m.apply(np.array([small, -small, small]), x, ctx, DT) is x


# --- linear ----------------------------------------------------------------------------------


@SETTINGS
@given(poses(), inputs)
def test_linear_base_moves_along_base_axes(x: np.ndarray, u: np.ndarray) -> None:
    ctx = FrameContext(robot={}, objects={}, frames={})
    out = linear("base").apply(u, x, ctx, DT)
    np.testing.assert_allclose(out[:3, 3], x[:3, 3] + 0.08 * DT * u, atol=1e-12)
    np.testing.assert_array_equal(out[:3, :3], x[:3, :3])
    np.testing.assert_allclose(
        out, se3.euler_to_matrix([*(0.08 * DT * u), 0, 0, 0]) @ x, atol=1e-12
    )


@SETTINGS
@given(poses(), inputs)
def test_linear_local_moves_along_the_features_own_axes(x: np.ndarray, u: np.ndarray) -> None:
    ctx = FrameContext(robot={}, objects={}, frames={})
    out = linear("local").apply(u, x, ctx, DT)
    np.testing.assert_allclose(out[:3, 3], x[:3, 3] + x[:3, :3] @ (0.08 * DT * u), atol=1e-12)
    np.testing.assert_allclose(
        out, x @ se3.euler_to_matrix([*(0.08 * DT * u), 0, 0, 0]), atol=1e-12
    )


@SETTINGS
@given(contexts(), poses(), inputs, st.sampled_from(["local", "base"]))
def test_linear_on_a_feature_moves_it_along_its_or_the_base_axes(
    ctx: FrameContext, x: np.ndarray, u: np.ndarray, frame: str
) -> None:
    f = ctx.feature(TIP, x)
    out = linear(frame, TIP).apply(u, x, ctx, DT)
    f2 = ctx.feature(TIP, out)
    t = 0.08 * DT * u
    expected = f[:3, 3] + (f[:3, :3] @ t if frame == "local" else t)
    np.testing.assert_allclose(f2[:3, 3], expected, atol=1e-12)
    np.testing.assert_allclose(f2[:3, :3], f[:3, :3], atol=1e-12)


def test_matrix_with_signs_and_a_permutation() -> None:
    """axes {x: -ty, y: tx, z: rz}: u_x drives -ty, u_y drives tx, u_z drives rz."""
    a = np.zeros((6, 3))
    a[1, 0], a[0, 1], a[5, 2] = -1.0, 1.0, 1.0
    m = linear("local", None, a, gain_translation=0.1, gain_rotation=0.6)
    ctx = FrameContext(robot={}, objects={}, frames={})
    u = np.array([0.5, -0.25, 1.0])
    d = m.displacement(u, np.eye(4), ctx, 0.1)
    np.testing.assert_allclose(d[:3, 3], [0.1 * -0.25 * 0.1, -0.1 * 0.5 * 0.1, 0.0])
    np.testing.assert_allclose(d[:3, :3], se3.rpy_matrix(0, 0, 0.6 * 1.0 * 0.1), atol=1e-15)
    np.testing.assert_allclose(d, se3.euler_to_matrix([-0.0025, -0.005, 0, 0, 0, 0.06]), atol=1e-15)


@SETTINGS
@given(
    contexts(), poses(), inputs, st.sampled_from(["local", "base"]), st.sampled_from([TIP, DYNAMIC])
)
def test_algorithm_1_round_trip_at_a_feature(
    ctx: FrameContext, x: np.ndarray, u: np.ndarray, frame: str, feature: dict[str, Any]
) -> None:
    """The displacement moves the feature exactly by δT; X keeps its pose relative to it."""
    m = linear(frame, feature, np.eye(6)[:, :3] + np.eye(6)[:, 3:])  # translation and rotation
    f = ctx.feature(feature, x)
    d = m.displacement(u, x, ctx, DT)
    out = m.apply(u, x, ctx, DT)
    if frame == "local":
        f_new = f @ d
    else:
        f_new = np.eye(4)
        f_new[:3, :3] = d[:3, :3] @ f[:3, :3]
        f_new[:3, 3] = f[:3, 3] + d[:3, 3]
    assert se3.is_rigid(out)
    assert close(se3.inverse(f_new) @ out, se3.inverse(f) @ x)  # X keeps its pose rel. to F
    if feature is TIP:  # a static feature is found again where it was moved to
        assert close(ctx.feature(TIP, out), f_new)


@SETTINGS
@given(poses(), inputs, st.floats(0.01, 1.0), st.floats(0.001, 0.1))
def test_displacement_scales_with_gain_and_dt(
    x: np.ndarray, u: np.ndarray, gain: float, dt: float
) -> None:
    ctx = FrameContext(robot={}, objects={}, frames={})
    rot = np.eye(6)[:, :3] + np.eye(6)[:, 3:]
    m1 = linear("base", None, rot, gain_translation=gain, gain_rotation=gain)
    m2 = linear("base", None, rot, gain_translation=2 * gain, gain_rotation=2 * gain)
    d1, d2 = m1.displacement(u, x, ctx, dt), m2.displacement(u, x, ctx, dt)
    np.testing.assert_allclose(d1[:3, 3], gain * dt * u, atol=1e-15)
    np.testing.assert_allclose(d2[:3, 3], 2 * d1[:3, 3], atol=1e-15)
    np.testing.assert_allclose(m1.displacement(u, x, ctx, 2 * dt), d2, atol=1e-15)
    np.testing.assert_allclose(d1[:3, :3], se3.rpy_matrix(*(gain * dt * u)), atol=1e-15)


# --- tilt ------------------------------------------------------------------------------------


@SETTINGS
@given(contexts(), poses(), inputs, st.sampled_from(["x", "y", "z", "-x", "-y", "-z"]))
def test_tilt_turns_about_the_features_axis_through_its_origin(
    ctx: FrameContext, x: np.ndarray, u: np.ndarray, axis: str
) -> None:
    m = TiltMapping(
        frame="local", feature=TIP, inputs=(0, 1), axis=axis, gain_rotation=0.4, toward=OPENING
    )
    f = ctx.feature(TIP, x)
    out = m.apply(u, x, ctx, DT)
    f_new = ctx.feature(TIP, out)
    np.testing.assert_allclose(f_new[:3, 3], f[:3, 3], atol=1e-12)  # the origin stays
    # the scalar product with the horizontal direction to the opening gives the angle and sign
    d = ctx.resolve(OPENING, x)[:2, 3] - f[:2, 3]
    assume(np.linalg.norm(d) > 1e-6)
    s = float(u[:2] @ d / np.linalg.norm(d))
    expected = f @ np.block(
        [[se3.axis_angle(se3.AXES[axis], 0.4 * s * DT), np.zeros((3, 1))], [np.zeros((1, 3)), 1]]
    )
    assert close(f_new, expected)
    assert close(se3.inverse(f_new) @ out, se3.inverse(f) @ x)


@SETTINGS
@given(contexts(), poses(), inputs)
def test_tilt_on_a_dynamic_feature_and_in_base(
    ctx: FrameContext, x: np.ndarray, u: np.ndarray
) -> None:
    """Local: about the dynamic frame's y through the tip; base: about the base y."""
    f = ctx.feature(DYNAMIC, x)
    d = ctx.resolve(OPENING, x)[:2, 3] - f[:2, 3]
    assume(np.linalg.norm(d) > 1e-6)
    angle = 0.4 * float(u[:2] @ d / np.linalg.norm(d)) * DT
    for frame, w in (("local", f[:3, :3] @ se3.AXES["y"]), ("base", se3.AXES["y"])):
        m = TiltMapping(
            frame=frame, feature=DYNAMIC, inputs=(0, 1), axis="y", gain_rotation=0.4, toward=OPENING
        )
        out = m.apply(u, x, ctx, DT)
        r = se3.axis_angle(w, angle)
        np.testing.assert_allclose(out[:3, :3], r @ x[:3, :3], atol=1e-12)
        np.testing.assert_allclose(out[:3, 3], f[:3, 3] + r @ (x[:3, 3] - f[:3, 3]), atol=1e-12)


def test_tilt_sign_follows_the_scalar_product() -> None:
    """Pushing towards the target turns positively about the axis, pulling back negatively."""
    ctx = FrameContext(robot={}, objects={"target": se3.make([1.0, 1.0, 0.0])}, frames={})
    toward = {"object": "target", "frame": None}
    m = TiltMapping(frame="local", inputs=(0, 1), axis="y", gain_rotation=0.5, toward=toward)
    x = np.eye(4)
    push = m.apply(np.array([1.0, 1.0, 0.0]), x, ctx, 0.1)  # s = √2 (towards the target)
    pull = m.apply(np.array([-1.0, 0.0, 0.0]), x, ctx, 0.1)  # s = -1/√2
    side = m.apply(np.array([1.0, -1.0, 0.0]), x, ctx, 0.1)  # s = 0: no motion
    np.testing.assert_allclose(
        push[:3, :3], se3.axis_angle(se3.AXES["y"], 0.5 * math.sqrt(2) * 0.1)
    )
    np.testing.assert_allclose(
        pull[:3, :3], se3.axis_angle(se3.AXES["y"], -0.5 / math.sqrt(2) * 0.1)
    )
    np.testing.assert_allclose(side, x, atol=1e-15)
    m2 = TiltMapping(
        frame="local", inputs=(0, 1), axis="y", gain_rotation=0.5, direction=(2.0, 0.0)
    )
    np.testing.assert_allclose(
        m2.apply(np.array([0.5, 1.0, 0.0]), x, ctx, 0.1)[:3, :3],
        se3.axis_angle(se3.AXES["y"], 0.5 * 0.5 * 0.1),
    )
    # at the target (horizontally): no direction, no motion
    above = se3.make([1.0, 1.0, 0.5])
    assert m.apply(np.array([1.0, 1.0, 0.0]), above, ctx, 0.1) is above


@SETTINGS
@given(st.floats(0.05, 1.0), st.floats(0.001, 0.1), st.floats(-1.0, 1.0))
def test_tilt_angle_scales_with_gain_dt_and_input(gain: float, dt: float, v: float) -> None:
    ctx = FrameContext(robot={}, objects={}, frames={})
    m = TiltMapping(frame="base", inputs=(0, 1), axis="z", gain_rotation=gain, direction=(1.0, 0.0))
    d = m.displacement(np.array([v, 0.3, 0.0]), np.eye(4), ctx, dt)
    np.testing.assert_allclose(d[:3, :3], se3.axis_angle(se3.AXES["z"], gain * v * dt), atol=1e-15)


# --- compiled mappings -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def compiled_fsms(bundled: sctkit.CheckResult) -> list[dict[str, Any]]:
    files = sctkit.compile_library(bundled.resolved, pddl=False)
    return [json.loads(text) for path, text in files.items() if path.startswith("fsm/")]


def test_builds_every_bundled_mapping(compiled_fsms: list[dict[str, Any]]) -> None:
    seen: set[str] = set()
    for fsm in compiled_fsms:
        for state in fsm["states"].values():
            for d in state.get("input_mappings", []):
                m = mapping_from_json(d)
                assert isinstance(m, MAPPING_BY_TYPE[d["type"]])
                assert m.frame == d["frame"] and m.dead_zone == d["dead_zone"]
                seen.add(d["type"])
    assert seen == set(MAPPING_BY_TYPE)


def test_mapping_from_json_errors() -> None:
    with pytest.raises(CompiledError, match="known: linear, tilt"):
        mapping_from_json({"type": "spiral"})
    with pytest.raises(CompiledError, match="matrix"):
        mapping_from_json(
            {"type": "linear", "frame": "base", "gain": {"translation": 1, "rotation": 1}}
        )
    with pytest.raises(CompiledError, match="frame"):
        linear("world")
    with pytest.raises(CompiledError, match="6×n"):
        linear("base", None, [[1, 0, 0]])
    with pytest.raises(CompiledError, match="exactly one"):
        TiltMapping(frame="local", inputs=(0, 1), axis="y", gain_rotation=0.1)
    with pytest.raises(CompiledError, match="axis"):
        TiltMapping(frame="local", inputs=(0, 1), axis="w", gain_rotation=0.1, direction=(1, 0))


@SETTINGS
@given(
    poses(),
    inputs,
    contexts(),
    st.sampled_from([None, EE, TIP, DYNAMIC]),
    st.sampled_from([0.0, 0.2]),
)
def test_a_base_translation_takes_the_short_way_to_the_same_pose(
    x: np.ndarray, u: np.ndarray, ctx: FrameContext, feature: Any, dead_zone: float
) -> None:
    """``LinearMapping.apply`` adds a base translation to ``X`` directly: bit for bit what the
    general Algorithm 1 (``InputMapping.apply`` through the 4×4 ``δT``) gives."""
    m = linear("base", feature, dead_zone=dead_zone)
    short, general = m.apply(u, x, ctx, DT), InputMapping.apply(m, u, x, ctx, DT)
    np.testing.assert_array_equal(short, general)
    assert (short is x) == (general is x)
    assert m.apply(np.zeros(3), x, ctx, DT) is x
