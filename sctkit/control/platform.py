"""Platform motion control of §2.3.2: boundary springs, admittance, wheel PI loop, odometry.

- Activation boundaries, ``(x_E, y_E)`` the EE position w.r.t. the manipulator base W
  (parameters ``[x_min; r_x]``, ``[y_min; y_max]``), exactly as the spec's piecewise
  definitions, cases tried in the order written::

      h1(x_E, y_E) = sqrt(x_E² + y_E²) − r_x   if sqrt(x_E² + y_E²) ≥ r_x
                     x_E − x_min                 if x_E < x_min
                     0                           else
      h2(y_E)      = y_E − y_max                 if y_E ≥ y_max
                     y_E − y_min                 if y_E < y_min
                     0                           else

- Commanded platform forces ``τ_b = K_WB diag(h1, h2)``, taken as the 2-vector
  ``τ_b = [K_WB,1 h1, K_WB,2 h2]``: the forward force (from h1) and the rotational torque
  about z (from h2).
- One more source of ``τ_b`` ("τ_b can be combined from different sources", §2.3.2): the
  elbow's joint limit. With a margin ``θ_e > 0`` (a state's ``whole_body.elbow_margin``), the
  chair backs away while the elbow joint is within ``θ_e`` of a limit:
  ``τ_b,1 −= K_e (θ_e − d)``, ``d`` the elbow's distance to its nearer limit, ``K_e``
  (``elbow_stiffness``, N/rad). h1 sees only where the hand is; the arm can run out of room
  at the elbow with the hand well inside the boundaries (a door swinging towards the chair:
  the hand comes in, the elbow folds to its limit at 0.6 m from the arm's base), and the
  chair backing away unfolds it.
- Admittance ``M_adm η̇_d + D_adm η_d = τ_b + τ_b^ext`` (diagonal ``M_adm``, ``D_adm``),
  integrated at the control rate with the exact discretization of the first-order lag
  (``η_d ← η_∞ + (η_d − η_∞) e^{−Δt D/M}``, ``η_∞ = (τ_b + τ_b^ext)/D_adm``; unconditionally
  stable), giving the desired chair twist ``η_d = (v, ω)``, clamped to the velocity limits.
  With a constant input it converges to ``(τ_b + τ_b^ext)/D_adm``.
- Differential drive (rear axle, wheel radius ``r``, track ``b`` read from the MJCF):
  ``φ̇_l = (v − ω b/2)/r``, ``φ̇_r = (v + ω b/2)/r``.
- PI loop on the wheel velocities: ``u = k_p e + k_i ∫e``, ``e = φ̇_d − φ̇``, clamped to the
  wheel motors' ``ctrlrange``, with anti-windup (the integrator does not grow while the output
  saturates in the direction of the error).
- Odometry: ``v = r (φ̇_r + φ̇_l)/2``, ``ω = r (φ̇_r − φ̇_l)/b`` and the planar pose
  ``(x, y, θ)`` integrated from them (midpoint heading).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from sctkit.control.gains import PlatformGains
from sctkit.sim.model import RobotModelError

__all__ = [
    "DiffDrive",
    "Odometry",
    "PlatformController",
    "WheelPI",
    "elbow_force",
    "h1",
    "h2",
    "platform_forces",
]

Array = NDArray[np.float64]


def h1(x_e: float, y_e: float, x_min: float, r_x: float) -> float:
    """The forward/backward activation of §2.3.2 (the arc ``r_x`` and the line ``x_min``)."""
    dist = math.hypot(x_e, y_e)
    if dist >= r_x:
        return dist - r_x
    if x_e < x_min:
        return x_e - x_min
    return 0.0


def h2(y_e: float, y_min: float, y_max: float) -> float:
    """The rotational activation of §2.3.2 (the lines ``y_min`` and ``y_max``)."""
    if y_e >= y_max:
        return y_e - y_max
    if y_e < y_min:
        return y_e - y_min
    return 0.0


def elbow_force(q: float, lo: float, hi: float, margin: float, stiffness: float) -> float:
    """The elbow's share of the forward force: ``−K_e (θ_e − d)`` while the elbow joint ``q``
    is within ``margin`` (``θ_e``) of its nearer limit (``d = min(q − lo, hi − q)``), else 0."""
    short = margin - min(q - lo, hi - q)
    if margin <= 0.0 or short <= 0.0:
        return 0.0
    return -stiffness * short


def platform_forces(ee_in_w: Array, gains: PlatformGains) -> Array:
    """``τ_b = [K_WB,1 h1(x_E, y_E), K_WB,2 h2(y_E)]`` for the EE position in W."""
    x_e, y_e = float(ee_in_w[0]), float(ee_in_w[1])
    return np.array(
        [
            gains.stiffness[0] * h1(x_e, y_e, gains.x_min, gains.r_x),
            gains.stiffness[1] * h2(y_e, gains.y_min, gains.y_max),
        ]
    )


# The integration steps as functions of floats: the classes below call them, and
# sctkit.sim._fastloop compiles the same code into the 1 kHz loop.


def admittance_step(
    e0: float,
    e1: float,
    tau0: float,
    tau1: float,
    m0: float,
    m1: float,
    d0: float,
    d1: float,
    l0: float,
    l1: float,
    dt: float,
) -> tuple[float, float]:
    """One exact step of ``M η̇ + D η = τ`` from ``η = (e0, e1)``, clamped to ``±(l0, l1)``."""
    inf0, inf1 = tau0 / d0, tau1 / d1
    e0 = inf0 + (e0 - inf0) * math.exp(-dt * d0 / m0)
    e1 = inf1 + (e1 - inf1) * math.exp(-dt * d1 / m1)
    return min(max(e0, -l0), l0), min(max(e1, -l1), l1)


def pi_step(
    e: float, integral: float, kp: float, ki: float, lo: float, hi: float, dt: float
) -> tuple[float, float]:
    """One wheel's PI step on the velocity error ``e``: the clamped output and the integral.
    The integral grows only where the output is not saturated in the error's direction."""
    r = kp * e + ki * (integral + e * dt)
    if not ((r > hi and e > 0) or (r < lo and e < 0)):
        integral += e * dt
    return min(max(r, lo), hi), integral


