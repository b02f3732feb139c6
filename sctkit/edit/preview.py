"""Preview geometry: what a state's constraints, mappings and transitions look like in 3D.

A pure function of a compiled state and the frames of one step (:func:`state_preview`) gives
:class:`Shape` values in the base frame: triangle meshes and polylines that the editor draws
as they are (nothing here imports viser), so that the geometry is testable without a browser.
Each active constraint is drawn at its frame ``G`` (``sctkit.runtime.constraints``):

- ``plane``: a square of side :data:`PLANE_SIZE` centred on ``G``'s origin moved by ``offset``
  along the normal ``n``, every vertex with ``n · (v − c) = 0``;
- ``cone``: apex at ``G``'s origin, axis ``a``: a ring of slant length :data:`CONE_LENGTH`,
  each ring vertex ``v`` with ``∠(v − apex, a) = α``;
- ``cylinder``: radius ``r`` about ``a`` through ``G``, heights ``range`` (or ±:data:`FREE`);
- ``arc``: the circle of ``radius`` in the plane ⟂ ``a`` through ``G``, angles from ``G``'s x
  axis (y when ``a`` is ±x) over ``range``;
- ``line``: the segment ``range`` of ``a`` through ``G`` (±:data:`FREE` when unbounded);
- ``box``: the box ``[min, max]`` in ``G``; ``sphere``: radius ``r`` about ``G``'s origin;
- ``orientation``: ``G``'s axes (the locked DoFs named in the label).

Input mappings are drawn as one arrow per input DoF: the motion of the EE in one second at
``u = e_i`` (Algorithm 1 applied with ``dt = 1 s``), rotations as arrows along their axis
(0.1 m per radian). A transition's distance threshold is a sphere of its radius around its
frame. The whole-body boundaries of a state (§2.3.2: ``x_min``, ``r_x``, ``y_min``,
``y_max`` in the manipulator base ``W``) are a flat rectangle in ``W``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sctkit.runtime import se3
from sctkit.runtime.constraints import constraint_from_json
from sctkit.runtime.frames import AXIS_INDEX, FrameContext, FrameError
from sctkit.runtime.mappings import mapping_from_json
from sctkit.runtime.se3 import Array

__all__ = [
    "CONE_LENGTH",
    "FREE",
    "PLANE_SIZE",
    "Shape",
    "constrained_pose",
    "frames_preview",
    "mapping_arrows",
    "spread_labels",
    "state_preview",
]

PLANE_SIZE = 0.3
"""Side of the square that draws a plane (m)."""
CONE_LENGTH = 0.25
"""Slant length of a drawn cone (m)."""
FREE = 0.3
"""Half length drawn for an unbounded line or cylinder (m)."""
FREE_RADIUS = 0.08
"""Radius drawn for a cylinder or arc whose radius is free (m)."""
SEGMENTS = 48
"""Segments of a drawn circle."""
ROTATION_ARROW = 0.1
"""Metres of arrow per radian of a rotational input DoF."""

CONSTRAINT_COLOR = (70, 130, 230)
MAPPING_COLOR = (230, 120, 30)
ROTATION_COLOR = (170, 60, 200)
THRESHOLD_COLOR = (60, 190, 90)
BOUNDARY_COLOR = (220, 60, 60)


@dataclass(frozen=True)
class Shape:
    """One thing to draw, in the base frame."""

    name: str
    """A unique, stable name (``constraint/0/cone``): the scene node's name."""
    kind: str
    """``cone``, ``plane``, ``cylinder``, ``arc``, ``line``, ``box``, ``sphere``, ``axes``,
    ``arrow``, ``threshold``, ``boundary``."""
    label: str
    """What it is, as the author wrote it (``cone at object.handle, 20°``)."""
    params: Mapping[str, Any]
    """The parameters the geometry was built from (SI units, base frame)."""
    vertices: Array = field(default_factory=lambda: np.zeros((0, 3)))
    """Mesh vertices (N×3), or the points of a polyline / the two ends of an arrow."""
    faces: Array | None = None
    """Triangles (M×3 vertex indices); None: ``vertices`` is a polyline."""
    pose: Array = field(default_factory=lambda: np.eye(4))
    """The frame the shape is attached to (``G`` for a constraint)."""
    color: tuple[int, int, int] = CONSTRAINT_COLOR
    opacity: float = 0.35


# --- mesh builders ---------------------------------------------------------------------------


