"""The perception parameters of ``robot/perception.yaml``, in SI units, with defaults.

The file (kind ``perception``, ``schemas/perception.schema.json``) has one block per part of
the pipeline: ``anchoring:`` (§2.4.4) and ``odometry:`` (the wheel encoders and their error
model). A missing file, block or key takes the default below; ``sct validate`` checks the
values, and :func:`anchoring_parameters` / :func:`odometry_parameters` check them again, so
that a document built in code cannot bring a NaN or a negative distance in.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from sctkit.dsl.units import parse_quantity
from sctkit.errors import UsageError
from sctkit.runtime.library import RuntimeLibrary

__all__ = [
    "AnchoringParameters",
    "OdometryParameters",
    "PerceptionParameterError",
    "anchoring_parameters",
    "odometry_parameters",
]


class PerceptionParameterError(UsageError):
    """A perception parameter that is not a finite quantity of its kind, or out of range."""


@dataclass(frozen=True)
class AnchoringParameters:
    """The anchoring process' distances (m) and times (s) (§2.4.4)."""

    min_distance: float = 0.06
    """No two anchors nearer than this: a detection this near an anchor is that anchor (same
    category) or its rival (another category, arbitrated)."""
    match_distance: float = 0.15
    """A detection at most this far from an anchor of its category updates it."""
    arbitration_window: float = 2.0
    """Two categories detected within this time at one pose are arbitrated."""
    detection_window: float = 5.0
    """Arbitration weighs the detections of this last time."""
    forget_after: float = 5.0
    """Not perceived for this long (while in view, not occluded, not held, in no task):
    deleted."""
    rmse_scale: float = 0.01
    """ICP residual at which a pose's quality is ``1/e`` of ``fitness · score``."""
    confirm: int = 1
    """Detections within ``detection_window`` before a new track becomes an instance: one
    false positive does not create an object."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise PerceptionParameterError(
                    f"anchoring.{f.name} must be a positive finite number, got {value!r}"
                )
        if self.match_distance < self.min_distance:
            raise PerceptionParameterError(
                f"anchoring.match_distance {self.match_distance:g} m is below min_distance "
                f"{self.min_distance:g} m"
            )


@dataclass(frozen=True)
class OdometryParameters:
    """The wheel encoders and the odometry's error model (:mod:`sctkit.perception.odometry`)."""

    ticks_per_rev: int = 4096
    """Encoder ticks per wheel revolution."""
    radius_error: float = 0.005
    """Bound of each wheel radius' relative calibration error (drawn once, uniformly)."""
    track_error: float = 0.005
    """Bound of the track's relative calibration error (drawn once, uniformly)."""
    slip: float = 0.02
    """Standard deviation of a tick's travel, relative to a tick (slip noise)."""
    seed: int = 0
    """Seed of the random draws."""
    gyro: bool = True
    """The heading from the yaw gyro (True) or from the wheels' difference (False)."""
    gyro_bias: float = 5e-5
    """The gyro's rate bias (rad/s), drawn once with a random sign."""
    gyro_noise: float = 1e-4
    """The gyro's rate noise density (rad/s/sqrt(Hz))."""

    def __post_init__(self) -> None:
        for name in ("gyro_bias", "gyro_noise"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0.0 <= value <= 0.1):
                raise PerceptionParameterError(
                    f"odometry.{name} must be in [0, 0.1], got {value!r}"
                )
        for name in ("ticks_per_rev", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise PerceptionParameterError(
                    f"odometry.{name} must be a non-negative integer, got {value!r}"
                )
        if self.ticks_per_rev < 1:
            raise PerceptionParameterError("odometry.ticks_per_rev must be at least 1")
        for name in ("radius_error", "track_error", "slip"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0.0 <= value < 1.0):
                raise PerceptionParameterError(
                    f"odometry.{name} must be a ratio in [0, 1), got {value!r}"
                )


_KINDS = {
    "min_distance": "length",
    "match_distance": "length",
    "rmse_scale": "length",
    "arbitration_window": "duration",
    "detection_window": "duration",
    "forget_after": "duration",
    "radius_error": "ratio",
    "track_error": "ratio",
    "slip": "ratio",
}
"""The kind of quantity of every key that may carry a unit."""


def _block(source: RuntimeLibrary | Mapping[str, Any] | None, block: str) -> dict[str, Any]:
    """One block of the perception document, its quantities in SI (keys as written)."""
    doc = source.perception if isinstance(source, RuntimeLibrary) else source
    values = (doc or {}).get(block) or {}
    if not isinstance(values, Mapping):
        raise PerceptionParameterError(f"{block}: expected a mapping, got {values!r}")
    out: dict[str, Any] = {}
    for key, value in values.items():
        if key == "doc":
            continue
        kind = _KINDS.get(str(key))
        if kind is None:
            out[str(key)] = value
            continue
        q = parse_quantity(value, kind)
        if q.value is None:
            raise PerceptionParameterError(f"{block}.{key}: {q.error}")
        out[str(key)] = q.value
    return out


def anchoring_parameters(
    source: RuntimeLibrary | Mapping[str, Any] | None = None,
) -> AnchoringParameters:
    """The anchoring parameters of a library (its ``perception`` file) or of a perception
    document; defaults for whatever is not written (everything, for ``None``).

    Raises:
        PerceptionParameterError: For an unknown key, or a value of the wrong kind or range.
    """
    try:
        return AnchoringParameters(**_block(source, "anchoring"))
    except TypeError as e:  # an unknown key
        raise PerceptionParameterError(f"anchoring: {e}") from None


def odometry_parameters(
    source: RuntimeLibrary | Mapping[str, Any] | None = None,
) -> OdometryParameters:
    """The odometry parameters of a library or a perception document (defaults as above).

    Raises:
        PerceptionParameterError: For an unknown key, or a value of the wrong kind or range.
    """
    try:
        return OdometryParameters(**_block(source, "odometry"))
    except TypeError as e:
        raise PerceptionParameterError(f"odometry: {e}") from None
