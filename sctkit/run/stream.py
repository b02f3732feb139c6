"""The stream poured from a tilted bottle: where it lands, for the pour criterion (the physics'
verdict) and the simulated person (who watches the stream and aims it). No MuJoCo here: the
person's model runs without the simulation too (the tablet GUI, the sEMG source)."""

from __future__ import annotations

import math

from sctkit.runtime.se3 import Array

__all__ = ["GRAVITY", "POUR_SPEED", "miss"]

POUR_SPEED = 0.5
"""Horizontal speed (m/s) of the stream leaving a tilted bottle's tip, towards the opening: the
order of magnitude of a half-litre bottle poured past 90°. The stream lands
``POUR_SPEED √(2 h / g)`` further on, ``h`` the tip's height above the rim."""
GRAVITY = 9.81


def miss(offset: Array) -> float | None:
    """How far (m) from the opening's axis the stream lands, for the tip at ``offset`` (tip
    minus opening, z up) pouring towards the opening; None when the tip is not above the rim.
    The template keeps the tip's x axis (the pouring direction) pointing at the opening."""
    drop = float(offset[2])
    if drop <= 0.0:
        return None
    dist = math.hypot(float(offset[0]), float(offset[1]))
    throw = POUR_SPEED * math.sqrt(2.0 * drop / GRAVITY)  # ballistic: v t, t = √(2h/g)
    return abs(dist - throw)
