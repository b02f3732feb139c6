"""Transition events (§2.6.3): compiled event dicts into small predicates over the readings.

Events are spatial (the distance between two frames crossing a threshold), of force (contact
with a drawer), of sensors (a time-of-flight sensor between the fingers seeing the object), of
the hand's state, the user's trigger, an articulated object's joint, and — seldom — time.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sctkit.runtime import se3
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.se3 import AXES, Array


@dataclass(frozen=True)
class Readings:
    """What the robot senses at one step; missing values are simply absent."""

    force: Array | None = None
    """External force at the EE in the EE frame (N), or None if not measured."""
    sensors: Mapping[str, float] = field(default_factory=dict)
    """Named sensor values in SI units (``tof`` in m, ``hand_closure`` 0..1, ...)."""
    hand: str | None = None
    """The hand's state: ``open``, ``closed``, ``grasped`` or ``empty``."""
    trigger: bool = False
    """The user's trigger signal."""
    joints: Mapping[str, float] = field(default_factory=dict)
    """Joint positions of articulated bound objects, by binding (m or rad)."""
    ee: Array | None = None
    """The measured EE pose in the base frame (4x4), or None if not measured (a state's
    ``max_lead`` then does nothing)."""

    def problems(self) -> list[str]:
        """Non-finite readings (a step holds its pose when there are any)."""
        if not self.sensors and not self.joints and self.force is None and self.ee is None:
            return []  # most rows of a stream: nothing to look at
        out = []
        if self.force is not None and not se3.all_finite(self.force):
            out.append("force reading is not finite")
        out += [
            f"sensor '{k}' reading is not finite"
            for k, v in self.sensors.items()
            if not math.isfinite(v)
        ]
        out += [
            f"joint '{k}' reading is not finite"
            for k, v in self.joints.items()
            if not math.isfinite(v)
        ]
        if self.ee is not None and not se3.all_finite(self.ee):
            out.append("the measured EE pose is not finite")
        return out


@dataclass(frozen=True)
class EventInput:
    """Everything an event may look at."""

    x: Array
    ctx: FrameContext
    readings: Readings
    time_in_state: float


Event = Callable[[EventInput], bool]


def _threshold(spec: Mapping[str, Any]) -> Callable[[float], bool]:
    if "below" in spec:
        below = float(spec["below"])
        return lambda v: v < below
    above = float(spec["above"])
    return lambda v: v > above


def distance(spec: Mapping[str, Any], ctx: FrameContext, x: Array) -> float:
    """The value a compiled ``distance`` event compares with its threshold, for the EE pose
    ``x``: the Euclidean distance of the two frames' origins (``measure: position``), the angle
    between their orientations (``measure: angle``), or, with an ``axis``, the signed offset of
    ``from``'s origin from ``to``'s along that axis of ``to``: ``(p_from − p_to) · R_to a``."""
    a, b = ctx.resolve(spec["from"], x), ctx.resolve(spec["to"], x)
    if spec.get("measure", "position") == "angle":
        return se3.rotation_angle(a[:3, :3].T @ b[:3, :3])
    axis = spec.get("axis")
    if axis:
        return float((a[:3, 3] - b[:3, 3]) @ (b[:3, :3] @ AXES[axis]))
    return se3.norm(a[:3, 3] - b[:3, 3])


def compile_event(spec: Mapping[str, Any]) -> Event:
    """A compiled event dict (``schemas/compiled_fsm.schema.json#/$defs/event``) as a predicate."""
    ((kind, value),) = spec.items()
    if kind == "distance":
        crosses = _threshold(value)

        def dist(e: EventInput) -> bool:
            return crosses(distance(value, e.ctx, e.x))

        return dist
    if kind == "force":
        crosses = _threshold(value)
        axis = AXES[value["axis"]] if value.get("axis") else None

        def force(e: EventInput) -> bool:
            f = e.readings.force
            if f is None:
                return False
            return crosses(float(np.dot(f, axis)) if axis is not None else se3.norm(f))

        return force
    if kind == "sensor":
        crosses = _threshold(value)
        name = value["name"]
        return lambda e: name in e.readings.sensors and crosses(e.readings.sensors[name])
    if kind == "joint":
        crosses = _threshold(value)
        of = value["of"]
        return lambda e: of in e.readings.joints and crosses(e.readings.joints[of])
    if kind == "hand":
        return lambda e: e.readings.hand == value
    if kind == "trigger":
        return lambda e: bool(e.readings.trigger)
    if kind == "timer":
        after = float(value)
        return lambda e: e.time_in_state >= after
    if kind in {"all", "any"}:
        parts = [compile_event(p) for p in value]
        if kind == "all":
            return lambda e: all(p(e) for p in parts)
        return lambda e: any(p(e) for p in parts)
    raise ValueError(f"unknown event kind {kind!r}")
