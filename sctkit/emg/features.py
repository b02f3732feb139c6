"""Bias removal and the four Hudgins time-domain features, online at 1 kHz (§2.1.1).

The samples are the ADC's 12-bit integer counts. The DC bias ``b_c`` of channel ``c`` is an
integer (the rounded mean of the rest recording), so the bias-removed signal
``x_k = raw_k − b_c`` stays an integer and every running sum below is exact: the online
features equal a direct computation over each window *bit for bit*, however long the stream.

Over the last ``N = 150`` samples ``x_{t−N+1} … x_t`` of one channel (Hudgins et al. 1993):

- mean absolute value ``MAV_t = (1/N) Σ_{k=t−N+1}^{t} |x_k|``;
- waveform length ``WL_t = Σ_{k=t−N+2}^{t} |x_k − x_{k−1}|`` (the N−1 differences inside the
  window);
- zero crossings ``ZC_t = #{k ∈ [t−N+2, t] : x_{k−1}·x_k < 0 and |x_k − x_{k−1}| ≥ ε_c}``;
- slope sign changes ``SSC_t = #{k ∈ [t−N+2, t−1] : (x_k − x_{k−1})(x_k − x_{k+1}) ≥ ε_c²}``
  (a strict local extremum whose two slopes have a product of at least ``ε_c²``).

``ε_c`` is one integer threshold per channel in ADC counts, so that baseline noise makes few
crossings: ``ε_c = max(1, round(3 σ_c))`` with ``σ_c`` the standard deviation of the channel's
bias-removed rest recording (:func:`thresholds_from_rest`); ``ε_c = 1`` before training.

**Online, O(1) per sample.** Each feature is a sliding sum of one per-sample term (``|x_t|``,
``|x_t − x_{t−1}|``, the crossing at ``(t−1, t)``, the extremum at ``t−1`` seen when ``x_t``
arrives). A ring of the last ``N`` cumulative sums (int64) gives each window sum as one
difference ``S_t − S_{t−L}`` (``L`` = N, N−1, N−1, N−2). A block of ``k`` samples is done in
one vectorised pass (:meth:`OnlineFeatures.push`), a single sample in one short one
(:meth:`OnlineFeatures.push_one`). Before the first ``N`` samples the stream is taken to be
preceded by zeros (as if at rest), and :func:`direct_features` computes the same.

The feature vector of ``C`` channels is ``[MAV_0..MAV_{C−1}, WL…, ZC…, SSC…]`` (4C floats).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "FEATURE_NAMES",
    "WINDOW",
    "OnlineFeatures",
    "direct_features",
    "remove_bias",
    "thresholds_from_rest",
]

WINDOW = 150
"""Samples in the sliding window (§2.1.1): 150 ms at 1 kHz."""
FEATURE_NAMES = ("mav", "wl", "zc", "ssc")
"""The features in the order of the feature vector (each for every channel)."""

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RestStatistics:
    """What the rest recording says about each channel."""

    bias: IntArray
    """DC bias per channel (counts), the rounded mean."""
    noise: FloatArray
    """Standard deviation of the bias-removed rest samples per channel (counts)."""


def remove_bias(raw: NDArray[np.integer], bias: IntArray) -> IntArray:
    """``raw − bias`` as int64 (counts), for samples of shape ``(n, C)`` or ``(C,)``."""
    out: IntArray = np.asarray(raw, dtype=np.int64) - bias
    return out


def rest_statistics(raw_rest: NDArray[np.integer]) -> RestStatistics:
    """Bias (rounded mean) and baseline noise per channel of a rest recording ``(n, C)``."""
    r = np.asarray(raw_rest, dtype=np.int64)
    bias = np.rint(r.mean(axis=0)).astype(np.int64)
    noise = (r - bias).std(axis=0)
    return RestStatistics(bias, noise.astype(np.float64))


def thresholds_from_rest(noise: FloatArray) -> IntArray:
    """The ZC/SSC threshold ``ε_c = max(1, round(3 σ_c))`` per channel (counts)."""
    out: IntArray = np.maximum(1, np.rint(3.0 * np.asarray(noise, float))).astype(np.int64)
    return out


class OnlineFeatures:
    """The sliding-window features of ``n_channels`` channels, updated sample by sample.

    Args:
        n_channels: Channels per sample.
        thresholds: ``ε_c`` per channel (counts); 1 for every channel when ``None``.
        window: Samples per window (the spec's 150).
    """

    def __init__(
        self, n_channels: int, thresholds: IntArray | None = None, window: int = WINDOW
    ) -> None:
        if window < 3:
            raise ValueError(f"window must be at least 3 samples, got {window}")
        self.n_channels = int(n_channels)
        self.window = int(window)
        eps = np.ones(n_channels, np.int64) if thresholds is None else np.asarray(thresholds)
        if eps.shape != (n_channels,):
            raise ValueError(f"thresholds: expected {n_channels} values, got shape {eps.shape}")
        self.eps = eps.astype(np.int64)
        self.eps2 = self.eps * self.eps
        n, c = self.window, self.n_channels
        lags = np.repeat(np.array([n, n - 1, n - 1, n - 2], dtype=np.int64), c)
        self._div = np.repeat(np.array([float(n), 1.0, 1.0, 1.0]), c)  # MAV = S / N, as directly
        # _table[s]: flat ring positions of S_{t−L} for each feature of a sample in slot s
        slots = (np.arange(n)[:, None] - lags[None, :]) % n
        self._table = slots * 4 * c + np.arange(4 * c)[None, :]
        self.reset()

    def reset(self) -> None:
        """Forget the stream: as if it started now, preceded by zeros."""
        n, c = self.window, self.n_channels
        self._ring = np.zeros((n, 4 * c), dtype=np.int64)  # cumulative sums S_t at slot t % n
        self._flat = self._ring.reshape(-1)
        self._cum = np.zeros(4 * c, dtype=np.int64)
        self._p1 = np.zeros(c, dtype=np.int64)  # x_{t−1}
        self._back = np.zeros(c, dtype=np.int64)  # x_{t−1} − x_{t−2}
        self.count = 0
        """Samples pushed since the start."""

    @property
    def ready(self) -> bool:
        """Whether a whole window of real samples has been seen."""
        return self.count >= self.window

    def push(self, x: NDArray[np.integer]) -> FloatArray:
        """Push ``k`` bias-removed samples ``(k, C)``; the feature vectors ``(k, 4C)`` after
        each of them."""
        xs: IntArray = np.asarray(x, dtype=np.int64)
        if xs.ndim != 2 or xs.shape[1] != self.n_channels:
            raise ValueError(f"samples: expected shape (k, {self.n_channels}), got {xs.shape}")
        out = np.empty((xs.shape[0], 4 * self.n_channels))
        step = self.window - 2  # reads reach back at most N − 2 slots beyond a chunk's start
        for start in range(0, xs.shape[0], step):
            chunk = xs[start : start + step]
            out[start : start + len(chunk)] = self._push_chunk(chunk)
        return out

    def _push_chunk(self, x: IntArray) -> FloatArray:
        k = x.shape[0]
        prev = np.concatenate([self._p1[None], x[:-1]])
        step = x - prev
        back = np.concatenate([self._back[None], step[:-1]])
        zc = (x * prev < 0) & (np.abs(step) >= self.eps)
        ssc = back * step <= -self.eps2  # (x_{t−1}−x_{t−2})(x_{t−1}−x_t) >= ε² at centre t−1
        terms = np.concatenate([np.abs(x), np.abs(step), zc, ssc], axis=1)
        cums = self._cum + np.cumsum(terms, axis=0)  # S_t for each new t
        slots = (self.count + np.arange(k)) % self.window
        old = self._flat.take(self._table[slots])  # S_{t−L}: all from before this chunk
        self._ring[slots] = cums
        self._cum = cums[-1]
        self._p1, self._back = x[-1].copy(), step[-1].copy()
        self.count += k
        out: FloatArray = (cums - old) / self._div
        return out

    def push_one(self, x: NDArray[np.integer]) -> FloatArray:
        """Push one bias-removed sample ``(C,)``; the feature vector ``(4C,)`` after it."""
        xi: IntArray = np.asarray(x, dtype=np.int64)
        p1 = self._p1
        step = xi - p1
        w = np.abs(step)
        terms = np.concatenate(
            (np.abs(xi), w, (xi * p1 < 0) & (w >= self.eps), self._back * step <= -self.eps2)
        )
        cum = self._cum
        cum += terms
        slot = self.count % self.window
        old = self._flat.take(self._table[slot])
        self._ring[slot] = cum
        self._p1, self._back = xi, step
        self.count += 1
        out: FloatArray = (cum - old) / self._div
        return out


def direct_features(
    x: NDArray[np.integer], thresholds: IntArray | None = None, window: int = WINDOW
) -> FloatArray:
    """The features after every sample of ``x`` (n, C), each from its own window, directly.

    The reference the online extractor is checked against: for each ``t`` the window
    ``x_{t−N+1..t}`` (zeros before the start) is cut out and the four sums of the module
    docstring are evaluated on it. O(N) per sample.
    """
    x = np.asarray(x, dtype=np.int64)
    n, c = x.shape
    eps = np.ones(c, np.int64) if thresholds is None else np.asarray(thresholds, np.int64)
    padded = np.concatenate([np.zeros((window - 1, c), np.int64), x])
    out = np.empty((n, 4 * c))
    for t in range(n):
        w = padded[t : t + window]
        d = np.diff(w, axis=0)
        out[t, :c] = np.abs(w).sum(axis=0) / window
        out[t, c : 2 * c] = np.abs(d).sum(axis=0)
        out[t, 2 * c : 3 * c] = ((w[1:] * w[:-1] < 0) & (np.abs(d) >= eps)).sum(axis=0)
        out[t, 3 * c :] = ((d[:-1] * -d[1:]) >= eps * eps).sum(axis=0)
    return out
