"""What a Fitts' law test measured: the table per distance, the index of performance, the fit.

For each completed goal ``i`` with index of difficulty ``ID_i = log2(D_i / W + 1)`` and motion
time ``MT_i`` (s; :mod:`sctkit.fitts.trial` says what it spans)::

    IP = (1/n) Σ_i ID_i / MT_i        (bits/s, the mean of the goals' throughputs)

over the goals of a set: all completed goals (``IP overall``), or those of one z bin
(:func:`~sctkit.fitts.layout.split_by_z`, the spec's §1.3). This is the "mean of means"
throughput of ISO 9241-9 taken per goal; the spec's numbers read the same way (its table's
``ID/MT`` are 0.64–0.81 bit/s, its IPs 0.69 and 0.84 bit/s, while the slope of its table,
1.92 s/bit, would give 0.52 bit/s). The linear regression ``MT = a + b ID`` (least squares over
the completed goals) is reported beside it, with its ``r²``, and ``1/b`` is *not* called IP.

Goals that timed out count in ``failed`` and in no mean. A set without a completed goal has
no IP (``None``, ``null`` in JSON).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sctkit.fitts.layout import Goal, split_by_z

__all__ = ["DistanceRow", "FittsSummary", "GoalResult", "Regression", "summarize"]


@dataclass
class GoalResult:
    """What happened at one goal."""

    goal: Goal
    completed: bool
    motion_time: float | None
    """``MT`` (s) of a completed goal, else ``None``."""
    index_of_difficulty: float
    """``ID`` (bits) with the test's width."""
    reason: str = ""
    """Why the goal failed (empty when completed)."""
    path_length: float = 0.0
    """Length of the measured EE path during the goal (m)."""
    path: list[tuple[float, float, float, float]] = field(default_factory=list)
    """``(t, x, y, z)``: the measured EE position (base frame) at each SCT step of the goal."""

    @property
    def throughput(self) -> float | None:
        """``ID / MT`` (bits/s) of a completed goal."""
        if self.motion_time is None or self.motion_time <= 0:
            return None
        return self.index_of_difficulty / self.motion_time

    def row(self) -> dict[str, Any]:
        """The goal as a JSON-ready row."""
        g = self.goal
        return {
            "goal": g.index,
            "leg": g.leg,
            "distance_m": g.distance,
            "id_bits": round(self.index_of_difficulty, 4),
            "z_motion_m": round(g.z_motion, 4),
            "start": [round(v, 4) for v in g.start],
            "target": [round(v, 4) for v in g.target],
            "completed": self.completed,
            "mt_s": None if self.motion_time is None else round(self.motion_time, 3),
            "path_m": round(self.path_length, 4),
            "reason": self.reason,
        }


@dataclass(frozen=True)
class DistanceRow:
    """One row of the table: the goals of one distance."""

    distance: float
    index_of_difficulty: float
    mean_mt: float | None
    """Mean ``MT`` (s) of the completed goals."""
    sd_mt: float | None
    """Sample standard deviation of their ``MT`` (s; ``None`` below two goals)."""
    n: int
    """Completed goals."""
    failed: int
    """Goals that timed out."""

    def row(self) -> dict[str, Any]:
        return {
            "distance_m": self.distance,
            "id_bits": round(self.index_of_difficulty, 4),
            "mt_mean_s": _round(self.mean_mt, 3),
            "mt_sd_s": _round(self.sd_mt, 3),
            "n": self.n,
            "failed": self.failed,
        }


@dataclass(frozen=True)
class Regression:
    """``MT = intercept + slope · ID`` by least squares over the completed goals."""

    intercept: float
    """``a`` (s)."""
    slope: float
    """``b`` (s/bit)."""
    r2: float
    """Coefficient of determination."""

    def row(self) -> dict[str, Any]:
        return {
            "intercept_s": round(self.intercept, 4),
            "slope_s_per_bit": round(self.slope, 4),
            "r2": round(self.r2, 4),
        }


@dataclass(frozen=True)
class FittsSummary:
    """The numbers of one test (the text table and ``--format json`` show these)."""

    width: float
    table: list[DistanceRow]
    ip_overall: float | None
    ip_low_z: float | None
    ip_high_z: float | None
    z_median: float
    """The median z-motion (m) the bins are split at."""
    n_low_z: int
    """Completed goals in the low-z bin (of half the goals)."""
    n_high_z: int
    regression: Regression | None
    """``None`` with fewer than two distinct IDs among the completed goals."""
    completed: int
    goals: int

    def row(self) -> dict[str, Any]:
        return {
            "width_m": self.width,
            "goals": self.goals,
            "completed": self.completed,
            "table": [r.row() for r in self.table],
            "ip_bits_per_s": {
                "overall": _round(self.ip_overall, 4),
                "low_z": _round(self.ip_low_z, 4),
                "high_z": _round(self.ip_high_z, 4),
            },
            "z_median_m": round(self.z_median, 4),
            "z_bins_completed": {"low_z": self.n_low_z, "high_z": self.n_high_z},
            "regression": None if self.regression is None else self.regression.row(),
        }


def _round(v: float | None, digits: int) -> float | None:
    return None if v is None else round(v, digits)


def _ip(results: Sequence[GoalResult]) -> float | None:
    tps = [tp for r in results if (tp := r.throughput) is not None]
    return float(np.mean(tps)) if tps else None


def _regression(results: Sequence[GoalResult]) -> Regression | None:
    done = [r for r in results if r.motion_time is not None]
    ids = np.array([r.index_of_difficulty for r in done])
    mts = np.array([r.motion_time for r in done], dtype=float)
    if len(done) < 2 or np.ptp(ids) <= 1e-12:
        return None
    slope, intercept = np.polyfit(ids, mts, 1)
    residual = mts - (intercept + slope * ids)
    total = float(np.sum((mts - mts.mean()) ** 2))
    r2 = 1.0 - float(np.sum(residual**2)) / total if total > 0 else 1.0
    return Regression(float(intercept), float(slope), r2)


def summarize(results: Sequence[GoalResult], width: float) -> FittsSummary:
    """The table per distance, the IPs (overall and per z bin) and the regression."""
    table = []
    for dist in sorted({r.goal.distance for r in results}):
        rows = [r for r in results if r.goal.distance == dist]
        mts = [r.motion_time for r in rows if r.motion_time is not None]
        table.append(
            DistanceRow(
                distance=dist,
                index_of_difficulty=rows[0].index_of_difficulty,
                mean_mt=float(np.mean(mts)) if mts else None,
                sd_mt=float(np.std(mts, ddof=1)) if len(mts) > 1 else None,
                n=len(mts),
                failed=len(rows) - len(mts),
            )
        )
    by_goal = {r.goal.index: r for r in results}
    low, high, median = split_by_z([r.goal for r in results])
    low_r = [by_goal[g.index] for g in low]
    high_r = [by_goal[g.index] for g in high]
    return FittsSummary(
        width=width,
        table=table,
        ip_overall=_ip(results),
        ip_low_z=_ip(low_r),
        ip_high_z=_ip(high_r),
        z_median=median if math.isfinite(median) else 0.0,
        n_low_z=sum(r.completed for r in low_r),
        n_high_z=sum(r.completed for r in high_r),
        regression=_regression(results),
        completed=sum(r.completed for r in results),
        goals=len(results),
    )
