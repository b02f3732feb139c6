"""Input mappings (§2.6.1, Algorithm 1): the user command ``u`` displaces ``X_sct``.

A mapping computes a displacement ``δT`` from ``u`` (:meth:`InputMapping.displacement`, one per
type) and applies it at its feature frame ``F`` (:meth:`InputMapping.apply`, shared):

1. ``F = feature(X)``, ``T = F⁻¹ X``;
2. ``δT = displacement(u, X, ctx, dt)``;
3. ``local``: ``F' = F δT``; ``base``: ``F' = [R_δ R_F, p_F + t_δ]`` (base-aligned translation,
   rotation about base-aligned axes through the feature's origin);
4. ``X' = F' T``.

Types are built from compiled dicts by :func:`mapping_from_json` through the explicit registry
:data:`MAPPING_BY_TYPE`. See docs/runtime.md for the conventions.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Self

import numpy as np

from sctkit.runtime import se3
from sctkit.runtime.frames import (
    AXIS_INDEX,
    IDENTITY,
    CompiledError,
    FrameContext,
    build_from_registry,
    reattach,
)
from sctkit.runtime.se3 import Array

__all__ = [
    "MAPPING_BY_TYPE",
    "NO_MOTION",
    "InputMapping",
    "LinearMapping",
    "TiltMapping",
    "apply_dead_zone",
    "mapping_from_json",
]

NO_MOTION: Array = IDENTITY
"""The displacement a mapping returns when nothing moves; :meth:`InputMapping.apply` then
returns ``X`` itself (zero input leaves the pose exactly). Read-only."""

FRAMES = ("local", "base")
"""Where a displacement is applied: in the feature frame, or along the base frame's axes."""


def _dead(v: float, d: float) -> float:
    """The dead zone of :func:`apply_dead_zone` on one float."""
    a = abs(v)
    if a < d:
        return 0.0
    return math.copysign((a - d) / (1.0 - d), v) if d > 0.0 else v


def apply_dead_zone(u: Array | Sequence[float], d: float) -> Array:
    """The dead zone of docs/runtime.md, per input DoF.

    ``u_i ↦ 0`` if ``|u_i| < d``, else ``sign(u_i) (|u_i| − d) / (1 − d)``: continuous, and a
    full input (``|u_i| = 1``) stays full.

    Args:
        u: The user command.
        d: The dead zone, in ``[0, 1)``.

    Returns:
        A new float array (``u`` as floats when ``d`` is 0).

    Raises:
        ValueError: ``d`` is not in ``[0, 1)``.
    """
    if not 0.0 <= d < 1.0:
        raise ValueError(f"dead zone must be in [0, 1), got {d!r}")
    if d == 0.0:
        return np.array(u, dtype=float)
    return np.array([_dead(v, d) for v in np.asarray(u, dtype=float).tolist()])


def _on_ee(feature: Mapping[str, Any] | None) -> bool:
    """Whether a feature reference is the EE itself (``F = X``, ``T = I``)."""
    return feature is None or (feature.get("robot") == "ee" and len(feature) == 1)


@dataclass(frozen=True, kw_only=True, eq=False)
class InputMapping(abc.ABC):
    """An input mapping: a displacement per type, applied at a feature frame (Algorithm 1)."""

    type_name: ClassVar[str]
    """The compiled ``type`` this class implements."""

    frame: str
    """``local`` (``F δT``, along the feature's own axes) or ``base`` (along the base axes)."""
    feature: Mapping[str, Any] | None = None
    """The feature frame it acts on (a compiled frame reference, possibly dynamic); None: ``ee``."""
    dead_zone: float = 0.0
    """Input magnitude below which an input DoF counts as zero, in ``[0, 1)``."""

    _on_ee: bool = field(init=False, repr=False)
    _translates_only: bool = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.frame not in FRAMES:
            raise CompiledError(
                f"{self.type_name} mapping: unknown frame {self.frame!r}; expected local or base"
            )
        if not 0.0 <= self.dead_zone < 1.0:
            raise CompiledError(
                f"{self.type_name} mapping: dead_zone must be in [0, 1), got {self.dead_zone!r}"
            )
        object.__setattr__(self, "_on_ee", _on_ee(self.feature))
        object.__setattr__(self, "_translates_only", False)

    @classmethod
    @abc.abstractmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """Build the mapping from its compiled dict (``schemas/compiled_fsm.schema.json``)."""

    @abc.abstractmethod
    def displacement(self, u: Array, x: Array, ctx: FrameContext, dt: float) -> Array:
        """The displacement ``δT`` (4×4) of one step; :data:`NO_MOTION` when nothing moves.

        Args:
            u: The user command (n values, nominally in ``[-1, 1]``).
            x: The current EE pose ``X_sct(t-1)`` (base frame).
            ctx: The frames of the step.
            dt: The step's duration (s).
        """

    def apply(self, u: Array, x: Array, ctx: FrameContext, dt: float) -> Array:
        """Algorithm 1 (§2.6.1): ``X' = F' F⁻¹ X`` with ``F'`` the displaced feature frame.

        ``local``: ``F' = F δT``; ``base``: ``F' = [R_δ R_F, p_F + t_δ]``. A pure translation
        in ``base`` moves ``X`` by ``t_δ`` whatever the feature (``δT X`` for the EE).

        Args:
            u: The user command.
            x: The current EE pose (base frame).
            ctx: The frames of the step.
            dt: The step's duration (s).

        Returns:
            The displaced EE pose; ``x`` itself when the displacement is :data:`NO_MOTION`.
        """
        d = self.displacement(u, x, ctx, dt)
        if d is NO_MOTION:
            return x
        local = self.frame == "local"
        if self._translates_only and not (local and self._on_ee):
            # F' F⁻¹ = [I, R_F t] (local) or [I, t] (base): X only translates.
            out = x.copy()
            if local:
                out[:3, 3] += ctx.feature(self.feature, x)[:3, :3].dot(d[:3, 3])
            else:
                out[:3, 3] += d[:3, 3]
            return out
        f = x if self._on_ee else ctx.feature(self.feature, x)
        if local:
            f_new = f.dot(d)
        else:
            f_new = np.empty((4, 4))
            f_new[:3, :3] = d[:3, :3].dot(f[:3, :3])
            f_new[:3, 3] = f[:3, 3] + d[:3, 3]
            f_new[3] = IDENTITY[3]
        return f_new if self._on_ee else reattach(f_new, f, x)