def _basis(a: Array) -> tuple[Array, Array]:
    """Two unit vectors making a right-handed frame with the unit vector ``a``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def _ring(center: Array, a: Array, radius: float, n: int = SEGMENTS) -> Array:
    u, v = _basis(a)
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return np.asarray(center + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v)))


def cone_mesh(apex: Array, a: Array, half_angle: float, length: float = CONE_LENGTH) -> Shape:
    """The cone's surface: the apex (vertex 0) joined to a ring at slant length ``length``."""
    ring = _ring(apex + length * math.cos(half_angle) * a, a, length * math.sin(half_angle))
    verts = np.vstack([apex, ring])
    n = len(ring)
    faces = np.array([[0, 1 + i, 1 + (i + 1) % n] for i in range(n)])
    return Shape("", "cone", "", {}, verts, faces)


def square_mesh(center: Array, normal: Array, size: float = PLANE_SIZE) -> Shape:
    u, v = _basis(normal)
    h = size / 2.0
    verts = np.array(
        [center + h * (su * u + sv * v) for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    )
    return Shape("", "plane", "", {}, verts, np.array([[0, 1, 2], [0, 2, 3]]))


def cylinder_mesh(base: Array, a: Array, radius: float, height: float) -> Shape:
    bottom = _ring(base, a, radius)
    top = bottom + height * a
    n = len(bottom)
    faces = []
    for i in range(n):
        j = (i + 1) % n
        faces += [[i, j, n + j], [i, n + j, n + i]]
    return Shape("", "cylinder", "", {}, np.vstack([bottom, top]), np.array(faces))


def box_mesh(g: Array, lo: Sequence[float], hi: Sequence[float]) -> Shape:
    corners = np.array(
        [[(lo, hi)[(k >> i) & 1][i] for i in range(3)] for k in range(8)], dtype=float
    )
    verts = corners @ g[:3, :3].T + g[:3, 3]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [tri for a, b, c, d in quads for tri in ((a, b, c), (a, c, d))]
    return Shape("", "box", "", {}, verts, np.array(faces))


def sphere_mesh(center: Array, radius: float, rings: int = 12, segments: int = 24) -> Shape:
    """A UV sphere: the two poles and ``rings − 1`` rings of ``segments`` vertices."""
    th = np.linspace(0.0, math.pi, rings + 1)[1:-1]
    ph = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    unit = np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])
    last = len(unit) - 1
    j = np.arange(segments)
    k = (j + 1) % segments
    faces = [np.stack([np.zeros(segments, int), 1 + j, 1 + k], 1)]
    for i in range(rings - 2):
        r0, r1 = 1 + i * segments, 1 + (i + 1) * segments
        faces += [np.stack([r0 + j, r1 + j, r1 + k], 1), np.stack([r0 + j, r1 + k, r0 + k], 1)]
    r0 = 1 + (rings - 2) * segments
    faces.append(np.stack([r0 + j, np.full(segments, last), r0 + k], 1))
    return Shape("", "sphere", "", {}, np.asarray(center) + radius * unit, np.vstack(faces))


# --- constraints -----------------------------------------------------------------------------


def _signed_axis(g: Array, name: str) -> Array:
    k, sign = AXIS_INDEX[name]
    return np.asarray(sign * g[:3, k], dtype=float)


def _ref_name(ref: Mapping[str, Any] | None) -> str:
    if ref is None:
        return "ee"
    if "robot" in ref:
        return str(ref["robot"])
    if "object" in ref:
        return str(ref["object"]) + (f".{ref['frame']}" if ref.get("frame") else "")
    if ref.get("dynamic"):
        return f"{_ref_name(ref.get('frame'))} → {_ref_name(ref.get('point_at'))}"
    return "?"


