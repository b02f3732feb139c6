"""How well a decoder does on a session: per-axis R², direction accuracy, false activations at
rest, trigger precision and recall.

The session is streamed through the decoder as online (bias, features, gate, GPs, trigger);
the first window (150 samples) is left out. On the remaining samples:

- **R²** per axis: ``1 − Σ(u − û)² / Σ(u − ū)²`` of the decoded command against the intended.
- **Direction accuracy**: over samples whose intent has a dominant axis of at least 0.2, the
  fraction whose decoded command is active with the same dominant axis and sign.
- **False activations at rest**: over samples at rest (no intended command or trigger in the
  whole feature window and the 150 ms before it: the muscles' activation has died away), the
  fraction with the gate open (the robot would move or the trigger fire).
- **Trigger**, per impulse: an intended impulse (a run of trigger samples) is *found* if the
  decoded trigger fires during it or within 300 ms after (the window and the activation's
  decay); a decoded trigger run is *true* if it overlaps an intended impulse extended by
  300 ms. Precision = true / decoded runs, recall =
  found / intended impulses. The per-sample figures are given too.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sctkit.emg.decoder import Decoded, Decoder
from sctkit.emg.features import WINDOW, OnlineFeatures, remove_bias
from sctkit.emg.session import PARTS, Session

__all__ = ["Evaluation", "decode_session", "evaluate"]

SETTLE = 150
"""Samples after the window the muscles' activation needs to die away (5 τ of 30 ms)."""
TRIGGER_SLACK = WINDOW + SETTLE
"""Samples after an impulse in which its decoded trigger still counts (the window and the
muscles' activation still hold it)."""


@dataclass(frozen=True)
class Evaluation:
    """Figures of one decoder on one session (module docstring)."""

    samples: int
    r2: tuple[float, float, float]
    direction_accuracy: float
    rest_samples: int
    false_activation_rate: float
    trigger_impulses: int
    trigger_precision: float
    trigger_recall: float
    trigger_sample_precision: float
    trigger_sample_recall: float

    def as_json(self) -> dict[str, Any]:
        out = asdict(self)
        out["r2"] = dict(zip("xyz", self.r2, strict=True))
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()} | {
            "r2": {k: round(v, 4) for k, v in out["r2"].items()}
        }


def decode_session(dec: Decoder, s: Session, keep: NDArray[np.bool_] | None = None) -> Decoded:
    """Stream a session through the decoder (bias, features, decoding); decode the samples
    of ``keep`` (all by default)."""
    if s.n_channels != dec.n_channels:
        raise ValueError(
            f"{s.source}: {s.n_channels} channels, the decoder was trained on {dec.n_channels} "
            f"({', '.join(dec.channels)})"
        )
    f = OnlineFeatures(dec.n_channels, dec.eps).push(remove_bias(s.counts, dec.bias))
    return dec.predict(f if keep is None else f[keep])


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))


def _ratio(a: float, b: float) -> float:
    return float(a / b) if b else float("nan")


def evaluate(dec: Decoder, s: Session, parts: tuple[str, ...] | None = None) -> Evaluation:
    """The figures of the module docstring, over the samples of ``parts`` (all by default)."""
    keep = np.ones(len(s), bool)
    keep[:WINDOW] = False
    if parts is not None:
        keep &= np.isin(s.part, [PARTS[p] for p in parts])
    out = decode_session(dec, s, keep)
    u, uh = s.intent[keep], out.u
    ss_res = ((u - uh) ** 2).sum(axis=0)
    ss_tot = ((u - u.mean(axis=0)) ** 2).sum(axis=0)
    r2 = tuple(
        float(1 - a / b) if b > 0 else float("nan") for a, b in zip(ss_res, ss_tot, strict=True)
    )
    mag = np.abs(u)
    axis = mag.argmax(axis=1)
    strong = mag.max(axis=1) >= 0.2
    rows = np.arange(len(u))
    want = np.sign(u[rows, axis])
    got_axis = np.abs(uh).argmax(axis=1)
    got = np.sign(uh[rows, got_axis])
    hit = out.active & (got_axis == axis) & (got == want) & ~out.trigger
    idle = ~(np.abs(s.intent).max(axis=1) > 0) & ~s.trigger
    span = WINDOW + SETTLE
    calm_counts = np.convolve(idle.astype(np.int64), np.ones(span, np.int64))[: len(s)]
    calm = (calm_counts == span)[keep]
    false = out.active & calm
    trig_true, trig_dec = s.trigger[keep], out.trigger
    impulses = _runs(trig_true)
    decoded = _runs(trig_dec)
    found = sum(bool(trig_dec[a : b + TRIGGER_SLACK].any()) for a, b in impulses)
    extended = np.zeros(len(trig_true), bool)
    for a, b in impulses:
        extended[a : b + TRIGGER_SLACK] = True
    true_runs = sum(bool(extended[a:b].any()) for a, b in decoded)
    return Evaluation(
        samples=int(keep.sum()),
        r2=(r2[0], r2[1], r2[2]),
        direction_accuracy=_ratio(float(hit[strong].sum()), float(strong.sum())),
        rest_samples=int(calm.sum()),
        false_activation_rate=_ratio(float(false.sum()), float(calm.sum())),
        trigger_impulses=len(impulses),
        trigger_precision=_ratio(true_runs, len(decoded)),
        trigger_recall=_ratio(found, len(impulses)),
        trigger_sample_precision=_ratio(float((trig_dec & trig_true).sum()), float(trig_dec.sum())),
        trigger_sample_recall=_ratio(float((trig_dec & trig_true).sum()), float(trig_true.sum())),
    )
