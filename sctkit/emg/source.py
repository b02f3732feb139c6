"""The sEMG interface as a user-input source: intent → muscles → features → decoder → command.

:class:`SemgInterface` stands for the whole chain of Fig. 3 on synthetic signals: on creation
it records a synthetic person's training session (5 s rest, four cycles of the six
directions, the trigger set) and trains a decoder on it (:func:`sctkit.emg.training.train`);
then every :meth:`SemgInterface.decode` call turns the command a person intends for the next
``dt`` seconds into ``dt · 1 kHz`` samples of that person's muscles (a fresh session of the
same person: other noise, other drift), streams them through bias removal and the features,
and decodes the last sample's window: the command the robot receives, zero below the activity
threshold.

**Hybrid** (Fig. 4): x and y come straight from a 2-DoF joystick (the person's ``u_x, u_y``),
z from the sEMG decoder, the trigger from sEMG too. Training is the same; the muscles still
show the activity of working the joystick, which the z GP learnt to read as zero.

:class:`SemgUser` puts the interface behind a :class:`~sctkit.run.person.SimulatedUser`, as a
``Source`` of :mod:`sctkit.run.simulation` (``sct run --user semg|hybrid``).

Training takes a few seconds; decoders are cached per ``(n_channels, seed)`` in the process.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from sctkit.emg.decoder import Decoder
from sctkit.emg.features import WINDOW, OnlineFeatures, remove_bias
from sctkit.emg.signals import RATE_HZ, Person, SyntheticSource, drive_of, training_session
from sctkit.emg.training import TrainingResult, train
from sctkit.errors import UsageError

if TYPE_CHECKING:
    from sctkit.run.person import SimulatedUser, UserModel

__all__ = ["DecodeStatus", "SemgInterface", "SemgUser", "trained"]

Array = NDArray[np.float64]
LIVE_SESSION = 1000
"""Offset of the live session's seed from the training session's (same person, new noise)."""


@functools.lru_cache(maxsize=8)
def trained(n_channels: int = 8, seed: int = 0) -> TrainingResult:
    """The decoder of synthetic person ``seed`` with ``n_channels`` sensors (cached)."""
    person = Person.synthetic(n_channels, seed)
    return train(training_session(person, seed))


class DecodeStatus(NamedTuple):
    """What the last decode saw (for displays: the tablet's "activity" circle, Fig. 5 C)."""

    active: bool
    """Activity above the threshold."""
    activity: float
    """The activity measure ``a``."""
    emg_u: Array
    """The sEMG decoder's own command (3,) (in hybrid mode x, y are then replaced)."""


class SemgInterface:
    """The intended command -> synthetic muscles -> features -> decoder -> decoded command.

    Args:
        hybrid: x-y from a joystick, z (and trigger) from sEMG (Fig. 4).
        seed: The synthetic person (and their training session).
        n_channels: Sensors, 1 to 8.
        dt: Seconds between :meth:`decode` calls (the SCT step, 1/30 s).
    """

    def __init__(
        self, *, hybrid: bool = False, seed: int = 0, n_channels: int = 8, dt: float = 1 / 30
    ) -> None:
        if not 1 <= n_channels <= 8:
            raise UsageError(f"n_channels must be 1 to 8, got {n_channels}")
        if not 1e-3 <= dt <= 1.0:
            raise UsageError(f"dt must be between 1 ms and 1 s, got {dt}")
        if seed < 0:
            raise UsageError(f"the sEMG person's seed must be an integer >= 0, got {seed}")
        self.hybrid = hybrid
        self.dt = float(dt)
        self.result = trained(n_channels, seed)
        self.decoder: Decoder = self.result.decoder
        self.source = SyntheticSource(Person.synthetic(n_channels, seed), seed + LIVE_SESSION)
        self.features = OnlineFeatures(n_channels, self.decoder.eps)
        self._carry = 0.0
        self.status = DecodeStatus(False, 0.0, np.zeros(3))
        """What the last :meth:`decode` saw."""
        self.decode(np.zeros(3), False, 0.0, seconds=WINDOW / RATE_HZ)  # fill the window

    @property
    def warnings(self) -> list[str]:
        """What training warned about."""
        return list(self.result.warnings)

    def decode(
        self, u: Array, trigger: bool, time: float, *, seconds: float | None = None
    ) -> tuple[Array, bool]:
        """u (3,) in [-1,1]^3 the person intends for the next dt seconds, and whether they
        want the trigger -> the decoded (u (3,), trigger) the robot receives.

        ``time`` is not needed (the signals keep their own clock at 1 kHz); ``seconds``
        overrides ``dt`` for this call.
        """
        want = np.zeros(3)
        given = np.asarray(u, float).reshape(-1)[:3]
        want[: len(given)] = np.nan_to_num(given)
        n_exact = (self.dt if seconds is None else seconds) * RATE_HZ + self._carry
        n = max(1, round(n_exact))
        self._carry = n_exact - n
        drives = np.repeat(drive_of(want, float(bool(trigger)))[None], n, axis=0)
        counts = self.source.generate(drives)
        f = self.features.push(remove_bias(counts, self.decoder.bias))[-1]
        out, trig, active = self.decoder.step(f)
        c = self.decoder.n_channels
        activity = float(np.max((f[:c] - self.decoder.rest_mav) / self.decoder.rest_mav_sd))
        self.status = DecodeStatus(active, activity, out.copy())
        if self.hybrid:
            out = np.array([np.clip(want[0], -1, 1), np.clip(want[1], -1, 1), out[2]])
        return out, trig


class SemgUser:
    """A Source for sctkit.run.simulation (see its `Source` protocol): a SimulatedUser whose
    output drives the muscles of a SemgInterface.

    The simulated user's hand (delay, low-pass, noise, tremor, wrong-direction episodes)
    shapes the command first; it then drives the muscles, and the robot receives what the
    decoder makes of them, with as many entries as the user gave.
    """

    def __init__(self, user: SimulatedUser, interface: SemgInterface) -> None:
        self.user = user
        self.interface = interface

    @property
    def model(self) -> UserModel:
        """The wrapped user's model (its pacing is used by the intent model)."""
        return self.user.model

    def command(self, intent: Any, time: float) -> tuple[Array, bool]:
        """``(u, trigger)`` decoded from the muscles the user's command drives."""
        u, trigger = self.user.command(intent, time)
        u = np.asarray(u, float)
        decoded, trig = self.interface.decode(u, trigger, time)
        out: Array = decoded[: len(u)].copy()
        return out, trig
