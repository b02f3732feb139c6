"""The layout of the 3D Fitts' law test and its ID: the spec's Fig. 2 table, by hand."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from sctkit.fitts.layout import (
    CENTRE,
    DEFAULT_WIDTH,
    DISTANCES,
    SPEC_TABLE,
    WORKSPACE,
    fitts_layout,
    index_of_difficulty,
    split_by_z,
)


def test_the_default_width_reproduces_the_id_column_of_the_spec_table() -> None:
    for d, id_bits, _ in SPEC_TABLE:
        assert round(index_of_difficulty(d, DEFAULT_WIDTH), 2) == id_bits
        # and the width each row implies, W = D / (2^ID - 1), is 0.06 m to the table's precision
        assert implied_width(d, id_bits) == pytest.approx(DEFAULT_WIDTH, abs=3e-4)


def implied_width(d: float, id_bits: float) -> float:
    return d / (2.0**id_bits - 1.0)


def test_index_of_difficulty_by_hand() -> None:
    # log2(0.16 / 0.06 + 1) = log2(11 / 3); log2(0.24 / 0.06 + 1) = log2(5)
    assert index_of_difficulty(0.16, 0.06) == pytest.approx(math.log(11 / 3) / math.log(2))
    assert index_of_difficulty(0.24, 0.06) == pytest.approx(2.321928094887362)
    assert index_of_difficulty(0.0, 0.06) == 0.0
    for bad in (0.0, -0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match="width"):
            index_of_difficulty(0.16, bad)


def test_32_goals_8_per_distance_each_exactly_its_distance_and_chained() -> None:
    goals = fitts_layout()
    assert len(goals) == 32
    assert [g.index for g in goals] == list(range(32))
    for d in DISTANCES:
        assert sum(g.distance == d for g in goals) == 8
    for g in goals:
        assert math.dist(g.start, g.target) == pytest.approx(g.distance, abs=1e-12)
    for a, b in itertools.pairwise(goals):
        assert b.start == a.target  # each goal starts where the previous one ended
    assert [g.leg for g in goals] == ["out", "back"] * 16
    assert all(g.target == CENTRE for g in goals if g.leg == "back")
    assert goals[0].start == CENTRE
    # the distances take turns
    assert [g.distance for g in goals[:8:2]] == list(DISTANCES)


def test_every_goal_is_in_the_comfortable_workspace() -> None:
    points = np.array([g.target for g in fitts_layout()])
    for axis, (lo, hi) in enumerate(WORKSPACE):
        assert points[:, axis].min() >= lo and points[:, axis].max() <= hi
    arm_base = np.array([0.20, -0.32, 0.70])  # robot/edan.xml
    reach = np.linalg.norm(points - arm_base, axis=1)
    assert reach.max() < 1.15 and reach.min() > 0.6  # ARM_REACH of sctkit.run.scenario


def test_the_z_bins_are_equal_and_each_holds_every_distance() -> None:
    goals = fitts_layout()
    low, high, median = split_by_z(goals)
    assert len(low) == len(high) == 16
    assert max(g.z_motion for g in low) <= median <= min(g.z_motion for g in high)
    assert max(g.z_motion for g in low) < min(g.z_motion for g in high)  # no tie at the median
    for bin_ in (low, high):
        assert {g.distance for g in bin_} == set(DISTANCES)
        assert sum(g.leg == "out" for g in bin_) == 8  # an out-and-back pair stays together
    # the bins differ clearly in the vertical motion they need
    assert np.mean([g.z_motion for g in high]) > 3 * np.mean([g.z_motion for g in low])


def test_split_by_z_breaks_ties_by_position_and_handles_odd_counts() -> None:
    goals = fitts_layout()[:5]
    low, high, _ = split_by_z(goals)
    assert len(low) == 2 and len(high) == 3
    assert split_by_z([])[:2] == ([], [])


def test_layout_rejects_mismatched_directions() -> None:
    with pytest.raises(ValueError, match="one list of directions per distance"):
        fitts_layout(distances=(0.1, 0.2), directions=(((0.0, 0.0),),))
