"""The input device of a Fitts' law test: what reaches the robot of the person's command.

An :class:`Interface` maps the simulated user's command ``u ∈ [−1, 1]³`` (what the person's
hand or muscles mean, :class:`~sctkit.run.person.SimulatedUser`) and trigger to what the robot
receives, once per SCT step::

    (u', trigger') = decode(u, trigger, time)

- ``joystick``: a 3-DoF joystick, ``u' = u`` (the reference condition: no decoder in between);
- ``semg``: the sEMG interface of §2.1.1 (all three axes decoded from synthetic muscle
  signals, :mod:`sctkit.emg`);
- ``hybrid``: the hybrid interface of Fig. 4 (x-y from a 2-DoF joystick, z from sEMG), as P-C
  used in the spec's test.

The sEMG interfaces come from :mod:`sctkit.emg.source`, imported only when asked for.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any, Protocol, cast

import numpy as np

from sctkit.errors import UsageError
from sctkit.runtime.se3 import Array

__all__ = ["INTERFACES", "Interface", "Joystick", "make_interface"]


class Interface(Protocol):
    """An input device between the person and the robot."""

    def decode(self, u: Array, trigger: bool, time: float) -> tuple[Array, bool]:
        """``(u', trigger')`` the robot receives for the person's ``(u, trigger)`` at ``time``
        (s)."""
        ...


class Joystick:
    """A 3-DoF joystick: the person's command reaches the robot as it is."""

    def decode(self, u: Array, trigger: bool, time: float) -> tuple[Array, bool]:
        return np.asarray(u, dtype=float).copy(), bool(trigger)


def _semg(hybrid: bool) -> Callable[[int], Interface]:
    def make(seed: int) -> Interface:
        # imported by name: sctkit.emg is optional here and loads its decoder's libraries
        try:
            source = importlib.import_module("sctkit.emg.source")
            factory: Any = source.SemgInterface
        except (ImportError, AttributeError) as exc:
            raise UsageError(
                f"--interface {'hybrid' if hybrid else 'semg'}: the sEMG interface is not "
                f"available ({exc}); use --interface joystick"
            ) from None
        return cast(Interface, factory(hybrid=hybrid, seed=seed))

    return make


INTERFACES: Mapping[str, Callable[[int], Interface]] = {
    "joystick": lambda seed: Joystick(),
    "semg": _semg(hybrid=False),
    "hybrid": _semg(hybrid=True),
}
"""Interface name -> a factory taking the seed."""


def make_interface(name: str, seed: int = 0) -> Interface:
    """The interface called ``name``, seeded.

    Raises:
        UsageError: An unknown name (the message lists the known ones), or an sEMG interface
            that cannot be imported.
    """
    factory = INTERFACES.get(name)
    if factory is None:
        raise UsageError(f"unknown interface '{name}'; interfaces: {', '.join(INTERFACES)}")
    return factory(seed)
