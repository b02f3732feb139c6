"""Active constraints (§2.6.2, Algorithm 2): projections, residuals, and their geometry."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sctkit
from sctkit.runtime import se3
from sctkit.runtime.constraints import (
    CONSTRAINT_BY_TYPE,
    ActiveConstraint,
    Arc,
    Box,
    Cone,
    Cylinder,
    Line,
    Orientation,
    Plane,
    Sphere,
    apply_all,
    constraint_from_json,
    matrix_to_rpy,
)
from sctkit.runtime.frames import CompiledError, FrameContext, residual_between
from sctkit.runtime.library import RuntimeLibrary
from tests.strategies import poses, rotations

SETTINGS = settings(deadline=None, max_examples=40)
TOL = 1e-9
AXES = ["x", "y", "z", "-x", "-y", "-z"]
BASE: dict[str, Any] = {"robot": "base"}
G_REF: dict[str, Any] = {"object": "target", "frame": "g"}
TIP: dict[str, Any] = {"object": "object", "frame": "tip"}

lengths = st.floats(0.0, 0.5)


@st.composite
def ranges(draw: st.DrawFn, lo: float, hi: float) -> tuple[float, float] | None:
    if draw(st.booleans()):
        return None
    a, b = draw(st.floats(lo, hi)), draw(st.floats(lo, hi))
    return (min(a, b), max(a, b))


def _constraint(kind: str, draw: st.DrawFn, frame: Any, feature: Any) -> ActiveConstraint:
    axis = draw(st.sampled_from(AXES))
    common: dict[str, Any] = {"frame": frame, "feature": feature}
    if kind == "plane":
        return Plane(normal=axis, offset=draw(st.floats(-0.5, 0.5)), **common)
    if kind == "line":
        return Line(axis=axis, range=draw(ranges(-1.0, 1.0)), **common)
    if kind == "cone":
        half = draw(st.floats(0.0, math.pi))
        return Cone(axis=axis, half_angle=half, orient=draw(st.booleans()), **common)
    if kind == "cylinder":
        radius = draw(st.none() | lengths)
        return Cylinder(axis=axis, radius=radius, range=draw(ranges(-1.0, 1.0)), **common)
    if kind == "arc":
        radius = draw(st.none() | lengths)
        return Arc(axis=axis, radius=radius, range=draw(ranges(-4.0, 4.0)), **common)
    if kind == "box":
        a = [draw(st.floats(-0.5, 0.5)) for _ in range(3)]
        b = [draw(st.floats(-0.5, 0.5)) for _ in range(3)]
        lo = tuple(min(p, q) for p, q in zip(a, b, strict=True))
        hi = tuple(max(p, q) for p, q in zip(a, b, strict=True))
        return Box(min=lo, max=hi, **common)  # type: ignore[arg-type]
    if kind == "sphere":
        return Sphere(radius=draw(lengths), inside=draw(st.booleans()), **common)
    lock = draw(st.lists(st.sampled_from(["rx", "ry", "rz"]), unique=True))
    return Orientation(lock=tuple(lock), tolerance=draw(st.floats(0.0, 0.5)), **common)


@st.composite
def constraints(draw: st.DrawFn, kind: str, frame: Any = G_REF, feature: Any = None) -> Any:
    return _constraint(kind, draw, frame, feature)


@st.composite
def contexts(draw: st.DrawFn) -> FrameContext:
    """A constraint frame ``target.g`` anywhere; an object held by the hand, with a ``tip``."""
    return FrameContext(
        robot={},
        objects={"target": draw(poses())},
        frames={"target": {"g": draw(poses(0.5))}, "object": {"tip": draw(poses(0.3))}},
        held={"object": draw(poses(0.2))},
    )


KINDS = sorted(CONSTRAINT_BY_TYPE)


def close(a: np.ndarray, b: np.ndarray, tol: float = TOL) -> bool:
    return bool(np.abs(a - b).max() <= tol)


# --- properties of every type ----------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@SETTINGS
@given(data=st.data())
def test_projection_is_idempotent_and_satisfies(kind: str, data: st.DataObject) -> None:
    c = data.draw(constraints(kind))
    f, g = data.draw(poses()), data.draw(poses())
    p = c.project_feature(f, g)
    assert se3.is_rigid(p)
    pp = c.project_feature(p, g)
    assert close(pp, p)  # idempotent
    assert c.residual_feature(p, g) <= TOL  # satisfies the constraint
    assert pp is p or close(pp, p)  # a satisfying pose is unchanged (to rounding near an axis)


@pytest.mark.parametrize("kind", KINDS)
@SETTINGS
@given(data=st.data())
def test_residual_is_the_distance_to_the_projection(kind: str, data: st.DataObject) -> None:
    """``≥ 0``, 0 iff the pose satisfies it, in metres with 0.1 m per radian."""
    c = data.draw(constraints(kind))
    f, g = data.draw(poses()), data.draw(poses())
    p = c.project_feature(f, g)
    r = c.residual_feature(f, g)
    assert r >= 0.0
    assert r == pytest.approx(residual_between(f, p), abs=1e-11)  # within the slack EPS
    if p is f or close(p, f, 1e-12):
        assert r <= 1e-11
    else:
        assert r > 0.0


@pytest.mark.parametrize("kind", KINDS)
@SETTINGS
@given(data=st.data())
def test_satisfying_pose_is_returned_unchanged(kind: str, data: st.DataObject) -> None:
    ctx = data.draw(contexts())
    c = data.draw(constraints(kind))
    x = c.apply(data.draw(poses()), ctx)  # now satisfies it
    again = c.apply(x, ctx)
    assert again is x or close(again, x)
    assert c.residual(x, ctx) <= TOL


@pytest.mark.parametrize("kind", KINDS)
@SETTINGS
@given(data=st.data())
def test_algorithm_2_round_trip_at_a_feature(kind: str, data: st.DataObject) -> None:
    """``X' = F' F⁻¹ X``: the feature is projected, and X keeps its pose relative to it."""
    ctx = data.draw(contexts())
    c = data.draw(constraints(kind, feature=TIP))
    x = data.draw(poses())
    f, g = ctx.feature(TIP, x), ctx.resolve(G_REF, x)
    out = c.apply(x, ctx)
    f_new = ctx.feature(TIP, out)
    assert se3.is_rigid(out)
    assert close(f_new, c.project_feature(f, g))
    assert close(se3.inverse(f_new) @ out, se3.inverse(f) @ x)
    assert c.residual(out, ctx) <= TOL


@pytest.mark.parametrize("kind", KINDS)
@SETTINGS
@given(data=st.data())
def test_on_the_ee_apply_is_the_projection(kind: str, data: st.DataObject) -> None:
    ctx = data.draw(contexts())
    c = data.draw(constraints(kind, feature={"robot": "ee"}))
    x = data.draw(poses())
    assert close(c.apply(x, ctx), c.project_feature(x, ctx.resolve(G_REF, x)), 0.0)


def test_apply_all_applies_in_order() -> None:
    ctx = FrameContext(robot={}, objects={}, frames={})
    cs = [Plane(frame=BASE, normal="z", offset=0.5), Sphere(frame=BASE, radius=1.0)]
    x = se3.make([3.0, 0.0, 2.0])
    out = apply_all(cs, x, ctx)
    np.testing.assert_allclose(out[:3, 3], np.array([3.0, 0, 0.5]) / math.hypot(3.0, 0.5))
    assert apply_all([], x, ctx) is x


# --- geometry, hand-picked -------------------------------------------------------------------

ROT = se3.make([0.3, -0.2, 0.5], [math.cos(0.4), 0.0, 0.0, math.sin(0.4)])  # G: turned 0.8 about z


def in_g(p: list[float], r: np.ndarray | None = None) -> np.ndarray:
    """A pose given in ``ROT``'s frame, in the base frame."""
    local = np.eye(4)
    local[:3, 3] = p
    if r is not None:
        local[:3, :3] = r
    return ROT @ local


