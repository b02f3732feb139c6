"""The frame interpolator (§2.3.5): 30 Hz targets in, a 1 kHz trajectory out that never exceeds
its velocity limits and is continuous in position and velocity."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sctkit.control.interpolator import (
    SAMPLE_TIME,
    FrameInterpolator,
    _qconj,
    _qexp,
    _qlog,
    _qmul,
)
from sctkit.runtime import se3
from tests.strategies import poses, unit_quats

SETTINGS = settings(deadline=None, max_examples=25)
DT = 1e-3
REL = 1e-9  # relative tolerance on the limits (rounding)
ABS = 1e-12


@dataclass
class Trace:
    """Every tick's output, and the largest speeds and steps seen."""

    poses: list[np.ndarray] = field(default_factory=list)
    twists: list[np.ndarray] = field(default_factory=list)


def run(fi: FrameInterpolator, targets: dict[int, np.ndarray], ticks: int, k0: int = 0) -> Trace:
    """Tick ``fi`` from tick ``k0`` on; ``targets[k]`` arrives just before tick ``k``."""
    trace = Trace([fi.pose], [fi.twist])
    for k in range(k0 + 1, k0 + ticks + 1):
        t = k * DT
        if k in targets:
            fi.set_target(targets[k], t - 0.5 * DT)
        pose, twist = fi.step(t)
        trace.poses.append(pose)
        trace.twists.append(twist)
    return trace


def check_limits_and_continuity(trace: Trace, v_max: float, w_max: float, wn: float) -> None:
    # a velocity step of a tick is at most (2 ω_n / e) limit dt (see the module docstring)
    accel = (2.0 * wn / math.e + wn * wn * DT) * DT
    for a, b, ta, tb in zip(
        trace.poses, trace.poses[1:], trace.twists, trace.twists[1:], strict=False
    ):
        assert se3.is_rigid(b, tol=1e-12)
        dp, dr = se3.distance(a, b)
        assert dp <= v_max * DT * (1 + REL) + ABS  # position continuous, speed (FD) limited
        assert dr <= w_max * DT * (1 + REL) + ABS
        assert np.linalg.norm(tb[:3]) <= v_max * (1 + REL) + ABS  # returned twist limited
        assert np.linalg.norm(tb[3:]) <= w_max * (1 + REL) + ABS
        assert np.linalg.norm(tb[:3] - ta[:3]) <= accel * v_max * (1 + 1e-6) + ABS
        assert np.linalg.norm(tb[3:] - ta[3:]) <= accel * w_max * (1 + 1e-6) + ABS


@SETTINGS
@given(
    start=poses(),
    targets=st.lists(poses(), min_size=1, max_size=30),
    v_max=st.floats(0.02, 1.5),
    w_max=st.floats(0.1, 4.0),
    hz=st.floats(10.0, 40.0),
)
def test_random_30hz_targets_with_jumps_stay_within_the_limits_and_continuous(
    start: np.ndarray, targets: list[np.ndarray], v_max: float, w_max: float, hz: float
) -> None:
    fi = FrameInterpolator(start, max_velocity=v_max, max_angular_velocity=w_max)
    period = round(1.0 / hz / DT)
    schedule = {1 + i * period: x for i, x in enumerate(targets)}
    trace = run(fi, schedule, ticks=len(targets) * period + 200)
    check_limits_and_continuity(trace, v_max, w_max, fi.natural_frequency)


