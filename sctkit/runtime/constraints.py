"""Active constraints (§2.6.2, Algorithm 2): ``X_im`` is projected onto the permitted poses.

A constraint projects its feature frame ``F`` onto a set expressed in its frame ``G``
(:meth:`ActiveConstraint.project_feature`, one per type) and carries ``X`` along
(:meth:`ActiveConstraint.apply`, shared):

1. ``F = feature(X)``, ``T = F⁻¹ X``, ``G`` = the constraint's frame;
2. ``F' = project(F, G)``;
3. ``X' = F' T``.

:meth:`ActiveConstraint.residual` says how far ``F`` is from the set, in metres with 0.1 m per
radian of orientation error (the maximum of the two), so that one threshold (a template's
``autostart.residual``) serves every type. Positions ``p = G⁻¹ p_F`` are in ``G``. A
projection returns ``F`` itself when ``F`` satisfies the constraint (to 1e-12), so that ``X``
is then returned unchanged, exactly.

Types are built from compiled dicts by :func:`constraint_from_json` through the explicit
registry :data:`CONSTRAINT_BY_TYPE`. See docs/runtime.md for the conventions.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Self

import numpy as np

from sctkit.runtime import se3
from sctkit.runtime.frames import (
    AXIS_INDEX,
    MIN_DISTANCE,
    CompiledError,
    FrameContext,
    build_from_registry,
    reattach,
    residual_between,
    turn_toward,
)
from sctkit.runtime.se3 import Array

__all__ = [
    "CONSTRAINT_BY_TYPE",
    "ActiveConstraint",
    "Arc",
    "Box",
    "Cone",
    "Cylinder",
    "Line",
    "Orientation",
    "Plane",
    "Sphere",
    "apply_all",
    "constraint_from_json",
    "matrix_to_rpy",
]

EPS = 1e-12
"""Slack (m, rad) within which a pose counts as satisfying a constraint and is kept as is."""

NEAR_AXIS = MIN_DISTANCE
"""Closer than this (m) to its axis, a cylinder takes the radial direction from the feature's
x axis, not from the position (whose rounding error would turn the orientation)."""

Vec3 = tuple[float, float, float]
_TAU = 2.0 * math.pi


# --- plain-float helpers (a 3-vector op on numpy costs ~1 µs, on floats ~0.1 µs) -------------


def _frame(g: Array) -> tuple[tuple[Vec3, Vec3, Vec3], Vec3]:
    """The columns (x, y, z axes) and the origin of a pose, as floats."""
    (a, b, c, x), (d, e, h, y), (i, j, k, z), _ = g.tolist()
    return ((a, d, i), (b, e, j), (c, h, k)), (x, y, z)


def _origin(f: Array) -> Vec3:
    """The origin of a pose, as floats (``item``: Python floats, not numpy scalars, whose
    arithmetic costs several times more for the same result)."""
    return f.item(0, 3), f.item(1, 3), f.item(2, 3)


def _dot(u: Vec3, v: Vec3) -> float:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _sub(u: Vec3, v: Vec3) -> Vec3:
    return u[0] - v[0], u[1] - v[1], u[2] - v[2]


def _scaled(u: Vec3, s: float) -> Vec3:
    return u[0] * s, u[1] * s, u[2] * s


def _cross(u: Vec3, v: Vec3) -> Vec3:
    return u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]


def _norm(u: Vec3) -> float:
    return math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])


def _to_base(origin: Vec3, cols: tuple[Vec3, Vec3, Vec3], p: Vec3) -> Vec3:
    """``p_G + R_G p``."""
    x, y, z = cols
    return (
        origin[0] + x[0] * p[0] + y[0] * p[1] + z[0] * p[2],
        origin[1] + x[1] * p[0] + y[1] * p[1] + z[1] * p[2],
        origin[2] + x[2] * p[0] + y[2] * p[1] + z[2] * p[2],
    )


def _moved(f: Array, p: Vec3) -> Array:
    """``f`` with its origin at ``p`` (a new array)."""
    out = f.copy()
    out[:3, 3] = p
    return out


def _same_point(u: Vec3, v: Vec3) -> bool:
    return abs(u[0] - v[0]) <= EPS and abs(u[1] - v[1]) <= EPS and abs(u[2] - v[2]) <= EPS


def _axis(cols: tuple[Vec3, Vec3, Vec3], k: int, sign: float) -> Vec3:
    """The signed axis ``k`` of a frame, in the base frame."""
    return _scaled(cols[k], sign)


def _radial(q: Vec3, a: Vec3) -> Vec3:
    """The unit vector of ``q`` made normal to the unit vector ``a`` (to rounding).

    Gram-Schmidt twice: once loses orthogonality when ``q`` is nearly along ``a``.
    """
    w = _sub(q, _scaled(a, _dot(a, q)))
    w = _scaled(w, 1.0 / _norm(w))
    w = _sub(w, _scaled(a, _dot(a, w)))
    return _scaled(w, 1.0 / _norm(w))


def _clip(v: float, bounds: tuple[float, float] | None) -> float:
    if bounds is None:
        return v
    return min(max(v, bounds[0]), bounds[1])


def matrix_to_rpy(r: Array) -> tuple[float, float, float]:
    """Fixed-axis roll, pitch, yaw of ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (docs/dsl.md, Poses).

    ``yaw = atan2(R₁₀, R₀₀)``, then roll and pitch from ``Rz(−yaw) R = Ry(pitch) Rx(roll)``, so
    that ``rpy_matrix(*matrix_to_rpy(R)) == R`` to rounding even near gimbal lock
    (``pitch = ±π/2``, where the split between roll and yaw is ill-determined: roll makes up
    for whatever yaw is found, 0 at exact lock). ``pitch ∈ [−π/2, π/2]``.
    """
    (m00, m01, m02), (m10, m11, m12), (m20, _m21, _m22) = r[:3, :3].tolist()
    yaw = math.atan2(m10, m00)
    cy, sy = math.cos(yaw), math.sin(yaw)
    pitch = math.atan2(-m20, cy * m00 + sy * m10)
    roll = math.atan2(sy * m02 - cy * m12, cy * m11 - sy * m01)
    return roll, pitch, yaw


# --- the base class ---------------------------------------------------------------------------


def _on_ee(feature: Mapping[str, Any] | None) -> bool:
    """Whether a feature reference is the EE itself (``F = X``, ``T = I``)."""
    return feature is None or (feature.get("robot") == "ee" and len(feature) == 1)


def _axis_field(kind: str, name: str, value: Any) -> tuple[int, float]:
    """(index, sign) of a compiled signed axis name, or a :class:`CompiledError`."""
    try:
        return AXIS_INDEX[value]
    except (KeyError, TypeError):
        raise CompiledError(
            f"{kind} constraint: unknown {name} {value!r}; expected one of {', '.join(AXIS_INDEX)}"
        ) from None


def _range_field(kind: str, value: Any) -> tuple[float, float] | None:
    """A compiled ``range`` ([min, max] or null) as a sorted float pair."""
    if value is None:
        return None
    lo, hi = (float(v) for v in value)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise CompiledError(f"{kind} constraint: range must be [min, max], got {list(value)}")
    return lo, hi


@dataclass(frozen=True, kw_only=True, eq=False)
class ActiveConstraint(abc.ABC):
    """An active constraint: a projection per type, applied at a feature frame (Algorithm 2)."""

    type_name: ClassVar[str]
    """The compiled ``type`` this class implements."""
    keeps_orientation: ClassVar[bool] = True
    """Whether :meth:`project_feature` only ever moves the feature's origin."""

    frame: Mapping[str, Any]
    """The frame ``G`` its geometry is expressed in (a compiled frame reference)."""
    feature: Mapping[str, Any] | None = None
    """The frame it constrains (a compiled frame reference, possibly dynamic); None: ``ee``."""

    _on_ee: bool = field(init=False, repr=False)
    _keeps: bool = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_on_ee", _on_ee(self.feature))
        object.__setattr__(self, "_keeps", self.keeps_orientation)

    @classmethod
    @abc.abstractmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """Build the constraint from its compiled dict (``schemas/compiled_fsm.schema.json``)."""

    @abc.abstractmethod
    def project_feature(self, f: Array, g: Array) -> Array:
        """``project_m`` of §2.6.2: the nearest permitted feature pose.

        Args:
            f: The feature pose ``F`` (base frame).
            g: The constraint frame's pose ``G`` (base frame).

        Returns:
            ``F'``, idempotent (``project(project(F)) == project(F)``); ``f`` itself when it
            already satisfies the constraint.
        """

    @abc.abstractmethod
    def residual_feature(self, f: Array, g: Array) -> float:
        """How far ``F`` is from the permitted set: ``max(‖Δp‖, 0.1 m/rad · Δθ)``, metres.

        Args:
            f: The feature pose ``F`` (base frame).
            g: The constraint frame's pose ``G`` (base frame).

        Returns:
            ``≥ 0``, and 0 when ``F`` satisfies the constraint.
        """

    def apply(self, x: Array, ctx: FrameContext) -> Array:
        """Algorithm 2 (§2.6.2): ``X' = F' F⁻¹ X`` with ``F' = project(F, G)``.

        Args:
            x: The EE pose ``X_im`` (base frame).
            ctx: The frames of the step.

        Returns:
            The constrained EE pose; ``x`` itself when the feature satisfies the constraint.
        """
        f = x if self._on_ee else ctx.feature(self.feature, x)
        f_new = self.project_feature(f, ctx.resolve(self.frame, x))
        if f_new is f:
            return x
        if self._on_ee:
            return f_new
        if self._keeps:
            return _moved(x, _sub(_origin(x), _sub(_origin(f), _origin(f_new))))
        return reattach(f_new, f, x)

    def residual(self, x: Array, ctx: FrameContext) -> float:
        """:meth:`residual_feature` at the feature frame of ``x`` (metres, 0.1 m per radian)."""
        f = x if self._on_ee else ctx.feature(self.feature, x)
        return self.residual_feature(f, ctx.resolve(self.frame, x))


