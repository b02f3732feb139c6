"""The Hudgins features: online (O(1) a sample) equals the direct windowed computation bit for
bit, and both equal an independent implementation written the other way round."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.lib.stride_tricks import sliding_window_view

from sctkit.emg.features import (
    WINDOW,
    OnlineFeatures,
    direct_features,
    remove_bias,
    rest_statistics,
    thresholds_from_rest,
)
from sctkit.emg.signals import Person, SyntheticSource, drive_of


def _signal(n: int = 1200, c: int = 8, seed: int = 0) -> np.ndarray:
    """Bias-removed counts of a synthetic person: rest, then activity of every motion."""
    src = SyntheticSource(Person.synthetic(c, seed), seed)
    drives = np.zeros((n, 7))
    for k in range(7):
        drives[(k + 1) * n // 9 : (k + 2) * n // 9, k] = 0.2 + 0.1 * k
    raw = src.generate(drives)
    return remove_bias(raw, rest_statistics(raw[: n // 9]).bias)


def _independent(x: np.ndarray, eps: np.ndarray, window: int = WINDOW) -> np.ndarray:
    """Hudgins' definitions over every window at once (a strided view), as in the paper:
    ZC where consecutive samples differ in sign by at least eps, SSC where a sample is a strict
    local extremum whose two slopes multiply to at least eps²."""
    c = x.shape[1]
    padded = np.vstack([np.zeros((window - 1, c), np.int64), x])
    w = sliding_window_view(padded, window, axis=0)  # (n, c, window)
    left, mid, right = w[..., :-2], w[..., 1:-1], w[..., 2:]
    e = eps[None, :, None]
    mav = np.abs(w).mean(axis=2)
    wl = np.abs(w[..., 1:] - w[..., :-1]).sum(axis=2)
    sign_change = np.sign(w[..., 1:]) * np.sign(w[..., :-1]) == -1
    zc = (sign_change & (np.abs(w[..., 1:] - w[..., :-1]) >= e)).sum(axis=2)
    peak = (mid > left) & (mid > right)
    trough = (mid < left) & (mid < right)
    ssc = ((peak | trough) & ((mid - left) * (mid - right) >= e * e)).sum(axis=2)
    return np.hstack([mav, wl, zc, ssc]).astype(float)


def test_online_equals_direct_exactly_in_blocks_and_sample_by_sample() -> None:
    x = _signal()
    eps = np.array([1, 2, 3, 4, 5, 6, 7, 8])
    direct = direct_features(x, eps)
    block = OnlineFeatures(8, eps).push(x)
    one = OnlineFeatures(8, eps)
    single = np.array([one.push_one(row) for row in x])
    mixed = OnlineFeatures(8, eps)
    pieces = [mixed.push(x[:1]), mixed.push(x[1:2]), mixed.push(x[2:400])]
    pieces += [mixed.push_one(r)[None] for r in x[400:450]]
    pieces += [mixed.push(x[i : i + 33]) for i in range(450, len(x), 33)]
    np.testing.assert_array_equal(block, direct)
    np.testing.assert_array_equal(single, direct)
    np.testing.assert_array_equal(np.vstack(pieces), direct)


@settings(max_examples=25, deadline=None)
@given(
    data=st.lists(
        st.lists(st.integers(-2048, 2047), min_size=3, max_size=3), min_size=1, max_size=400
    ),
    eps=st.lists(st.integers(1, 50), min_size=3, max_size=3),
    window=st.integers(3, 40),
    split=st.integers(1, 60),
)
def test_online_equals_direct_for_any_counts_window_and_block_size(
    data: list[list[int]], eps: list[int], window: int, split: int
) -> None:
    x = np.array(data, np.int64)
    e = np.array(eps, np.int64)
    f = OnlineFeatures(3, e, window=window)
    online = np.vstack([f.push(x[i : i + split]) for i in range(0, len(x), split)])
    np.testing.assert_array_equal(online, direct_features(x, e, window=window))


def test_both_equal_an_independent_implementation() -> None:
    x = _signal(seed=3)
    eps = thresholds_from_rest(np.full(8, 2.0))
    np.testing.assert_allclose(
        OnlineFeatures(8, eps).push(x), _independent(x, eps), rtol=1e-12, atol=0
    )
    # the integer features are equal outright
    np.testing.assert_array_equal(
        OnlineFeatures(8, eps).push(x)[:, 8:], _independent(x, eps)[:, 8:]
    )


def test_no_drift_over_a_long_stream() -> None:
    """Running sums of integers stay exact: after 200 000 full-scale samples the features are
    those of the last window computed afresh."""
    rng = np.random.default_rng(5)
    x = rng.integers(-2048, 2048, (200_000, 2))
    f = OnlineFeatures(2, np.array([3, 9]))
    out = f.push(x)
    tail = x[-(WINDOW + 5) :]
    np.testing.assert_array_equal(out[-5:], direct_features(tail, np.array([3, 9]))[-5:])


def test_features_of_known_windows() -> None:
    """A square wave of ±10 over a whole window: MAV 10, WL 20 per flip, every flip a zero
    crossing and every inner sample a slope sign change; a threshold above the step hides the
    crossings."""
    x = np.tile([[10], [-10]], (WINDOW, 1))[: 2 * WINDOW]
    f = OnlineFeatures(1, np.array([5])).push(x)[-1]
    assert f.tolist() == [10.0, 20.0 * (WINDOW - 1), WINDOW - 1, WINDOW - 2]
    f = OnlineFeatures(1, np.array([21])).push(x)[-1]
    assert f[2] == 0 and f[3] == 0  # 20-count steps are below ε = 21 (ε² = 441 > 400)
    assert OnlineFeatures(1).push(np.zeros((300, 1), np.int64))[-1].tolist() == [0, 0, 0, 0]


def test_bias_and_thresholds_from_rest() -> None:
    rng = np.random.default_rng(0)
    raw = (37 + rng.normal(0, 4.0, (5000, 2))).round().astype(np.int16)
    stats = rest_statistics(raw)
    assert stats.bias.tolist() == [37, 37]
    assert np.allclose(stats.noise, 4.0, rtol=0.05)
    assert thresholds_from_rest(stats.noise).tolist() == [12, 12]  # 3 σ
    assert thresholds_from_rest(np.array([0.0])).tolist() == [1]
    assert remove_bias(raw, stats.bias).dtype == np.int64


def test_bad_shapes_are_refused() -> None:
    with pytest.raises(ValueError, match="expected shape"):
        OnlineFeatures(3).push(np.zeros((5, 2), np.int64))
    with pytest.raises(ValueError, match="thresholds"):
        OnlineFeatures(3, np.array([1, 2]))


def test_drives_of_a_command() -> None:
    assert drive_of(np.array([0.5, -1.0, 0.0]), 1.0).tolist() == [0.5, 0, 0, 1, 0, 0, 1]
