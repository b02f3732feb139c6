"""Wheel odometry from quantised encoders, with a seeded error model, so that it drifts.

The chair's pose in the world state comes from here, not from the simulator's ground truth
(§2.4.4: anchors are tracked "taking into consideration wheelchair odometry"). Each update
takes the two driven wheels' true absolute angles and

1. quantises them as an encoder does: ``n = round(φ / Δ)``, ``Δ = 2π / ticks_per_rev``;
2. adds slip to each wheel's increment ``Δn``: ``δφ = Δ (Δn + slip · sqrt(|Δn|) · N(0, 1))``
   (independent per tick, so the variance grows with the distance rolled, not with time);
3. integrates ``δφ`` through the differential-drive model of :mod:`sctkit.control.platform`
   (:func:`~sctkit.control.platform.chair_twist`, then
   :func:`~sctkit.control.platform.odometry_step` over one unit step) with *miscalibrated*
   geometry: each wheel's radius ``r (1 + e_l)``, ``r (1 + e_r)`` and the track ``b (1 + e_b)``,
   ``e_l, e_r ~ U(±radius_error)``, ``e_b ~ U(±track_error)``, drawn once from the seed.

Unequal radii turn a straight drive into an arc and a wrong track scales every turn: the drift
of real wheel odometry. A four-wheeled chair turning on its casters scrubs, so that the wheels'
difference overstates a docking's turn by degrees; with ``gyro`` (the default) the heading
integrates a yaw gyro's rate instead, with its bias (drawn once, ± ``gyro_bias``) and white
noise, as wheelchair robots do. With every error zero the pose is the platform's
:class:`~sctkit.control.platform.Odometry` of the quantised angles.
"""

from __future__ import annotations

import math

import numpy as np

from sctkit.control.platform import DiffDrive, chair_twist, odometry_step
from sctkit.perception.parameters import OdometryParameters
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = ["WheelOdometry"]


def _planar(T: Array) -> tuple[float, float, float]:
    """``(x, y, θ)`` of a pose (its heading about z)."""
    return float(T[0, 3]), float(T[1, 3]), math.atan2(float(T[1, 0]), float(T[0, 0]))


class WheelOdometry:
    """The chair's pose integrated from the wheel encoders, with calibration error and slip."""

    def __init__(
        self,
        drive: DiffDrive,
        start: Array,
        params: OdometryParameters | None = None,
        *,
        phi: tuple[float, float] = (0.0, 0.0),
        axle: float = 0.0,
    ) -> None:
        """Odometry starting at ``start``.

        Args:
            drive: The true wheel radius and track (the model's).
            start: ``T_world_base`` at the start (4x4); the chair moves in the plane, level,
                at the start's height.
            params: Encoder resolution and error model (default: the defaults).
            phi: The wheels' absolute angles at the start (rad), left and right.
            axle: The driven axle's x in the base frame (m): the wheels move the axle's
                midpoint, and the base frame is carried round it.
        """
        self.drive = drive
        self.params = params or OdometryParameters()
        self._rng = np.random.default_rng(self.params.seed)
        p = self.params
        e_l, e_r = self._rng.uniform(-p.radius_error, p.radius_error, 2)
        e_b = self._rng.uniform(-p.track_error, p.track_error)
        self.radii = (drive.radius * (1.0 + float(e_l)), drive.radius * (1.0 + float(e_r)))
        """The wheel radii the odometry believes (m), left and right."""
        self.track = drive.track * (1.0 + float(e_b))
        """The track the odometry believes (m)."""
        self._tick = 2.0 * math.pi / p.ticks_per_rev
        self._ticks = self._count(phi)
        self._start = np.array(start, dtype=float)
        self.axle = float(axle)
        x, y, self.theta = _planar(self._start)  # the axle's midpoint from here on
        self.x = x + self.axle * math.cos(self.theta)
        self.y = y + self.axle * math.sin(self.theta)
        sign = np.random.default_rng((self.params.seed, 1)).choice((-1.0, 1.0))  # own stream
        self.gyro_bias = float(sign) * self.params.gyro_bias

    def _count(self, phi: tuple[float, float]) -> tuple[int, int]:
        return round(phi[0] / self._tick), round(phi[1] / self._tick)

    def _travel(self, dn: int) -> float:
        """A wheel's measured angle increment (rad) for ``dn`` ticks, with slip."""
        slip = self.params.slip * math.sqrt(abs(dn)) * self._rng.standard_normal() if dn else 0.0
        return self._tick * (dn + slip)

    def update(
        self, phi_left: float, phi_right: float, turn: float | None = None, dt: float = 0.0
    ) -> Array:
        """Advance to the wheels' new absolute angles (rad); returns :attr:`pose`.

        Args:
            turn: The chair's true heading change since the last update (rad), which the yaw
                gyro measures over ``dt`` (s) with its bias and noise; with ``gyro`` on, the
                heading integrates it instead of the wheels' difference. None: the wheels.

        A non-finite angle is ignored (the encoders keep their count).
        """
        if not (math.isfinite(phi_left) and math.isfinite(phi_right)):
            return self.pose
        ticks = self._count((phi_left, phi_right))
        dl = self._travel(ticks[0] - self._ticks[0])
        dr = self._travel(ticks[1] - self._ticks[1])
        self._ticks = ticks
        # chair_twist with unequal radii: v = (r_r dr + r_l dl)/2, ω = (r_r dr − r_l dl)/b
        rl, rr = self.radii
        v, omega = chair_twist(dl * rl, dr * rr, 1.0, self.track)
        p = self.params
        if p.gyro and turn is not None and math.isfinite(turn) and dt >= 0:
            noise = p.gyro_noise * math.sqrt(dt) * float(self._rng.standard_normal())
            omega = turn + self.gyro_bias * dt + noise
        self.x, self.y, self.theta = odometry_step(self.x, self.y, self.theta, v, omega, 1.0)
        return self.pose

    @property
    def pose(self) -> Array:
        """``T_world_base`` as odometry has it (4x4: level, at the start pose's height)."""
        T = se3.identity()
        T[:3, :3] = se3.rpy_matrix(0.0, 0.0, self.theta)
        T[:3, 3] = (
            self.x - self.axle * math.cos(self.theta),
            self.y - self.axle * math.sin(self.theta),
            self._start[2, 3],
        )
        return T
