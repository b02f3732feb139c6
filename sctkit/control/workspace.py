"""Virtual workspace boundaries, §2.3.3: ``f_Vi = K_Vi (x − x_d,VE) + D_Vi ẋ``, ``τ = Σ Jᵀ f_Vi``.

Planes, spheres, capsules and cylinders mark zones a point of the robot shall not enter (set per
user). For each boundary and each of its points (the EE site ``ee`` and other points of the
arm, e.g. the ``elbow`` site) that penetrates it, ``x_d,VE`` is the projection of the point
``x`` onto the boundary surface and ``n`` the surface normal pointing out of the forbidden zone.
A boundary may keep a point a ``clearance`` outside its shape (the radius of the robot part
around the point, and a margin): the shape grown by it, for every kind, is the depth plus it.

**Sign.** The wrench is the one that *pushes the point out*: with penetration depth
``p = (x_d,VE − x)·n > 0``,

    f_Vi = −K_Vi (x − x_d,VE) − D_Vi (ẋ·n) n = K_Vi p n − D_Vi (ẋ·n) n,

i.e. the spec's ``K_Vi (x − x_d,VE) + D_Vi ẋ`` taken as the spring-damper's *reaction*, so that
``τ_d,VE = Σ J_iᵀ f_Vi`` (``J_i`` the 3×n linear Jacobian of the point) drives the point back.
This is the sign §2.3.4's ``c(f_V, ẋ_d)`` expects: integration stops when ``−f_V·ẋ_d > 0``,
i.e. when the command points into the wall, against ``f_V``. The damping acts along the normal
only and the wrench is unilateral (``f·n ≥ 0``: the boundary pushes, never pulls).
Translational only: no boundary torque.

:attr:`WorkspaceBoundaries.total_force` is the summed boundary force ``f_V = Σ f_Vi`` on the
EE (the velocity integration of §2.3.4 uses it).
"""

from __future__ import annotations

import abc
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sctkit.control.gains import ControllerConfigError, WorkspaceGains

__all__ = [
    "Boundary",
    "BoundaryFile",
    "Capsule",
    "Cylinder",
    "Plane",
    "Sphere",
    "WorkspaceBoundaries",
    "boundary_file",
    "boundary_from_dict",
]

Array = NDArray[np.float64]


def _unit(v: Sequence[float] | Array, what: str) -> Array:
    arr = np.asarray(v, dtype=float)
    norm = float(np.linalg.norm(arr))
    if arr.shape != (3,) or not np.isfinite(norm) or norm < 1e-12:
        raise ControllerConfigError(f"workspace boundary: {what} must be a non-zero 3-vector")
    out: Array = arr / norm
    return out


@dataclass
class Boundary(abc.ABC):
    """A forbidden zone. ``stiffness``/``damping`` ``None`` take :class:`WorkspaceGains`'."""

    name: str = ""
    points: tuple[str, ...] = ("ee",)
    stiffness: float | None = None
    damping: float | None = None
    clearance: Mapping[str, float] = field(default_factory=dict)
    """Per point: how far outside the shape it is kept (m; 0 when not given)."""

    @abc.abstractmethod
    def penetration(self, x: Array) -> tuple[float, Array]:
        """``(p, n)``: depth ``p > 0`` inside the zone (else ``≤ 0``) and the outward normal."""

    def depth(self, x: Array, point: str) -> tuple[float, Array]:
        """:meth:`penetration` of the shape grown by ``point``'s clearance."""
        p, n = self.penetration(x)
        return p + self.clearance.get(point, 0.0), n


@dataclass
class Plane(Boundary):
    """The half-space behind a plane: forbidden where ``(x − point)·normal < 0``."""

    point: Array = field(default_factory=lambda: np.zeros(3))
    normal: Array = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))

    def __post_init__(self) -> None:
        self.point = np.asarray(self.point, dtype=float)
        self.normal = _unit(self.normal, "plane normal")

    def penetration(self, x: Array) -> tuple[float, Array]:
        return float(-(x - self.point) @ self.normal), self.normal


