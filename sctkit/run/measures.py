"""Measures and costs of the simulated person, as a template state's ``user:`` declares them.

A measure is a number the person reads off the pose they see: the commanded (or predicted) EE
pose ``x`` in the base frame, and the frames of the running task (a
:class:`~sctkit.runtime.frames.FrameContext`). A cost is a weighted sum of measures; the
person pushes the inputs the way that lowers it (:class:`sctkit.run.person.IntentModel`). The
vocabulary (``schemas/template.schema.json#/$defs/measure``):

===========  ===================================================================================
measure      value
===========  ===================================================================================
height       the frame's z in the base frame (m)
distance     the distance of two frames' origins (m)
lean         how far a held object's z axis leans from vertical towards a frame (rad), in the
             vertical plane through the horizontal direction from ``from`` (default: the
             object's origin) to ``toward``; negative leaning away
stream_miss  how far from the opening's axis a stream poured from ``from`` would land (m, as
             though it flowed, :func:`sctkit.run.stream.miss`); below the rim, 1 m plus the depth
ring         the distance of ``of`` from the ring ``radius`` around ``around``'s vertical axis
             (on ``of``'s side) and ``above`` above it (m)
spot         the horizontal distance of the bound object from where it stood when last picked up
===========  ===================================================================================

No MuJoCo here: the person's model also runs without the simulation (the tablet view).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from sctkit.run import stream
from sctkit.runtime import se3
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.se3 import Array

__all__ = ["Measure", "cost", "lean", "measure"]

Measure = Callable[[Array, FrameContext], float]
"""A measure of the pose ``x`` (base frame) in a task's frames."""


def lean(z: Array, d: Array) -> float:
    """The angle (rad) of an axis ``z`` from vertical, in the vertical plane through the
    horizontal direction ``d``: positive leaning along ``d``; with no direction (``d`` ~ 0:
    right above or below) the unsigned angle from vertical."""
    n = float(np.hypot(d[0], d[1]))
    if n < 1e-9:
        return math.acos(max(-1.0, min(1.0, float(z[2]))))
    return math.atan2(float(z[:2] @ d) / n, float(z[2]))


def measure(spec: Mapping[str, Any], spots: Mapping[str, Array] | None = None) -> Measure:
    """The measure of a compiled spec (one key: its kind).

    Args:
        spots: Binding -> where the object stood when last picked up (base frame xyz), for
            ``spot``.
    """
    ((kind, v),) = spec.items()
    if kind == "height":
        ref = v

        def height(x: Array, ctx: FrameContext) -> float:
            return float(ctx.resolve(ref, x)[2, 3])

        return height
    if kind == "distance":

        def distance(x: Array, ctx: FrameContext) -> float:
            return se3.norm(ctx.resolve(v["from"], x)[:3, 3] - ctx.resolve(v["to"], x)[:3, 3])

        return distance
    if kind == "lean":
        of, toward, start = v["of"], v["toward"], v.get("from")

        def leaning(x: Array, ctx: FrameContext) -> float:
            pose = ctx.object_pose(of, x)
            p = pose[:3, 3] if start is None else ctx.resolve(start, x)[:3, 3]
            return lean(pose[:3, 2], ctx.resolve(toward, x)[:2, 3] - p[:2])

        return leaning
    if kind == "stream_miss":

        def miss(x: Array, ctx: FrameContext) -> float:
            offset = ctx.resolve(v["from"], x)[:3, 3] - ctx.resolve(v["into"], x)[:3, 3]
            landing = stream.miss(offset)
            return 1.0 - float(offset[2]) if landing is None else landing

        return miss
    if kind == "ring":
        radius, above = float(v["radius"]), float(v["above"])

        def ring(x: Array, ctx: FrameContext) -> float:
            d = ctx.resolve(v["of"], x)[:3, 3] - ctx.resolve(v["around"], x)[:3, 3]
            h = float(np.hypot(d[0], d[1]))
            return float(np.hypot(h - radius, d[2] - above))

        return ring
    if kind == "spot":
        binding = str(v)
        where = (spots or {}).get(binding)

        def spot(x: Array, ctx: FrameContext) -> float:
            if where is None:
                return 0.0
            p = ctx.object_pose(binding, x)[:3, 3]
            return float(np.hypot(*(p[:2] - where[:2])))

        return spot
    raise ValueError(f"unknown measure {kind!r}")  # the schema admits no other


def cost(terms: Sequence[Mapping[str, Any]], spots: Mapping[str, Array] | None = None) -> Measure:
    """The weighted sum of a compiled cost's terms (``{measure, weight}`` each)."""
    parts = [(measure(t["measure"], spots), float(t["weight"])) for t in terms]

    def total(x: Array, ctx: FrameContext) -> float:
        return sum(w * m(x, ctx) for m, w in parts)

    return total
