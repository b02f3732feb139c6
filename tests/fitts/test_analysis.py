"""The table, the index of performance and the regression, against hand computations and an
independent implementation (scipy)."""

from __future__ import annotations

import math

import pytest
from scipy import stats

from sctkit.fitts.analysis import GoalResult, summarize
from sctkit.fitts.layout import DEFAULT_WIDTH, fitts_layout, split_by_z


def _results(mts: list[float | None]) -> list[GoalResult]:
    out = []
    for goal, mt in zip(fitts_layout(), mts, strict=False):
        out.append(
            GoalResult(
                goal,
                mt is not None,
                mt,
                goal.index_of_difficulty(DEFAULT_WIDTH),
                reason="" if mt is not None else "timed out",
            )
        )
    return out


def test_ip_is_the_mean_of_id_over_mt_per_goal() -> None:
    mts: list[float | None] = [1.5 + 0.1 * i for i in range(32)]
    results = _results(mts)
    s = summarize(results, DEFAULT_WIDTH)
    ids = [math.log2(g.distance / 0.06 + 1) for g in fitts_layout()]
    by_hand = sum(i / m for i, m in zip(ids, mts, strict=True) if m) / 32
    assert s.ip_overall == pytest.approx(by_hand)
    low, high, median = split_by_z(fitts_layout())
    for bin_, ip in ((low, s.ip_low_z), (high, s.ip_high_z)):
        want = sum(ids[g.index] / mts[g.index] for g in bin_) / len(bin_)  # type: ignore[operator]
        assert ip == pytest.approx(want)
    assert s.z_median == pytest.approx(median)
    assert s.completed == s.goals == 32 and s.n_low_z == s.n_high_z == 16


def test_table_per_distance_and_failed_goals() -> None:
    mts: list[float | None] = [2.0] * 32
    mts[0] = None  # D 0.16, out
    mts[2] = 3.0  # D 0.24, out
    s = summarize(_results(mts), DEFAULT_WIDTH)
    rows = {r.distance: r for r in s.table}
    assert [r.distance for r in s.table] == [0.16, 0.24, 0.32, 0.4]
    assert rows[0.16].n == 7 and rows[0.16].failed == 1 and rows[0.16].mean_mt == 2.0
    assert rows[0.24].n == 8 and rows[0.24].mean_mt == pytest.approx((3.0 + 7 * 2.0) / 8)
    assert rows[0.16].index_of_difficulty == pytest.approx(math.log2(0.16 / 0.06 + 1))
    assert s.completed == 31
    doc = s.row()
    assert doc["table"][0]["failed"] == 1 and doc["ip_bits_per_s"]["overall"] is not None


def test_regression_matches_scipy() -> None:
    mts: list[float | None] = [
        0.4 + 1.3 * g.index_of_difficulty(0.06) + 0.05 * ((-1) ** g.index) for g in fitts_layout()
    ]
    mts[5] = None
    results = _results(mts)
    reg = summarize(results, DEFAULT_WIDTH).regression
    assert reg is not None
    done = [r for r in results if r.motion_time is not None]
    ref = stats.linregress([r.index_of_difficulty for r in done], [r.motion_time for r in done])
    assert reg.slope == pytest.approx(ref.slope)
    assert reg.intercept == pytest.approx(ref.intercept)
    assert reg.r2 == pytest.approx(ref.rvalue**2)


def test_no_completed_goal_gives_no_ip_and_no_regression() -> None:
    s = summarize(_results([None] * 32), DEFAULT_WIDTH)
    assert s.ip_overall is None and s.ip_low_z is None and s.ip_high_z is None
    assert s.regression is None
    assert all(r.mean_mt is None and r.n == 0 and r.failed == 8 for r in s.table)
    assert s.row()["ip_bits_per_s"] == {"overall": None, "low_z": None, "high_z": None}
