"""The MuJoCo scene of a world: the robot plus every placed instance, built with ``MjSpec``.

:func:`build_scene` starts from the robot's MJCF (``robot/edan.xml``: its options, defaults,
floor, light, actuators, sensors and keyframe ``home``) and adds one body per instance of the
world state that has a pose, at that world pose, from the object database (resolved objects
in SI units, :func:`sctkit.compile.artefacts.object_json`):

* **geometry**: the object's ``geometry`` primitive standing on the object's origin
  (``docs/dsl.md``): a ``box {size: [x, y, z]}`` (full extents) spans ``z in [0, z]``, centred
  in x and y; a ``cylinder {radius, height}`` spans ``z in [0, height]`` about the z axis; a
  ``sphere {radius}`` touches the origin from above. Meshes are not supported yet: such
  instances are left out and :attr:`Scene.notes` says so.
* **mass and inertia**: ``attributes.mass`` with the solid primitive's inertia, given
  explicitly per body (the robot file compiles with ``inertiafromgeom="false"``, so geoms carry
  no mass).
* **graspables** (``_graspable`` in the lineage: mug, bottle) get a free joint, contacts
  with torsional friction (``condim`` 4), and an inactive weld equality ``grasp/<instance>``
  to the robot's ``hand`` body. The fingers close on the object by contact; once they touch
  it, the simulation (:mod:`sctkit.run.simulation`) activates the weld at the relative pose of
  that moment, so a grasp holds without tuning finger friction against a 1 kHz solver. It is
  the simulation's model of a firm power grasp, not a claim about the real hand's friction.
  While welded, a free object does not collide with the robot (the fingers are locked where
  they closed, :data:`sctkit.run.simulation.HELD_CONTACT_BITS`). An articulated object's moving
  part (the handle is on it) gets the same weld, its contacts with the hand kept.
* **articulated objects** (a ``joint``: drawer, fridge, door) get a static carcass and a moving
  part on a slide (prismatic) or hinge (revolute) joint at ``joint.frame``, along/about its
  ``joint.axis``, limited to ``joint.range``, with ``joint.damping``, ``joint.friction``
  (dry friction: a latch or a seal) and ``joint.stiffness`` (a spring back to ``joint.rest``:
  a push button; the geometry is built at joint position 0), and the handle (a capsule bar
  along the handle frame's y, or its z with ``attributes.handle_axis: z``, on two standoffs;
  none with ``attributes.handle_length: 0``) on the moving part at the ``handle`` frame.
  Which part moves follows from the face the handle is in front of (the *front*):

  - prismatic: the whole box slides; the carcass is a housing of 2 cm plates on the other five
    faces, around the back ``attributes.housing_depth`` of the box (default: all of it; less,
    and the front of the box stands proud of the housing: a push button on its plate);
  - revolute, box no thicker than the leaf (``attributes.thickness``, else 4 cm; the door): the
    whole box swings; the carcass is a frame of 5 cm posts beside it and a lintel above;
  - revolute, thicker box (the fridge): a leaf of that thickness at the front swings (with the
    matching share of the mass); the rest of the box is the carcass.

  Contacts between carcass and moving part are excluded.
* everything else (the table) is static: geoms on a jointless body welded to the world.

Instances without a pose (the hand, part of the robot) are skipped. The robot's chair is put at
``world.T_world_base`` (or ``robot_pose_world``): its body pose in the spec (hence ``qpos0``)
and the base part of keyframe ``home`` (MuJoCo pads the shorter keyframe with the new bodies'
``qpos0``).

Bad input raises :class:`SceneError` before anything is simulated: instances placed inside
each other (their world-placed primitives' axis-aligned boxes overlap by more than
:data:`OVERLAP_TOLERANCE` along every axis; so standing on a top surface or touching a side is
fine), instances further than :data:`MAX_REACH` from the robot, unknown database objects and
unsupported geometry or joint data.

Names in the model: body ``<instance>`` (carcass or the free/static body), body
``<instance>/moving``, joint ``<instance>/free`` or ``<instance>/<joint.frame>``, geoms
``<instance>/geom``, ``<instance>/carcass_<k>``, ``<instance>/leaf``, ``<instance>/handle``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

import mujoco
import numpy as np

from sctkit.errors import SctError
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array
from sctkit.runtime.world_state import WorldState
from sctkit.sim.model import robot_model_path

__all__ = [
    "HAND_BODY",
    "MAX_REACH",
    "OVERLAP_TOLERANCE",
    "ROBOT_BASE_BODY",
    "Scene",
    "SceneError",
    "SceneObject",
    "build_scene",
]

MAX_REACH = 20.0
"""An instance whose origin is further than this from the robot (m) is out of reach."""
OVERLAP_TOLERANCE = 2e-3
"""Two instances overlap when their boxes intersect deeper than this (m) along every axis."""
ROBOT_BASE_BODY = "base"
"""The robot's top body (frame C), carrying the free joint ``floating_base``."""
HAND_BODY = "hand"
"""The robot's hand body: a free instance's grasp weld attaches it there."""