def g_coords(f: np.ndarray) -> np.ndarray:
    """The origin of ``f`` in ``ROT``'s frame."""
    out: np.ndarray = (se3.inverse(ROT) @ f)[:3, 3]
    return out


def test_plane() -> None:
    c = Plane(frame=BASE, normal="-y", offset=0.1)
    f = in_g([0.4, 0.3, -0.2])
    p = c.project_feature(f, ROT)
    np.testing.assert_allclose(g_coords(p), [0.4, -0.1, -0.2])  # -y · p = 0.1
    np.testing.assert_array_equal(p[:3, :3], f[:3, :3])
    assert c.residual_feature(f, ROT) == pytest.approx(0.4)


def test_line_clipped_to_its_range() -> None:
    c = Line(frame=BASE, axis="x", range=(-0.2, 0.0))
    for p, expected in (([-0.1, 0.3, 0.4], -0.1), ([0.5, 0.0, 0.0], 0.0), ([-0.7, 0, 0.1], -0.2)):
        got = g_coords(c.project_feature(in_g(p), ROT))
        np.testing.assert_allclose(got, [expected, 0, 0], atol=1e-12)
    assert c.residual_feature(in_g([0.5, 0, 0]), ROT) == pytest.approx(0.5)


def test_cone_apex_axis_and_half_angle() -> None:
    c = Cone(frame=BASE, axis="z", half_angle=math.radians(30))
    inside = in_g([0.1, 0.0, 0.5])  # 11° off the axis
    assert c.project_feature(inside, ROT) is inside
    on_edge = in_g([0.5 * math.tan(math.radians(30)), 0.0, 0.5])
    assert c.project_feature(on_edge, ROT) is on_edge
    # outside, beside the cone: onto the surface line at 30°, at the nearest point
    p = g_coords(c.project_feature(in_g([1.0, 0.0, 1.0]), ROT))
    assert math.degrees(math.atan2(p[0], p[2])) == pytest.approx(30.0)
    g = np.array([math.sin(math.radians(30)), 0.0, math.cos(math.radians(30))])
    np.testing.assert_allclose(p, (np.array([1.0, 0, 1.0]) @ g) * g)
    # behind the apex (more than 90° from the surface): the apex
    np.testing.assert_allclose(
        g_coords(c.project_feature(in_g([0.1, 0.2, -1.0]), ROT)), 0, atol=1e-12
    )
    np.testing.assert_allclose(
        g_coords(c.project_feature(in_g([0.0, 0.0, -1.0]), ROT)), 0, atol=1e-12
    )
    assert c.residual_feature(in_g([0, 0, -1.0]), ROT) == pytest.approx(1.0)