def wheel_speeds(v: float, omega: float, radius: float, track: float) -> tuple[float, float]:
    """``(φ̇_l, φ̇_r) = ((v − ω b/2)/r, (v + ω b/2)/r)``."""
    half = 0.5 * omega * track
    return (v - half) / radius, (v + half) / radius


def chair_twist(wl: float, wr: float, radius: float, track: float) -> tuple[float, float]:
    """``(v, ω) = (r (φ̇_r + φ̇_l)/2, r (φ̇_r − φ̇_l)/b)``."""
    return radius * (wr + wl) / 2.0, radius * (wr - wl) / track


def odometry_step(
    x: float, y: float, theta: float, v: float, omega: float, dt: float
) -> tuple[float, float, float]:
    """The planar pose advanced by the twist ``(v, ω)`` over ``dt`` (midpoint heading)."""
    heading = theta + 0.5 * omega * dt
    return x + v * math.cos(heading) * dt, y + v * math.sin(heading) * dt, theta + omega * dt


@dataclass(frozen=True)
class DiffDrive:
    """The chair's differential drive: wheel radius and track (m)."""

    radius: float
    track: float

    def wheel_velocities(self, v: float, omega: float) -> Array:
        """``(φ̇_l, φ̇_r)`` (rad/s) for the chair twist ``(v, ω)``."""
        return np.array(wheel_speeds(v, omega, self.radius, self.track))

    def twist(self, wl: float, wr: float) -> tuple[float, float]:
        """``(v, ω)`` of the chair from the wheel velocities (odometry model)."""
        return chair_twist(wl, wr, self.radius, self.track)

    @classmethod
    def from_model(
        cls, mj_model: Any, left: str = "wheel_left", right: str = "wheel_right", prefix: str = ""
    ) -> DiffDrive:
        """Radius (the tyre cylinder's) and track (distance of the wheel bodies) of the MJCF."""
        ids = [
            mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, prefix + n) for n in (left, right)
        ]
        if min(ids) < 0:
            raise RobotModelError(f"no wheel bodies {left!r}, {right!r} in the model")
        track = float(np.linalg.norm(mj_model.body_pos[ids[0]] - mj_model.body_pos[ids[1]]))
        radius = 0.0
        for g in range(mj_model.ngeom):
            if (
                mj_model.geom_bodyid[g] == ids[0]
                and mj_model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
            ):
                radius = float(mj_model.geom_size[g, 0])
        if radius <= 0:
            raise RobotModelError(f"wheel {left!r} has no cylinder geom")
        return cls(radius, track)