GRASPABLE = "_graspable"
HOUSING_THICKNESS = 0.02
FRAME_WIDTH = 0.05
LEAF_THICKNESS = 0.04
FLOOR_CLEARANCE = 0.01
"""A moving part reaching the floor is trimmed to clear it by this much (m): no friction
against the floor plane."""
HANDLE_LENGTH = 0.12
HANDLE_DIAMETER = 0.012
# Graspables: sliding friction like rubber on ceramic/glass, torsional friction so that a
# two-point grasp holds against rotation (condim 4), a little rolling friction is not needed.
GRASP_CONDIM = 4
GRASP_FRICTION = (1.0, 0.01, 0.0001)

Kind = Literal["static", "free", "articulated"]


class SceneError(SctError):
    """A world the scene cannot be built from (overlaps, out of reach, unknown objects, ...)."""


@dataclass(frozen=True)
class SceneObject:
    """Where an instance of the world lives in the MuJoCo model."""

    instance: str
    """The instance name of the world state."""
    object: str
    """The database object it is an instance of."""
    kind: Kind
    """``static`` (welded), ``free`` (free joint) or ``articulated`` (carcass + moving part)."""
    body: str
    """The instance's body: its origin is the object's origin (the carcass when articulated)."""
    body_id: int
    joint: str | None = None
    """The free joint, or the articulation's slide/hinge; None when static."""
    joint_id: int | None = None
    qpos_adr: int | None = None
    """Start of the joint's ``qpos`` (7 for a free joint, 1 otherwise)."""
    dof_adr: int | None = None
    """Start of the joint's dofs (``qvel``, ``qfrc_applied``)."""
    moving_body: str | None = None
    """The moving part of an articulated object: its origin is the joint frame."""
    moving_body_id: int | None = None
    joint_range: tuple[float, float] | None = None
    """The articulation's range in SI (m or rad)."""
    grasp_weld: int | None = None
    """The weld of a free instance (or an articulated one's moving part) to the robot's hand:
    inactive until a grasp (see the module docstring)."""


@dataclass(frozen=True)
class Scene:
    """A compiled scene: the spec it came from, the model and where each instance is."""

    spec: Any
    """The ``mujoco.MjSpec`` (kept: it can be edited and compiled again, or written out)."""
    model: Any
    """The compiled ``mujoco.MjModel``."""
    objects: Mapping[str, SceneObject]
    """Instance name -> its bodies and joints in the model."""
    T_world_base: Array
    """The robot's initial pose in the world."""
    notes: tuple[str, ...] = field(default=())
    """What was left out and why (an instance with a mesh, ...)."""
    robot_base: str = ROBOT_BASE_BODY

    def object_pose(self, data: Any, instance: str) -> Array:
        """``T_world_obj`` of an instance from ``data`` (after ``mj_forward``/``mj_step``)."""
        b = self.objects[instance].body_id
        return se3.make(data.xpos[b], data.xquat[b])  # make copies the values

    def joint_position(self, data: Any, instance: str) -> float:
        """The articulation's position (m or rad) of an articulated instance."""
        so = self.objects[instance]
        if so.kind != "articulated" or so.qpos_adr is None:
            raise SceneError(f"instance '{instance}' is not articulated")
        return float(data.qpos[so.qpos_adr])

    def make_data(self, keyframe: str | None = None) -> Any:
        """A fresh ``MjData`` after ``mj_forward``.

        Args:
            keyframe: A keyframe of the model (``"home"``: the arm ready in front of the chair);
                None for ``qpos0``: the robot at its base pose with every joint at zero (the arm
                straight up), objects at their world poses, articulations closed.
        """
        data = mujoco.MjData(self.model)
        if keyframe is not None:
            key = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, keyframe)
            if key < 0:
                raise SceneError(f"the scene has no keyframe '{keyframe}'")
            mujoco.mj_resetDataKeyframe(self.model, data, key)
        mujoco.mj_forward(self.model, data)
        return data


