"""Velocity integration for direct control (§2.3.4).

In direct control the user's command ``u ∈ [−1, 1]³`` (unit-less) is a velocity command at the
EE, scaled by the maximum control velocity of the selected subset of DoFs::

    ẋ_d = k u,    k ∈ {k_trans, k_rot, k_grasp}

and integrated into the desired pose (translation or rotation) or the hand's grasp synergy. So
that the desired pose respects the virtual workspace boundaries of §2.3.3 already at the
position and velocity level, the spec integrates

    x_d = ∫₀ᵗ [ẋ_d − c(f_V, ẋ_d)] dt

with a boundary term ``c`` that "stops translational integration of the decoded velocity signal
if such a boundary is hit and the velocity direction points towards the wall", ``f_V = Σ f_Vi``
being the boundary wrench.

**How the boundary term is read here.** As printed, ``c = (−f_V·ẋ_d)/(‖f_V‖‖ẋ_d‖) · f_V/‖f_V‖``
for ``−f_V·ẋ_d > 0`` is a cosine (unit-less) times a unit vector, which cannot be subtracted
from a velocity, and its sign would push further into the wall. The stated intent is to remove
the part of the commanded translational velocity that points into the wall, so this module
implements, with ``f_V`` the force that pushes the EE *out of* the wall and
``n = −f_V / ‖f_V‖`` the direction into it::

    ẋ_d' = ẋ_d − (ẋ_d · n) n    if ẋ_d · n > 0   (the spec's condition −f_V · ẋ_d > 0)
    ẋ_d' = ẋ_d                  otherwise

i.e. ``c = ‖ẋ_d‖ cos∠(−f_V, ẋ_d) · n``: the spec's cosine scaled by ``‖ẋ_d‖`` and turned
towards the wall. The tangential component is kept (the EE slides along the wall) and a command
away from the wall is untouched. Rotation and grasping are not affected by boundaries.

Integration (base frame, exact for one tick of constant command):

- translation: ``p ← p + ẋ_d' dt`` along base axes;
- rotation: ``R ← exp([k_rot u]_× dt) R``, about base-aligned axes through the EE position
  (the position does not change);
- grasp: the synergy ``σ ← clip(σ + k_grasp u₀ dt, 0, 1)`` (0 open, 1 closed), from the first
  input component.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import StrEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from sctkit.runtime import se3

Array = NDArray[np.float64]

BOUNDARY_FORCE_EPS = 1e-9
"""A boundary force ``‖f_V‖`` at or below this (N) is no boundary contact."""


class Mode(StrEnum):
    """The subset of DoFs the user's command drives (Fig. 5's mode switch)."""

    TRANSLATION = "translation"
    """``u`` is a translational velocity, ``k_trans`` (m/s)."""
    ROTATION = "rotation"
    """``u`` is an angular velocity about base axes, ``k_rot`` (rad/s)."""
    GRASP = "grasp"
    """``u₀`` is the grasp synergy's velocity, ``k_grasp`` (1/s)."""


class IntegrationStep(NamedTuple):
    """The result of one :meth:`VelocityIntegrator.step`."""

    pose: Array
    """The new desired EE pose ``x_d`` (4×4, base frame)."""
    synergy: float
    """The new grasp synergy in [0, 1]."""
    twist: Array
    """The velocity that was integrated (linear m/s, angular rad/s, base axes), after the
    boundary term; zero in grasp mode."""


def remove_into_wall(xd_dot: Array, f_v: Array) -> Array:
    """``ẋ_d − c(f_V, ẋ_d)``: the translational velocity without its component into the wall.

    Args:
        xd_dot: the commanded translational velocity ``ẋ_d`` (3, base frame).
        f_v: the boundary force ``f_V`` (3, base frame), pushing the EE out of the wall.

    Returns:
        ``ẋ_d − (ẋ_d · n) n`` with ``n = −f_V / ‖f_V‖`` if ``ẋ_d · n > 0``, else ``ẋ_d`` (a new
        array either way).
    """
    norm = math.sqrt(float(f_v @ f_v))
    if norm <= BOUNDARY_FORCE_EPS:
        return xd_dot.copy()
    n = -f_v / norm
    into = float(xd_dot @ n)
    if into <= 0.0:
        return xd_dot.copy()
    return xd_dot - into * n


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(
            f"velocity integration: {name} must be a positive finite number, got {value!r}"
        )
    return value