@pytest.mark.parametrize(
    ("first", "second", "saturated"),
    [
        # translation-dominated: reverses while at full speed
        (
            se3.make([1.0, 0.5, -0.3], np.array([0.9, 0.1, 0.3, 0.0]) / math.sqrt(0.91)),
            se3.make([-1.0, 0, 0]),
            0,
        ),
        # rotation-dominated: turns about another axis while at full rate
        (se3.make([0.1, 0, 0], (0.0, 0.0, 0.0, 1.0)), se3.make([0, 0, 0], (0.0, 1.0, 0.0, 0.0)), 1),
    ],
)
def test_saturated_motion_reaches_the_limits_without_exceeding_them(
    first: np.ndarray, second: np.ndarray, saturated: int
) -> None:
    fi = FrameInterpolator(np.eye(4), max_velocity=0.2, max_angular_velocity=0.5)
    trace = run(fi, {1: first, 2000: second}, ticks=10000)
    check_limits_and_continuity(trace, 0.2, 0.5, fi.natural_frequency)
    peak = max(np.linalg.norm(tw[3 * saturated : 3 * saturated + 3]) for tw in trace.twists)
    assert peak == pytest.approx((0.2, 0.5)[saturated], rel=1e-6)  # the limit is used
    np.testing.assert_allclose(trace.poses[-1], second, atol=1e-9)


def test_the_first_tick_after_a_jump_starts_from_rest() -> None:
    fi = FrameInterpolator(np.eye(4), max_velocity=0.5)
    fi.set_target(se3.make([0.3, 0.0, 0.0]), 0.0)
    _, twist = fi.step(DT)
    assert 0.0 < twist[0] < 0.05 * 0.5  # ramps up, no velocity step


@settings(deadline=None, max_examples=12)
@given(start=poses(), target=poses(), v_max=st.floats(0.5, 2.0), w_max=st.floats(1.0, 4.0))
def test_converges_to_a_fixed_target(
    start: np.ndarray, target: np.ndarray, v_max: float, w_max: float
) -> None:
    fi = FrameInterpolator(start, max_velocity=v_max, max_angular_velocity=w_max)
    fi.set_target(target, 0.0)
    t_q = fi.interpolation_time
    dp, dr = se3.distance(start, target)
    assert t_q == pytest.approx(max(dp / v_max, dr / w_max, SAMPLE_TIME), rel=1e-9)
    ticks = math.ceil((t_q + 1.0) / DT)
    for k in range(1, ticks + 1):
        pose, twist = fi.step(k * DT)
    np.testing.assert_allclose(pose, target, atol=1e-9)
    np.testing.assert_allclose(twist, np.zeros(6), atol=1e-9)


def test_slerp_takes_the_short_way() -> None:
    # 200° about +z is 160° about −z
    target = se3.make(
        [0, 0, 0], (math.cos(math.radians(100)), 0.0, 0.0, math.sin(math.radians(100)))
    )
    fi = FrameInterpolator(np.eye(4), max_angular_velocity=2.0)
    fi.set_target(target, 0.0)
    assert fi.interpolation_time == pytest.approx(math.radians(160) / 2.0)
    trace = run(fi, {}, ticks=3000)
    for pose in trace.poses:
        angle = se3.rotation_angle(pose[:3, :3])
        assert angle <= math.radians(160) + 1e-9
        assert pose[1, 0] <= 1e-12  # sin of the yaw: turning clockwise
    for twist in trace.twists:
        assert twist[5] <= 1e-12
    np.testing.assert_allclose(trace.poses[-1], target, atol=1e-9)


@SETTINGS
@given(q0=unit_quats(), q1=unit_quats(), s=st.floats(0.0, 1.0))
def test_the_reference_is_slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> None:
    assume(abs(float(q0 @ q1)) > 1e-6)  # the short way is defined
    a, b = tuple(q0.tolist()), tuple(q1.tolist())
    phi = _qlog(_qmul(b, _qconj(a)))
    ours = _qmul(_qexp((s * phi[0], s * phi[1], s * phi[2])), a)
    ref = se3.slerp(q0, q1, s)
    np.testing.assert_allclose(se3.quat_to_matrix(ours), se3.quat_to_matrix(ref), atol=1e-9)