# --- geometry ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Prim:
    """A primitive in some frame: MuJoCo type, MuJoCo size, pose of its centre."""

    type: str  # "box" | "cylinder" | "sphere" | "capsule"
    size: tuple[float, ...]
    T: Array  # centre pose in the frame it is expressed in

    def half_extents(self) -> Array:
        """Half extents of its local bounding box."""
        if self.type == "box":
            return np.array(self.size[:3])
        if self.type == "sphere":
            return np.full(3, self.size[0])
        r, h = self.size[0], self.size[1]
        return np.array([r, r, h + (r if self.type == "capsule" else 0.0)])

    def aabb(self, T_world_frame: Array) -> tuple[Array, Array]:
        t = T_world_frame @ self.T
        half = np.abs(t[:3, :3]) @ self.half_extents()
        return t[:3, 3] - half, t[:3, 3] + half


def _trans(xyz: Sequence[float] | Array) -> Array:
    return se3.make(xyz)


def _primitive(geometry: Mapping[str, Any]) -> _Prim:
    """The object's geometry as a primitive standing on the object's origin."""
    kind = geometry.get("type")
    if kind == "box":
        sx, sy, sz = (float(v) for v in geometry["size"])
        return _Prim("box", (sx / 2, sy / 2, sz / 2), _trans([0, 0, sz / 2]))
    if kind == "cylinder":
        r, h = float(geometry["radius"]), float(geometry["height"])
        return _Prim("cylinder", (r, h / 2), _trans([0, 0, h / 2]))
    if kind == "sphere":
        r = float(geometry["radius"])
        return _Prim("sphere", (r,), _trans([0, 0, r]))
    raise SceneError(f"geometry type '{kind}' is not supported (box, cylinder, sphere)")


def _inertia(p: _Prim, mass: float) -> Array:
    """Principal moments of the solid primitive about its centre, in its axes."""
    if p.type == "box":
        a, b, c = (2 * s for s in p.size[:3])
        box: Array = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
        return box
    if p.type == "cylinder":
        r, h = p.size[0], 2 * p.size[1]
        i = mass * (3 * r * r + h * h) / 12
        return np.array([i, i, mass * r * r / 2])
    r = p.size[0]
    return np.full(3, 0.4 * mass * r * r)


_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
}

_COLORS = {
    "red": (0.8, 0.1, 0.1, 1),
    "white": (0.92, 0.92, 0.92, 1),
    "clear": (0.7, 0.85, 0.95, 0.5),
    "beige": (0.87, 0.8, 0.65, 1),
    "oak": (0.65, 0.5, 0.3, 1),
    "black": (0.1, 0.1, 0.1, 1),
    "blue": (0.15, 0.3, 0.8, 1),
}


def _pose_of(t: Array) -> tuple[list[float], list[float]]:
    return [float(v) for v in t[:3, 3]], [float(v) for v in se3.matrix_to_quat(t[:3, :3])]


def _add_geom(body: Any, name: str, p: _Prim, rgba: Sequence[float], **attrs: Any) -> Any:
    pos, quat = _pose_of(p.T)
    size = [*p.size, 0.0, 0.0][:3]
    return body.add_geom(
        name=name, type=_GEOM_TYPES[p.type], size=size, pos=pos, quat=quat, rgba=list(rgba), **attrs
    )


PERSON_PREFIX = "person/"
"""The person's geoms are named ``person/<segment>`` (``robot/boundaries.yaml``)."""

PERSON_CONTACT_BITS = (8, 2)
"""``(contype, conaffinity)`` of the person's geoms: they meet the robot's (contype 2), and
neither the world's (1, 1) nor a held object's (4, 1): the cup at the lips is no contact."""

PERSON_RGBA = (0.85, 0.68, 0.55, 1.0)


def _within(body: Any, roots: set[str]) -> bool:
    """Whether a spec body is one of ``roots`` or below one."""
    while body is not None and body.name:
        if body.name in roots:
            return True
        body = body.parent
    return False