@dataclass
class Sphere(Boundary):
    """The inside of a sphere."""

    center: Array = field(default_factory=lambda: np.zeros(3))
    radius: float = 0.1

    def __post_init__(self) -> None:
        self.center = np.asarray(self.center, dtype=float)

    def penetration(self, x: Array) -> tuple[float, Array]:
        r = x - self.center
        dist = float(np.linalg.norm(r))
        n = r / dist if dist > 1e-12 else np.array([0.0, 0.0, 1.0])
        return self.radius - dist, n


@dataclass
class Capsule(Boundary):
    """The points within ``radius`` of the segment from ``start`` to ``end``."""

    start: Array = field(default_factory=lambda: np.zeros(3))
    end: Array = field(default_factory=lambda: np.array([0.0, 0.0, 0.1]))
    radius: float = 0.05

    def __post_init__(self) -> None:
        self.start = np.asarray(self.start, dtype=float)
        self.end = np.asarray(self.end, dtype=float)

    def closest(self, x: Array) -> Array:
        """The segment's point nearest ``x``."""
        axis = self.end - self.start
        length2 = float(axis @ axis)
        s = 0.0 if length2 < 1e-24 else min(max(float((x - self.start) @ axis) / length2, 0.0), 1.0)
        out: Array = self.start + s * axis
        return out

    def penetration(self, x: Array) -> tuple[float, Array]:
        r = x - self.closest(x)
        dist = float(np.linalg.norm(r))
        n = r / dist if dist > 1e-12 else _perpendicular(_unit(self.end - self.start, "capsule"))
        return self.radius - dist, n


@dataclass
class Cylinder(Boundary):
    """The inside of a cylinder of axis ``axis`` through ``center`` (``half_length`` ∞ if None)."""

    center: Array = field(default_factory=lambda: np.zeros(3))
    axis: Array = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    radius: float = 0.1
    half_length: float | None = None

    def __post_init__(self) -> None:
        self.center = np.asarray(self.center, dtype=float)
        self.axis = _unit(self.axis, "cylinder axis")

    def penetration(self, x: Array) -> tuple[float, Array]:
        r = x - self.center
        along = float(r @ self.axis)
        radial = r - along * self.axis
        dist = float(np.linalg.norm(radial))
        n_side = radial / dist if dist > 1e-12 else _perpendicular(self.axis)
        side = self.radius - dist
        if self.half_length is None:
            return side, n_side
        cap = self.half_length - abs(along)
        if side <= cap:  # the nearest surface is the mantle (or the point is outside)
            return min(side, cap), n_side
        return cap, self.axis * (1.0 if along >= 0 else -1.0)


def _perpendicular(a: Array) -> Array:
    v = np.cross(a, [1.0, 0.0, 0.0])
    if np.linalg.norm(v) < 1e-6:
        v = np.cross(a, [0.0, 1.0, 0.0])
    out: Array = v / np.linalg.norm(v)
    return out


def boundary_from_dict(spec: Mapping[str, Any]) -> Boundary:
    """A boundary from a mapping: ``{type: plane|sphere|cylinder, ...fields}`` (world frame)."""
    spec = dict(spec)
    kind = spec.pop("type", None)
    classes: dict[str, type[Boundary]] = {
        "plane": Plane,
        "sphere": Sphere,
        "capsule": Capsule,
        "cylinder": Cylinder,
    }
    if kind not in classes:
        raise ControllerConfigError(f"workspace boundary: unknown type {kind!r}")
    if "points" in spec:
        spec["points"] = tuple(spec["points"])
    try:
        return classes[kind](**spec)
    except TypeError as exc:
        raise ControllerConfigError(f"workspace boundary {kind}: {exc}") from exc