def test_cone_degenerate_angles() -> None:
    ray = Cone(frame=BASE, axis="x", half_angle=0.0)  # a ray from the apex
    on = in_g([0.4, 0.0, 0.0])
    assert ray.project_feature(on, ROT) is on
    np.testing.assert_allclose(g_coords(ray.project_feature(in_g([0.4, 0.3, 0]), ROT)), [0.4, 0, 0])
    behind = ray.project_feature(in_g([-0.4, 0.0, 0.0]), ROT)
    np.testing.assert_allclose(g_coords(behind), 0, atol=1e-12)
    half = Cone(frame=BASE, axis="x", half_angle=math.pi / 2)  # a half space
    np.testing.assert_allclose(
        g_coords(half.project_feature(in_g([-0.4, 0.3, 0]), ROT)), [0, 0.3, 0], atol=1e-12
    )
    wide = Cone(frame=BASE, axis="x", half_angle=3.0)  # all but a thin cone behind
    beside = in_g([-0.4, 0.3, 0.0])
    assert wide.project_feature(beside, ROT) is beside


def test_cone_orient_faces_the_apex() -> None:
    c = Cone(frame=BASE, axis="-x", half_angle=math.radians(20), orient=True)
    f = in_g([-0.3, 0.05, 0.0], se3.rpy_matrix(0.2, 0.3, 0.1))
    p = c.project_feature(f, ROT)
    np.testing.assert_allclose(p[:3, 3], f[:3, 3])  # inside: position kept
    to_apex = (ROT[:3, 3] - p[:3, 3]) / np.linalg.norm(ROT[:3, 3] - p[:3, 3])
    np.testing.assert_allclose(p[:3, 0], to_apex, atol=1e-12)  # x points at the apex
    facing = c.project_feature(p, ROT)
    assert facing is p


def test_cylinder_faces_its_axis() -> None:
    c = Cylinder(frame=BASE, axis="z", radius=0.05, range=(0.0, 0.1))
    p = c.project_feature(in_g([0.3, 0.4, 0.2], se3.rpy_matrix(0.5, 0.1, 2.0)), ROT)
    np.testing.assert_allclose(g_coords(p), [0.03, 0.04, 0.1])  # radius 5 cm, height clipped
    r = ROT[:3, :3].T @ p[:3, :3]  # in G
    np.testing.assert_allclose(r[:, 0], [-0.6, -0.8, 0], atol=1e-12)  # x radially inwards
    np.testing.assert_allclose(r[:, 2], [0, 0, 1], atol=1e-12)  # z along the axis
    free = Cylinder(frame=BASE, axis="z")
    np.testing.assert_allclose(
        g_coords(free.project_feature(in_g([0.3, 0.4, 0.2]), ROT)), [0.3, 0.4, 0.2]
    )