def _add_person(spec: Any, base: Any, segments: Sequence[Any], parts: set[str]) -> None:
    """The seated person's segments (spheres and capsules in the chair frame) as geoms of the
    chair's body: massless (the chair's inertial is explicit), moving with it. They touch the
    robot's parts (the robot file's ``parts``: the arm and the hand), not the chair it sits in
    (its wheels and casters are excluded). Each segment has a contact sensor per outermost
    part, ``person/<segment>@<body>``: ``found`` and ``dist`` of its deepest contact with it,
    every step."""
    found = 1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND)
    dist = 1 << int(mujoco.mjtConDataField.mjCONDATA_DIST)
    chair = [b for b in spec.bodies if b is not base and _within(b, {base.name})]
    roots = sorted(b.name for b in chair if b.name in parts and not _within(b.parent, parts)) or [
        base.name
    ]
    if parts:
        for b in chair:
            if not _within(b, parts):
                spec.add_exclude(bodyname1=base.name, bodyname2=b.name)
    for seg in segments:
        attrs: dict[str, Any] = {
            "name": PERSON_PREFIX + seg.name,
            "contype": PERSON_CONTACT_BITS[0],
            "conaffinity": PERSON_CONTACT_BITS[1],
            "rgba": list(PERSON_RGBA),
            "group": 1,
            "mass": 0.0,
        }
        if hasattr(seg, "start"):  # a capsule
            fromto = [*map(float, seg.start), *map(float, seg.end)]
            base.add_geom(
                type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[seg.radius, 0, 0], fromto=fromto, **attrs
            )
        else:
            base.add_geom(
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[seg.radius, 0, 0],
                pos=[float(v) for v in seg.center],
                **attrs,
            )
        for root in roots:
            sensor = spec.add_sensor(
                name=f"{PERSON_PREFIX}{seg.name}@{root}",
                type=mujoco.mjtSensor.mjSENS_CONTACT,
                objtype=mujoco.mjtObj.mjOBJ_GEOM,
                objname=PERSON_PREFIX + seg.name,
                reftype=mujoco.mjtObj.mjOBJ_XBODY,  # the part's subtree
                refname=root,
            )
            sensor.intprm[0], sensor.intprm[1], sensor.intprm[2] = found | dist, 1, 1  # mindist


def _set_inertial(body: Any, p: _Prim, mass: float) -> None:
    """Explicit inertial of ``body`` from a primitive (expressed in the body frame)."""
    pos, quat = _pose_of(p.T)
    body.mass = mass
    body.ipos = pos
    body.iquat = quat
    body.inertia = [float(v) for v in _inertia(p, mass)]
    body.explicitinertial = True


# --- articulations ----------------------------------------------------------------------


_AXES = {"x": 0, "y": 1, "z": 2}


def _axis_vector(text: str) -> list[float]:
    sign = -1.0 if text.startswith("-") else 1.0
    name = text.lstrip("+-")
    if name not in _AXES:
        raise SceneError(f"joint axis '{text}' is not one of x, y, z")
    v = [0.0, 0.0, 0.0]
    v[_AXES[name]] = sign
    return v


def _front(box: _Prim, point: Array) -> tuple[int, float]:
    """The box face ``point`` is most outside of: (axis, sign)."""
    d = point - box.T[:3, 3]
    excess = np.abs(d) - np.array(box.size[:3])
    a = int(np.argmax(excess))
    return a, 1.0 if d[a] >= 0 else -1.0


def _slab(box: _Prim, axis: int, lo: float, hi: float) -> _Prim:
    """The part of ``box`` between ``lo`` and ``hi`` along ``axis`` (box coordinates)."""
    size = list(box.size[:3])
    size[axis] = (hi - lo) / 2
    centre = np.zeros(3)
    centre[axis] = (hi + lo) / 2
    return _Prim("box", tuple(size), box.T @ _trans(centre))


def _plate(box: _Prim, axis: int, sign: float, thick: float, grow: Sequence[int] = ()) -> _Prim:
    """A plate of thickness ``thick`` outside the face (axis, sign) of ``box``."""
    size = list(box.size[:3])
    centre = np.zeros(3)
    centre[axis] = sign * (size[axis] + thick / 2)
    size[axis] = thick / 2
    for k in grow:
        size[k] += thick
    return _Prim("box", tuple(size), box.T @ _trans(centre))


@dataclass(frozen=True)
class _Articulation:
    carcass: tuple[_Prim, ...]  # in the object frame
    moving: _Prim  # in the object frame
    mass_share: float