@dataclass(frozen=True)
class BoundaryFile:
    """A boundary file (``robot/boundaries.yaml``) read, in the chair frame C.

    ``person`` is the seated person's body, segment by segment, as written (the scene builds it);
    ``zones`` are the keep-out zones: every body segment and every other zone of the file, each
    a :class:`Boundary` named after it whose ``clearance`` keeps each robot point its part's
    radius plus the file's margin outside. ``gates`` maps a gate to the zones it opens."""

    zones: tuple[Boundary, ...]
    gates: Mapping[str, tuple[str, ...]]
    person: tuple[Boundary, ...] = ()

    def active(self, open_gates: Sequence[str] = ()) -> list[Boundary]:
        """The zones that act while ``open_gates`` are open."""
        opened = {z for g in open_gates for z in self.gates.get(g, ())}
        return [b for b in self.zones if b.name not in opened]

    def in_frame(self, t: Array, open_gates: Sequence[str] = ()) -> list[Boundary]:
        """The active zones moved by ``t`` (4×4, e.g. ``T_world_C``: where the chair is)."""
        return [moved(b, t) for b in self.active(open_gates)]


def moved(b: Boundary, t: Array) -> Boundary:
    """``b`` moved by the rigid transform ``t`` (4×4)."""
    rot, pos = t[:3, :3], t[:3, 3]
    if isinstance(b, Plane):
        return replace(b, point=rot @ b.point + pos, normal=rot @ b.normal)
    if isinstance(b, Sphere):
        return replace(b, center=rot @ b.center + pos)
    if isinstance(b, Capsule):
        return replace(b, start=rot @ b.start + pos, end=rot @ b.end + pos)
    if isinstance(b, Cylinder):
        return replace(b, center=rot @ b.center + pos, axis=rot @ b.axis)
    raise TypeError(f"unknown boundary {type(b).__name__}")


def boundary_file(data: Mapping[str, Any]) -> BoundaryFile:
    """Read a boundary file (as written, units and all; checked by ``sct validate``)."""
    from sctkit.dsl.units import parse_quantity

    def quantity(v: Any, kind: str) -> float:
        q = parse_quantity(v, kind)
        if q.value is None:
            raise ControllerConfigError(f"workspace boundaries: {q.error}")
        return float(q.value)

    def point(v: Sequence[Any]) -> Array:
        return np.array([quantity(c, "length") for c in v])

    written = data.get("points") or ["ee"]
    radii = (
        {str(k): quantity(v, "length") for k, v in written.items()}
        if isinstance(written, Mapping)
        else {str(k): 0.0 for k in written}
    )
    margin = 0.0 if data.get("margin") is None else quantity(data["margin"], "length")

    def shape(name: str, zone: Mapping[str, Any]) -> Boundary:
        points = tuple(zone.get("points") or radii)
        common: dict[str, Any] = {
            "name": name,
            "points": points,
            "damping": None if zone.get("damping") is None else float(zone["damping"]),
            "stiffness": None,
            "clearance": {p: margin + radii.get(p, 0.0) for p in points},
        }
        if zone.get("stiffness") is not None:
            common["stiffness"] = quantity(zone["stiffness"], "stiffness")
        if "sphere" in zone:
            s = zone["sphere"]
            return Sphere(
                center=point(s["centre"]), radius=quantity(s["radius"], "length"), **common
            )
        if "capsule" in zone:
            c = zone["capsule"]
            return Capsule(
                start=point(c["from"]),
                end=point(c["to"]),
                radius=quantity(c["radius"], "length"),
                **common,
            )
        if "cylinder" in zone:
            c = zone["cylinder"]
            a, b = point(c["from"]), point(c["to"])
            return Cylinder(
                center=(a + b) / 2,
                axis=b - a,
                radius=quantity(c["radius"], "length"),
                half_length=float(np.linalg.norm(b - a)) / 2,
                **common,
            )
        p = zone["plane"]
        return Plane(point=point(p["point"]), normal=p["normal"], **common)

    person = tuple(
        shape(str(n), z) for n, z in ((data.get("person") or {}).get("segments") or {}).items()
    )
    others = tuple(shape(str(n), z) for n, z in (data.get("zones") or {}).items())
    gates = {
        str(g): tuple(spec.get("opens") or ()) for g, spec in (data.get("gates") or {}).items()
    }
    return BoundaryFile(person + others, gates, person)


