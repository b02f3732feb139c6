"""The preview geometry: drawn constraints match their parameters and the runtime's sets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sctkit.edit.preview import (
    CONE_LENGTH,
    PLANE_SIZE,
    constraint_shape,
    mapping_arrows,
    state_preview,
    threshold_spheres,
)
from sctkit.runtime import se3
from sctkit.runtime.constraints import constraint_from_json
from sctkit.runtime.frames import FrameContext

RNG = np.random.default_rng(6)
FRAME = {"robot": "base"}


def random_pose() -> np.ndarray:
    q = RNG.normal(size=4)
    return np.asarray(se3.make(RNG.uniform(-1, 1, 3), q / np.linalg.norm(q)))


def on_the_set(d: dict[str, object], g: np.ndarray, points: np.ndarray) -> float:
    """How far the runtime's projection moves the drawn points (m): 0 on the permitted set
    (positions only: a cylinder also turns the feature to face its axis)."""
    c = constraint_from_json({**d, "frame": FRAME, "feature": {"robot": "ee"}})
    worst = 0.0
    for p in points:
        f = np.eye(4)
        f[:3, 3] = p
        worst = max(worst, float(np.linalg.norm(c.project_feature(f, g)[:3, 3] - p)))
    return worst


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("axis", ["x", "-y", "z"])
def test_cone_apex_axis_and_half_angle(seed: int, axis: str) -> None:
    g = random_pose()
    alpha = RNG.uniform(0.1, 1.4)
    d = {"type": "cone", "axis": axis, "half_angle": alpha}
    s = constraint_shape(0, d, g)
    k, sign = {"x": (0, 1), "-y": (1, -1), "z": (2, 1)}[axis]
    a = sign * g[:3, k]
    np.testing.assert_allclose(s.vertices[0], g[:3, 3], atol=1e-12)  # apex at G
    np.testing.assert_allclose(s.params["axis"], a, atol=1e-12)
    rays = s.vertices[1:] - s.vertices[0]
    lengths = np.linalg.norm(rays, axis=1)
    np.testing.assert_allclose(lengths, CONE_LENGTH, rtol=1e-9)
    angles = np.arccos(np.clip(rays @ a / lengths, -1, 1))
    np.testing.assert_allclose(angles, alpha, atol=1e-9)
    assert on_the_set(d, g, s.vertices) < 1e-9  # the runtime keeps every drawn point


@pytest.mark.parametrize("seed", range(4))
def test_plane_normal_offset_and_size(seed: int) -> None:
    g = random_pose()
    d = {"type": "plane", "normal": "-z", "offset": 0.05}
    s = constraint_shape(0, d, g)
    n = -g[:3, 2]
    np.testing.assert_allclose(s.params["normal"], n, atol=1e-12)
    np.testing.assert_allclose((s.vertices - g[:3, 3]) @ n, 0.05, atol=1e-12)
    edges = np.linalg.norm(np.diff(np.vstack([s.vertices, s.vertices[:1]]), axis=0), axis=1)
    np.testing.assert_allclose(edges, PLANE_SIZE, rtol=1e-9)
    normal = np.cross(s.vertices[1] - s.vertices[0], s.vertices[2] - s.vertices[0])
    assert abs(abs(normal @ n) - np.linalg.norm(normal)) < 1e-9
    assert on_the_set(d, g, s.vertices) < 1e-9


@pytest.mark.parametrize(
    "d",
    [
        {"type": "cylinder", "axis": "y", "radius": 0.07, "range": [-0.1, 0.2]},
        {"type": "arc", "axis": "z", "radius": 0.5, "range": [0.0, 1.2]},
        {"type": "arc", "axis": "-x", "radius": 0.3, "range": [-0.5, 0.5]},
        {"type": "line", "axis": "x", "range": [0.0, 0.4]},
        {"type": "box", "min": [-0.1, -0.2, 0.0], "max": [0.1, 0.2, 0.3]},
        {"type": "sphere", "radius": 0.12},
    ],
    ids=lambda d: str(d["type"]),
)
def test_drawn_points_lie_on_the_runtime_constraint(d: dict[str, object]) -> None:
    """Every vertex drawn is a pose the runtime's projection leaves where it is."""
    g = random_pose()
    s = constraint_shape(3, d, g)
    assert s.name == f"constraint/3/{d['type']}"
    assert on_the_set(d, g, s.vertices) < 1e-9
    if d["type"] == "arc":
        rel = s.vertices - g[:3, 3]
        np.testing.assert_allclose(np.linalg.norm(rel, axis=1), d["radius"], rtol=1e-9)
    if d["type"] == "line":
        a = g[:3, 0]
        np.testing.assert_allclose(s.vertices, [g[:3, 3], g[:3, 3] + 0.4 * a], atol=1e-12)
    if d["type"] == "box":
        local = (s.vertices - g[:3, 3]) @ g[:3, :3]
        np.testing.assert_allclose(local.min(axis=0), d["min"], atol=1e-12)
        np.testing.assert_allclose(local.max(axis=0), d["max"], atol=1e-12)