def constraint_shape(index: int, d: Mapping[str, Any], g: Array) -> Shape:
    """The shape of compiled constraint ``d`` whose frame ``G`` is at ``g`` (base frame)."""
    kind = str(d.get("type"))
    origin = np.asarray(g[:3, 3], dtype=float)
    where = _ref_name(d.get("frame"))
    params: dict[str, Any] = {"frame": where}
    label = f"{kind} at {where}"
    if kind == "plane":
        n = _signed_axis(g, d["normal"])
        center = origin + float(d.get("offset", 0.0)) * n
        shape = square_mesh(center, n)
        params |= {"center": center, "normal": n}
    elif kind == "cone":
        a = _signed_axis(g, d["axis"])
        alpha = float(d["half_angle"])
        shape = cone_mesh(origin, a, alpha)
        params |= {"apex": origin, "axis": a, "half_angle": alpha}
        label += f", half angle {math.degrees(alpha):.3g}°"
    elif kind == "cylinder":
        a = _signed_axis(g, d["axis"])
        radius = d.get("radius")
        r = FREE_RADIUS if radius is None else float(radius)
        lo, hi = d.get("range") or (-FREE, FREE)
        shape = cylinder_mesh(origin + float(lo) * a, a, r, float(hi) - float(lo))
        params |= {"axis": a, "radius": r, "range": (float(lo), float(hi)), "origin": origin}
    elif kind == "arc":
        a = _signed_axis(g, d["axis"])
        k = AXIS_INDEX[d["axis"]][0]
        e1 = np.asarray(g[:3, 1] if k == 0 else g[:3, 0], dtype=float)
        e2 = np.cross(a, e1)
        radius = d.get("radius")
        r = FREE_RADIUS if radius is None else float(radius)
        lo, hi = sorted(d.get("range") or (0.0, 2.0 * math.pi))
        t = np.linspace(float(lo), float(hi), SEGMENTS + 1)
        pts = origin + r * (np.outer(np.cos(t), e1) + np.outer(np.sin(t), e2))
        shape = Shape("", "arc", "", {}, pts, None)
        params |= {"center": origin, "axis": a, "radius": r, "range": (float(lo), float(hi))}
    elif kind == "line":
        a = _signed_axis(g, d["axis"])
        lo, hi = d.get("range") or (-FREE, FREE)
        pts = np.array([origin + float(lo) * a, origin + float(hi) * a])
        shape = Shape("", "line", "", {}, pts, None)
        params |= {"origin": origin, "axis": a, "range": (float(lo), float(hi))}
    elif kind == "box":
        shape = box_mesh(g, d["min"], d["max"])
        params |= {"min": tuple(d["min"]), "max": tuple(d["max"])}
    elif kind == "sphere":
        r = float(d["radius"])
        shape = sphere_mesh(origin, r)
        params |= {"center": origin, "radius": r, "inside": bool(d.get("inside", True))}
    else:  # orientation, and any type drawn as its frame only
        shape = Shape("", "axes", "", {}, origin[None, :], None)
        lock = ", ".join(d.get("lock") or ())
        tol = math.degrees(float(d.get("tolerance", 0.0)))
        label += f", lock {lock} ±{tol:.3g}°" if lock else ""
        params |= {"lock": tuple(d.get("lock") or ()), "tolerance": d.get("tolerance", 0.0)}
    return Shape(
        f"constraint/{index}/{kind}",
        shape.kind,
        label,
        params,
        shape.vertices,
        shape.faces,
        np.array(g, dtype=float),
        CONSTRAINT_COLOR,
        0.3,
    )


def constrained_pose(state: Mapping[str, Any], ctx: FrameContext, x: Array) -> Array:
    """The state's active constraints applied to the commanded pose ``x`` (Algorithm 2)."""
    out = x
    for d in state.get("active_constraints") or ():
        out = constraint_from_json(d).apply(out, ctx)
    return out


# --- mappings, transitions, boundaries -------------------------------------------------------


def mapping_arrows(
    state: Mapping[str, Any], ctx: FrameContext, x: Array, n_inputs: int
) -> list[Shape]:
    """One arrow per input DoF and direction it moves: the EE's motion in 1 s at ``u = e_i``."""
    mappings = [mapping_from_json(d) for d in state.get("input_mappings") or ()]
    if not mappings:
        return []
    out = []
    p0 = np.asarray(x[:3, 3], dtype=float)
    for i in range(n_inputs):
        u = np.zeros(n_inputs)
        u[i] = 1.0
        y = x
        for m in mappings:
            y = m.apply(u, y, ctx, 1.0)
        dp = np.asarray(y[:3, 3], dtype=float) - p0
        rot = se3.matrix_to_quat(y[:3, :3] @ x[:3, :3].T)
        angle = 2.0 * math.atan2(float(np.linalg.norm(rot[1:])), abs(float(rot[0])))
        if np.linalg.norm(dp) > 1e-9:
            out.append(
                Shape(
                    f"mapping/u{i}/translation",
                    "arrow",
                    f"u[{i}] = +1: {np.linalg.norm(dp) * 100:.3g} cm/s",
                    {"input": i, "velocity": dp},
                    np.array([p0, p0 + dp]),
                    color=MAPPING_COLOR,
                    opacity=1.0,
                )
            )
        if angle > 1e-9:
            axis = np.sign(float(rot[0]) or 1.0) * rot[1:] / np.linalg.norm(rot[1:])
            out.append(
                Shape(
                    f"mapping/u{i}/rotation",
                    "arrow",
                    f"u[{i}] = +1: {math.degrees(angle):.3g}°/s about this axis",
                    {"input": i, "angular_velocity": axis * angle},
                    np.array([p0, p0 + ROTATION_ARROW * angle * axis]),
                    color=ROTATION_COLOR,
                    opacity=1.0,
                )
            )
    return out