# --- the types --------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True, eq=False)
class Plane(ActiveConstraint):
    """On the plane ``n · p = offset`` of ``G``: ``p' = p − (n · p − offset) n``; R kept."""

    type_name: ClassVar[str] = "plane"

    normal: str
    """The plane's normal, an axis of ``G`` (``x`` ... ``-z``)."""
    offset: float = 0.0
    """Offset along the normal (m)."""

    _k: int = field(init=False, repr=False)
    _sign: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        k, sign = _axis_field("plane", "normal", self.normal)
        object.__setattr__(self, "_k", k)
        object.__setattr__(self, "_sign", sign)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``plane``: ``normal``, ``offset`` (default 0)."""
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            normal=d["normal"],
            offset=float(d.get("offset", 0.0)),
        )

    def _error(self, f: Array, g: Array) -> tuple[float, Vec3]:
        """``e = n · p − offset`` and ``n`` in the base frame."""
        cols, origin = _frame(g)
        n = _axis(cols, self._k, self._sign)
        return _dot(n, _sub(_origin(f), origin)) - self.offset, n

    def project_feature(self, f: Array, g: Array) -> Array:
        """``p' = p − (n · p − offset) n`` in ``G``; the orientation is kept."""
        e, n = self._error(f, g)
        if abs(e) <= EPS:
            return f
        return _moved(f, _sub(_origin(f), _scaled(n, e)))

    def residual_feature(self, f: Array, g: Array) -> float:
        """``|n · p − offset|`` (m)."""
        return abs(self._error(f, g)[0])


