"""Quantities with units: ``25deg``, ``1.5cm``, ``500ms``, or a plain number in SI units.

A field declares the *kind* of quantity it holds (length, angle, ...); a unit of another kind is
as wrong as an unknown one. Plain numbers are taken as SI (m, rad, s, N, ...).
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

# kind -> unit -> factor to SI
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "cm": 0.01, "mm": 0.001},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "duration": {"s": 1.0, "ms": 0.001},
    "force": {"N": 1.0},
    "torque": {"Nm": 1.0},
    "velocity": {"m/s": 1.0, "cm/s": 0.01, "mm/s": 0.001},
    "angular_velocity": {"rad/s": 1.0, "deg/s": math.pi / 180.0},
    "stiffness": {"N/m": 1.0},
    "rotational_stiffness": {"Nm/rad": 1.0},
    "mass": {"kg": 1.0, "g": 0.001},
    "ratio": {},
}
"""Every unit sctkit accepts, by the kind of quantity, with its factor to SI."""

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/%]*)\s*$")


class Quantity(NamedTuple):
    """A parsed quantity in SI units, or the reason it could not be parsed."""

    value: float | None
    """The value in SI units, ``None`` when it could not be parsed."""
    error: str | None = None
    """Why not (for the diagnostic)."""
    hint: str | None = None
    """How to fix it."""
    code: str = "E-unit"
    """The diagnostic code: ``E-unit`` for units, ``E-value`` for numbers out of range."""


def _a(kind: str) -> str:
    """``kind`` with its article: "a length", "an angle"."""
    words = kind.replace("_", " ")
    return ("an " if words[0] in "aeiou" else "a ") + words


def _units_of(kind: str) -> str:
    units = UNITS[kind]
    return ", ".join(units) if units else "no unit"


def parse_quantity(value: object, kind: str) -> Quantity:
    """Convert ``value`` (a number or a ``"<number><unit>"`` string) of ``kind`` to SI."""
    if isinstance(value, bool):
        return Quantity(None, f"expected {_a(kind)}, got a boolean")
    if isinstance(value, int | float):
        try:
            number = float(value)
        except OverflowError:
            return Quantity(None, "the number is too large", code="E-value")
        if not math.isfinite(number):
            return Quantity(None, f"{value} is not a finite number", code="E-value")
        return Quantity(number)
    if not isinstance(value, str):
        return Quantity(None, f"expected {_a(kind)}, got {type(value).__name__}")
    match = _QUANTITY.match(value)
    if match is None:
        return Quantity(
            None,
            f"'{value}' is not a quantity",
            f"write a number with an optional unit ({_units_of(kind)})",
        )
    number, unit = float(match.group(1)), match.group(2)
    if not math.isfinite(number):
        return Quantity(None, f"'{value}' is too large", code="E-value")
    if not unit:
        return Quantity(number)
    units = UNITS[kind]
    if unit in units:
        return Quantity(number * units[unit])
    other = next((k for k, us in UNITS.items() if unit in us), None)
    if other is not None:
        return Quantity(
            None,
            f"unit '{unit}' is {_a(other)}, but this field is {_a(kind)}",
            f"use {_units_of(kind)}",
        )
    return Quantity(None, f"unknown unit '{unit}'", f"use {_units_of(kind)}")


def unit_of(value: object) -> str | None:
    """The unit written in a quantity (``""`` for none), or None when ``value`` is not one."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        return None
    if not isinstance(value, str):
        return ""
    match = _QUANTITY.match(value)
    return None if match is None else match.group(2)


def is_known_unit(unit: str) -> bool:
    """Whether some kind of quantity has ``unit`` (``""``, a plain number, always)."""
    return not unit or any(unit in units for units in UNITS.values())
