"""Frame references of compiled templates, resolved to poses in the base frame (docs/runtime.md).

A compiled template names frames, not poses: ``{"robot": "mouth"}``, ``{"object": "object",
"frame": "opening"}``, or a dynamic feature frame. :class:`FrameContext` holds what the world
knows at one step (robot frames, object poses, the object frames of the database, the objects
held by the hand) and turns a reference plus the current EE pose ``X`` into a 4×4 pose.

The helpers :func:`reattach` and :func:`residual_between` are the shared steps of Algorithms 1
and 2. Poses returned here may be shared with the context (or be ``X`` itself): treat them as
read-only.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sctkit.errors import SctError
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = [
    "AXIS_INDEX",
    "IDENTITY",
    "MIN_DISTANCE",
    "ORIENTATION_WEIGHT",
    "CompiledError",
    "FrameContext",
    "FrameError",
    "reattach",
    "residual_between",
    "turn_toward",
]

IDENTITY: Array = np.eye(4)
"""The identity pose, read-only (shared: never written to)."""
IDENTITY.setflags(write=False)

ORIENTATION_WEIGHT = 0.1
"""Metres of residual per radian of orientation error (docs/runtime.md, Active constraints)."""

_EPS = 1e-12
"""Below this (unit-vector components) two directions count as the same."""

MIN_DISTANCE = 1e-6
"""Closer than this (m), two points give no direction: rounding would turn frames at random,
so a frame is then not turned (a dynamic feature at its target, a cone feature at the apex)."""

AXIS_INDEX: dict[str, tuple[int, float]] = {
    name: (i, sign)
    for i, axis in enumerate("xyz")
    for name, sign in ((axis, 1.0), (f"-{axis}", -1.0))
}
"""Signed axis name of the DSL (``x`` ... ``-z``) -> (column index, sign)."""


class FrameError(SctError, LookupError):
    """A frame reference that cannot be resolved: an unknown robot frame, binding or frame.

    A :class:`LookupError` too, so that a step that meets one fails like any failed lookup.
    """


class CompiledError(SctError, ValueError):
    """A compiled mapping or constraint the runtime cannot build: unknown type, bad value."""


def build_from_registry(registry: Mapping[str, Any], d: Mapping[str, Any], what: str) -> Any:
    """``registry[d["type"]].from_json(d)``, every failure a :class:`CompiledError`.

    Args:
        registry: Compiled ``type`` -> class with a ``from_json`` class method.
        d: The compiled dict.
        what: What is built, for messages ("input mapping", "active constraint").
    """
    kind = d.get("type")
    cls = registry.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise CompiledError(f"unknown {what} type {kind!r}; known: {', '.join(registry)}")
    try:
        return cls.from_json(d)
    except CompiledError:
        raise
    except (KeyError, TypeError, IndexError, ValueError) as exc:
        raise CompiledError(f"{kind} {what} {dict(d)}: bad or missing key {exc}") from None


def _describe(ref: Mapping[str, Any]) -> str:
    """A frame reference as the DSL spells it (``ee``, ``object.tip``)."""
    if "robot" in ref:
        return str(ref["robot"])
    if "object" in ref:
        frame = ref.get("frame")
        return str(ref["object"]) if frame is None else f"{ref['object']}.{frame}"
    return repr(dict(ref))


def turn_toward(f: Array, k: int, sign: float, target: Array) -> Array:
    """``f`` turned about its origin by the smallest rotation pointing axis ``k`` at ``target``.

    With ``w = sign R_f e_k`` and ``d`` the unit vector from ``f``'s origin to ``target``, the
    rotation is ``I + [v]× + [v]×² / (1 + c)`` with ``v = w × d``, ``c = w · d`` (exact for unit
    vectors; Rodrigues through :func:`se3.rotation_between` when they are nearly opposite).
    """
    (r00, r01, r02, px), (r10, r11, r12, py), (r20, r21, r22, pz), _ = f.tolist()
    dx, dy, dz = target.item(0, 3) - px, target.item(1, 3) - py, target.item(2, 3) - pz
    n = math.sqrt(dx * dx + dy * dy + dz * dz)
    if n < MIN_DISTANCE:
        return f
    dx, dy, dz = dx / n, dy / n, dz / n
    col = ((r00, r10, r20), (r01, r11, r21), (r02, r12, r22))[k]
    wx, wy, wz = sign * col[0], sign * col[1], sign * col[2]
    c = wx * dx + wy * dy + wz * dz
    vx, vy, vz = wy * dz - wz * dy, wz * dx - wx * dz, wx * dy - wy * dx
    if vx * vx + vy * vy + vz * vz < _EPS * _EPS and c > 0:
        return f
    out = f.copy()
    if c > -0.9:
        h = 1.0 / (1.0 + c)
        turn = np.array(
            [
                [1.0 - h * (vy * vy + vz * vz), h * vx * vy - vz, h * vx * vz + vy],
                [h * vx * vy + vz, 1.0 - h * (vx * vx + vz * vz), h * vy * vz - vx],
                [h * vx * vz - vy, h * vy * vz + vx, 1.0 - h * (vx * vx + vy * vy)],
            ]
        )
    else:
        turn = se3.rotation_between(np.array([wx, wy, wz]), np.array([dx, dy, dz]))
    out[:3, :3] = turn.dot(f[:3, :3])
    return out


def reattach(f_new: Array, f: Array, x: Array) -> Array:
    """``X' = F' (F⁻¹ X)``: the pose that keeps ``X``'s pose relative to the moved feature.

    Step 4 of Algorithm 1 and step 7 of Algorithm 2 (§2.6.1–2.6.2), without a matrix inverse:
    ``F⁻¹ X = [R_Fᵀ R_X, R_Fᵀ (p_X − p_F)]`` is the top of ``Fᵀ [R_X, p_X − p_F]``.

    Args:
        f_new: The moved feature pose ``F'`` (base frame).
        f: The feature pose ``F`` before (base frame).
        x: The EE pose ``X`` (base frame).

    Returns:
        A new 4×4 pose.
    """
    y = x.copy()
    y[:3, 3] -= f[:3, 3]
    t = f.T.dot(y)
    t[3] = IDENTITY[3]
    out: Array = f_new.dot(t)
    return out


def residual_between(f: Array, f_new: Array) -> float:
    """How far ``f_new`` is from ``f``: ``max(‖p − p'‖, 0.1 m/rad · ∠(R, R'))`` in metres.

    The residual of docs/runtime.md: one number (metres, 0.1 m per radian) for every type.
    """
    if f_new is f:
        return 0.0
    dp = se3.norm(f_new[:3, 3] - f[:3, 3])
    angle = se3.rotation_angle(f[:3, :3].T.dot(f_new[:3, :3]))
    return max(dp, ORIENTATION_WEIGHT * angle)


@dataclass
class FrameContext:
    """What a step knows about frames: robot frames, objects, their frames, held objects.

    Everything is in the base frame (the wheelchair, ``base``); the EE pose ``X`` is passed to
    each call, since mappings and constraints move it during a step.
    """

    robot: dict[str, Array]
    """Robot frames in the base frame (``base`` -> identity, ``mouth``, ``world`` ...); not ``ee``,
    which is ``X``."""
    objects: dict[str, Array]
    """Binding (``object``, ``target``, ...) -> the object's origin pose in the base frame."""
    frames: dict[str, dict[str, Array]]
    """Binding -> frame name -> the frame's pose in that object's origin frame."""
    held: dict[str, Array] = field(default_factory=dict)
    """Binding -> ``T_ee_obj`` of an object held by the hand (it moves with ``X``)."""
    _memo: dict[int, tuple[Array, Array, Array]] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    def see_frames(self, binding: str, frames: Mapping[str, Array]) -> None:
        """Frames of a bound object seen elsewhere than the database has them (the world
        state's :attr:`~sctkit.runtime.world_state.AnchoredObject.frames`): they stand in for
        the database's of the same name."""
        if frames:
            self.frames[binding] = {**self.frames.get(binding, {}), **frames}

    @contextmanager
    def steady(self) -> Iterator[FrameContext]:
        """Within, :meth:`resolve` keeps the frames of objects not held (``T_base_obj`` times
        the frame's offset: they do not depend on ``X``) and hands out the same array for the
        same pose and offset again: for the many one-step predictions of one SCT step (a
        person's gradient, a scripted user's candidates), between which nothing moves. A pose
        or offset replaced in the meantime is not matched (by identity); one changed in place
        would be: do not write into the context's poses within."""
        saved = self._memo
        self._memo = {}
        try:
            yield self
        finally:
            self._memo = saved

    def object_pose(self, binding: str, x: Array) -> Array:
        """``T_base_obj`` of a bound object: ``X @ held[b]`` if held, else ``objects[b]``.

        Raises:
            FrameError: ``binding`` is neither held nor known.
        """
        held = self.held.get(binding)
        if held is not None:
            moved: Array = x.dot(held)  # ndarray.dot: ~0.6 µs against ~1.6 µs for @
            return moved
        pose = self.objects.get(binding)
        if pose is None:
            known = sorted({*self.objects, *self.held})
            raise FrameError(
                f"unknown object {binding!r}; known objects: {', '.join(known) or '(none)'}"
            )
        return pose

    def resolve(self, ref: Mapping[str, Any], x: Array) -> Array:
        """The pose in the base frame of a compiled frame reference.

        ``{"robot": "ee"}`` is ``x``; ``{"robot": r}`` is ``robot[r]`` (``base`` defaults to the
        identity); ``{"object": b, "frame": f}`` is ``T_base_obj(b) @ frames[b][f]`` (``f``
        None: the origin; a frame missing from :attr:`frames` falls back to the ``pose`` the
        compiler embedded in the reference, if any). A dynamic feature frame is resolved as by
        :meth:`feature`.

        Raises:
            FrameError: the reference names an unknown frame, or is not a frame reference.
        """
        name = ref.get("robot")
        if name is not None:
            if name == "ee":
                return x
            pose = self.robot.get(name)
            if pose is None:
                if name == "base":
                    return IDENTITY
                known = sorted({"ee", "base", *self.robot})
                raise FrameError(
                    f"unknown robot frame {name!r} in {dict(ref)}; known: {', '.join(known)}"
                )
            return pose
        binding = ref.get("object")
        if binding is not None:
            pose = self.object_pose(binding, x)
            frame = ref.get("frame")
            if frame is None:
                return pose
            offset = self.frames.get(binding, {}).get(frame)
            if offset is None:
                compiled = ref.get("pose")
                if compiled is None:
                    known = sorted(self.frames.get(binding, {}))
                    raise FrameError(
                        f"unknown frame {_describe(ref)!r}: {binding!r} has frames "
                        f"{', '.join(known) or '(none)'}"
                    )
                offset = se3.from_json(compiled)
            memo = self._memo
            if memo is None or binding in self.held:  # a held object's frame moves with X
                framed: Array = pose.dot(offset)
                return framed
            key = id(ref)  # the entry keeps pose and offset alive: their ids are not reused
            hit = memo.get(key)
            if hit is not None and hit[0] is pose and hit[1] is offset:
                return hit[2]
            shared: Array = pose.dot(offset)
            shared.flags.writeable = False  # handed out again: nobody may write into it
            memo[key] = (pose, offset, shared)
            return shared
        if ref.get("dynamic"):
            return self._dynamic(ref, x)
        raise FrameError(
            f"not a frame reference: {dict(ref)}; expected {{'robot': ...}} or "
            "{'object': ..., 'frame': ...}"
        )

    def feature(self, ref: Mapping[str, Any] | None, x: Array) -> Array:
        """The feature frame of a mapping or constraint: ``x`` for None, else the resolved ref.

        A dynamic feature ``{"dynamic": true, "frame": r, "point_at": p, "axis": a}`` is the pose
        of ``r`` turned about its origin by the smallest rotation that makes its axis ``a`` point
        at the origin of ``p`` (unchanged when the origins are within :data:`MIN_DISTANCE`).

        Raises:
            FrameError: the reference names an unknown frame.
        """
        if ref is None:
            return x
        return self.resolve(ref, x)

    def _dynamic(self, ref: Mapping[str, Any], x: Array) -> Array:
        """A dynamic feature frame (see :meth:`feature`)."""
        try:
            k, sign = AXIS_INDEX[ref["axis"]]
            frame, point_at = ref["frame"], ref["point_at"]
        except KeyError as exc:
            raise FrameError(
                f"bad dynamic feature frame {dict(ref)}: {exc} (axis one of "
                f"{', '.join(AXIS_INDEX)}; frame and point_at required)"
            ) from None
        return turn_toward(self.resolve(frame, x), k, sign, self.resolve(point_at, x))

    @classmethod
    def for_task(
        cls,
        bindings: Mapping[str, str],
        objects_json: Mapping[str, Any],
        poses_world: Mapping[str, Array],
        t_base_world: Array,
        robot_frames: Mapping[str, Array],
    ) -> FrameContext:
        """The context of one task: its bindings' poses brought into the base frame.

        ``T_base_obj(b) = T_base_world @ poses_world[bindings[b]]``; a binding without a world
        pose (the hand) gets none. ``world`` defaults to ``T_base_world`` and ``base`` to the
        identity among the robot frames; ``ee`` is dropped (it is ``X``).

        Args:
            bindings: Binding (``object``, ``target``, ...) -> instance name.
            objects_json: Instance name -> compiled object (an ``objects.json`` entry, with
                ``frames: {name: {"xyz", "quat"}}``).
            poses_world: Instance name -> pose in the world frame.
            t_base_world: The world frame in the base frame.
            robot_frames: Robot frame name -> pose in the base frame.
        """
        robot = {name: pose for name, pose in robot_frames.items() if name != "ee"}
        robot.setdefault("base", IDENTITY)
        robot.setdefault("world", t_base_world)
        objects: dict[str, Array] = {}
        frames: dict[str, dict[str, Array]] = {}
        for binding, instance in bindings.items():
            pose = poses_world.get(instance)
            if pose is not None:
                objects[binding] = t_base_world.dot(pose)
            compiled = objects_json.get(instance) or {}
            frames[binding] = {
                name: se3.from_json(p) for name, p in (compiled.get("frames") or {}).items()
            }
        return cls(robot=robot, objects=objects, frames=frames)