@dataclass
class Contact:
    """One penetrating point of the last :meth:`WorkspaceBoundaries.torque`."""

    boundary: str
    point: str
    depth: float
    force: Array


class WorkspaceBoundaries:
    """The virtual environment of one user: its boundaries and ``τ_d,VE``."""

    def __init__(self, gains: WorkspaceGains, boundaries: Sequence[Boundary] = ()) -> None:
        self.gains = gains
        self.boundaries: list[Boundary] = list(boundaries)
        self.frame: Array | None = None
        """``T_world_F`` (4×4) of the frame the boundaries are written in (the chair's, which
        moves); ``None``: the world's."""
        self.total_force = np.zeros(3)
        """``f_V = Σ f_Vi`` on the EE point at the last :meth:`torque` (world)."""
        self.contacts: list[Contact] = []
        """Penetrations at the last :meth:`torque`."""
        self.deepest = 0.0
        """The deepest penetration at the last tick (m; 0 when none)."""
        self.worst = 0.0
        """The deepest penetration since a reader last set it to 0 (m)."""

    @property
    def points(self) -> tuple[str, ...]:
        """The robot points any boundary applies to."""
        seen: dict[str, None] = {}
        for b in self.boundaries:
            for p in b.points:
                seen[p] = None
        return tuple(seen)

    def any_penetration(self, positions: Mapping[str, Array]) -> bool:
        """Whether some point penetrates some boundary (depth > 0) at the given positions.

        When none does, :meth:`torque` is exactly zero (each boundary acts only on a
        penetrating point), so the caller may skip it and the points' Jacobians.
        """
        local = {name: self._local(x) for name, x in positions.items()}
        return any(b.depth(local[name], name)[0] > 0 for b in self.boundaries for name in b.points)

    def _local(self, x: Array) -> Array:
        """A world point in the boundaries' frame."""
        t = self.frame
        if t is None:
            return x
        out: Array = t[:3, :3].T @ (x - t[:3, 3])
        return out

    def torque(
        self, states: Mapping[str, tuple[Array, Array, Array]], n: int, ee: str = "ee"
    ) -> Array:
        """``τ_d,VE = Σ J_iᵀ f_Vi`` over the arm joints.

        Args:
            states: For each point name: ``(x, ẋ, J)``, position and linear velocity (world)
                and its 3×n linear Jacobian over the arm joints; the forces are in the world
                (boundaries in :attr:`frame` are met where it is).
            n: Number of arm joints.
            ee: The point whose summed force is :attr:`total_force`.
        """
        tau = np.zeros(n)
        self.total_force = np.zeros(3)
        self.contacts = []
        for b in self.boundaries:
            k = self.gains.stiffness if b.stiffness is None else b.stiffness
            d = self.gains.damping if b.damping is None else b.damping
            for name in b.points:
                x, xd, jac = states[name]
                depth, normal = b.depth(self._local(x), name)
                if depth <= 0:
                    continue
                if self.frame is not None:
                    normal = self.frame[:3, :3] @ normal
                mag = max(k * depth - d * float(xd @ normal), 0.0)
                force = mag * normal
                tau += jac.T @ force
                if name == ee:
                    self.total_force += force
                self.contacts.append(Contact(b.name, name, depth, force))
        self.deepest = max((c.depth for c in self.contacts), default=0.0)
        self.worst = max(self.worst, self.deepest)
        return tau