def test_arc_clipped_at_its_range_end() -> None:
    """A door: hinge axis z, handle at 0.8 m, opening from 0 to 90°."""
    c = Arc(frame=BASE, axis="z", radius=0.8, range=(0.0, math.pi / 2))
    # inside the range, off the circle: radially onto it, orientation kept
    f = in_g([0.5, 0.5, 0.3], se3.rpy_matrix(0, 0, 0.7))
    p = c.project_feature(f, ROT)
    np.testing.assert_allclose(g_coords(p), [0.8 / math.sqrt(2), 0.8 / math.sqrt(2), 0.0])
    np.testing.assert_allclose(p[:3, :3], f[:3, :3])
    # past the end (at 120°): clipped to 90°, turned back by 30° about the axis
    f = in_g([math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3), 0.0], se3.rpy_matrix(0, 0, 0.7))
    p = c.project_feature(f, ROT)
    np.testing.assert_allclose(g_coords(p), [0.0, 0.8, 0.0], atol=1e-12)
    np.testing.assert_allclose(ROT[:3, :3].T @ p[:3, :3], se3.rpy_matrix(0, 0, 0.7 - math.pi / 6))
    # before the start (at -20°): clipped to 0, turned by +20°
    f = in_g([math.cos(-0.35), math.sin(-0.35), 0.0])
    p = c.project_feature(f, ROT)
    np.testing.assert_allclose(g_coords(p), [0.8, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ROT[:3, :3].T @ p[:3, :3], se3.rpy_matrix(0, 0, 0.35), atol=1e-12)
    # at 200°, nearer the start (0°/360°) than the end (90°): the short way round, to 0
    f = in_g([math.cos(math.radians(300)), math.sin(math.radians(300)), 0.0])
    np.testing.assert_allclose(g_coords(c.project_feature(f, ROT)), [0.8, 0, 0], atol=1e-12)
    f = in_g([math.cos(math.radians(200)), math.sin(math.radians(200)), 0.0])
    np.testing.assert_allclose(g_coords(c.project_feature(f, ROT)), [0, 0.8, 0], atol=1e-12)


def test_arc_range_beyond_pi() -> None:
    """The bundled door opens from 60° to 110°: angles past 180° are not wrapped wrongly."""
    c = Arc(frame=BASE, axis="z", radius=1.0, range=(math.radians(60), math.radians(250)))
    f = in_g([math.cos(math.radians(200)), math.sin(math.radians(200)), 0.0])
    assert c.project_feature(f, ROT) is f


def test_box() -> None:
    c = Box(frame=BASE, min=(-0.1, -0.2, 0.0), max=(0.1, 0.2, 0.3))
    inside = in_g([0.05, -0.1, 0.2])
    assert c.project_feature(inside, ROT) is inside
    p = c.project_feature(in_g([0.5, -0.1, -0.4]), ROT)
    np.testing.assert_allclose(g_coords(p), [0.1, -0.1, 0.0])
    assert c.residual_feature(in_g([0.5, -0.1, -0.4]), ROT) == pytest.approx(math.hypot(0.4, 0.4))


def test_sphere_inside_and_outside() -> None:
    inner = Sphere(frame=BASE, radius=0.06, inside=True)
    p = inner.project_feature(in_g([0.3, 0.0, 0.4]), ROT)  # 0.5 m away: onto the sphere
    np.testing.assert_allclose(g_coords(p), [0.036, 0.0, 0.048])
    assert inner.residual_feature(in_g([0.3, 0.0, 0.4]), ROT) == pytest.approx(0.44)
    near = in_g([0.01, 0.02, 0.0])
    assert inner.project_feature(near, ROT) is near
    outer = Sphere(frame=BASE, radius=0.5, inside=False)
    np.testing.assert_allclose(
        g_coords(outer.project_feature(near, ROT)), np.array([1, 2, 0]) * 0.5 / math.sqrt(5)
    )
    centre = in_g([0.0, 0.0, 0.0])
    np.testing.assert_allclose(
        g_coords(outer.project_feature(centre, ROT)), [0.5, 0, 0], atol=1e-12
    )
    far = in_g([1.0, 0, 0])
    assert outer.project_feature(far, ROT) is far


def test_orientation_lock_keeps_yaw_and_zeroes_roll_and_pitch() -> None:
    c = Orientation(frame=BASE, lock=("rx", "ry"), tolerance=0.0)
    f = in_g([0.1, 0.2, 0.3], se3.rpy_matrix(0.3, -0.2, 1.1))
    p = c.project_feature(f, ROT)
    np.testing.assert_array_equal(p[:3, 3], f[:3, 3])
    np.testing.assert_allclose(ROT[:3, :3].T @ p[:3, :3], se3.rpy_matrix(0, 0, 1.1), atol=1e-12)
    tolerant = Orientation(frame=BASE, lock=("rx", "ry"), tolerance=0.25)
    p = tolerant.project_feature(f, ROT)
    np.testing.assert_allclose(matrix_to_rpy(ROT[:3, :3].T @ p[:3, :3]), (0.25, -0.2, 1.1))
    assert tolerant.residual_feature(f, ROT) > 0
    yaw = Orientation(frame=BASE, lock=("rz",), tolerance=0.1)
    p = yaw.project_feature(f, ROT)
    np.testing.assert_allclose(matrix_to_rpy(ROT[:3, :3].T @ p[:3, :3]), (0.3, -0.2, 0.1))
    assert Orientation(frame=BASE, lock=()).project_feature(f, ROT) is f


@SETTINGS
@given(rotations())
def test_matrix_to_rpy_inverts_rpy_matrix(r: np.ndarray) -> None:
    roll, pitch, yaw = matrix_to_rpy(r)
    assert -math.pi / 2 <= pitch <= math.pi / 2
    np.testing.assert_allclose(se3.rpy_matrix(roll, pitch, yaw), r, atol=1e-9)


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2])
def test_matrix_to_rpy_at_gimbal_lock(pitch: float) -> None:
    r = se3.rpy_matrix(0.3, pitch, -0.4)
    np.testing.assert_allclose(se3.rpy_matrix(*matrix_to_rpy(r)), r, atol=1e-12)