def _split(
    box: _Prim,
    joint: Mapping[str, Any],
    front: tuple[int, float],
    attrs: Mapping[str, Any],
    height: float = 0.0,
) -> _Articulation:
    """Carcass and moving part of an articulated box; ``height``: the world height of the
    object's origin (a moving part is trimmed only where it would reach the floor)."""
    a, s = front
    others = [k for k in range(3) if k != a]
    if joint["type"] == "prismatic":
        h = box.size[a]
        depth = float(attrs.get("housing_depth", 2 * h))
        if not 0 < depth <= 2 * h + 1e-9:
            raise SceneError(
                f"attributes.housing_depth must be in (0, {2 * h:g}] m (the box's depth along "
                f"the slide), got {depth:g}"
            )
        # the housing holds the back `depth` of the box: the rest stands proud of it (a button)
        shell = _slab(box, a, -h, -h + depth) if s > 0 else _slab(box, a, h - depth, h)
        plates = tuple(
            _plate(shell, k, sg, HOUSING_THICKNESS)
            for k in range(3)
            for sg in (-1.0, 1.0)
            if (k, sg) != (a, s)
        )
        return _Articulation(plates, _lift(box, height), 1.0)
    if joint["type"] != "revolute":
        raise SceneError(f"joint type '{joint['type']}' is not supported (prismatic, revolute)")
    thick = float(attrs.get("thickness", LEAF_THICKNESS))
    depth = 2 * box.size[a]
    if depth <= thick + 1e-9:
        posts = tuple(
            _plate(box, k, sg, FRAME_WIDTH, grow=[j for j in others if j != k])
            for k in others
            for sg in (-1.0, 1.0)
            if not (k == 2 and sg < 0)  # no sill on the floor
        )
        return _Articulation(posts, _lift(box, height), 1.0)
    h = box.size[a]
    if s > 0:
        leaf, rest = _slab(box, a, h - thick, h), _slab(box, a, -h, h - thick)
    else:
        leaf, rest = _slab(box, a, -h, -h + thick), _slab(box, a, -h + thick, h)
    return _Articulation((rest,), _lift(leaf, height), thick / depth)


def _lift(p: _Prim, height: float = 0.0) -> _Prim:
    """A moving box (axis-aligned in the object frame, whose origin is ``height`` above the
    floor) trimmed to clear the floor. A switch on a wall is not trimmed: its box's bottom is
    at its origin, but the origin is a metre up."""
    bottom = height + p.T[2, 3] - p.size[2]
    if bottom >= FLOOR_CLEARANCE:
        return p
    size = (p.size[0], p.size[1], p.size[2] - (FLOOR_CLEARANCE - bottom) / 2)
    return _Prim("box", size, p.T @ _trans([0, 0, (FLOOR_CLEARANCE - bottom) / 2]))


# --- checks -----------------------------------------------------------------------------


def _check_overlaps(boxes: Mapping[str, tuple[Array, Array]]) -> None:
    names = sorted(boxes)
    bad: list[str] = []
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            (alo, ahi), (blo, bhi) = boxes[a], boxes[b]
            depth = np.minimum(ahi, bhi) - np.maximum(alo, blo)
            if bool(np.all(depth > OVERLAP_TOLERANCE)):
                bad.append(f"{a} and {b} (by {1000 * float(depth.min()):.0f} mm)")
    if bad:
        raise SceneError("objects placed inside each other: " + "; ".join(bad))


def _check_reach(positions: Mapping[str, Array], base: Array) -> None:
    far = {n: float(np.linalg.norm(p - base)) for n, p in positions.items()}
    far = {n: d for n, d in far.items() if d > MAX_REACH}
    if far:
        listed = ", ".join(f"{n} ({d:.1f} m)" for n, d in sorted(far.items()))
        raise SceneError(
            f"objects out of reach of everything (further than {MAX_REACH:g} m from the robot): "
            + listed
        )


def _robot_penetrations(model: Any, owner: Mapping[int, str], key: int | None) -> list[str]:
    """Robot geoms deeper than the tolerance in an instance, at ``qpos0`` or a keyframe."""
    data = mujoco.MjData(model)
    if key is not None:
        mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    robot = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, ROBOT_BASE_BODY))
    worst: dict[tuple[str, str], float] = {}
    for c in data.contact[: data.ncon]:
        b1, b2 = (int(model.geom_bodyid[g]) for g in (c.geom1, c.geom2))
        for rb, ob, rg in ((b1, b2, c.geom1), (b2, b1, c.geom2)):
            if ob in owner and int(model.body_rootid[rb]) == robot and c.dist < -OVERLAP_TOLERANCE:
                body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, rb)
                what = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, rg) or f"{body} geom"
                k = (what, owner[ob])
                worst[k] = max(worst.get(k, 0.0), -float(c.dist))
    return [f"{g} is inside {o} (by {1000 * d:.0f} mm)" for (g, o), d in sorted(worst.items())]


