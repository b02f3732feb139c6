"""The training procedure of §2.1.1: baseline, activity threshold, data sets, GP fit.

From one session (:mod:`sctkit.emg.session`):

1. **Baseline** (part ``rest``, 5 s without voluntary activity): the DC bias of each channel
   (its rounded mean, subtracted from the stream from then on), the baseline noise ``σ_c``
   (which sets the ZC/SSC thresholds ``ε_c``), and the mean and spread ``μ_c, s_c`` of each
   channel's MAV at rest (the noise level the activity measure subtracts).
2. **Activity threshold** by binary search: the smallest ``θ*`` for which at most
   :attr:`TrainingOptions.rest_rate` of the rest windows have an activity above it (the
   fraction is monotone in ``θ``, so bisection finds it), then ``θ = margin · θ*``. The spec
   cites [3] for the details; this is our reading of it.
3. **Training sets** from the last three of the four cycles: per direction, the first 2000
   samples of its trial whose activity exceeds ``θ`` (activity is recorded "as soon as the
   activity threshold was exceeded"), labelled with the intended command; the rest between
   directions, below ``θ``, labelled 0. All three axes are labelled on every sample, so
   muscle activity of x and y trials is labelled zero for z, as the hybrid interface needs.
4. **Trigger set** (part ``trigger``): the impulses' samples above ``θ`` are the positives of
   a logistic regression whose negatives are every direction's samples; it fires at a
   probability above 0.88 (:data:`TRIGGER_LOGIT`).
5. **GPs** (:mod:`sctkit.emg.decoder`): a stratified subset of data; hyperparameters fitted
   on a smaller one.

Bad input is refused before anything is fitted: a constant channel, a baseline that is too
short, a direction or the trigger without any activity above the threshold, each named; a
direction with few samples above the threshold, or a clipping channel, is a warning.
"""

from __future__ import annotations

import warnings as _warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sctkit.emg.decoder import Decoder, one_thread, pattern_features
from sctkit.emg.features import (
    WINDOW,
    OnlineFeatures,
    remove_bias,
    rest_statistics,
    thresholds_from_rest,
)
from sctkit.emg.session import PARTS, Session, check_signals
from sctkit.emg.signals import ACTIVE_SAMPLES, DIRECTION_NAMES, DIRECTIONS
from sctkit.errors import SctError

__all__ = ["TrainingError", "TrainingOptions", "TrainingResult", "binary_search_threshold", "train"]

FloatArray = NDArray[np.float64]
TRIGGER_LOGIT = 2.0
"""The trigger fires when the classifier's log-odds exceed this (probability 0.88), not 0.5:
a false trigger confirms a state, a missed one is only repeated."""
MIN_BASELINE = 1000
"""Fewest rest samples the baseline needs (the spec records 5000)."""


class TrainingError(SctError):
    """The session cannot train a decoder; the message names the channel or direction."""


@dataclass(frozen=True)
class TrainingOptions:
    """Choices of the training procedure (module docstring)."""

    rest_rate: float = 0.001
    """Fraction of rest windows allowed above ``θ*`` in the binary search."""
    margin: float = 1.5
    """``θ = margin · θ*``."""
    cycles: tuple[int, ...] = (2, 3, 4)
    """Training cycles used (the spec: the last three of four)."""
    inducing: int = 600
    """``M``, points the GPs are conditioned on."""
    fit_points: int = 240
    """Points the hyperparameters are fitted on."""
    min_active: float = 0.5
    """A direction with fewer than this fraction of its 2000 samples above ``θ`` warns."""
    seed: int = 0
    """Seed of the subsets."""


@dataclass
class TrainingResult:
    """The decoder and what training found on the way."""

    decoder: Decoder
    warnings: list[str] = field(default_factory=list)
    """One line each."""
    samples: dict[str, int] = field(default_factory=dict)
    """Training samples per class (direction, ``rest``, ``trigger``)."""
    threshold_star: float = 0.0
    """``θ*`` of the binary search."""
    hyperparameters: list[dict[str, float]] = field(default_factory=list)
    """Per axis, the fitted values of :func:`gp_kernel`'s hyperparameters."""