class Odometry:
    """Chair twist and planar pose ``(x, y, θ)`` integrated from the wheel velocities."""

    def __init__(self, drive: DiffDrive, pose: tuple[float, float, float] = (0.0, 0.0, 0.0)):
        self.drive = drive
        self.x, self.y, self.theta = pose
        self.v = 0.0
        self.omega = 0.0

    def update(self, wl: float, wr: float, dt: float) -> tuple[float, float, float]:
        """Advance by ``dt`` with the wheel velocities; returns the pose."""
        self.v, self.omega = self.drive.twist(wl, wr)
        self.x, self.y, self.theta = odometry_step(
            self.x, self.y, self.theta, self.v, self.omega, dt
        )
        return self.x, self.y, self.theta


class WheelPI:
    """PI on the two wheel velocities, output torques clamped to ``[lo, hi]`` (anti-windup)."""

    def __init__(self, kp: float, ki: float, lo: Array, hi: Array) -> None:
        self.kp, self.ki = kp, ki
        self.lo, self.hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        self.integral = np.zeros(2)

    def reset(self) -> None:
        self.integral = np.zeros(2)

    def step(
        self, desired: Array | Sequence[float], measured: Array | Sequence[float], dt: float
    ) -> Array:
        # on floats: for two wheels numpy's per-call overhead is most of the cost
        lo0, lo1 = self.lo.tolist()
        hi0, hi1 = self.hi.tolist()
        i0, i1 = self.integral.tolist()
        e0 = float(desired[0]) - float(measured[0])
        e1 = float(desired[1]) - float(measured[1])
        u0, i0 = pi_step(e0, i0, self.kp, self.ki, lo0, hi0, dt)
        u1, i1 = pi_step(e1, i1, self.kp, self.ki, lo1, hi1, dt)
        self.integral = np.array((i0, i1))
        return np.array((u0, u1))