GRASP_SOLREF = (0.004, 1.0)
"""The grasp weld of a free object: time constant 4 ms (twice the 1 kHz step's, MuJoCo's
least for a stable constraint), critically damped. At MuJoCo's default (20 ms) the fingers'
friction ratcheted the held bottle round in the weld while it was drunk from and carried
home: 12 degrees off the grasp, so it was set down leaning and fell over as the hand
opened (measured)."""


def _add_grasp_weld(spec: Any, instance: str, body: str, *, stiff: bool = False) -> None:
    """An inactive weld of ``body`` to the hand: the grasp (see the module docstring);
    ``stiff``: at :data:`GRASP_SOLREF` (a free object's)."""
    weld = spec.add_equality(
        type=mujoco.mjtEq.mjEQ_WELD,
        name=f"grasp/{instance}",
        name1=HAND_BODY,
        name2=body,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        active=False,
    )
    if stiff:
        weld.solref = list(GRASP_SOLREF)


def _equality(model: Any, name: str) -> int | None:
    eq = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name))
    return eq if eq >= 0 else None


# --- assembly ---------------------------------------------------------------------------


@dataclass
class _Placed:
    instance: str
    object: str
    T: Array
    obj: Mapping[str, Any]
    prim: _Prim
    kind: Kind


def _rgba(obj: Mapping[str, Any]) -> tuple[float, ...]:
    color = (obj.get("attributes") or {}).get("color")
    return _COLORS.get(str(color), (0.6, 0.6, 0.6, 1))


def _place(lib: RuntimeLibrary, world: WorldState, notes: list[str]) -> list[_Placed]:
    placed: list[_Placed] = []
    for name, inst in sorted(world.objects.items()):
        if inst.pose is None:
            continue
        obj = lib.objects.get(inst.object)
        if obj is None:
            raise SceneError(f"instance '{name}': unknown object '{inst.object}'")
        geometry = obj.get("geometry")
        if geometry is None:
            notes.append(f"{name}: no geometry in the object database; left out of the scene")
            continue
        if geometry.get("type") == "mesh":
            notes.append(f"{name}: mesh geometry is not supported yet; left out of the scene")
            continue
        prim = _primitive(geometry)
        kind: Kind = (
            "articulated"
            if obj.get("joint") is not None
            else "free"
            if GRASPABLE in (obj.get("lineage") or ())
            else "static"
        )
        if kind == "articulated" and prim.type != "box":
            raise SceneError(f"instance '{name}': an articulated object needs a box geometry")
        placed.append(_Placed(name, inst.object, np.asarray(inst.pose, float), obj, prim, kind))
    return placed


def _mass(p: _Placed) -> float:
    mass = float((p.obj.get("attributes") or {}).get("mass", 0.0))
    if p.kind != "static" and not mass > 0:
        raise SceneError(f"instance '{p.instance}': a moving object needs attributes.mass > 0")
    return mass


def _frame(p: _Placed, name: str) -> Array:
    frames = p.obj.get("frames") or {}
    if name not in frames:
        raise SceneError(f"instance '{p.instance}': no frame '{name}' for its joint or handle")
    return se3.from_json(frames[name])


def _handle_geoms(
    p: _Placed, T_obj_handle: Array, front: tuple[int, float], box: _Prim
) -> list[tuple[str, _Prim]]:
    """The handle bar along the handle frame's y (``handle_axis``: ``z``, along its z), and
    standoffs to the front face (object frame).

    The fingers close in the palm's x-y plane (``robot/edan.xml``): they wrap around a bar
    along z. A bar along y lies in their plane, longer than the gap between thumb and fingers:
    the thumb meets its end and the two fingers pass above and below it at the palm's height,
    so two fingers touch it only with the hand a centimetre or more above or below it.
    """
    attrs = p.obj.get("attributes") or {}
    length = float(attrs.get("handle_length", HANDLE_LENGTH))
    r = float(attrs.get("handle_diameter", HANDLE_DIAMETER)) / 2
    if length <= 0:  # no bar: the moving part is pushed, not grasped (a button)
        return []
    along_z = attrs.get("handle_axis", "y") == "z"
    turn = se3.make([0, 0, 0], [math.sqrt(0.5), -math.sqrt(0.5), 0, 0])  # capsule z onto y
    bar = _Prim("capsule", (r, length / 2), T_obj_handle if along_z else T_obj_handle @ turn)
    axis = np.array([0.0, 0.0, 1.0]) if along_z else np.array([0.0, 1.0, 0.0])
    out = [("handle", bar)]
    a, s = front
    face = float(box.T[a, 3] + s * box.size[a])
    for k, end in enumerate((-1.0, 1.0)):
        tip = (T_obj_handle @ np.append(end * (length / 2 - r) * axis, 1.0))[:3]
        gap = s * (tip[a] - face)
        if gap <= r:
            continue
        mid = tip.copy()
        mid[a] = face + s * gap / 2
        # a capsule along the object axis ``a``: rotate z onto it
        rot = se3.rotation_between(np.array([0.0, 0.0, 1.0]), np.eye(3)[a])
        t = np.eye(4)
        t[:3, :3] = rot
        t[:3, 3] = mid
        out.append((f"handle_post_{k}", _Prim("capsule", (r, gap / 2), t)))
    return out


