"""Poses as written (``{xyz, rpy}`` with units) converted to SI position + unit quaternion.

Only what the DSL layer needs, in pure Python so that ``sct validate`` stays light; the
runtime's pose math lives with the runtime.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Quaternion = tuple[float, float, float, float]
"""A unit quaternion ``(w, x, y, z)``, MuJoCo's order."""


def rpy_to_quat(roll: float, pitch: float, yaw: float) -> Quaternion:
    """Fixed-axis X-Y-Z angles to a quaternion: ``q = qz(yaw) qy(pitch) qx(roll)``."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def canonical(q: Sequence[float]) -> Quaternion:
    """``q`` rounded to 12 digits with ``w >= 0``, so compiled output is byte-stable."""
    w, x, y, z = q
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    return (_r(w), _r(x), _r(y), _r(z))


def _r(v: float) -> float:
    out = round(v, 12)
    return 0.0 if out == 0 else out  # no "-0.0" in the output


def round_vec(v: Sequence[float]) -> list[float]:
    """A vector rounded like :func:`canonical` (byte-stable JSON)."""
    return [_r(x) for x in v]
