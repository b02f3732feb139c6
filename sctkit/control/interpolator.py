"""The frame interpolator of §2.3.5: the 30 Hz SCT target ``X_sct`` as a smooth 1 kHz trajectory.

Shared control computes a desired EE pose ``X_sct`` at ``1/T_s = 30`` Hz; the Cartesian
impedance controller runs at 1 kHz and needs a desired pose that is continuous in position and
velocity and never faster than the state's velocity limits. Following the spec (and its
reference [10], Weitschat et al.), the interpolator has two stages:

1. **Reference** ``r(t)``: when a target ``X_b = (p_b, q_b)`` arrives at ``t_a``, a linear
   segment starts at the reference's own pose ``X_a = r(t_a) = (p_a, q_a)`` (so ``r`` is
   continuous)::

       s(t)   = clip((t − t_a) / T_q, 0, 1)
       p_r(t) = p_a + s(t) (p_b − p_a)
       q_r(t) = slerp(q_a, q_b, s(t)) = exp(s(t) φ) ⊗ q_a,   φ = log(q_b ⊗ q_a⁻¹)

   with the shortest rotation ``φ`` (``|φ| ≤ π``) and the interpolation time::

       T_m = max(‖p_b − p_a‖ / v_max, |φ| / ω_max),    T_q = max(T_m, T_s)

   so ``‖ṗ_r‖ ≤ v_max`` and ``‖ω_r‖ ≤ ω_max`` by construction, and the reference never moves
   faster than the source signal (``T_q ≥ T_s``).

2. **Filter**: the piecewise linear reference has velocity steps; a critically damped
   second-order filter (natural frequency ``ω_n``, default ``2π · 10 Hz``) smooths them::

       p̈ = ω_n² (p_r − p) − 2 ω_n ṗ
       ω̇ = −ω_n² e − 2 ω_n ω,   ė = ω − ω_r,   with  q = exp(e) ⊗ q_r

   (the orientation error ``e`` is the base-frame rotation vector from the reference to the
   output; this is the translational law on the tangent space of SO(3), exact to first order
   in ``e``, which stays below ``2 ω_max / ω_n``). Each tick is integrated **exactly** for a
   reference moving at its chord velocity over the tick (first-order hold), not by an Euler
   step, so there is no discretisation overshoot.

**Why the output never exceeds the limits.** The filter's impulse response
``h(t) = ω_n² t e^{−ω_n t}`` is non-negative and integrates to 1, and the output velocity is
``v = h * v_r`` (starting at rest on the reference). Hence ``‖v(t)‖ ≤ ∫ h ‖v_r‖ ≤ v_max``: a
critically damped filter does not overshoot in velocity, and the position step of a tick, the
mean of ``v`` over it, is at most ``v_max · dt``. The same bound holds for the angular velocity
in the linearised error dynamics. What is left (rounding, the second-order terms of the
rotation error, lowering the limits while moving faster than the new ones) is caught by a final
guard that clamps every tick's position and rotation increment to ``limit · dt`` and the
reported velocities to ``limit``; it is inactive in normal operation. The same argument bounds
the velocity change of a tick by ``(2 ω_n / e) · limit · dt`` (``h`` rises to ``ω_n / e`` and
falls back to 0), which is what "continuous in velocity" means at 1 kHz.

Bad input: a target or time that is not finite, or a target that is not a rigid transform, is
refused with :class:`ValueError` (the watchdog holds the robot); a *stale* target is not the
interpolator's business, it keeps converging to the last one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from sctkit.runtime import se3

Array = NDArray[np.float64]

SAMPLE_TIME = 1.0 / 30.0
"""``T_s``: the sample time of the shared control module (s)."""

DEFAULT_NATURAL_FREQUENCY = 2.0 * math.pi * 10.0
"""``ω_n`` of the filter (rad/s): 10 Hz, well below the 500 Hz Nyquist limit of the 1 kHz loop
and fast enough that the filter lags a constant velocity by only ``2 v / ω_n`` (~32 ms)."""

DEFAULT_MAX_VELOCITY = 0.1
"""Translational velocity limit ``v_max`` (m/s) until a state sets its own."""

DEFAULT_MAX_ANGULAR_VELOCITY = 0.5
"""Rotational velocity limit ``ω_max`` (rad/s) until a state sets its own."""


Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
# The tick works on tuples of Python floats: on 3- and 4-vectors, numpy's per-call overhead
# costs more than the arithmetic (a tick on numpy arrays took ~37 µs, on floats ~12 µs).


def _qmul(a: Quat, b: Quat) -> Quat:
    """Quaternion product ``a ⊗ b`` (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _qconj(q: Quat) -> Quat:
    """``q⁻¹`` of a unit quaternion."""
    return (q[0], -q[1], -q[2], -q[3])


def _qlog(q: Quat) -> Vec3:
    """Rotation vector of the unit quaternion ``q``, the shortest one (angle in [0, π])."""
    w, x, y, z = q
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = math.sqrt(x * x + y * y + z * z)
    f = 2.0 / w if n < 1e-12 else 2.0 * math.atan2(n, w) / n  # θ / n → 2 / w as n → 0
    return (f * x, f * y, f * z)


def _qexp(r: Vec3) -> Quat:
    """Unit quaternion of the rotation vector ``r``."""
    x, y, z = r
    theta = math.sqrt(x * x + y * y + z * z)
    if theta < 1e-12:
        n = math.sqrt(1.0 + 0.25 * theta * theta)
        return (1.0 / n, 0.5 * x / n, 0.5 * y / n, 0.5 * z / n)
    s = math.sin(0.5 * theta) / theta
    return (math.cos(0.5 * theta), s * x, s * y, s * z)


def _scale(v: Vec3, k: float) -> Vec3:
    return (v[0] * k, v[1] * k, v[2] * k)


def _add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _norm(v: Vec3) -> float:
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def _position(x: Array) -> Vec3:
    """The translation of a pose, as floats."""
    return (float(x[0, 3]), float(x[1, 3]), float(x[2, 3]))


def _orientation(x: Array) -> Quat:
    """The unit quaternion ``(w, x, y, z)`` of a pose, as floats."""
    w, i, j, k = se3.matrix_to_quat(x[:3, :3]).tolist()
    return (w, i, j, k)


def _clamp(v: Vec3, limit: float) -> Vec3:
    """``v`` scaled down to norm ``limit`` if longer."""
    n = _norm(v)
    return _scale(v, limit / n) if n > limit else v


def _check_limit(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(
            f"frame interpolator: {name} must be a positive finite number, got {value!r}"
        )
    return value


def _check_pose(name: str, x: Array | Sequence[Sequence[float]]) -> Array:
    pose = np.array(x, dtype=float)
    if pose.shape != (4, 4):
        raise ValueError(f"frame interpolator: {name} must be a 4x4 pose, got shape {pose.shape}")
    if not np.all(np.isfinite(pose)):
        raise ValueError(f"frame interpolator: {name} has non-finite values (NaN or inf): {pose!r}")
    if not se3.is_rigid(pose, tol=1e-6):
        raise ValueError(f"frame interpolator: {name} is not a rigid transform: {pose!r}")
    return pose


def _check_time(t: float) -> float:
    t = float(t)
    if not math.isfinite(t):
        raise ValueError(f"frame interpolator: time must be finite, got {t!r}")
    return t


def _pose_matrix(p: Vec3, q: Quat, out: Array) -> None:
    """The top 3×4 of the pose at ``p`` with unit quaternion ``q`` into ``out``
    (``se3.quat_to_matrix``'s expressions)."""
    qw, qx, qy, qz = q
    out[0, 0] = 1 - 2 * (qy * qy + qz * qz)
    out[0, 1] = 2 * (qx * qy - qw * qz)
    out[0, 2] = 2 * (qx * qz + qw * qy)
    out[1, 0] = 2 * (qx * qy + qw * qz)
    out[1, 1] = 1 - 2 * (qx * qx + qz * qz)
    out[1, 2] = 2 * (qy * qz - qw * qx)
    out[2, 0] = 2 * (qx * qz - qw * qy)
    out[2, 1] = 2 * (qy * qz + qw * qx)
    out[2, 2] = 1 - 2 * (qx * qx + qy * qy)
    out[0, 3], out[1, 3], out[2, 3] = p


def _reference(
    p_a: Vec3, q_a: Quat, dp: Vec3, phi: Vec3, t_a: float, t_q: float, t: float
) -> tuple[Vec3, Quat]:
    """``r(t)`` of the segment from ``(p_a, q_a)`` at ``t_a`` by ``(dp, φ)`` in ``T_q``."""
    s = min(max((t - t_a) / t_q, 0.0), 1.0)
    return _add(p_a, _scale(dp, s)), _qmul(_qexp(_scale(phi, s)), q_a)


def _advance(
    p0: Vec3,
    q0: Quat,
    v0: Vec3,
    w0: Vec3,
    p_ref: Vec3,
    q_ref: Quat,
    reference: tuple[Vec3, Quat],
    dt: float,
    wn: float,
    v_max: float,
    w_max: float,
) -> tuple[Vec3, Quat, Vec3, Vec3, Vec3, Quat]:
    """One tick of the filter (``dt > 0``): from the output ``(p0, q0)``, its velocity
    ``(v0, w0)`` and the reference of the last tick to the new ``reference``; returns the new
    output, its velocity and the reference (to keep for the next tick).

    A function of floats and tuples only: :meth:`FrameInterpolator.step` runs it in Python and
    :mod:`sctkit.sim._fastloop` compiles the same code into the 1 kHz loop."""
    decay = math.exp(-wn * dt)
    p_r, q_r = reference

    # translation: the exact solution for a reference moving at its chord velocity
    e, v = _filter_exact(
        _sub(p0, p_ref),
        v0,
        _scale(_sub(p_r, p_ref), 1.0 / dt),
        wn,
        dt,
        decay,
    )
    p = _add(p_r, e)
    # rotation: the same law on the rotation vector e of q = exp(e) ⊗ q_r
    q_ref_inv = _qconj(q_ref)
    e, w = _filter_exact(
        _qlog(_qmul(q0, q_ref_inv)),
        w0,
        _scale(_qlog(_qmul(q_r, q_ref_inv)), 1.0 / dt),
        wn,
        dt,
        decay,
    )
    q = _qmul(_qexp(e), q_r)

    # the guard: increments within limit · dt, velocities within the limits
    p = _add(p0, _clamp(_sub(p, p0), v_max * dt))
    rot = _qlog(_qmul(q, _qconj(q0)))
    if _norm(rot) > w_max * dt:
        q = _qmul(_qexp(_clamp(rot, w_max * dt)), q0)
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    q = (q[0] / n, q[1] / n, q[2] / n, q[3] / n)
    return p, q, _clamp(v, v_max), _clamp(w, w_max), p_r, q_r


class FrameInterpolator:
    """Linear + slerp interpolation towards ``X_sct``, then a critically damped filter (§2.3.5).

    The equations, and why the output stays within the limits, are in the module docstring.
    Call :meth:`set_target` whenever the SCT step produces a new ``X_sct`` (30 Hz) and
    :meth:`step` every control tick (1 kHz). All poses and twists are in the base frame.

    Args:
        initial_pose: the pose to start from, at rest (usually the EE's current pose).
        t0: the time of ``initial_pose`` (s).
        max_velocity: ``v_max`` (m/s).
        max_angular_velocity: ``ω_max`` (rad/s).
        natural_frequency: ``ω_n`` of the filter (rad/s).
        sample_time: ``T_s``, the shortest interpolation time (s).

    Raises:
        ValueError: a non-finite or non-rigid pose, or a limit that is not positive.
    """

    def __init__(
        self,
        initial_pose: Array,
        *,
        t0: float = 0.0,
        max_velocity: float = DEFAULT_MAX_VELOCITY,
        max_angular_velocity: float = DEFAULT_MAX_ANGULAR_VELOCITY,
        natural_frequency: float = DEFAULT_NATURAL_FREQUENCY,
        sample_time: float = SAMPLE_TIME,
    ) -> None:
        self._wn = _check_limit("natural_frequency", natural_frequency)
        """``ω_n`` (rad/s)."""
        self._ts = _check_limit("sample_time", sample_time)
        """``T_s`` (s)."""
        self._v_max = _check_limit("max_velocity", max_velocity)
        self._w_max = _check_limit("max_angular_velocity", max_angular_velocity)
        self.reset(initial_pose, t0)

    # -- state -------------------------------------------------------------------------------

    def reset(self, pose: Array, t: float) -> None:
        """Put the output, the reference and the target at ``pose``, at rest, at time ``t``.

        This is a deliberate jump (e.g. after the watchdog held the robot at its measured pose);
        continuity holds from here on.
        """
        x = _check_pose("pose", pose)
        self._t = _check_time(t)
        p, q = _position(x), _orientation(x)
        zero: Vec3 = (0.0, 0.0, 0.0)
        # the filter's output and its velocity
        self._p, self._q = p, q
        self._v, self._w = zero, zero
        # the reference at the last tick
        self._p_ref, self._q_ref = p, q
        # the current segment: from (p_a, q_a) at t_a by (dp, phi) in T_q
        self._target = x
        self._t_a = self._t
        self._p_a, self._q_a = p, q
        self._dp, self._phi = zero, zero
        self._t_q = self._ts

    @property
    def natural_frequency(self) -> float:
        """``ω_n`` of the filter (rad/s)."""
        return self._wn

    @property
    def limits(self) -> tuple[float, float]:
        """``(v_max, ω_max)`` in m/s and rad/s."""
        return self._v_max, self._w_max

    @property
    def target(self) -> Array:
        """The last target pose (a copy)."""
        return self._target.copy()

    @property
    def interpolation_time(self) -> float:
        """``T_q`` of the current segment (s)."""
        return self._t_q

    @property
    def pose(self) -> Array:
        """The output pose of the last tick."""
        out = np.empty((4, 4))
        out[3] = (0.0, 0.0, 0.0, 1.0)
        _pose_matrix(self._p, self._q, out)
        return out

    @property
    def twist(self) -> Array:
        """The output velocity of the last tick: linear (m/s) then angular (rad/s), base axes."""
        return np.array(self._v + self._w)

    # -- the state as numbers (the compiled 1 kHz loop) -------------------------------------

    STATE_SIZE = 39
    """Length of :meth:`export_state`'s vector."""

    def export_state(self) -> Array:
        """The whole state as one vector: ``t``, the output ``p, q, v, w``, the last tick's
        reference ``p_r, q_r``, the segment ``t_a, p_a, q_a, dp, φ, T_q`` and ``ω_n, v_max,
        ω_max`` (:mod:`sctkit.sim._fastloop` runs the ticks on it, :meth:`import_state` takes
        it back)."""
        return np.array(
            (
                *(self._t, *self._p, *self._q, *self._v, *self._w, *self._p_ref, *self._q_ref),
                *(self._t_a, *self._p_a, *self._q_a, *self._dp, *self._phi, self._t_q),
                *(self._wn, self._v_max, self._w_max),
            )
        )

    def import_state(self, state: Array) -> None:
        """Take back the ticks' part of :meth:`export_state` (``t``, output, reference)."""
        x = state.tolist()
        self._t = x[0]
        self._p, self._q = (x[1], x[2], x[3]), (x[4], x[5], x[6], x[7])
        self._v, self._w = (x[8], x[9], x[10]), (x[11], x[12], x[13])
        self._p_ref, self._q_ref = (x[14], x[15], x[16]), (x[17], x[18], x[19], x[20])

    # -- inputs ------------------------------------------------------------------------------

    def set_limits(self, max_velocity: float, max_angular_velocity: float) -> None:
        """Set ``v_max`` and ``ω_max`` (a template state's ``robot.interpolator``).

        The current segment is re-planned from the reference's pose now to the same target with
        the new limits, so the reference stays continuous. If the output is moving faster than
        the new limits, its velocity is scaled down at the next tick (the one velocity step the
        interpolator ever makes: it cannot both obey a lower limit at once and be continuous).

        Raises:
            ValueError: a limit that is not a positive finite number.
        """
        self._v_max = _check_limit("max_velocity", max_velocity)
        self._w_max = _check_limit("max_angular_velocity", max_angular_velocity)
        self._start_segment(self._target, self._t)

    def set_target(self, x: Array, t: float) -> None:
        """A new ``X_sct`` arrived at time ``t``: start a segment towards it.

        The segment starts at the reference's pose at ``max(t, last tick)``, so the reference is
        continuous even for a target stamped before the last tick.

        Raises:
            ValueError: a non-finite or non-rigid ``x``, or a non-finite ``t``.
        """
        target = _check_pose("target X_sct", x)
        t = _check_time(t)
        self._start_segment(target, max(t, self._t))

    def _start_segment(self, target: Array, t: float) -> None:
        p_a, q_a = self._reference(t)
        p_b, q_b = _position(target), _orientation(target)
        self._target = target
        self._t_a = t
        self._p_a, self._q_a = p_a, q_a
        self._dp = _sub(p_b, p_a)
        self._phi = _qlog(_qmul(q_b, _qconj(q_a)))
        t_m = max(_norm(self._dp) / self._v_max, _norm(self._phi) / self._w_max)
        self._t_q = max(t_m, self._ts)

    def _reference(self, t: float) -> tuple[Vec3, Quat]:
        return _reference(self._p_a, self._q_a, self._dp, self._phi, self._t_a, self._t_q, t)

    # -- the tick ----------------------------------------------------------------------------

    def step(self, t: float) -> tuple[Array, Array]:
        """Advance to time ``t`` (one control tick) and return the output.

        Returns:
            ``(pose, twist)``: the 4×4 desired pose and its velocity (linear m/s, then angular
            rad/s, base axes).

        Raises:
            ValueError: ``t`` not finite, or earlier than the last tick.
        """
        t = _check_time(t)
        dt = t - self._t
        if dt < 0.0:
            raise ValueError(f"frame interpolator: time went backwards ({t!r} < {self._t!r})")
        if dt == 0.0:
            return self.pose, self.twist
        p, q, v, w, p_r, q_r = _advance(
            self._p,
            self._q,
            self._v,
            self._w,
            self._p_ref,
            self._q_ref,
            self._reference(t),
            dt,
            self._wn,
            self._v_max,
            self._w_max,
        )
        self._t = t
        self._p, self._q, self._v, self._w = p, q, v, w
        self._p_ref, self._q_ref = p_r, q_r
        return self.pose, self.twist


def _filter_exact(
    e0: Vec3, v0: Vec3, rd: Vec3, wn: float, dt: float, decay: float
) -> tuple[Vec3, Vec3]:
    """One exact step of ``ë = −ω_n² e − 2 ω_n (ė + ṙ)`` for a constant reference velocity ``ṙ``.

    ``e = x − r`` is the error to the reference and ``v = ė + ṙ`` the output velocity. With the
    steady lag ``e_ss = −2 ṙ / ω_n`` and ``ẽ = e − e_ss`` (critically damped, homogeneous)::

        ẽ(τ) = e^{−ω_n τ} (ẽ₀ + c τ),   ẽ'(τ) = e^{−ω_n τ} (ẽ'₀ − ω_n c τ),   c = ẽ'₀ + ω_n ẽ₀

    Returns:
        The error to the reference at the end of the step and the output velocity there.
    """
    # the same per-axis expressions, unrolled (this runs twice per 1 kHz tick)
    e_ss0, e_ss1, e_ss2 = -2.0 * rd[0] / wn, -2.0 * rd[1] / wn, -2.0 * rd[2] / wn
    a0, a1, a2 = e0[0] - e_ss0, e0[1] - e_ss1, e0[2] - e_ss2
    b0, b1, b2 = v0[0] - rd[0], v0[1] - rd[1], v0[2] - rd[2]
    c0, c1, c2 = b0 + wn * a0, b1 + wn * a1, b2 + wn * a2
    return (
        (
            e_ss0 + decay * (a0 + c0 * dt),
            e_ss1 + decay * (a1 + c1 * dt),
            e_ss2 + decay * (a2 + c2 * dt),
        ),
        (
            rd[0] + decay * (b0 - wn * dt * c0),
            rd[1] + decay * (b1 - wn * dt * c1),
            rd[2] + decay * (b2 - wn * dt * c2),
        ),
    )
