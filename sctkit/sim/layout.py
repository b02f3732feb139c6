"""The named fields of the flat arrays that cross into the compiled 1 kHz loop.

:func:`sctkit.sim._fastloop.run_ticks` takes its state and parameters as flat ``float64`` (and
one ``int64``) arrays: numba compiles a loop over arrays, not over Python objects. Both sides
index them through the enums below, one definition: the Python side packs them
(:class:`sctkit.sim.runner._FastTicks`, with :func:`pack`, which refuses a missing or
mis-sized field), the compiled side reads ``pparams[PParams.X_MIN]``. A field wider than one
entry is named by its first index (``PState.ETA`` and ``PState.ETA + 1``); :data:`WIDTHS`
gives every field's width, and each layout's entries are its fields end to end.

The ``park`` array holds ``t0``, ``seconds``, then four blocks of one entry per arm joint
(start, goal, ``JOINT_KP``, ``JOINT_KD``) from :attr:`ParkFields.JOINTS` on.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from enum import IntEnum
from typing import Any

import numpy as np

__all__ = [
    "WIDTHS",
    "Ctl",
    "Guard",
    "Hand",
    "Ints",
    "PParams",
    "PState",
    "ParkFields",
    "pack",
    "size",
]


class Ints(IntEnum):
    """Model indices (``int64``)."""

    EE_SITE = 0
    ELBOW_SITE = 1
    BASE_BODY = 2
    """The controller's base body."""
    SUBTREE = 3
    """The first arm link: the arm carries its subtree's gravity."""
    ARM_BASE = 4
    """The manipulator base W."""
    TENDON = 5
    """The grasp tendon."""
    HAND_ACTUATOR = 6
    WHEEL_LEFT = 7
    WHEEL_RIGHT = 8
    SENSOR_LEFT = 9
    """The left wheel's velocity sensor's address."""
    SENSOR_RIGHT = 10
    RIDE_BODY = 11
    """The body a ride is in (the chair)."""
    ELBOW_QPOS = 12
    """The elbow joint's ``qpos`` address."""


class Ctl(IntEnum):
    """The controller's switches and the last target."""

    ELBOW_ON = 0
    ELBOW_DAMPING = 1
    """The elbow task's damping ratio."""
    SUBTREE_MASS = 2
    TARGET = 3
    """Out: the last target, 3×4 row-major (12 entries)."""
    RIDING = 15
    PARKING = 16
    SETTLED = 17
    """Stop once the platform's velocity is within this (0: never)."""


class Hand(IntEnum):
    """The hand's synergy loop (:class:`~sctkit.sim.runner.HandDrive`)."""

    ON = 0
    VELOCITY = 1
    GAIN = 2
    EFFORT = 3


class ParkFields(IntEnum):
    """A joint-space park (:class:`~sctkit.sim.runner.Park`)."""

    T0 = 0
    SECONDS = 1
    JOINTS = 2
    """Start, goal, ``JOINT_KP``, ``JOINT_KD``: a block of one entry per arm joint each."""


class PState(IntEnum):
    """The platform's state (in and out)."""

    ETA = 0
    """``η_d`` (v, ω)."""
    TAU_B = 2
    INTEGRAL = 4
    """The wheel PI's integrals (left, right)."""
    ODO_X = 6
    ODO_Y = 7
    ODO_THETA = 8
    ODO_V = 9
    ODO_OMEGA = 10


class PParams(IntEnum):
    """The platform's parameters (:class:`~sctkit.control.platform.PlatformController`)."""

    ON = 0
    COMMAND_ON = 1
    ENABLED = 2
    """Whole-body motion."""
    DAMPING = 3
    """``D_adm`` (2)."""
    LIMITS = 5
    """The admittance's velocity limits (2)."""
    K_WB = 7
    """The whole-body stiffness (2)."""
    X_MIN = 9
    R_X = 10
    Y_MIN = 11
    Y_MAX = 12
    MASS = 13
    """``M_adm`` (2)."""
    WHEEL_RADIUS = 15
    TRACK = 16
    KP = 17
    KI = 18
    LEFT_LO = 19
    """The left wheel's torque range."""
    LEFT_HI = 20
    COMMAND = 21
    """A direct command (v, ω)."""
    RIGHT_LO = 23
    RIGHT_HI = 24
    ELBOW_MARGIN = 25
    ELBOW_STIFFNESS = 26
    ELBOW_LO = 27
    """The elbow joint's range."""
    ELBOW_HI = 28
    TAU_EXT = 29
    """``τ_b^ext`` (2), added to ``τ_b`` in whole-body mode."""


class Guard(IntEnum):
    """The divergence guard's bounds, and what the last ticks left."""

    MAX_ENERGY = 0
    ENERGY_JUMP = 1
    ENERGY_FLOOR = 2
    ENERGY = 3
    """In and out: the last kinetic energy."""
    SATURATED = 4
    """Out: whether the last torque saturated."""


WIDTHS: Mapping[str, int] = {
    "Ctl.TARGET": 12,
    "PState.ETA": 2,
    "PState.TAU_B": 2,
    "PState.INTEGRAL": 2,
    "PParams.DAMPING": 2,
    "PParams.LIMITS": 2,
    "PParams.K_WB": 2,
    "PParams.MASS": 2,
    "PParams.COMMAND": 2,
    "PParams.TAU_EXT": 2,
}
"""Fields wider than one entry (every other field is one)."""


def width(field: IntEnum) -> int:
    """How many entries a field has (by its qualified name: the enums' values are plain ints,
    equal across layouts)."""
    return WIDTHS.get(f"{type(field).__name__}.{field.name}", 1)


def size(layout: type[IntEnum]) -> int:
    """The number of entries of a layout (its last field's end)."""
    last = max(layout, key=int)
    return int(last) + width(last)


def pack(layout: type[IntEnum], out: Any, **values: Any) -> None:
    """Write every field of ``layout`` into ``out`` by name (lower case).

    Raises:
        ValueError: A field missing or unknown, or a value of the wrong width.
    """
    fields = _fields(layout)
    if values.keys() != fields.keys():
        missing, unknown = set(fields) - set(values), set(values) - set(fields)
        raise ValueError(f"{layout.__name__}: missing {sorted(missing)}, unknown {sorted(unknown)}")
    for name, value in values.items():
        start, n = fields[name]
        if n == 1 and type(value) is float:  # most fields: no array made (30 a step)
            out[start] = value
            continue
        v = np.asarray(value, dtype=float).reshape(-1)
        if v.size != n:
            raise ValueError(f"{layout.__name__}.{name.upper()}: {v.size} entries, not {n}")
        out[start : start + n] = v


@functools.cache
def _fields(layout: type[IntEnum]) -> dict[str, tuple[int, int]]:
    """Each field of ``layout`` by its lower-case name: its start and width."""
    return {f.name.lower(): (int(f), width(f)) for f in layout}
