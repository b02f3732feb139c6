"""The trained sEMG decoder: activity gate, three GP regressors and the trigger classifier.

§2.1.1 "Decoding with Gaussian process regression": three independent GPs, one per axis
(±x, ±y, ±z), map the feature vector to the continuous command; the output is applied only
while the activity exceeds the individual threshold, otherwise the robot holds still.

For a feature vector ``f`` (4C, :mod:`sctkit.emg.features`):

1. activity ``a = max_c (MAV_c − μ_c) / s_c`` (``μ_c, s_c``: mean and standard deviation of
   channel ``c``'s MAV over the rest baseline, i.e. the baseline noise subtracted and
   normalised); *active* iff ``a > θ``;
2. standardisation ``z = (f − m) / σ`` (over the training set);
3. per axis ``i``, the GP posterior mean with a squared-exponential plus linear kernel
   ``k(z, z') = s_i² exp(−|z − z'|² / 2ℓ_i²) + c_i² (σ₀ᵢ² + z·z')``:
   ``û_i = Σ_j α_ij k(z, z_j) = Σ_j α_ij s_i² exp(−|z − z_j|² / 2ℓ_i²) + w_i·z + b_i`` over
   the ``M`` points ``z_j`` (subset of data, below), ``α_i = (K_i + σ²_{n,i} I)⁻¹ y_i``; the
   linear part is folded into ``w_i = c_i² Σ_j α_ij z_j`` and ``b_i = c_i² σ₀ᵢ² Σ_j α_ij``;
4. trigger iff active and ``w·p + b > 0`` (logistic regression on the activity pattern
   ``p = [MAV_c / Σ MAV, WL_c / Σ WL]``, which does not change with the strength of a
   contraction: a strong push in some direction is not mistaken for the trigger);
5. output ``u = clip(û, −1, 1)`` when active and not triggering, else ``0``.

**Approximation: subset of data.** The GPs are conditioned on ``M`` points (default 600)
drawn, stratified by class (each direction and rest), from the ~55 000 training samples;
their hyperparameters ``(s_i, ℓ_i, σ_{n,i})`` are fitted once by maximising the marginal
likelihood (scikit-learn's :class:`~sklearn.gaussian_process.GaussianProcessRegressor`) on a
smaller stratified subset. Prediction is ``k(z, Z_M) @ α``: the three GPs share the squared
distances ``|z − z_j|²``, so a step is one (M × 4C) matrix-vector product and one ``exp``
of 3M values.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from sctkit.errors import UsageError
from sctkit.files import write_atomic

__all__ = ["Decoded", "Decoder", "one_thread", "pattern_features"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
FORMAT_VERSION = 1


def pattern_features(f: FloatArray, c: int) -> FloatArray:
    """What the trigger classifier sees: each channel's share of the total MAV and of the
    total WL (2C), the pattern of activity whatever its strength."""
    mav, wl = f[..., :c], f[..., c : 2 * c]
    out: FloatArray = np.concatenate(
        [
            mav / np.maximum(mav.sum(axis=-1, keepdims=True), 1e-9),
            wl / np.maximum(wl.sum(axis=-1, keepdims=True), 1e-9),
        ],
        axis=-1,
    )
    return out


def one_thread() -> Any:
    """A context in which BLAS uses one thread: the matrices here are small, and on a
    shared or busy machine OpenBLAS's threads spin against each other (a 240 × 240 Cholesky
    took 85 ms with two threads on two busy cores, 0.7 ms with one)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(1)


class Decoded(NamedTuple):
    """Decoded commands of ``n`` samples."""

    u: FloatArray
    """``(n, 3)`` commands (0 when not active or triggering)."""
    trigger: NDArray[np.bool_]
    """``(n,)``."""
    active: NDArray[np.bool_]
    """``(n,)``: activity above the threshold."""
    activity: FloatArray
    """``(n,)``: the activity measure ``a``."""