def binary_search_threshold(activity: FloatArray, rate: float, iterations: int = 60) -> float:
    """The smallest ``θ`` with ``mean(activity > θ) ≤ rate``, by bisection on ``[0, max]``."""
    lo, hi = 0.0, max(float(np.max(activity)), 0.0) + 1e-9
    if float(np.mean(activity > lo)) <= rate:
        return lo
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if float(np.mean(activity > mid)) <= rate:
            hi = mid
        else:
            lo = mid
    return hi


def direction_of(intent: FloatArray) -> NDArray[np.int64]:
    """Index into :data:`DIRECTIONS` of each command's dominant axis and sign; −1 for 0."""
    axis = np.argmax(np.abs(intent), axis=1)
    value = intent[np.arange(len(intent)), axis]
    out = 2 * axis + (value < 0)
    out[value == 0] = -1
    result: NDArray[np.int64] = out.astype(np.int64)
    return result


def session_features(s: Session, bias: NDArray[np.int64], eps: NDArray[np.int64]) -> FloatArray:
    """Features after every sample of a session, the stream in one pass."""
    return OnlineFeatures(s.n_channels, eps).push(remove_bias(s.counts, bias))


def train(s: Session, options: TrainingOptions | None = None) -> TrainingResult:
    """Train a decoder on a session with a ``rest`` baseline, training cycles and a
    ``trigger`` set (module docstring).

    Raises:
        DslError: A constant channel.
        TrainingError: Missing parts, or a direction or the trigger without activity.
    """
    with one_thread():
        return _train(s, options or TrainingOptions())