def _distances(when: Any) -> Iterator[Mapping[str, Any]]:
    """Every ``distance`` condition in a (nested) transition condition."""
    if isinstance(when, Mapping):
        for key, value in when.items():
            if key == "distance" and isinstance(value, Mapping):
                yield value
            else:
                yield from _distances(value)
    elif isinstance(when, list):
        for item in when:
            yield from _distances(item)


def _threshold_plane(
    dist: Mapping[str, Any],
    tr: Mapping[str, Any],
    t_index: int,
    k: int,
    ctx: FrameContext,
    x: Array,
) -> list[Shape]:
    """The plane at the threshold of an offset along an axis of ``to``: ``to``'s origin moved
    by the threshold along that axis, the axis its normal."""
    ref, value = dist.get("to"), dist.get("below", dist.get("above"))
    name = dist.get("axis")
    if not isinstance(ref, Mapping) or not isinstance(value, int | float) or name not in AXIS_INDEX:
        return []
    g = ctx.resolve(ref, x)
    normal = _signed_axis(g, name)
    center = np.asarray(g[:3, 3], dtype=float) + float(value) * normal
    op = "below" if "below" in dist else "above"
    label = f"offset from {_ref_name(ref)} along {name} {op} {value * 100:.3g} cm"
    return [
        _threshold_shape(
            (t_index, k),
            tr,
            label,
            {"center": center, "normal": normal},
            square_mesh(center, normal),
            g,
        )
    ]


def _threshold_shape(
    at: tuple[int, int],
    tr: Mapping[str, Any],
    label: str,
    params: dict[str, Any],
    mesh: Shape,
    g: Array,
) -> Shape:
    """The shape of a distance threshold: transition ``at[0]``'s ``at[1]``-th distance."""
    return Shape(
        f"transition/{at[0]}/{at[1]}/distance",
        "threshold",
        f"to {tr.get('to')}: {label}",
        {**params, "to": tr.get("to")},
        mesh.vertices,
        mesh.faces,
        np.array(g, dtype=float),
        THRESHOLD_COLOR,
        0.15,
    )


def threshold_spheres(state: Mapping[str, Any], ctx: FrameContext, x: Array) -> list[Shape]:
    """A sphere for each distance threshold of the state's transitions, around its frame; a
    square (the plane the threshold lies on) for an offset along an axis of ``to``."""
    out = []
    for t_index, tr in enumerate(state.get("transitions") or ()):
        for k, dist in enumerate(_distances(tr.get("when"))):
            if dist.get("measure", "position") != "position":
                continue
            if dist.get("axis"):
                out.extend(_threshold_plane(dist, tr, t_index, k, ctx, x))
                continue
            ref = dist.get("to")
            if not isinstance(ref, Mapping) or ref.get("robot") == "ee":
                ref = dist.get("from")
            radius = dist.get("below", dist.get("above"))
            if not isinstance(ref, Mapping) or not isinstance(radius, int | float):
                continue
            g = ctx.resolve(ref, x)
            center = np.asarray(g[:3, 3], dtype=float)
            op = "below" if "below" in dist else "above"
            label = f"distance to {_ref_name(ref)} {op} {radius * 100:.3g} cm"
            out.append(
                _threshold_shape(
                    (t_index, k),
                    tr,
                    label,
                    {"center": center, "radius": float(radius)},
                    sphere_mesh(center, float(radius)),
                    g,
                )
            )
    return out


