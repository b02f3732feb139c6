"""The goals of the 3D Fitts' law test (spec §1.3, Fig. 2): 32 goals at the table's 4 distances.

**Index of difficulty** (Shannon formulation, MacKenzie's reading of Fitts [1])::

    ID = log2(D / W + 1)   (bits)

with ``D`` the distance from the start to the target's centre and ``W`` the target's width
(the diameter of the target sphere: a goal is reached inside ``W / 2`` of its centre).

**The width.** The spec's Fig. 2 table gives ``D`` and ``ID`` but not ``W``; solving each row
for it, ``W = D / (2^ID − 1)``, gives 0.0602, 0.0601, 0.0601 and 0.0600 m, so the test uses
``W = 0.06`` m (:data:`DEFAULT_WIDTH`), which reproduces the ID column to its two decimals
(1.874, 2.322, 2.663, 2.939 bits; ``tests/fitts`` checks it).

**The layout** (robot base frame C: x forward, y left, z up, origin on the floor under the
chair's centre). The test is *centre-out and back*: from the centre ``c`` (:data:`CENTRE`,
0.79 m ahead of and 0.30 m above the arm's base, on its side of the chair, near the arm's
home pose) the person moves to an outer target at distance ``D`` along a unit direction
``d = (cos φ cos θ, cos φ sin θ, sin φ)`` (azimuth ``θ`` from +x towards +y, elevation ``φ``),
then back to the centre: two goals of distance ``D`` each. Four directions per distance
(:data:`DIRECTIONS`) make 16 out-and-back pairs, 32 goals, 8 per distance.

- *Vertical.* Per distance, two directions need much vertical motion (``|φ|`` of 70°, 55°,
  45°, 35°: the steepest that keep the goal within ±0.25 m of the centre's height) and two
  little (``|φ| ≤ 15°``), so the median split of the z-motion ``|Δz| = D |sin φ|`` puts each
  distance's steep pairs into the *high-z* bin and its flat pairs into the *low-z* bin: both
  bins hold all four distances, and they compare directions, not distances.
- *Depth.* The directions are mostly lateral and vertical, with forward/backward components
  of at most 0.11 m: with the palm kept forward the arm cannot bring the hand much closer to
  the chair than about 0.85 m (asked for 0.75 m ahead at this height, the arm stops 6 cm short)
  nor much beyond 1.1 m at the top and bottom of the box.
- *Where.* The targets lie in the box 0.88–1.10 m ahead, −0.71–0.07 m to the side and
  0.77–1.23 m high (within :data:`WORKSPACE`), 0.77–1.05 m from the arm's base (its reach is
  1.15 m), clear of the chair and of the user's knees and face.

**Order.** Pair ``j`` of distance ``k`` comes at position ``4 j + k``: the distances take
turns (0.16, 0.24, 0.32, 0.40 m, then again), so practice and fatigue spread over all of them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CENTRE",
    "DEFAULT_WIDTH",
    "DIRECTIONS",
    "DISTANCES",
    "SPEC_TABLE",
    "WORKSPACE",
    "Goal",
    "fitts_layout",
    "index_of_difficulty",
    "split_by_z",
]

Array = NDArray[np.float64]

SPEC_TABLE: tuple[tuple[float, float, float], ...] = (
    (0.16, 1.87, 2.52),
    (0.24, 2.32, 2.88),
    (0.32, 2.66, 3.96),
    (0.40, 2.94, 4.57),
)
"""The table of the spec's Fig. 2 (P-C, hybrid interface): ``(D m, ID bits, MT s)``."""

DISTANCES: tuple[float, ...] = tuple(row[0] for row in SPEC_TABLE)
"""The four distances ``D`` of the test (m)."""

DEFAULT_WIDTH = 0.06
"""Target width ``W`` (m) that reproduces the table's ID column (module docstring)."""

CENTRE: tuple[float, float, float] = (0.99, -0.32, 1.00)
"""The centre target ``c`` in the base frame (m): 0.79 m ahead of and 0.30 m above the arm's
base ``(0.20, −0.32, 0.70)``, 6 cm from the palm's home position."""

DIRECTIONS: tuple[tuple[tuple[float, float], ...], ...] = (
    ((60.0, 70.0), (240.0, -70.0), (120.0, -10.0), (300.0, 10.0)),
    ((75.0, 55.0), (255.0, -55.0), (65.0, -15.0), (245.0, 15.0)),
    ((105.0, -45.0), (285.0, 45.0), (110.0, 5.0), (290.0, -5.0)),
    ((80.0, 35.0), (260.0, -35.0), (75.0, 0.0), (255.0, 0.0)),
)
"""Per distance (in the order of :data:`DISTANCES`), the ``(azimuth θ, elevation φ)`` of the
four outward directions (degrees): first the two steep ones, then the two flat ones."""

