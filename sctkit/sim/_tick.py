"""Formulas of one 1 kHz tick, as functions of floats: :mod:`sctkit.sim.runner`'s Python tick
calls them and :mod:`sctkit.sim._fastloop` compiles the same code into its loop."""

from __future__ import annotations

import math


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