def test_lowering_the_limits_while_moving_keeps_the_new_limits() -> None:
    fi = FrameInterpolator(np.eye(4), max_velocity=0.5, max_angular_velocity=2.0)
    far = se3.make([2.0, 0.0, 0.0], (0.0, 0.0, 0.0, 1.0))
    run(fi, {1: far}, ticks=500)
    assert np.linalg.norm(fi.twist[:3]) > 0.4
    fi.set_limits(0.05, 0.2)
    assert fi.limits == (0.05, 0.2)
    trace = run(fi, {}, ticks=2000, k0=500)
    for a, b, tw in zip(trace.poses, trace.poses[1:], trace.twists[1:], strict=False):
        dp, dr = se3.distance(a, b)
        assert dp <= 0.05 * DT * (1 + REL) + ABS
        assert dr <= 0.2 * DT * (1 + REL) + ABS
        assert np.linalg.norm(tw[:3]) <= 0.05 * (1 + REL)
        assert np.linalg.norm(tw[3:]) <= 0.2 * (1 + REL)


def test_a_target_stamped_before_the_last_tick_starts_at_the_last_tick() -> None:
    fi = FrameInterpolator(np.eye(4), max_velocity=0.2)
    trace = run(fi, {1: se3.make([0.5, 0, 0])}, ticks=300)
    fi.set_target(se3.make([0.0, 0.4, 0]), 0.1)  # late: the last tick was at 0.3 s
    assert fi.interpolation_time == pytest.approx(
        math.dist(fi.target[:3, 3], [0.2 * (0.3 - 0.5 * DT), 0, 0]) / 0.2, rel=1e-9
    )
    trace.poses.pop()
    trace.twists.pop()
    more = run(fi, {}, ticks=3000, k0=300)
    trace.poses += more.poses
    trace.twists += more.twists
    check_limits_and_continuity(trace, 0.2, fi.limits[1], fi.natural_frequency)


def test_a_stale_target_is_simply_held() -> None:
    fi = FrameInterpolator(np.eye(4))
    target = se3.make([0.05, 0.0, 0.0])
    trace = run(fi, {1: target}, ticks=3000)
    np.testing.assert_allclose(trace.poses[-1], target, atol=1e-9)


def test_zero_time_step_returns_the_last_output() -> None:
    fi = FrameInterpolator(np.eye(4))
    fi.set_target(se3.make([0.05, 0.0, 0.0]), 0.0)
    p1, t1 = fi.step(0.01)
    p2, t2 = fi.step(0.01)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(t1, t2)


def _with(value: float, at: tuple[int, int] = (0, 3)) -> np.ndarray:
    x = np.eye(4)
    x[at] = value
    return x


@pytest.mark.parametrize(
    ("target", "match"),
    [
        (_with(math.nan), "non-finite"),
        (_with(math.inf), "non-finite"),
        (_with(2.0, (0, 0)), "not a rigid transform"),
        (np.eye(3), "4x4 pose"),
    ],
)
def test_a_bad_target_is_refused(target: np.ndarray, match: str) -> None:
    fi = FrameInterpolator(np.eye(4))
    with pytest.raises(ValueError, match=match):
        fi.set_target(target, 0.0)
    np.testing.assert_array_equal(fi.target, np.eye(4))  # nothing changed


def test_bad_times_and_limits_are_refused() -> None:
    fi = FrameInterpolator(np.eye(4))
    with pytest.raises(ValueError, match="time must be finite"):
        fi.set_target(np.eye(4), math.nan)
    with pytest.raises(ValueError, match="time must be finite"):
        fi.step(math.inf)
    fi.step(0.5)
    with pytest.raises(ValueError, match="time went backwards"):
        fi.step(0.4)
    with pytest.raises(ValueError, match="max_velocity must be a positive"):
        fi.set_limits(0.0, 1.0)
    with pytest.raises(ValueError, match="max_angular_velocity must be a positive"):
        FrameInterpolator(np.eye(4), max_angular_velocity=math.nan)