# --- compiled constraints --------------------------------------------------------------------


@pytest.fixture(scope="module")
def compiled(bundled: sctkit.CheckResult) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    files = sctkit.compile_library(bundled.resolved, pddl=False)
    fsms = [json.loads(text) for path, text in files.items() if path.startswith("fsm/")]
    return fsms, json.loads(files["objects.json"])["objects"]


def test_builds_and_applies_every_bundled_constraint(
    compiled: tuple[list[dict[str, Any]], dict[str, Any]],
) -> None:
    fsms, objects = compiled
    seen: set[str] = set()
    rng = np.random.default_rng(7)
    for fsm in fsms:
        bindings = {
            b: (
                fsm["object"]
                if b == "object"
                else next(n for n, o in objects.items() if cls in o["lineage"])
            )
            for b, cls in fsm["bindings"].items()
        }
        poses_world = {name: se3.make(rng.uniform(-1, 1, 3)) for name in bindings.values()}
        robot = RuntimeLibrary.bundled().robot_frames
        ctx = FrameContext.for_task(bindings, objects, poses_world, np.eye(4), dict(robot))
        for state in fsm["states"].values():
            for d in state.get("active_constraints", []):
                c = constraint_from_json(d)
                # a feature on an object is one the hand holds (pour, drink): it moves with X
                ctx.held.clear()
                feature = (d["feature"] or {}).get("frame", d["feature"])
                held = (feature if isinstance(feature, dict) else d["feature"] or {}).get("object")
                if held is not None:
                    ctx.held[held] = se3.make([0.0, 0.0, -0.1])
                assert isinstance(c, CONSTRAINT_BY_TYPE[d["type"]])
                x = se3.make(
                    rng.uniform(-1, 1, 3),
                    se3.matrix_to_quat(se3.rpy_matrix(*rng.uniform(-1, 1, 3))),
                )
                out = c.apply(x, ctx)
                assert se3.is_rigid(out)
                assert c.residual(out, ctx) <= TOL
                seen.add(d["type"])
    assert seen >= {"line", "cone", "arc", "sphere", "orientation"}


def test_constraint_from_json_errors() -> None:
    with pytest.raises(CompiledError, match="known: plane, line"):
        constraint_from_json({"type": "torus", "frame": BASE})
    with pytest.raises(CompiledError, match="half_angle"):
        constraint_from_json({"type": "cone", "frame": BASE, "axis": "z"})
    with pytest.raises(CompiledError, match="unknown axis 'w'"):
        constraint_from_json({"type": "line", "frame": BASE, "axis": "w"})
    with pytest.raises(CompiledError, match="min <= max"):
        Box(frame=BASE, min=(0, 0, 0), max=(1, -1, 1))
    with pytest.raises(CompiledError, match="'rw'"):
        Orientation(frame=BASE, lock=("rw",))
    with pytest.raises(CompiledError, match="range"):
        Line(frame=BASE, axis="x", range=(1.0, 0.0))