@dataclass(frozen=True, kw_only=True, eq=False)
class LinearMapping(InputMapping):
    """The 1-to-1 mapping of §2.6.1: ``δT = euler_to_matrix(diag(g) A u Δt)``.

    ``g = (g_t, g_t, g_t, g_r, g_r, g_r)``: rows ``tx ty tz`` scale with the translation gain
    (m/s at full input), rows ``rx ry rz`` with the rotation gain (rad/s at full input).
    """

    type_name: ClassVar[str] = "linear"

    matrix: Array
    """``A`` (6×n), rows ``tx ty tz rx ry rz``: at most one non-zero per row and column."""
    gain_translation: float
    """m/s at full input (rows 0–2)."""
    gain_rotation: float
    """rad/s at full input (rows 3–5)."""

    _scaled: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        a = np.array(self.matrix, dtype=float)
        if a.ndim != 2 or a.shape[0] != 6 or a.shape[1] < 1:
            raise CompiledError(f"linear mapping: matrix must be 6×n, got shape {a.shape}")
        a.setflags(write=False)
        gains = np.array([self.gain_translation] * 3 + [self.gain_rotation] * 3)
        scaled = a * gains[:, None]
        scaled.setflags(write=False)
        object.__setattr__(self, "matrix", a)
        object.__setattr__(self, "_scaled", scaled)
        object.__setattr__(self, "_translates_only", not scaled[3:].any())

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``linear`` mapping: ``matrix``, ``gain``, ``frame``, ``feature``."""
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            dead_zone=float(d.get("dead_zone", 0.0)),
            matrix=np.array(d["matrix"], dtype=float),
            gain_translation=float(d["gain"]["translation"]),
            gain_rotation=float(d["gain"]["rotation"]),
        )

    def apply(self, u: Array, x: Array, ctx: FrameContext, dt: float) -> Array:
        """:meth:`InputMapping.apply`; a pure translation along the base axes adds
        ``v[:3]`` to ``X``'s position directly (the same sums, without the 4×4 ``δT``)."""
        if not (self._translates_only and self.frame == "base"):
            return super().apply(u, x, ctx, dt)
        du = apply_dead_zone(u, self.dead_zone) if self.dead_zone else u
        v = (self._scaled.dot(du) * dt).tolist()
        if not any(v):
            return x
        out = x.copy()
        out[:3, 3] += v[:3]
        return out

    def displacement(self, u: Array, x: Array, ctx: FrameContext, dt: float) -> Array:
        """``δT = euler_to_matrix(v)``, ``v = diag(g) A dz(u) Δt`` (§2.6.1).

        Args:
            u: The user command (n values).
            x: The current EE pose (unused: a linear mapping does not depend on it).
            ctx: The frames of the step (unused).
            dt: The step's duration (s).
        """
        du = apply_dead_zone(u, self.dead_zone) if self.dead_zone else u
        v = (self._scaled.dot(du) * dt).tolist()
        if not any(v):
            return NO_MOTION
        if self._translates_only:
            out = IDENTITY.copy()
            out[:3, 3] = v[:3]
            return out
        return se3.euler_to_matrix(v)


def _feature_origin(ctx: FrameContext, ref: Mapping[str, Any] | None, x: Array) -> Array:
    """A pose whose origin is the feature's (a dynamic feature turns about its origin)."""
    if ref is None:
        return x
    if ref.get("dynamic"):
        return ctx.resolve(ref["frame"], x)
    return ctx.resolve(ref, x)