def _train(s: Session, o: TrainingOptions) -> TrainingResult:
    warns = check_signals(s)
    c = s.n_channels
    rest = s.mask("rest")
    if int(rest.sum()) < MIN_BASELINE:
        raise TrainingError(
            f"{s.source}: the rest baseline has {int(rest.sum())} samples; at least "
            f"{MIN_BASELINE} (the spec records 5 s) are needed to measure the baseline noise"
        )
    stats = rest_statistics(s.counts[rest])
    eps = thresholds_from_rest(stats.noise)
    feats = session_features(s, stats.bias, eps)
    mav = feats[:, :c]
    rest_idx = np.flatnonzero(rest)
    rest_idx = rest_idx[rest_idx >= rest_idx[0] + WINDOW]  # whole windows of rest
    mu = mav[rest_idx].mean(axis=0)
    sd = np.maximum(mav[rest_idx].std(axis=0), np.maximum(0.02 * mu, 0.05))
    activity = ((mav - mu) / sd).max(axis=1)
    theta_star = binary_search_threshold(activity[rest_idx], o.rest_rate)
    theta = o.margin * max(theta_star, 1.0)
    direction = direction_of(s.intent)
    xs: list[FloatArray] = []
    ys: list[FloatArray] = []
    classes: list[NDArray[np.int64]] = []
    counts: dict[str, int] = {}
    for cycle in o.cycles:
        in_cycle = s.part == PARTS[f"cycle{cycle}"]
        if not in_cycle.any():
            raise TrainingError(
                f"{s.source}: no samples of part 'cycle{cycle}'; training uses cycles "
                + ", ".join(map(str, o.cycles))
                + " (record four cycles; the first is left out)"
            )
        for k, d in enumerate(DIRECTIONS):
            trial = np.flatnonzero(in_cycle & (direction == k) & ~s.trigger)
            name = f"{d} ({DIRECTION_NAMES[d]})"
            if trial.size == 0:
                raise TrainingError(
                    f"{s.source}: cycle {cycle} has no samples labelled {name}; every cycle "
                    "records all six directions"
                )
            above = trial[activity[trial] > theta][:ACTIVE_SAMPLES]
            if above.size == 0:
                peak = (mav[trial] - mu) / sd
                ch = int(np.argmax(peak.max(axis=0)))
                raise TrainingError(
                    f"{s.source}: cycle {cycle}, direction {name}: no sample above the activity "
                    f"threshold {theta:.3g} (the most active, {s.describe_channel(ch)}, reached "
                    f"{float(peak.max()):.3g}); check the sensors for this direction or choose "
                    "another muscle for it"
                )
            if above.size < o.min_active * ACTIVE_SAMPLES:
                warns.append(
                    f"{s.source}: warning: cycle {cycle}, direction {name}: only {above.size} "
                    f"of {ACTIVE_SAMPLES} samples above the activity threshold"
                )
            xs.append(feats[above])
            ys.append(s.intent[above])
            classes.append(np.full(above.size, k))
            counts[d] = counts.get(d, 0) + int(above.size)
        calm = np.flatnonzero(in_cycle & (direction < 0) & ~s.trigger & (activity <= theta))
        xs.append(feats[calm])
        ys.append(np.zeros((calm.size, 3)))
        classes.append(np.full(calm.size, 6))
        counts["rest"] = counts.get("rest", 0) + int(calm.size)
    trig_part = s.mask("trigger")
    pos = np.flatnonzero(trig_part & s.trigger & (activity > theta))
    if pos.size == 0:
        what = "no trigger impulses" if not (trig_part & s.trigger).any() else "no impulse"
        raise TrainingError(
            f"{s.source}: trigger set: {what} above the activity threshold {theta:.3g}; record "
            "the 5 trigger impulses (part 'trigger', trigger 1)"
        )
    counts["trigger"] = int(pos.size)
    x_dir = np.concatenate(xs)
    y_dir = np.concatenate(ys)
    cls = np.concatenate(classes)
    mean = x_dir.mean(axis=0)
    scale = x_dir.std(axis=0)
    scale[scale < 1e-9] = 1.0
    z_dir = (x_dir - mean) / scale
    rng = np.random.default_rng([o.seed, 7500])
    pick = _stratified(cls, o.inducing, rng)
    fit = pick[_stratified(cls[pick], o.fit_points, rng)]
    length, noise, alpha, lin_w, lin_b, hyper = _fit_gps(z_dir, y_dir, pick, fit)
    trigger_w, trigger_b = _fit_trigger(pattern_features(x_dir, c), pattern_features(feats[pos], c))
    dec = Decoder(
        channels=s.channels,
        bias=stats.bias,
        eps=eps,
        rest_mav=mu,
        rest_mav_sd=sd,
        threshold=float(theta),
        mean=mean,
        scale=scale,
        inducing=z_dir[pick],
        alpha=alpha,
        linear_w=lin_w,
        linear_b=lin_b,
        length_scale=length,
        noise=noise,
        trigger_w=trigger_w,
        trigger_b=trigger_b,
    )
    return TrainingResult(dec, warns, counts, float(theta_star), hyper)