def test_a_cone_that_opens_past_90_degrees_is_drawn_backwards() -> None:
    g = np.eye(4)
    s = constraint_shape(0, {"type": "cone", "axis": "z", "half_angle": 2.0}, g)
    assert np.all(s.vertices[1:, 2] < 0)
    rays = s.vertices[1:]
    np.testing.assert_allclose(np.arccos(rays[:, 2] / np.linalg.norm(rays, axis=1)), 2.0)


def context() -> FrameContext:
    handle = se3.make([0.8, 0.2, 0.7])
    return FrameContext(robot={}, objects={"object": handle}, frames={"object": {}})


def test_mapping_arrows_are_the_motion_per_input_dof() -> None:
    state = {
        "input_mappings": [
            {
                "type": "linear",
                "frame": "base",
                "feature": {"robot": "ee"},
                "dead_zone": 0.0,
                "gain": {"translation": 0.08, "rotation": 0.5},
                "matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 1]],
            }
        ]
    }
    x = np.asarray(se3.make([0.5, 0.0, 0.8]))
    arrows = mapping_arrows(state, context(), x, 3)
    by_name = {a.name: a for a in arrows}
    np.testing.assert_allclose(by_name["mapping/u0/translation"].params["velocity"], [0.08, 0, 0])
    np.testing.assert_allclose(by_name["mapping/u1/translation"].params["velocity"], [0, 0.08, 0])
    w = by_name["mapping/u2/rotation"].params["angular_velocity"]
    np.testing.assert_allclose(w, [0, 0, 0.5], atol=1e-9)


def test_distance_thresholds_are_spheres_around_their_frame() -> None:
    state = {
        "transitions": [
            {
                "to": "grasp",
                "when": {
                    "all": [
                        {
                            "distance": {
                                "from": {"robot": "ee"},
                                "to": {"object": "object"},
                                "measure": "position",
                                "below": 0.02,
                            }
                        },
                        {"force": {"above": 5.0}},
                    ]
                },
            }
        ]
    }
    (sphere,) = threshold_spheres(state, context(), np.eye(4))
    np.testing.assert_allclose(np.linalg.norm(sphere.vertices - [0.8, 0.2, 0.7], axis=1), 0.02)
    assert sphere.params["to"] == "grasp"


def test_an_offset_along_an_axis_is_drawn_as_the_plane_of_its_threshold() -> None:
    # "at least 6 cm below the object's origin": a square 6 cm under it, facing down
    state = {
        "transitions": [
            {
                "to": "retreat",
                "when": {
                    "distance": {
                        "from": {"robot": "ee"},
                        "to": {"object": "object"},
                        "measure": "position",
                        "axis": "-z",
                        "above": 0.06,
                    }
                },
            }
        ]
    }
    (plane,) = threshold_spheres(state, context(), np.eye(4))
    np.testing.assert_allclose(plane.vertices[:, 2], 0.64)
    np.testing.assert_allclose(plane.params["normal"], [0.0, 0.0, -1.0])
    np.testing.assert_allclose(plane.vertices.mean(axis=0), [0.8, 0.2, 0.64])
    assert "along -z above 6 cm" in plane.label


def test_a_part_that_cannot_be_drawn_is_named_and_the_rest_drawn() -> None:
    state = {
        "active_constraints": [
            {"type": "cone", "frame": {"object": "nowhere"}, "axis": "x", "half_angle": 0.3},
            {"type": "sphere", "frame": {"object": "object"}, "radius": 0.1},
        ]
    }
    shapes, problems = state_preview(state, context(), np.eye(4))
    assert [s.kind for s in shapes] == ["sphere"]
    assert problems == [
        "active constraint 1 (cone): unknown object 'nowhere'; known objects: object"
    ]
    assert math.isclose(shapes[0].params["radius"], 0.1)
    # a part whose value did not compile (its frame None): no Python text reaches the author
    broken = {"active_constraints": [{"type": "cone", "frame": None, "axis": "x"}]}
    _, problems = state_preview(broken, context(), np.eye(4))
    assert problems == [
        "active constraint 1 (cone): not drawn until the error the Validation panel lists for "
        "it is fixed"
    ]


def test_labels_near_one_point_step_apart_clear_of_those_already_drawn() -> None:
    from sctkit.edit.preview import LABEL_GAP, spread_labels

    # 1.1 cm apart across a 2 cm grid line, at one point, and one far away
    points = [np.array([0.0, 0.0, 0.5]), np.array([0.011, 0.0, 0.5]), np.array([0.0, 0.0, 0.5])]
    points.append(np.array([1.0, 1.0, 1.0]))
    placed = [np.array([0.0, 0.0, 0.5 - LABEL_GAP])]  # a frame's label just under the point
    out = spread_labels(points, placed)
    everything = out + placed[:1]
    for i, a in enumerate(everything):
        for b in everything[i + 1 :]:
            assert np.linalg.norm(a - b) >= LABEL_GAP - 1e-9
    assert np.array_equal(out[3], points[3])  # a label with room keeps its anchor
    assert all(np.allclose(o[:2], p[:2]) and o[2] <= p[2] for o, p in zip(out, points, strict=True))
    assert len(placed) == 1 + len(points)  # the labels drawn so far, for the next ones
