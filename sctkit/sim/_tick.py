"""Formulas of one 1 kHz tick, as functions of floats: :mod:`sctkit.sim.runner`'s Python tick
calls them and :mod:`sctkit.sim._fastloop` compiles the same code into its loop."""

from __future__ import annotations

import math
from typing import Any


def synergy_command(velocity: float, measured: float, gain: float, effort: float) -> float:
    """The hand's synergy loop: ``clip(gain (velocity − measured), ±effort)``."""
    return min(effort, max(-effort, gain * (velocity - measured)))


def minimum_jerk(t: float, t0: float, seconds: float) -> float:
    """The minimum-jerk blend ``10 s³ − 15 s⁴ + 6 s⁵`` at ``s = min(1, (t − t0) / seconds)``."""
    s = min(1.0, (t - t0) / seconds)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def energy_tripped(
    energy: float, previous: float, max_energy: float, jump: float, floor: float
) -> tuple[bool, bool]:
    """The guard's energy tests: ``(blown, jumped)``; blown: above ``max_energy`` or not
    finite; jumped: above ``floor`` and ``jump`` times the larger of
    ``previous`` and ``floor``."""
    blown = energy > max_energy or not math.isfinite(energy)
    jumped = energy > floor and energy > jump * max(previous, floor)
    return blown, jumped


PLANE, SPHERE, CAPSULE, CYLINDER = 0, 1, 2, 3
"""Kinds of a workspace zone packed for the compiled loop (:func:`zone_penetration`)."""


def zone_penetration(
    kind: int, g: Any, x: float, y: float, z: float
) -> tuple[float, float, float, float]:
    """A point's depth in a zone (> 0 inside) and the zone's outward normal there, the zone
    packed as ``g``: ``a`` (3), ``b`` (3), radius, half length. A plane: ``a`` a point, ``b``
    the unit normal out of the zone; a sphere: ``a`` the centre; a capsule: its axis from ``a``
    to ``b``; a cylinder: ``a`` the centre, ``b`` the unit axis (half length ``inf``:
    unbounded). What :meth:`sctkit.control.workspace.Boundary.penetration` gives."""
    rx, ry, rz = x - g[0], y - g[1], z - g[2]
    if kind == PLANE:
        return float(-(rx * g[3] + ry * g[4] + rz * g[5])), g[3], g[4], g[5]
    cap, along = math.inf, 0.0
    if kind == CAPSULE:  # from the segment's nearest point
        ax, ay, az = g[3] - g[0], g[4] - g[1], g[5] - g[2]
        length2 = ax * ax + ay * ay + az * az
        s = 0.0
        if length2 >= 1e-24:
            s = min(max((rx * ax + ry * ay + rz * az) / length2, 0.0), 1.0)
        rx, ry, rz = rx - s * ax, ry - s * ay, rz - s * az
    elif kind == CYLINDER:  # radially from the axis, or through the nearer end face
        along = rx * g[3] + ry * g[4] + rz * g[5]
        rx, ry, rz = rx - along * g[3], ry - along * g[4], rz - along * g[5]
        cap = g[7] - abs(along)
    dist = math.sqrt(rx * rx + ry * ry + rz * rz)
    side = g[6] - dist
    if side > cap:
        sign = 1.0 if along >= 0 else -1.0
        return float(cap), sign * g[3], sign * g[4], sign * g[5]
    if dist > 1e-12:
        return float(side), rx / dist, ry / dist, rz / dist
    return float(side), 0.0, 0.0, 1.0  # at the centre or on the axis: any direction pushes out


def watch_contacts(sensordata: Any, adr: Any, state: Any) -> None:
    """After a step: contact sensors' ``found`` and ``dist`` (at ``adr[k]``, ``adr[k] + 1``)
    into ``state[k]``: in contact now, contacts begun (a count), the deepest penetration (m)."""
    for k in range(adr.shape[0]):
        a = adr[k]
        on = sensordata[a] > 0.0
        if on:
            depth = -sensordata[a + 1]
            if depth > state[k, 2]:
                state[k, 2] = depth
            if state[k, 0] == 0.0:
                state[k, 1] += 1.0
        state[k, 0] = 1.0 if on else 0.0