def _stratified(cls: NDArray[np.int64], n: int, rng: np.random.Generator) -> NDArray[np.int64]:
    """About ``n`` indices, as many from each class as it has (up to an equal share)."""
    labels = np.unique(cls)
    share = max(1, n // len(labels))
    out = []
    for lab in labels:
        idx = np.flatnonzero(cls == lab)
        out.append(rng.choice(idx, size=min(share, idx.size), replace=False))
    result: NDArray[np.int64] = np.sort(np.concatenate(out))
    return result


def _fit_gps(
    z: FloatArray, y: FloatArray, pick: NDArray[np.int64], fit: NDArray[np.int64]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, list[dict[str, float]]]:
    """Hyperparameters by marginal likelihood on ``fit``, then ``α`` on ``pick``, per axis.

    Returns ``ℓ (3,)``, ``σ²_n (3,)``, ``s² α (3, M)``, the linear part's weights ``(3, D)``
    and offsets ``(3,)``, and the hyperparameters.
    """
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.gaussian_process import GaussianProcessRegressor

    dim = z.shape[1]
    length, noise, alpha = np.empty(3), np.empty(3), np.empty((3, pick.size))
    lin_w, lin_b = np.empty((3, dim)), np.empty(3)
    hyper = []
    for i in range(3):
        gp = GaussianProcessRegressor(gp_kernel(dim), normalize_y=False, random_state=0)
        with _warnings.catch_warnings():
            _warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(z[fit], y[fit, i])
        h = kernel_parameters(gp.kernel_)
        hyper.append(h)
        # condition on the larger subset with these hyperparameters (no refit)
        final = GaussianProcessRegressor(
            gp_kernel(dim, h, fixed=True), optimizer=None, normalize_y=False
        ).fit(z[pick], y[pick, i])
        a = final.alpha_
        length[i], noise[i] = h["length_scale"], h["noise"]
        alpha[i] = h["rbf_variance"] * a
        lin_w[i] = h["linear_variance"] * (z[pick].T @ a)
        lin_b[i] = h["linear_variance"] * h["sigma_0"] ** 2 * float(a.sum())
    return length, noise, alpha, lin_w, lin_b, hyper


def gp_kernel(dim: int, h: dict[str, float] | None = None, *, fixed: bool = False) -> Any:
    """The GPs' kernel: ``s² exp(−|z−z'|²/2ℓ²) + c² (σ₀² + z·z') + σ²_n δ`` (scikit-learn).

    The squared-exponential part models the nonlinear map near the training data; the linear
    part lets commands that combine directions, never trained as such, decode as roughly the
    sum of their parts (§2.1.1: "a command can be a linear combination").
    """
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, DotProduct, WhiteKernel

    h = h or {
        "rbf_variance": 0.5,
        "length_scale": float(np.sqrt(dim)),
        "linear_variance": 0.01,
        "sigma_0": 1.0,
        "noise": 1e-2,
    }
    b: Any = "fixed" if fixed else None
    return (
        ConstantKernel(h["rbf_variance"], b or (1e-3, 1e2))
        * RBF(h["length_scale"], b or (1e-1, 1e3))
        + ConstantKernel(h["linear_variance"], b or (1e-6, 1e1))
        * DotProduct(h["sigma_0"], b or (1e-2, 1e1))
        + WhiteKernel(h["noise"], b or (1e-4, 1.0))
    )


def kernel_parameters(k: Any) -> dict[str, float]:
    """The fitted values of :func:`gp_kernel`'s hyperparameters."""
    return {
        "rbf_variance": float(k.k1.k1.k1.constant_value),
        "length_scale": float(k.k1.k1.k2.length_scale),
        "linear_variance": float(k.k1.k2.k1.constant_value),
        "sigma_0": float(k.k1.k2.k2.sigma_0),
        "noise": float(k.k2.noise_level),
    }


def _fit_trigger(z_neg: FloatArray, z_pos: FloatArray) -> tuple[FloatArray, float]:
    """Logistic regression on :func:`pattern_features`: trigger impulses against every
    direction's samples."""
    from sklearn.linear_model import LogisticRegression

    x = np.concatenate([z_neg, z_pos])
    y = np.concatenate([np.zeros(len(z_neg)), np.ones(len(z_pos))])
    from sklearn.exceptions import ConvergenceWarning

    clf = LogisticRegression(class_weight="balanced", C=10.0, max_iter=1000)
    with _warnings.catch_warnings():
        _warnings.simplefilter("ignore", ConvergenceWarning)  # the boundary is usable anyway
        clf.fit(x, y)
    return np.asarray(clf.coef_[0], float), float(clf.intercept_[0]) - TRIGGER_LOGIT