@dataclass(frozen=True, kw_only=True, eq=False)
class Line(ActiveConstraint):
    """On the line through ``G`` along ``a``: ``p' = clip(a · p, range) a``; R kept."""

    type_name: ClassVar[str] = "line"

    axis: str
    """The line's direction, an axis of ``G``."""
    range: tuple[float, float] | None = None
    """``[min, max]`` of ``a · p`` (m); None: unbounded."""

    _k: int = field(init=False, repr=False)
    _sign: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        k, sign = _axis_field("line", "axis", self.axis)
        object.__setattr__(self, "_k", k)
        object.__setattr__(self, "_sign", sign)
        object.__setattr__(self, "range", _range_field("line", self.range))

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``line``: ``axis``, ``range`` (null: unbounded)."""
        return cls(frame=d["frame"], feature=d.get("feature"), axis=d["axis"], range=d.get("range"))

    def _target(self, f: Array, g: Array) -> Vec3:
        cols, origin = _frame(g)
        a = _axis(cols, self._k, self._sign)
        s = _clip(_dot(a, _sub(_origin(f), origin)), self.range)
        return origin[0] + s * a[0], origin[1] + s * a[1], origin[2] + s * a[2]

    def project_feature(self, f: Array, g: Array) -> Array:
        """``p' = clip(a · p, range) a`` in ``G``; the orientation is kept."""
        p = self._target(f, g)
        return f if _same_point(p, _origin(f)) else _moved(f, p)

    def residual_feature(self, f: Array, g: Array) -> float:
        """``‖p − p'‖`` (m): the distance to the line (segment)."""
        return _norm(_sub(_origin(f), self._target(f, g)))