@dataclass(frozen=True, eq=False)
class Decoder:
    """A trained decoder (module docstring). Arrays are not to be changed."""

    channels: tuple[str, ...]
    """Channel names it was trained on."""
    bias: IntArray
    """DC bias per channel (counts)."""
    eps: IntArray
    """ZC/SSC threshold per channel (counts)."""
    rest_mav: FloatArray
    """``μ_c``."""
    rest_mav_sd: FloatArray
    """``s_c``."""
    threshold: float
    """``θ``, the activity threshold."""
    mean: FloatArray
    """``m``: feature means."""
    scale: FloatArray
    """``σ``: feature standard deviations."""
    inducing: FloatArray
    """``Z_M`` (M × 4C), standardised."""
    alpha: FloatArray
    """``α`` (3 × M) times ``s_i²``."""
    linear_w: FloatArray
    """``c² Z_Mᵀ α`` (3 × 4C): the linear kernel part, folded into weights."""
    linear_b: FloatArray
    """``c² σ₀² Σ α`` (3,)."""
    length_scale: FloatArray
    """``ℓ_i`` (3,)."""
    noise: FloatArray
    """``σ²_{n,i}`` (3,), for the record."""
    trigger_w: FloatArray
    """``w`` (2C,)."""
    trigger_b: float
    """``b``: the classifier's intercept less :data:`~sctkit.emg.training.TRIGGER_LOGIT`."""
    _act: tuple[FloatArray, FloatArray] = field(init=False, repr=False)
    _trig: FloatArray = field(init=False, repr=False)
    _stack: tuple[FloatArray, FloatArray] = field(init=False, repr=False)
    _zz: FloatArray = field(init=False, repr=False)
    _gamma: FloatArray = field(init=False, repr=False)
    _inv_scale: FloatArray = field(init=False, repr=False)
    _inv_sd: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        c, inv_scale = self.n_channels, 1.0 / self.scale
        inv_sd = 1.0 / self.rest_mav_sd
        # step() folds every constant into these: a = max(f[:C]·(1/s) − μ/s); the trigger's
        # four sums are one product; the distances and the linear part are one more
        object.__setattr__(self, "_act", (inv_sd, self.rest_mav * inv_sd))
        trig = np.zeros((4, 4 * c))
        trig[0, :c], trig[1, :c] = self.trigger_w[:c], 1.0
        trig[2, c : 2 * c], trig[3, c : 2 * c] = self.trigger_w[c:], 1.0
        object.__setattr__(self, "_trig", trig)
        stacked = np.concatenate([-2.0 * self.inducing, self.linear_w]) * inv_scale
        offset = -stacked @ self.mean
        object.__setattr__(self, "_stack", (stacked, offset))
        object.__setattr__(self, "_zz", np.einsum("ij,ij->i", self.inducing, self.inducing))
        object.__setattr__(self, "_gamma", (-0.5 / self.length_scale**2)[:, None])
        object.__setattr__(self, "_inv_scale", inv_scale)
        object.__setattr__(self, "_inv_sd", inv_sd)

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    def step(self, f: FloatArray) -> tuple[FloatArray, bool, bool]:
        """One feature vector (4C,) -> ``(u (3,), trigger, active)``."""
        c = self.n_channels
        inv_sd, off = self._act
        if not float((f[:c] * inv_sd - off).max()) > self.threshold:
            return np.zeros(3), False, False
        t = self._trig @ f
        if t[0] / max(t[1], 1e-9) + t[2] / max(t[3], 1e-9) + self.trigger_b > 0.0:
            return np.zeros(3), True, True
        stacked, offset = self._stack
        m = len(self._zz)
        s = stacked @ f + offset  # −2 z·z_j (M) and the linear part w_i·z (3)
        z = (f - self.mean) * self._inv_scale
        d2 = s[:m] + self._zz + z @ z
        u = np.einsum("ij,ij->i", np.exp(self._gamma * d2), self.alpha)
        u += s[m:] + self.linear_b
        np.clip(u, -1.0, 1.0, out=u)
        return u, False, True

    def gp_mean(self, features: FloatArray, chunk: int = 4096) -> FloatArray:
        """The three GPs' posterior means ``(n, 3)``, without gate or clipping."""
        out = np.empty((len(features), 3))
        for s in range(0, len(features), chunk):
            z = (features[s : s + chunk] - self.mean) * self._inv_scale
            zz = np.einsum("ij,ij->i", z, z)[:, None]
            d2 = np.maximum(self._zz[None] - 2.0 * z @ self.inducing.T + zz, 0.0)
            for i in range(3):
                out[s : s + chunk, i] = np.exp(self._gamma[i] * d2) @ self.alpha[i]
            out[s : s + chunk] += z @ self.linear_w.T + self.linear_b
        return out

    def activity(self, features: FloatArray) -> FloatArray:
        """The activity measure ``a`` of feature vectors ``(n, 4C)``."""
        c = self.n_channels
        out: FloatArray = ((features[:, :c] - self.rest_mav) * self._inv_sd).max(axis=1)
        return out

    def predict(self, features: FloatArray) -> Decoded:
        """Decode many feature vectors at once (as :meth:`step` does one by one)."""
        with one_thread():
            return self._predict(features)

    def _predict(self, features: FloatArray) -> Decoded:
        a = self.activity(features)
        active = a > self.threshold
        pattern = pattern_features(features, self.n_channels)
        trig = active & (pattern @ self.trigger_w + self.trigger_b > 0.0)
        u = np.clip(self.gp_mean(features), -1.0, 1.0)
        u[~active | trig] = 0.0
        return Decoded(u, trig, active, a)

    # -- files ------------------------------------------------------------------------------
    def save(self, path: Path) -> None:
        """Write as ``.npz`` (numpy arrays, no pickles) atomically."""

        path = Path(path)
        arrays: dict[str, Any] = {}
        for f in fields(self):
            if not f.init:
                continue
            v = getattr(self, f.name)
            arrays[f.name] = np.asarray(v) if f.name != "channels" else np.array(json.dumps(v))
        arrays["format"] = np.array(FORMAT_VERSION)
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        write_atomic(path, buffer.getvalue())

    @classmethod
    def load(cls, path: Path) -> Decoder:
        """Read a decoder written by :meth:`save`.

        Raises:
            UsageError: Not a readable decoder file.
        """
        try:
            with np.load(path, allow_pickle=False) as z:
                if int(z["format"]) != FORMAT_VERSION:
                    raise UsageError(f"{path}: decoder format {int(z['format'])} is not supported")
                kw: dict[str, Any] = {}
                for f in fields(cls):
                    if not f.init:
                        continue
                    v = z[f.name]
                    if f.name == "channels":
                        kw[f.name] = tuple(json.loads(str(v)))
                    elif f.name in ("threshold", "trigger_b"):
                        kw[f.name] = float(v)
                    else:
                        kw[f.name] = np.array(v)
        except (OSError, ValueError, KeyError) as exc:
            raise UsageError(
                f"{path}: not a decoder file written by sct emg train ({exc})"
            ) from exc
        c = len(kw["channels"])
        m = int(np.shape(kw["inducing"])[0]) if np.ndim(kw["inducing"]) == 2 else -1
        want = {
            "bias": (c,),
            "eps": (c,),
            "rest_mav": (c,),
            "rest_mav_sd": (c,),
            "mean": (4 * c,),
            "scale": (4 * c,),
            "inducing": (m, 4 * c),
            "alpha": (3, m),
            "linear_w": (3, 4 * c),
            "linear_b": (3,),
            "length_scale": (3,),
            "noise": (3,),
            "trigger_w": (2 * c,),
        }
        for name, shape in want.items():
            if np.shape(kw[name]) != shape:
                raise UsageError(
                    f"{path}: not a decoder file written by sct emg train ({name} has shape "
                    f"{np.shape(kw[name])}, {c} channels need {shape})"
                )
        return cls(**kw)