def _build_articulated(
    spec: Any, body: Any, p: _Placed, rgba: Sequence[float]
) -> tuple[Any, Any, tuple[float, float]]:
    joint = p.obj["joint"]
    attrs = p.obj.get("attributes") or {}
    frames = p.obj.get("frames") or {}
    T_obj_joint = _frame(p, joint["frame"])
    T_obj_handle = _frame(p, "handle") if "handle" in frames else None
    point = (T_obj_handle if T_obj_handle is not None else T_obj_joint)[:3, 3]
    front = _front(p.prim, point)
    art = _split(p.prim, joint, front, attrs, float(p.T[2, 3]))
    for k, prim in enumerate(art.carcass):
        _add_geom(body, f"{p.instance}/carcass_{k}", prim, rgba)

    pos, quat = _pose_of(T_obj_joint)
    moving = body.add_body(name=f"{p.instance}/moving", pos=pos, quat=quat)
    T_joint_obj = se3.inverse(T_obj_joint)
    leaf = _Prim(art.moving.type, art.moving.size, T_joint_obj @ art.moving.T)
    _add_geom(moving, f"{p.instance}/leaf", leaf, rgba)
    _set_inertial(moving, leaf, _mass(p) * art.mass_share)
    if T_obj_handle is not None:
        for gname, prim in _handle_geoms(p, T_obj_handle, front, p.prim):
            local = _Prim(prim.type, prim.size, T_joint_obj @ prim.T)
            _add_geom(moving, f"{p.instance}/{gname}", local, (0.25, 0.25, 0.27, 1))

    lo, hi = (float(v) for v in joint["range"])
    prismatic = joint["type"] == "prismatic"
    scale = 1.0 if prismatic or not spec.compiler.degree else 180.0 / math.pi
    jnt = moving.add_joint(
        name=f"{p.instance}/{joint['frame']}",
        type=mujoco.mjtJoint.mjJNT_SLIDE if prismatic else mujoco.mjtJoint.mjJNT_HINGE,
        axis=_axis_vector(str(joint["axis"])),
        range=[lo * scale, hi * scale],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        damping=float(joint.get("damping", 0.0)),
        frictionloss=float(joint.get("friction", 0.0)),
        # a spring back to `rest` (a push button); qpos0 stays 0, where the geometry is built
        stiffness=float(joint.get("stiffness", 0.0)),
        springref=float(joint.get("rest", 0.0)) * scale,
    )
    spec.add_exclude(bodyname1=p.instance, bodyname2=f"{p.instance}/moving")
    return moving, jnt, (lo, hi)