class VelocityIntegrator:
    """Direct control: integrates ``ẋ_d = k u`` into the desired pose and grasp synergy (§2.3.4).

    The equations, and how the boundary term is read, are in the module docstring.

    Args:
        initial_pose: the desired pose to start from (4×4, base frame).
        k_trans: maximum translational velocity (m/s).
        k_rot: maximum angular velocity (rad/s).
        k_grasp: maximum synergy velocity (1/s: full closure takes ``1 / k_grasp`` s).
        synergy: the initial grasp synergy in [0, 1].

    Raises:
        ValueError: a non-finite or non-rigid pose, a gain that is not positive, a synergy
            outside [0, 1].
    """

    def __init__(
        self,
        initial_pose: Array,
        *,
        k_trans: float = 0.1,
        k_rot: float = 0.5,
        k_grasp: float = 1.0,
        synergy: float = 0.0,
    ) -> None:
        self.k_trans = _positive("k_trans", k_trans)
        """Maximum translational velocity (m/s)."""
        self.k_rot = _positive("k_rot", k_rot)
        """Maximum angular velocity (rad/s)."""
        self.k_grasp = _positive("k_grasp", k_grasp)
        """Maximum grasp synergy velocity (1/s)."""
        self.reset(initial_pose, synergy)

    def reset(self, pose: Array, synergy: float | None = None) -> None:
        """Start integrating from ``pose`` (and ``synergy``, if given)."""
        x = np.array(pose, dtype=float)
        if x.shape != (4, 4) or not np.all(np.isfinite(x)) or not se3.is_rigid(x, tol=1e-6):
            raise ValueError(
                f"velocity integration: the pose must be a finite 4x4 rigid transform, got {x!r}"
            )
        self._pose = x
        if synergy is not None:
            s = float(synergy)
            if not 0.0 <= s <= 1.0:
                raise ValueError(f"velocity integration: synergy must be in [0, 1], got {s!r}")
            self._synergy = s

    @property
    def pose(self) -> Array:
        """The desired pose ``x_d`` (a copy)."""
        return self._pose.copy()

    @property
    def synergy(self) -> float:
        """The grasp synergy in [0, 1]."""
        return self._synergy

    def step(
        self,
        u: Sequence[float] | Array,
        mode: Mode | str,
        f_v: Sequence[float] | Array | None,
        dt: float,
    ) -> IntegrationStep:
        """Integrate one tick of the user's command.

        Args:
            u: the command, 3 components in [−1, 1] (values beyond are clipped); grasp mode
                uses ``u[0]``.
            mode: ``translation``, ``rotation`` or ``grasp``.
            f_v: the boundary wrench ``f_V`` on the EE (base frame, pushing out of the wall):
                its force, or the 6-vector wrench whose first 3 components are used; ``None``
                (or zero) when no boundary is touched. Used in translation mode only.
            dt: the tick (s), positive.

        Returns:
            The new desired pose, synergy and the integrated velocity.

        Raises:
            ValueError: a non-finite or wrongly sized ``u`` or ``f_v``, an unknown mode, a
                non-positive ``dt``.
        """
        try:
            mode = Mode(mode)
        except ValueError:
            valid = ", ".join(m.value for m in Mode)
            raise ValueError(
                f"velocity integration: unknown mode {mode!r}; valid modes: {valid}"
            ) from None
        cmd = np.asarray(u, dtype=float)
        if cmd.shape != (3,) or not np.all(np.isfinite(cmd)):
            raise ValueError(f"velocity integration: u must be 3 finite numbers, got {u!r}")
        cmd = np.clip(cmd, -1.0, 1.0)
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"velocity integration: dt must be positive and finite, got {dt!r}")
        twist = np.zeros(6)

        if mode is Mode.TRANSLATION:
            v = self.k_trans * cmd
            if f_v is not None:
                f = np.asarray(f_v, dtype=float)
                if f.shape not in ((3,), (6,)) or not np.all(np.isfinite(f)):
                    raise ValueError(
                        "velocity integration: f_v must be a finite 3-vector force or "
                        f"6-vector wrench, got {f_v!r}"
                    )
                v = remove_into_wall(v, f[:3])
            pose = self._pose.copy()
            pose[:3, 3] += v * dt
            self._pose = pose
            twist[:3] = v
        elif mode is Mode.ROTATION:
            w = self.k_rot * cmd
            angle = math.sqrt(float(w @ w)) * dt
            if angle > 0.0:
                pose = self._pose.copy()
                r = se3.axis_angle(w / math.sqrt(float(w @ w)), angle) @ pose[:3, :3]
                pose[:3, :3] = se3.quat_to_matrix(se3.matrix_to_quat(r))  # no drift from rigid
                self._pose = pose
            twist[3:] = w
        else:
            self._synergy = min(max(self._synergy + self.k_grasp * float(cmd[0]) * dt, 0.0), 1.0)
        return IntegrationStep(self._pose.copy(), self._synergy, twist)