@dataclass(frozen=True, kw_only=True, eq=False)
class Cone(ActiveConstraint):
    """Inside the cone with apex ``G``, axis ``a``, half angle ``α``; ``orient``: facing the apex.

    Inside (the angle between ``p`` and ``a`` is at most ``α``): kept. Outside: the nearest
    point of the surface, ``p' = max(0, p · g) g`` with ``g = cos α a + sin α e_r`` the
    surface line in the plane of ``a`` and ``p`` (the apex when behind). With ``orient``, the
    smallest rotation turns the feature's x axis to point at the apex.
    """

    type_name: ClassVar[str] = "cone"

    axis: str
    """The cone opens from the apex along this axis of ``G``."""
    half_angle: float
    """The half opening angle ``α`` (rad), in ``[0, π]``."""
    orient: bool = False
    """Also turn the feature's x axis to point at the apex."""

    _k: int = field(init=False, repr=False)
    _sign: float = field(init=False, repr=False)
    _cos: float = field(init=False, repr=False)
    _sin: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        k, sign = _axis_field("cone", "axis", self.axis)
        if not 0.0 <= self.half_angle <= math.pi:
            raise CompiledError(f"cone constraint: half_angle {self.half_angle!r} not in [0, π]")
        object.__setattr__(self, "_k", k)
        object.__setattr__(self, "_sign", sign)
        object.__setattr__(self, "_cos", math.cos(self.half_angle))
        object.__setattr__(self, "_sin", math.sin(self.half_angle))
        object.__setattr__(self, "_keeps", not self.orient)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``cone``: ``axis``, ``half_angle``, ``orient`` (default false)."""
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            axis=d["axis"],
            half_angle=float(d["half_angle"]),
            orient=bool(d.get("orient", False)),
        )

    def _target(self, f: Array, g: Array) -> Vec3 | None:
        """The projected origin, or None when ``F``'s origin is inside."""
        cols, origin = _frame(g)
        a = _axis(cols, self._k, self._sign)
        rel = _sub(_origin(f), origin)
        h = _dot(a, rel)
        q = _sub(rel, _scaled(a, h))
        r = _norm(q)
        # |p| sin(angle − α) ≤ 0 inside; the sign test misses "straight behind" when α = 0
        if r * self._cos - h * self._sin <= EPS and (h >= -EPS or self._cos < 0.0):
            return None
        # on the axis, behind: any radial direction will do (it matters only for α > π/2)
        e = _radial(q, a) if r > EPS else _axis(cols, (self._k + 1) % 3, 1.0)
        t = h * self._cos + r * self._sin
        if t <= 0.0:
            return origin
        tc, ts = t * self._cos, t * self._sin
        return (
            origin[0] + tc * a[0] + ts * e[0],
            origin[1] + tc * a[1] + ts * e[1],
            origin[2] + tc * a[2] + ts * e[2],
        )

    def project_feature(self, f: Array, g: Array) -> Array:
        """The nearest point of the cone (kept if inside); ``orient``: x turned to the apex."""
        p = self._target(f, g)
        out = f if p is None else _moved(f, p)
        return turn_toward(out, 0, 1.0, g) if self.orient else out

    def residual_feature(self, f: Array, g: Array) -> float:
        """The distance to the cone (m); with ``orient``, ``max`` with 0.1 m/rad · the turn."""
        if self.orient:
            return residual_between(f, self.project_feature(f, g))
        p = self._target(f, g)
        return 0.0 if p is None else _norm(_sub(_origin(f), p))