class PlatformController:
    """τ_b from the EE in W, the admittance to ``η_d = (v, ω)``, wheel PI, odometry."""

    def __init__(
        self,
        gains: PlatformGains,
        drive: DiffDrive,
        torque_limits: tuple[Array, Array] = (np.array([-60.0, -60.0]), np.array([60.0, 60.0])),
    ) -> None:
        self.gains = gains
        self.drive = drive
        self.mass = np.asarray(gains.admittance_mass, dtype=float)
        self.damping = np.asarray(gains.admittance_damping, dtype=float)
        self.limits = np.array([gains.max_linear, gains.max_angular])
        self.eta = np.zeros(2)
        """The desired chair twist ``η_d = (v, ω)``."""
        self.tau_b = np.zeros(2)
        self.tau_ext = np.zeros(2)
        """``τ_b^ext`` (forward force N, yaw torque N m): what pushes the hand, added to ``τ_b``
        in whole-body mode (an external force observer's, set each SCT step by the plant)."""
        self.pi = WheelPI(gains.wheel_kp, gains.wheel_ki, *torque_limits)
        self.odometry = Odometry(drive)
        self.enabled = True
        """Whole-body mode; when off, ``η_d`` decays to zero (the chair is brought to rest)."""
        self.command: Array | None = None
        """Direct wheelchair control (the joystick driving the chair, §2.1.2's device
        *wheelchair*): a desired twist ``(v, ω)`` that replaces ``τ_b`` by ``D_adm η_cmd``, so
        the admittance turns it into ``η_d`` with its time constant ``M_adm / D_adm``; ``None``
        for whole-body mode or rest."""

    def set_boundaries(self, **bounds: float) -> None:
        """Override the activation boundaries (``x_min``, ``r_x``, ``y_min``, ``y_max``) and the
        elbow's margin (``elbow_margin``, rad), as an SCT state's ``whole_body`` parameters do."""
        unknown = set(bounds) - {"x_min", "r_x", "y_min", "y_max", "elbow_margin"}
        if unknown:
            raise ValueError(f"platform: unknown boundary {sorted(unknown)[0]!r}")
        values: dict[str, Any] = {k: float(v) for k, v in bounds.items()}
        self.gains = replace(self.gains, **values)

    @classmethod
    def from_model(
        cls, mj_model: Any, gains: PlatformGains, prefix: str = ""
    ) -> PlatformController:
        """Drive geometry and wheel torque limits (motors ``wheel_l``, ``wheel_r``) of the MJCF."""
        lo, hi = [], []
        for name in ("wheel_l", "wheel_r"):
            aid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + name)
            if aid < 0:
                raise RobotModelError(f"no wheel motor {prefix + name!r}")
            lo.append(float(mj_model.actuator_ctrlrange[aid, 0]))
            hi.append(float(mj_model.actuator_ctrlrange[aid, 1]))
        return cls(
            gains, DiffDrive.from_model(mj_model, prefix=prefix), (np.array(lo), np.array(hi))
        )

    def admittance(self, tau: Array, dt: float) -> Array:
        """One exact step of ``M η̇ + D η = τ``; returns ``η_d`` (clamped to the limits)."""
        m0, m1 = self.mass.tolist()
        d0, d1 = self.damping.tolist()
        l0, l1 = self.limits.tolist()
        e0, e1 = self.eta.tolist()
        self.eta = np.array(
            admittance_step(e0, e1, float(tau[0]), float(tau[1]), m0, m1, d0, d1, l0, l1, dt)
        )
        return self.eta

    def step(
        self,
        ee_in_w: Array,
        wheel_velocities: Array,
        dt: float,
        tau_ext: Array | None = None,
        elbow: tuple[float, float, float] | None = None,
    ) -> Array:
        """One control tick: the wheel torques ``(u_l, u_r)`` (N m).

        Args:
            ee_in_w: The EE position in the manipulator base W (x, y used).
            wheel_velocities: Measured ``(φ̇_l, φ̇_r)`` (rad/s).
            dt: The tick (s).
            tau_ext: ``τ_b^ext`` (forward force, torque), e.g. from an external force observer;
                ``None``: :attr:`tau_ext`.
            elbow: The elbow joint's position and its limits ``(q, lo, hi)`` (rad), for the
                gains' ``elbow_margin`` (:func:`elbow_force`); ``None``: not measured.
        """
        if self.command is not None:
            self.tau_b = self.damping * np.clip(self.command, -self.limits, self.limits)
            tau = self.tau_b
        else:
            self.tau_b = platform_forces(ee_in_w, self.gains) if self.enabled else np.zeros(2)
            if self.enabled and elbow is not None:
                g = self.gains
                self.tau_b[0] += elbow_force(*elbow, g.elbow_margin, g.elbow_stiffness)
            ext = self.tau_ext if tau_ext is None else np.asarray(tau_ext, float)
            tau = self.tau_b + ext if self.enabled else self.tau_b
        eta = self.admittance(tau, dt)
        wl, wr = float(wheel_velocities[0]), float(wheel_velocities[1])
        self.odometry.update(wl, wr, dt)
        desired = self.drive.wheel_velocities(float(eta[0]), float(eta[1]))
        return self.pi.step(desired, (wl, wr), dt)