def build_scene(
    lib: RuntimeLibrary,
    world: WorldState,
    *,
    robot_pose_world: Array | None = None,
    robot_file: Path | None = None,
) -> Scene:
    """The MuJoCo scene of ``world``: the robot at its base pose and every placed instance.

    Args:
        lib: The library (its resolved objects give geometry, mass, frames and joints).
        world: The world state: instances with world poses, ``T_world_base``.
        robot_pose_world: The robot's pose in the world; ``world.T_world_base`` when None.
        robot_file: The robot's MJCF; the bundled ``robot/edan.xml`` when None.

    Returns:
        The spec, the compiled model and where each instance is (see the module docstring).

    Raises:
        SceneError: Instances inside each other, out of reach, unknown, or with data the scene
            cannot build; or MuJoCo refuses the assembled model. One line, naming the objects.
    """
    T_base = np.asarray(world.T_world_base if robot_pose_world is None else robot_pose_world, float)
    if T_base.shape != (4, 4) or not se3.is_rigid(T_base):
        raise SceneError("the robot's pose is not a rigid 4x4 transform")
    notes: list[str] = []
    placed = _place(lib, world, notes)
    _check_reach({p.instance: p.T[:3, 3] for p in placed}, T_base[:3, 3])
    _check_overlaps({p.instance: p.prim.aabb(p.T) for p in placed})

    path = robot_model_path() if robot_file is None else robot_file
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise SceneError(f"{path}: {exc}") from exc
    spec.modelname = f"{spec.modelname}_{world.name}"

    base = spec.body(ROBOT_BASE_BODY)
    if base is None:
        raise SceneError(f"{path}: the robot has no body '{ROBOT_BASE_BODY}'")
    boundaries = getattr(lib, "boundaries", None)  # a library without a boundary file: no one
    if boundaries is not None:
        from sctkit.control.workspace import boundary_file

        parts = {b for bodies in getattr(lib, "robot_parts", {}).values() for b in bodies}
        _add_person(spec, base, boundary_file(boundaries).person, parts)
    base_pos, base_quat = _pose_of(T_base)
    base.pos = base_pos
    base.quat = base_quat
    for key in spec.keys:
        qpos = list(key.qpos)
        if len(qpos) >= 7:
            qpos[:7] = [*base_pos, *base_quat]
            key.qpos = qpos

    taken = (
        {b.name for b in spec.bodies} | {j.name for j in spec.joints} | {g.name for g in spec.geoms}
    )
    clash = sorted(p.instance for p in placed if p.instance in taken)
    if clash:
        raise SceneError("instance names taken by the robot model: " + ", ".join(clash))

    made: list[tuple[_Placed, Any, Any, Any, tuple[float, float] | None]] = []
    for p in placed:
        rgba = _rgba(p.obj)
        pos, quat = _pose_of(p.T)
        body = spec.worldbody.add_body(name=p.instance, pos=pos, quat=quat)
        moving = jnt = None
        rng: tuple[float, float] | None = None
        if p.kind == "articulated":
            moving, jnt, rng = _build_articulated(spec, body, p, rgba)
            if spec.body(HAND_BODY) is not None:
                _add_grasp_weld(spec, p.instance, moving.name)
        else:
            attrs: dict[str, Any] = {}
            if p.kind == "free":
                attrs = {"condim": GRASP_CONDIM, "friction": list(GRASP_FRICTION)}
            _add_geom(body, f"{p.instance}/geom", p.prim, rgba, **attrs)
            if p.kind == "free":
                _set_inertial(body, p.prim, _mass(p))
                jnt = body.add_freejoint(name=f"{p.instance}/free")
                if spec.body(HAND_BODY) is not None:
                    _add_grasp_weld(spec, p.instance, p.instance, stiff=True)
        made.append((p, body, moving, jnt, rng))

    try:
        model = spec.compile()
    except ValueError as exc:
        raise SceneError(f"MuJoCo refuses the scene of world '{world.name}': {exc}") from exc
    owner = {
        int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b.name)): p.instance
        for p, body, moving, _, _ in made
        for b in (body, moving)
        if b is not None
    }
    inside = _robot_penetrations(model, owner, None)
    if inside:
        raise SceneError("objects placed inside the robot: " + "; ".join(inside))
    for k in range(model.nkey):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_KEY, k) or str(k)
        for hit in _robot_penetrations(model, owner, k):
            notes.append(f"keyframe '{name}': the robot's {hit}")

    objects: dict[str, SceneObject] = {}
    for p, body, moving, jnt, rng in made:
        jid = (
            None
            if jnt is None
            else int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, jnt.name))
        )
        objects[p.instance] = SceneObject(
            instance=p.instance,
            object=p.object,
            kind=p.kind,
            body=body.name,
            body_id=int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body.name)),
            joint=None if jnt is None else jnt.name,
            joint_id=jid,
            qpos_adr=None if jid is None else int(model.jnt_qposadr[jid]),
            dof_adr=None if jid is None else int(model.jnt_dofadr[jid]),
            moving_body=None if moving is None else moving.name,
            moving_body_id=None
            if moving is None
            else int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, moving.name)),
            joint_range=rng,
            grasp_weld=_equality(model, f"grasp/{p.instance}"),
        )
    return Scene(
        spec=spec,
        model=model,
        objects=MappingProxyType(objects),
        T_world_base=T_base,
        notes=tuple(notes),
    )
