"""Synthetic multi-channel sEMG at 1 kHz, digitised like EDAN's (§2.1.1 "Data acquisition").

Up to eight sensors on the arm (Table 4) go through a ±5 V analog stage into a 12-bit ADC at
1 kHz. A :class:`Person` fixes what does not change within a session (sensor placement,
activation patterns, amplitudes, DC biases, noise levels, cross-talk); a
:class:`SyntheticSource` turns intended commands into the digitised signals, sample by sample
and seeded. Per channel ``c`` and sample ``t`` (volts, then counts):

``v_c(t) = b_c + σ_c n_c(t) + Σ_{c'} X_{cc'} g_{c'}(t) A_{c'} a_{c'}(t) s_{c'}(t)``

- ``b_c`` the DC bias, ``σ_c n_c`` white baseline noise (``n ~ N(0, 1)``);
- ``a_c(t) = Σ_m P_{cm} d_m(t)`` the activation of the muscle under sensor ``c``: the pattern
  ``P`` (C × 7, non-negative) weighs the drives ``d_m`` of the six directions (+x, −x, +y, −y,
  +z, −z: the positive and negative parts of the intended ``u``) and the trigger; each drive
  passes a first-order low-pass of :attr:`SourceOptions.activation_tau` (muscle activation
  dynamics);
- ``s_c(t)`` unit-RMS band-limited noise (2nd-order Butterworth band-pass 20–450 Hz: the
  interference pattern of motor-unit action potentials), ``A_c`` the RMS at full activation;
- ``X`` cross-talk (volume conduction): identity plus ``κ`` between neighbouring sensors of
  one arm;
- ``g_c(t) = (1 + δ sin(2πt/T_c + φ_c)) (1 + f F_c(t))`` slow amplitude drift (electrode
  contact) and fatigue, ``F_c`` a 60 s low-pass of the activation (the sEMG amplitude of a
  constant effort rises as the muscle tires).

The counts are ``clip(round(v · 2048 / 5 V), −2048, 2047)``. Positive ``x`` is forward,
``y`` leftward and ``z`` upward, in the robot's base frame. :func:`training_session` records
the spec's training procedure; :func:`free_session` random multi-axis commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from sctkit.emg.session import PARTS, Session

__all__ = [
    "ADC_BITS",
    "DIRECTIONS",
    "FULL_SCALE_V",
    "MOTIONS",
    "PROTOCOL_ORDER",
    "RATE_HZ",
    "Person",
    "SourceOptions",
    "SyntheticSource",
    "counts_to_volts",
    "free_session",
    "training_session",
    "volts_to_counts",
]

RATE_HZ = 1000
"""Samples per second per channel."""
FULL_SCALE_V = 5.0
"""The analog range is ±FULL_SCALE_V."""
ADC_BITS = 12
"""Resolution of the ADC."""
COUNT_MIN, COUNT_MAX = -(2 ** (ADC_BITS - 1)), 2 ** (ADC_BITS - 1) - 1
DIRECTIONS = ("+x", "-x", "+y", "-y", "+z", "-z")
"""The six intended directions, in the order of the drives."""
DIRECTION_NAMES = {
    "+x": "forward",
    "-x": "backward",
    "+y": "leftward",
    "-y": "rightward",
    "+z": "upward",
    "-z": "downward",
}
MOTIONS = (*DIRECTIONS, "trigger")
"""Drives of the muscles: the six directions and the trigger."""
PROTOCOL_ORDER = ("+z", "-z", "+y", "-y", "+x", "-x")
"""The order the computer voice announces (§2.1.1): up, down, left, right, forward, back."""

# Table 4, participant P-A: the muscles anatomically closest to the sensors
MUSCLES = (
    "flexor_digiti_minimi",
    "thenar",
    "biceps_brachii",
    "extensor_indicis",
    "flexor_digitorum",
    "trapezius",
    "deltoid",
    "thenar_left",
)

Counts = NDArray[np.int16]
FloatArray = NDArray[np.float64]


def volts_to_counts(v: FloatArray) -> Counts:
    """The 12-bit ADC: ``clip(round(v · 2048 / 5), −2048, 2047)``."""
    c = np.rint(np.asarray(v) * (2 ** (ADC_BITS - 1) / FULL_SCALE_V))
    out: Counts = np.clip(c, COUNT_MIN, COUNT_MAX).astype(np.int16)
    return out


def counts_to_volts(c: NDArray[np.integer]) -> FloatArray:
    """Counts back to volts (the centre of each step)."""
    out: FloatArray = np.asarray(c, float) * (FULL_SCALE_V / 2 ** (ADC_BITS - 1))
    return out


def channel_names(n: int) -> tuple[str, ...]:
    """``s1_<muscle>`` … for ``n`` sensors; the last is on the left arm (the trigger's)."""
    if not 1 <= n <= len(MUSCLES):
        raise ValueError(f"n_channels must be 1..{len(MUSCLES)}, got {n}")
    names = [*MUSCLES[: n - 1], MUSCLES[-1]] if n > 1 else [MUSCLES[0]]
    return tuple(f"s{i + 1}_{m}" for i, m in enumerate(names))


@dataclass(frozen=True)
class Person:
    """What stays fixed in a session: placement, patterns, amplitudes, biases, noise."""

    channels: tuple[str, ...]
    """Sensor names (Table 4)."""
    patterns: FloatArray
    """``P`` (C × 7): activation of each sensor's muscle per unit drive of each motion."""
    amplitude_v: FloatArray
    """``A_c``: RMS (V) of a fully activated channel."""
    bias_v: FloatArray
    """``b_c``: DC bias (V)."""
    noise_v: FloatArray
    """``σ_c``: baseline noise RMS (V)."""
    crosstalk: FloatArray
    """``X`` (C × C)."""
    drift_period_s: FloatArray
    """``T_c`` of the amplitude drift."""
    drift_phase: FloatArray
    """``φ_c``."""

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    @classmethod
    def synthetic(cls, n_channels: int = 8, seed: int = 0) -> Person:
        """A plausible person with ``n_channels`` sensors, the same for the same seed.

        With seven or more sensors each motion has its own main sensor (the trigger the
        left-arm one) and a weaker second one; with fewer the patterns are random mixtures,
        kept at least 35° apart so the six directions and the trigger can be told apart.
        """
        names = channel_names(n_channels)
        rng = np.random.default_rng([seed, 7100])
        c, m = n_channels, len(MOTIONS)
        arm = max(c - 1, 1)  # sensors on the right arm; the last is the left arm's
        for _ in range(1000):
            p = rng.uniform(0.0, 0.08, (c, m))
            if c >= m:
                main = rng.permutation(arm)[: m - 1]
                for k, ch in enumerate(main):
                    p[ch, k] = 1.0
                    others = [o for o in range(arm) if o != ch]
                    p[rng.choice(others), k] += rng.uniform(0.3, 0.6)
                p[:, -1] = rng.uniform(0.0, 0.03, c)
                p[c - 1, -1] = 1.0
                p[c - 1, :-1] = rng.uniform(0.0, 0.03, m - 1)
            else:
                p = rng.gamma(0.6, 1.0, (c, m))
                p /= p.max(axis=0, keepdims=True)
            unit = p / np.linalg.norm(p, axis=0, keepdims=True)
            cos = unit.T @ unit - np.eye(m)
            if cos.max() < math.cos(math.radians(35)) or c == 1:
                break
        crosstalk = np.eye(c)
        for i in range(arm - 1):
            kappa = float(rng.uniform(0.05, 0.15))
            crosstalk[i, i + 1] = crosstalk[i + 1, i] = kappa
        return cls(
            channels=names,
            patterns=p,
            amplitude_v=rng.uniform(0.25, 0.6, c),
            bias_v=rng.uniform(-0.15, 0.15, c),
            noise_v=rng.uniform(0.006, 0.012, c),
            crosstalk=crosstalk,
            drift_period_s=rng.uniform(60.0, 180.0, c),
            drift_phase=rng.uniform(0.0, 2 * math.pi, c),
        )


@dataclass(frozen=True)
class SourceOptions:
    """How the signals vary in time."""

    activation_tau: float = 0.03
    """Time constant (s) of the muscles' activation dynamics."""
    drift: float = 0.05
    """``δ``: relative amplitude of the slow drift."""
    fatigue: float = 0.08
    """``f``: relative amplitude increase of a muscle fully tired."""
    fatigue_tau: float = 60.0
    """Time constant (s) of fatigue."""
    dead_channels: tuple[int, ...] = ()
    """Channels that give a constant value (a disconnected sensor), for tests of bad input."""
    silent: tuple[str, ...] = ()
    """Motions (e.g. ``-z``) the person cannot produce, for tests of bad input."""


def drive_of(u: FloatArray, trigger: float) -> FloatArray:
    """The drives ``d`` (7,) of an intended ``u`` (3,) and trigger: ``[u⁺_x, u⁻_x, …, t]``."""
    u = np.clip(np.asarray(u, float), -1.0, 1.0)
    d = np.empty(7)
    d[0:6:2] = np.maximum(u, 0.0)
    d[1:6:2] = np.maximum(-u, 0.0)
    d[6] = float(trigger)
    return d


class SyntheticSource:
    """The person's muscles and the sensors: drives in, 12-bit counts out (module docstring).

    Args:
        person: Who, and where the sensors are.
        seed: Seed of everything random in time (noise, the signals' phases).
        options: Drift, fatigue, activation dynamics, faults.
    """

    def __init__(self, person: Person, seed: int = 0, options: SourceOptions | None = None) -> None:
        from scipy import signal

        self.person = person
        self.options = options or SourceOptions()
        self.rng = np.random.default_rng([seed, 7200])
        c = person.n_channels
        self._b, self._a = signal.butter(2, [20.0, 450.0], btype="bandpass", fs=RATE_HZ)
        impulse = np.zeros(4000)
        impulse[0] = 1.0
        self._gain = 1.0 / math.sqrt(float(np.sum(signal.lfilter(self._b, self._a, impulse) ** 2)))
        self._zi = np.zeros((len(self._a) - 1, c))
        self._act_zi = np.zeros((1, len(MOTIONS)))  # filter states (lfilter's zi)
        self._fatigue_zi = np.zeros((1, c))
        self.t = 0
        """Samples generated so far."""
        self._silent = np.array([m in self.options.silent for m in MOTIONS])

    def generate(self, drives: FloatArray) -> Counts:
        """Counts ``(k, C)`` for drives ``(k, 7)`` at 1 kHz (each in [0, 1])."""
        from scipy import signal

        p, o = self.person, self.options
        d = np.clip(np.asarray(drives, float), 0.0, 1.0)
        d[:, self._silent] = 0.0
        k, c = d.shape[0], p.n_channels
        # first-order activation dynamics, exact discretisation
        alpha = 1.0 - math.exp(-1.0 / (RATE_HZ * o.activation_tau))
        act, self._act_zi = signal.lfilter([alpha], [1.0, alpha - 1.0], d, axis=0, zi=self._act_zi)
        muscle = act @ p.patterns.T  # (k, C)
        beta = 1.0 / (RATE_HZ * o.fatigue_tau)
        fat, self._fatigue_zi = signal.lfilter(
            [beta], [1.0, beta - 1.0], muscle, axis=0, zi=self._fatigue_zi
        )
        t = (self.t + np.arange(k))[:, None] / RATE_HZ
        gain = (1 + o.drift * np.sin(2 * math.pi * t / p.drift_period_s + p.drift_phase)) * (
            1 + o.fatigue * fat
        )
        white = self.rng.standard_normal((k, 2 * c))  # the carriers', then the noise
        carrier, self._zi = signal.lfilter(self._b, self._a, white[:, :c], axis=0, zi=self._zi)
        sources = gain * p.amplitude_v * muscle * carrier * self._gain
        v = p.bias_v + p.noise_v * white[:, c:] + sources @ p.crosstalk.T
        counts = volts_to_counts(v)
        for ch in o.dead_channels:
            counts[:, ch] = volts_to_counts(np.asarray(p.bias_v[ch]))
        self.t += k
        return counts


def _ramp(n: int, level: float, rise: int) -> FloatArray:
    """``n`` samples: a raised-cosine rise over ``rise`` samples to ``level``, hold, fall."""
    env = np.full(n, level)
    r = 0.5 - 0.5 * np.cos(np.pi * np.arange(rise) / rise)
    env[:rise] *= r
    env[n - rise :] *= r[::-1]
    return env


@dataclass
class _Recorder:
    source: SyntheticSource
    intents: list[FloatArray] = field(default_factory=list)
    triggers: list[NDArray[np.bool_]] = field(default_factory=list)
    parts: list[NDArray[np.int8]] = field(default_factory=list)
    counts: list[Counts] = field(default_factory=list)

    def add(self, intent: FloatArray, trigger: FloatArray, part: str) -> None:
        drives = np.zeros((len(intent), len(MOTIONS)))
        drives[:, 0:6:2] = np.maximum(intent, 0.0)
        drives[:, 1:6:2] = np.maximum(-intent, 0.0)
        drives[:, 6] = trigger
        self.counts.append(self.source.generate(drives))
        self.intents.append(intent)
        self.triggers.append(trigger > 0.5)
        self.parts.append(np.full(len(intent), PARTS[part], np.int8))

    def rest(self, n: int, part: str) -> None:
        self.add(np.zeros((n, 3)), np.zeros(n), part)

    def session(self, **meta: str) -> Session:
        return Session(
            counts=np.concatenate(self.counts),
            intent=np.concatenate(self.intents),
            trigger=np.concatenate(self.triggers),
            part=np.concatenate(self.parts),
            channels=self.source.person.channels,
            meta=dict(meta),
        )


ACTIVE_SAMPLES = 2000
"""Samples of activity recorded per direction and cycle (§2.1.1)."""
REST_SAMPLES = 1000
"""Samples of rest between directions."""
BASELINE_SAMPLES = 5000
"""The rest recording for the baseline: 5 s."""
CYCLES = 4
"""Training cycles recorded; the last three train."""
TRIGGER_IMPULSES = 5
"""Impulses in the trigger data set."""


def training_session(
    person: Person,
    seed: int = 0,
    options: SourceOptions | None = None,
    *,
    effort: tuple[float, float] = (0.1, 1.0),
) -> Session:
    """The spec's training procedure, recorded from a synthetic person.

    5 s of rest (part ``rest``); four cycles (``cycle1`` … ``cycle4``), each the six directions
    in :data:`PROTOCOL_ORDER` with 1 s of rest before each and after the last; a direction is
    held for 2.5 s (0.25 s rise, 2 s, 0.25 s fall) while the person sweeps the effort from a
    low to a high level within ``effort``, or back (chosen anew each time), so that more than
    2000 samples exceed any sensible activity threshold and every cycle shows the decoder the
    whole range of efforts (for proportional control); then the trigger set (``trigger``):
    5 impulses of 0.4 s, 1 s of rest around each. Labels are the intended command: the
    direction times the effort (at full effort, the spec's ``±1`` labels).
    """
    rng = np.random.default_rng([seed, 7300])
    rec = _Recorder(SyntheticSource(person, seed, options))
    rec.rest(BASELINE_SAMPLES, "rest")
    hold, rise = ACTIVE_SAMPLES + 500, 250
    mid = effort[0] + 0.25 * (effort[1] - effort[0])
    for cycle in range(1, CYCLES + 1):
        part = f"cycle{cycle}"
        for direction in PROTOCOL_ORDER:
            rec.rest(REST_SAMPLES, part)
            axis, sign = "xyz".index(direction[1]), 1.0 if direction[0] == "+" else -1.0
            low, high = rng.uniform(effort[0], mid), rng.uniform(mid, effort[1])
            if rng.random() < 0.5:
                low, high = high, low
            level = np.interp(np.arange(hold), [rise, hold - rise], [low, high])
            u = np.zeros((hold, 3))
            u[:, axis] = sign * _ramp(hold, 1.0, rise) * level
            rec.add(u, np.zeros(hold), part)
        rec.rest(REST_SAMPLES, part)
    for _ in range(TRIGGER_IMPULSES):
        rec.rest(REST_SAMPLES, "trigger")
        rec.add(np.zeros((400, 3)), _ramp(400, 1.0, 40), "trigger")
    rec.rest(REST_SAMPLES, "trigger")
    return rec.session(generator="sctkit training_session", seed=str(seed))


def free_session(
    person: Person,
    seed: int = 0,
    options: SourceOptions | None = None,
    *,
    duration: float = 60.0,
) -> Session:
    """Random commands for evaluation (part ``free``): 5 s of rest, then segments of 1–3 s,
    each rest (30 %), a single direction (35 %), a mixture of directions (25 %) or a trigger
    impulse (10 %), at efforts of 0.3–1, with 0.2 s raised-cosine transitions."""
    rng = np.random.default_rng([seed, 7400])
    rec = _Recorder(SyntheticSource(person, seed, options))
    rec.rest(BASELINE_SAMPLES, "rest")
    n_total = int(duration * RATE_HZ)
    done = 0
    while done < n_total:
        n = int(rng.uniform(1.0, 3.0) * RATE_HZ)
        kind = rng.choice(4, p=[0.3, 0.35, 0.25, 0.1])
        u, trig = np.zeros((n, 3)), np.zeros(n)
        if kind == 1:
            u[:, rng.integers(3)] = rng.choice([-1.0, 1.0])
        elif kind == 2:
            v = rng.normal(size=3)
            u[:] = v / np.linalg.norm(v)
        if kind in (1, 2):
            u *= _ramp(n, float(rng.uniform(0.3, 1.0)), 200)[:, None]
        if kind == 3:
            trig[n // 2 - 200 : n // 2 + 200] = _ramp(400, 1.0, 40)
        rec.add(u, trig, "free")
        done += n
    return rec.session(generator="sctkit free_session", seed=str(seed))