WORKSPACE: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] = (
    (0.85, 1.12),
    (-0.72, 0.08),
    (0.75, 1.25),
)
"""``(min, max)`` of x, y, z (m, base frame) that every goal lies within."""


@dataclass(frozen=True)
class Goal:
    """One goal of the test: move from ``start`` into the sphere of diameter ``W`` at
    ``target``."""

    index: int
    """Position in the test (0-based)."""
    distance: float
    """``D`` (m): the nominal distance from ``start`` to ``target``."""
    start: tuple[float, float, float]
    """Where the goal starts: the previous goal's target (base frame, m)."""
    target: tuple[float, float, float]
    """The target's centre (base frame, m)."""
    leg: str
    """``out`` (centre to an outer target) or ``back`` (to the centre)."""
    azimuth: float
    """``θ`` of the pair's outward direction (degrees)."""
    elevation: float
    """``φ`` of the pair's outward direction (degrees)."""

    @property
    def z_motion(self) -> float:
        """``|Δz|`` (m): the vertical motion the goal needs."""
        return abs(self.target[2] - self.start[2])

    def index_of_difficulty(self, width: float) -> float:
        """``ID = log2(D / W + 1)`` (bits)."""
        return index_of_difficulty(self.distance, width)


def index_of_difficulty(distance: float, width: float) -> float:
    """``ID = log2(D / W + 1)`` (bits), the Shannon formulation.

    Raises:
        ValueError: A distance that is negative or a width that is not positive (or either
            not finite).
    """
    if not (math.isfinite(distance) and distance >= 0):
        raise ValueError(f"the distance must be a finite number >= 0, got {distance!r}")
    if not (math.isfinite(width) and width > 0):
        raise ValueError(f"the target width must be a positive number, got {width!r}")
    return math.log2(distance / width + 1.0)


def _direction(azimuth: float, elevation: float) -> Array:
    th, ph = math.radians(azimuth), math.radians(elevation)
    return np.array([math.cos(ph) * math.cos(th), math.cos(ph) * math.sin(th), math.sin(ph)])


def _xyz(v: Array) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def fitts_layout(
    centre: Sequence[float] = CENTRE,
    distances: Sequence[float] = DISTANCES,
    directions: Sequence[Sequence[tuple[float, float]]] = DIRECTIONS,
) -> list[Goal]:
    """The goals of the test, in order (module docstring): for each direction slot ``j``, for
    each distance ``k``, the out goal then the back goal.

    Args:
        centre: The centre target (base frame, m).
        distances: ``D`` of each distance (m).
        directions: Per distance, the ``(azimuth, elevation)`` of its outward directions
            (degrees); every distance needs the same number of them.

    Raises:
        ValueError: Distances and direction lists that do not match.
    """
    if len(directions) != len(distances) or len({len(d) for d in directions}) > 1:
        raise ValueError("give one list of directions per distance, all of the same length")
    c = np.asarray(centre, dtype=float)
    goals: list[Goal] = []
    for j in range(len(directions[0]) if directions else 0):
        for k, dist in enumerate(distances):
            az, el = directions[k][j]
            outer = c + dist * _direction(az, el)
            for leg, start, target in (("out", c, outer), ("back", outer, c)):
                goals.append(
                    Goal(
                        index=len(goals),
                        distance=float(dist),
                        start=_xyz(start),
                        target=_xyz(target),
                        leg=leg,
                        azimuth=az,
                        elevation=el,
                    )
                )
    return goals


def split_by_z(goals: Sequence[Goal]) -> tuple[list[Goal], list[Goal], float]:
    """The two equal bins of the spec's §1.3: ``(low z, high z, median |Δz|)``.

    The goals are ranked by their z-motion (ties by their position in the test) and split in
    the middle; the median is the mean of the two middle values (for an odd count, the middle
    goal goes to the high bin).
    """
    ranked = sorted(goals, key=lambda g: (g.z_motion, g.index))
    half = len(ranked) // 2
    if not ranked:
        return [], [], float("nan")
    zs = [g.z_motion for g in ranked]
    median = float(np.median(zs))
    return ranked[:half], ranked[half:], median