def _axis_rotation(k: int, angle: float) -> Array:
    """The 4×4 rotation by ``angle`` about coordinate axis ``k`` (0: x, 1: y, 2: z)."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = (k + 1) % 3, (k + 2) % 3
    out = IDENTITY.copy()
    out[i, i] = c
    out[j, j] = c
    out[i, j] = -s
    out[j, i] = s
    return out


@dataclass(frozen=True, kw_only=True, eq=False)
class TiltMapping(InputMapping):
    """The pour mapping of §2.6.1: the scalar product of two input DoFs with a direction tilts.

    ``s = u_i d_0 + u_j d_1``; ``δT`` is the rotation by ``g_r s Δt`` about ``axis`` (of the
    feature frame for ``local``, of the base frame for ``base``), through the feature origin.
    ``d`` is the unit ``direction``, or the unit horizontal (base x-y) direction from the
    feature origin to ``toward`` (no motion when they coincide).
    """

    type_name: ClassVar[str] = "tilt"

    inputs: tuple[int, int]
    """The indices ``(i, j)`` of the two input DoFs."""
    axis: str
    """The axis turned about (``x`` ... ``-z``)."""
    gain_rotation: float
    """rad/s at full input (``|s| = 1``)."""
    direction: tuple[float, float] | None = None
    """A fixed input direction in the base x-y plane (normalised); or ``toward``."""
    toward: Mapping[str, Any] | None = None
    """The frame whose horizontal direction from the feature origin is the input direction."""

    _k: int = field(init=False, repr=False)
    _sign: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if (self.direction is None) == (self.toward is None):
            raise CompiledError("tilt mapping: needs exactly one of 'direction' and 'toward'")
        if self.axis not in AXIS_INDEX:
            raise CompiledError(
                f"tilt mapping: unknown axis {self.axis!r}; expected one of {', '.join(AXIS_INDEX)}"
            )
        i, j = (int(v) for v in self.inputs)
        if i < 0 or j < 0:
            raise CompiledError(f"tilt mapping: inputs must be indices >= 0, got {self.inputs}")
        object.__setattr__(self, "inputs", (i, j))
        if self.direction is not None:
            d0, d1 = (float(v) for v in self.direction)
            n = math.hypot(d0, d1)
            if n == 0.0 or not math.isfinite(n):
                raise CompiledError(f"tilt mapping: direction {self.direction} has no length")
            object.__setattr__(self, "direction", (d0 / n, d1 / n))
        k, sign = AXIS_INDEX[self.axis]
        object.__setattr__(self, "_k", k)
        object.__setattr__(self, "_sign", sign)

    @classmethod
    def from_json(cls, d: Mapping[str, Any]) -> Self:
        """A compiled ``tilt`` mapping: ``inputs``, ``axis``, ``gain``, ``direction|toward``."""
        direction = d.get("direction")
        i, j = d["inputs"]
        return cls(
            frame=d["frame"],
            feature=d.get("feature"),
            dead_zone=float(d.get("dead_zone", 0.0)),
            inputs=(int(i), int(j)),
            axis=d["axis"],
            gain_rotation=float(d["gain"]["rotation"]),
            direction=None if direction is None else (float(direction[0]), float(direction[1])),
            toward=d.get("toward"),
        )

    def displacement(self, u: Array, x: Array, ctx: FrameContext, dt: float) -> Array:
        """The rotation by ``g_r (u_i d_0 + u_j d_1) Δt`` about ``axis`` (§2.6.1, pour).

        Args:
            u: The user command; only ``u_i`` and ``u_j`` are read (after the dead zone).
            x: The current EE pose (base frame), for the feature origin.
            ctx: The frames of the step, for ``toward``.
            dt: The step's duration (s).
        """
        i, j = self.inputs
        dz = self.dead_zone
        ui, uj = _dead(float(u[i]), dz), _dead(float(u[j]), dz)
        if ui == 0.0 and uj == 0.0:
            return NO_MOTION
        toward = self.toward
        if toward is None:
            d0, d1 = self.direction or (0.0, 0.0)
        else:
            origin = _feature_origin(ctx, self.feature, x)
            target = ctx.resolve(toward, x)
            d0, d1 = target[0, 3] - origin[0, 3], target[1, 3] - origin[1, 3]
            n = math.hypot(d0, d1)
            if n < 1e-12:
                return NO_MOTION
            d0, d1 = d0 / n, d1 / n
        angle = self._sign * self.gain_rotation * (ui * d0 + uj * d1) * dt
        if angle == 0.0:
            return NO_MOTION
        return _axis_rotation(self._k, angle)


MAPPING_BY_TYPE: dict[str, type[InputMapping]] = {
    cls.type_name: cls for cls in (LinearMapping, TiltMapping)
}
"""Compiled ``type`` -> mapping class (explicit: no discovery)."""


def mapping_from_json(d: Mapping[str, Any]) -> InputMapping:
    """The mapping of a compiled dict (``states.*.input_mappings[*]`` of a compiled FSM).

    Raises:
        CompiledError: an unknown ``type``, a missing key or a bad value.
    """
    built: InputMapping = build_from_registry(MAPPING_BY_TYPE, d, "input mapping")
    return built