@dataclass(frozen=True, kw_only=True, eq=False)
class Cylinder(ActiveConstraint):
    """Around the axis ``a`` through ``G``: radius set (if given), height clipped; facing it.

    With ``h = a · p`` and ``e_r`` the radial unit vector, ``p' = clip(h, range) a + ρ' e_r``
    (``ρ' = radius``, or the current radial distance); the orientation is set: x points at the
    axis (``−e_r``), z along ``a``. On the axis, ``e_r`` is taken from the feature's x axis.
    """

    type_name: ClassVar[str] = "cylinder"
    keeps_orientation: ClassVar[bool] = False

    axis: str
    """The cylinder's axis, an axis of ``G``."""
    radius: float | None = None
    """The radius (m); None: free."""
    range: tuple[float, float] | None = None
    """``[min, max]`` of the height ``a · p`` (m); None: unbounded."""

    _k: int = field(init=False, repr=False)
    _sign: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        k, sign = _axis_field("cylinder", "axis", self.axis)
        if self.radius is not None and not self.radius >= 0.0:
            raise CompiledError(f"cylinder constraint: radius {self.radius!r} is negative")
        object.__setattr__(self, "_k", k)
        object.__setattr__(self, "_sign", sign)
        object.__setattr__(self, "range", _range_field("cylinder", self.range))

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``cylinder``: ``axis``, ``radius`` and ``range`` (null: free)."""
        radius = d.get("radius")
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            axis=d["axis"],
            radius=None if radius is None else float(radius),
            range=d.get("range"),
        )

    def project_feature(self, f: Array, g: Array) -> Array:
        """``p' = clip(h) a + ρ' e_r``; ``R' = [−e_r, a × (−e_r), a]``."""
        cols, origin = _frame(g)
        fcols, p = _frame(f)
        a = _axis(cols, self._k, self._sign)
        rel = _sub(p, origin)
        h = _dot(a, rel)
        q = _sub(rel, _scaled(a, h))
        rho = _norm(q)
        if rho >= NEAR_AXIS:
            e = _radial(q, a)
        else:  # on the axis: radially away from where the feature's x points
            fx = fcols[0]
            n = _norm(_sub(fx, _scaled(a, _dot(a, fx))))
            e = _radial(_scaled(fx, -1.0), a) if n > 1e-6 else _axis(cols, (self._k + 1) % 3, 1.0)
        if self.radius is not None:
            q = _scaled(e, self.radius)
        elif rho >= NEAR_AXIS:
            q = _scaled(e, rho)
        height = _clip(h, self.range)
        p_new = (
            origin[0] + height * a[0] + q[0],
            origin[1] + height * a[1] + q[1],
            origin[2] + height * a[2] + q[2],
        )
        x_new = _scaled(e, -1.0)
        y_new = _cross(a, x_new)
        if _same_point(p_new, p) and _same_point(x_new, fcols[0]) and _same_point(a, fcols[2]):
            return f
        return np.array(
            [
                [x_new[0], y_new[0], a[0], p_new[0]],
                [x_new[1], y_new[1], a[1], p_new[1]],
                [x_new[2], y_new[2], a[2], p_new[2]],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )

    def residual_feature(self, f: Array, g: Array) -> float:
        """``max(‖Δp‖, 0.1 m/rad · Δθ)`` to the projection."""
        return residual_between(f, self.project_feature(f, g))


def _wrapped_clip(theta: float, bounds: tuple[float, float] | None) -> tuple[float, float]:
    """``theta`` clipped to an angle interval: the kept or clipped angle and the signed move.

    The interval is ``[lo, hi]`` (taken modulo 2π); outside it, the nearer end (the short way
    round) is taken.
    """
    if bounds is None:
        return theta, 0.0
    lo, hi = bounds
    if hi - lo >= _TAU:
        return theta, 0.0
    t = lo + (theta - lo) % _TAU  # in [lo, lo + 2π)
    if t <= hi + EPS:
        return t, 0.0
    past_hi, before_lo = t - hi, lo + _TAU - t
    return (hi, -past_hi) if past_hi <= before_lo else (lo, before_lo)


@dataclass(frozen=True, kw_only=True, eq=False)
class Arc(ActiveConstraint):
    """On the circle of ``radius`` around ``a`` through ``G``, its angle clipped to ``range``.

    The angle is measured about ``a`` from ``G``'s x axis (from ``G``'s y axis when ``a`` is
    ``±x``). The position goes onto the circle in the plane ⟂ ``a`` through ``G``; the
    orientation turns about ``a`` by the angle the position moved along the arc (only a clip
    moves it along the arc).
    """

    type_name: ClassVar[str] = "arc"
    keeps_orientation: ClassVar[bool] = False

    axis: str
    """The arc's axis (a hinge), an axis of ``G``."""
    radius: float | None = None
    """The circle's radius (m); None: the current radial distance is kept."""
    range: tuple[float, float] | None = None
    """``[from, to]`` of the angle (rad), sorted; None: the whole circle."""

    _k: int = field(init=False, repr=False)
    _sign: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        k, sign = _axis_field("arc", "axis", self.axis)
        if self.radius is not None and not self.radius >= 0.0:
            raise CompiledError(f"arc constraint: radius {self.radius!r} is negative")
        bounds = None if self.range is None else tuple(sorted(float(v) for v in self.range))
        object.__setattr__(self, "_k", k)
        object.__setattr__(self, "_sign", sign)
        object.__setattr__(self, "range", _range_field("arc", bounds))

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``arc``: ``axis``, ``radius``, ``range`` (angles, null: whole circle)."""
        radius = d.get("radius")
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            axis=d["axis"],
            radius=None if radius is None else float(radius),
            range=d.get("range"),
        )

    def project_feature(self, f: Array, g: Array) -> Array:
        """``p' = ρ' (cos θ' e₁ + sin θ' e₂)``, ``θ' = clip(θ)``; ``R' = Rot(a, θ' − θ) R``."""
        cols, origin = _frame(g)
        a = _axis(cols, self._k, self._sign)
        e1 = cols[1] if self._k == 0 else cols[0]
        e2 = _cross(a, e1)
        p = _origin(f)
        rel = _sub(p, origin)
        c1, c2 = _dot(e1, rel), _dot(e2, rel)
        rho = math.hypot(c1, c2)
        if rho > EPS:  # a noisy angle near the axis moves the pose by rho × the noise only
            theta, moved = _wrapped_clip(math.atan2(c2, c1), self.range)
        else:  # at the centre: no angle to move from
            theta, moved = _wrapped_clip(0.0, self.range)[0], 0.0
        radial = rho if self.radius is None else self.radius
        cr, sr = radial * math.cos(theta), radial * math.sin(theta)
        p_new = (
            origin[0] + cr * e1[0] + sr * e2[0],
            origin[1] + cr * e1[1] + sr * e2[1],
            origin[2] + cr * e1[2] + sr * e2[2],
        )
        if abs(moved) * rho <= EPS:  # moved by less than EPS along the arc
            return f if _same_point(p_new, p) else _moved(f, p_new)
        out = _moved(f, p_new)
        out[:3, :3] = se3.axis_angle(np.array(a), moved).dot(f[:3, :3])
        return out

    def residual_feature(self, f: Array, g: Array) -> float:
        """``max(‖Δp‖, 0.1 m/rad · Δθ)`` to the projection."""
        return residual_between(f, self.project_feature(f, g))


@dataclass(frozen=True, kw_only=True, eq=False)
class Box(ActiveConstraint):
    """Inside the box ``[min, max]`` of ``G``: ``p' = clip(p, min, max)``; R kept."""

    type_name: ClassVar[str] = "box"

    min: tuple[float, float, float]
    """The lower corner in ``G`` (m)."""
    max: tuple[float, float, float]
    """The upper corner in ``G`` (m)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        lo = tuple(float(v) for v in self.min)
        hi = tuple(float(v) for v in self.max)
        if len(lo) != 3 or len(hi) != 3 or any(a > b for a, b in zip(lo, hi, strict=True)):
            raise CompiledError(f"box constraint: need min <= max, got {lo} and {hi}")
        object.__setattr__(self, "min", lo)
        object.__setattr__(self, "max", hi)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``box``: ``min``, ``max`` (3 values each)."""
        return cls(frame=d["frame"], feature=d.get("feature"), min=d["min"], max=d["max"])

    def _clipped(self, f: Array, g: Array) -> tuple[Vec3, Vec3, tuple[Vec3, Vec3, Vec3], Vec3]:
        """``p``, ``clip(p)`` (in ``G``), ``G``'s columns and origin."""
        cols, origin = _frame(g)
        rel = _sub(_origin(f), origin)
        p = (_dot(cols[0], rel), _dot(cols[1], rel), _dot(cols[2], rel))
        lo, hi = self.min, self.max
        q = (
            min(max(p[0], lo[0]), hi[0]),
            min(max(p[1], lo[1]), hi[1]),
            min(max(p[2], lo[2]), hi[2]),
        )
        return p, q, cols, origin

    def project_feature(self, f: Array, g: Array) -> Array:
        """``p' = clip(p, min, max)`` in ``G``; the orientation is kept."""
        p, q, cols, origin = self._clipped(f, g)
        return f if _same_point(p, q) else _moved(f, _to_base(origin, cols, q))

    def residual_feature(self, f: Array, g: Array) -> float:
        """``‖p − clip(p)‖`` (m): the distance to the box."""
        p, q, _, _ = self._clipped(f, g)
        return _norm(_sub(p, q))


@dataclass(frozen=True, kw_only=True, eq=False)
class Sphere(ActiveConstraint):
    """Inside (or outside) the sphere of ``radius`` around ``G``: ``p' = r p / ‖p‖``; R kept.

    Outside-type with the feature at the centre: it goes to ``r`` along ``G``'s x.
    """

    type_name: ClassVar[str] = "sphere"

    radius: float
    """The sphere's radius (m)."""
    inside: bool = True
    """Keep the feature inside (true) or outside (false)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.radius >= 0.0:
            raise CompiledError(f"sphere constraint: radius {self.radius!r} is negative")

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``sphere``: ``radius``, ``inside`` (default true)."""
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            radius=float(d["radius"]),
            inside=bool(d.get("inside", True)),
        )

    def _violation(self, f: Array, g: Array) -> tuple[float, Vec3, Vec3]:
        """How far the origin is on the wrong side (m, ≤ 0 when satisfied), ``p``, centre."""
        origin = _origin(g)
        rel = _sub(_origin(f), origin)
        n = _norm(rel)
        return (n - self.radius if self.inside else self.radius - n), rel, origin

    def project_feature(self, f: Array, g: Array) -> Array:
        """``p' = r p / ‖p‖`` when on the wrong side; the orientation is kept."""
        v, rel, origin = self._violation(f, g)
        if v <= EPS:
            return f
        n = _norm(rel)
        if n > EPS:
            d = _scaled(rel, self.radius / n)
        else:
            d = (self.radius * g[0, 0], self.radius * g[1, 0], self.radius * g[2, 0])
        return _moved(f, (origin[0] + d[0], origin[1] + d[1], origin[2] + d[2]))

    def residual_feature(self, f: Array, g: Array) -> float:
        """``max(0, ‖p‖ − r)`` inside, ``max(0, r − ‖p‖)`` outside (m)."""
        return max(0.0, self._violation(f, g)[0])


ROTATIONAL_DOFS = ("rx", "ry", "rz")
"""The rotational DoFs an orientation constraint can lock (roll, pitch, yaw of ``rpy``)."""


@dataclass(frozen=True, kw_only=True, eq=False)
class Orientation(ActiveConstraint):
    """The locked rotational DoFs of ``F`` equal to ``G``'s, within ``tolerance``; p kept.

    With ``(r, p, y) = rpy(R_Gᵀ R_F)`` (fixed axes x-y-z, docs/dsl.md), the locked angles are
    clamped to ``±tolerance`` and ``R' = R_G rpy(r, p, y)``.
    """

    type_name: ClassVar[str] = "orientation"
    keeps_orientation: ClassVar[bool] = False

    lock: tuple[str, ...]
    """The locked DoFs, a subset of ``rx``, ``ry``, ``rz``."""
    tolerance: float = 0.0
    """The allowed deviation of each locked angle (rad)."""

    _locked: tuple[bool, bool, bool] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        lock = tuple(self.lock)
        bad = [d for d in lock if d not in ROTATIONAL_DOFS]
        if bad:
            raise CompiledError(
                f"orientation constraint: unknown DoF {bad[0]!r} in lock; "
                f"expected a subset of {', '.join(ROTATIONAL_DOFS)}"
            )
        if not self.tolerance >= 0.0:
            raise CompiledError(f"orientation constraint: tolerance {self.tolerance!r} < 0")
        object.__setattr__(self, "lock", lock)
        locked = tuple(d in lock for d in ROTATIONAL_DOFS)
        object.__setattr__(self, "_locked", locked)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``orientation``: ``lock``, ``tolerance`` (default 0)."""
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            lock=tuple(d["lock"]),
            tolerance=float(d.get("tolerance", 0.0)),
        )

    def project_feature(self, f: Array, g: Array) -> Array:
        """``R' = R_G rpy(clamp(r), clamp(p), clamp(y))`` for the locked angles; p kept."""
        rg = g[:3, :3]
        angles = matrix_to_rpy(rg.T.dot(f[:3, :3]))
        tol = self.tolerance
        clamped = tuple(
            min(max(v, -tol), tol) if locked and abs(v) > tol + EPS else v
            for v, locked in zip(angles, self._locked, strict=True)
        )
        if clamped == angles:
            return f
        out = f.copy()
        out[:3, :3] = rg.dot(se3.rpy_matrix(*clamped))
        return out

    def residual_feature(self, f: Array, g: Array) -> float:
        """``0.1 m/rad · ∠(R_F, R')``."""
        return residual_between(f, self.project_feature(f, g))


CONSTRAINT_BY_TYPE: dict[str, type[ActiveConstraint]] = {
    cls.type_name: cls for cls in (Plane, Line, Cone, Cylinder, Arc, Box, Sphere, Orientation)
}
"""Compiled ``type`` -> constraint class (explicit: no discovery)."""


def constraint_from_json(d: Mapping[str, Any]) -> ActiveConstraint:
    """The constraint of a compiled dict (``states.*.active_constraints[*]`` of a compiled FSM).

    Raises:
        CompiledError: an unknown ``type``, a missing key or a bad value.
    """
    built: ActiveConstraint = build_from_registry(CONSTRAINT_BY_TYPE, d, "active constraint")
    return built


def apply_all(constraints: Sequence[ActiveConstraint], x: Array, ctx: FrameContext) -> Array:
    """The constraints of a state in order (§2.6.2: "applied iteratively")."""
    for c in constraints:
        x = c.apply(x, ctx)
    return x