def boundary_shapes(
    state: Mapping[str, Any], ctx: FrameContext, defaults: Mapping[str, float]
) -> list[Shape]:
    """The whole-body boundaries of a state (§2.3.2) as a rectangle in the arm base ``W``."""
    wb = (state.get("robot") or {}).get("whole_body")
    if not isinstance(wb, Mapping) or not wb.get("enabled"):
        return []
    b = {k: float(wb.get(k, defaults.get(k, 0.0))) for k in ("x_min", "r_x", "y_min", "y_max")}
    w = ctx.robot.get("arm_base", np.eye(4))
    corners = [
        (b["x_min"], b["y_min"]),
        (b["r_x"], b["y_min"]),
        (b["r_x"], b["y_max"]),
        (b["x_min"], b["y_max"]),
        (b["x_min"], b["y_min"]),
    ]
    pts = np.array([w[:3, :3] @ [cx, cy, 0.0] + w[:3, 3] for cx, cy in corners])
    return [
        Shape(
            "boundary/whole_body",
            "boundary",
            "whole-body boundaries x_min, r_x, y_min, y_max (W)",
            b,
            pts,
            None,
            np.array(w, dtype=float),
            BOUNDARY_COLOR,
            1.0,
        )
    ]


def state_preview(
    state: Mapping[str, Any],
    ctx: FrameContext,
    x: Array,
    *,
    n_inputs: int = 3,
    boundary_defaults: Mapping[str, float] | None = None,
) -> tuple[list[Shape], list[str]]:
    """Every shape of a compiled state, and what could not be drawn (one line each).

    Args:
        state: A compiled state (``states.NAME`` of a compiled FSM).
        ctx: The frames of the step (objects, robot frames).
        x: The EE pose (base frame), for frames and mappings that depend on it.
        n_inputs: The number of input DoFs of the template.
        boundary_defaults: The controller's whole-body boundaries (``platform``).

    Returns:
        ``(shapes, problems)``: a part that fails (a frame the context lacks) is left out and
        named in ``problems`` instead; the rest is drawn.
    """
    shapes: list[Shape] = []
    problems: list[str] = []
    for i, d in enumerate(state.get("active_constraints") or ()):
        try:
            shapes.append(constraint_shape(i, d, ctx.resolve(d["frame"], x)))
        except Exception as exc:  # draw what can be drawn
            problems.append(f"active constraint {i + 1} ({d.get('type')}): {_why_not(exc)}")
    try:
        shapes += mapping_arrows(state, ctx, x, n_inputs)
    except Exception as exc:
        problems.append(f"input mappings: {_why_not(exc)}")
    try:
        shapes += threshold_spheres(state, ctx, x)
    except Exception as exc:
        problems.append(f"transitions: {_why_not(exc)}")
    shapes += boundary_shapes(state, ctx, boundary_defaults or {})
    return shapes, problems


def _why_not(exc: Exception) -> str:
    """What to tell the author about a part that could not be drawn: a frame the preview
    does not know is named; anything else follows from an error the Validation panel lists
    (a value that did not compile is missing from the compiled state)."""
    if isinstance(exc, FrameError):
        return str(exc)
    if isinstance(exc, ValueError | ArithmeticError) and str(exc):
        return f"cannot be drawn here: {exc}"
    return "not drawn until the error the Validation panel lists for it is fixed"


LABEL_GAP = 0.035
"""Closest two labels' anchors may be (m): a line of label text is about 3 cm at arm's length."""


def spread_labels(
    points: Sequence[Array], placed: list[Array] | None = None, gap: float = LABEL_GAP
) -> list[Array]:
    """Where to draw labels anchored at ``points`` (base frame) so that no two, nor any of
    ``placed`` (labels already drawn, extended with these), lie closer than ``gap``: each keeps
    its anchor or steps down by ``gap`` until it is clear (a column under a crowded point)."""
    placed = [] if placed is None else placed
    out = []
    down = np.array([0.0, 0.0, -gap])
    for p in points:
        at = np.asarray(p, dtype=float)
        while any(float(np.linalg.norm(at - q)) < gap - 1e-9 for q in placed):
            at = at + down
        placed.append(at)
        out.append(at)
    return out


def frames_preview(ctx: FrameContext, x: Array) -> list[tuple[str, Array]]:
    """Every named frame of the step: robot frames and each bound object's frames (base)."""
    out: list[tuple[str, Array]] = [(name, np.asarray(p)) for name, p in sorted(ctx.robot.items())]
    for binding in sorted(ctx.objects):
        pose = ctx.object_pose(binding, x)
        out.append((binding, np.asarray(pose)))
        for name, offset in sorted(ctx.frames.get(binding, {}).items()):
            out.append((f"{binding}.{name}", np.asarray(pose @ offset)))
    return out
