"""Wheel odometry: quantised encoders through the platform's drive model, with a seeded drift."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sctkit.control.platform import DiffDrive, Odometry
from sctkit.perception.odometry import WheelOdometry
from sctkit.perception.parameters import OdometryParameters, PerceptionParameterError

DRIVE = DiffDrive(radius=0.17, track=0.58)
"""The simulated chair's rear axle (robot/edan.xml)."""
ERRORS = OdometryParameters(ticks_per_rev=4096, radius_error=0.005, track_error=0.005, slip=0.02)
EXACT = OdometryParameters(ticks_per_rev=4096, radius_error=0.0, track_error=0.0, slip=0.0)
STEPS = 200


def _drive(odo: WheelOdometry, left: float, right: float) -> np.ndarray:
    """Roll the wheels by ``left``, ``right`` (rad) in STEPS equal steps; the final pose."""
    for k in range(1, STEPS + 1):
        odo.update(left * k / STEPS, right * k / STEPS)
    return odo.pose


def _heading(T: np.ndarray) -> float:
    return math.atan2(T[1, 0], T[0, 0])


@pytest.mark.parametrize("seed", range(10))
def test_straight_2m_stays_within_the_error_model(seed: int) -> None:
    params = OdometryParameters(**{**ERRORS.__dict__, "seed": seed})
    odo = WheelOdometry(DRIVE, np.eye(4), params)
    angle = 2.0 / DRIVE.radius
    T = _drive(odo, angle, angle)
    e = params.radius_error
    slack = 2e-3  # quantisation and slip: well under a millimetre and a milliradian here
    heading_bound = 2 * e * 2.0 / (DRIVE.track * (1 - params.track_error)) + slack
    assert abs(math.hypot(T[0, 3], T[1, 3]) - 2.0) <= e * 2.0 + slack
    assert abs(_heading(T)) <= heading_bound
    assert abs(T[1, 3]) <= 2.0 * heading_bound / 2 + slack
    # it drifts: unequal radii bend the line (the model is not silently exact)
    assert abs(_heading(T)) > 1e-4


@pytest.mark.parametrize("seed", range(10))
def test_turn_90deg_in_place_stays_within_the_error_model(seed: int) -> None:
    params = OdometryParameters(**{**ERRORS.__dict__, "seed": seed})
    odo = WheelOdometry(DRIVE, np.eye(4), params)
    wheel = (math.pi / 2) * DRIVE.track / (2 * DRIVE.radius)
    T = _drive(odo, -wheel, wheel)
    rel = (params.radius_error + params.track_error) / (1 - params.track_error)
    assert abs(_heading(T) - math.pi / 2) <= math.pi / 2 * rel + 2e-3
    assert math.hypot(T[0, 3], T[1, 3]) <= 3e-3
    assert abs(_heading(T) - math.pi / 2) > 1e-5


def test_seeded_runs_are_reproducible_and_seeds_differ() -> None:
    def run(seed: int) -> np.ndarray:
        params = OdometryParameters(**{**ERRORS.__dict__, "seed": seed})
        return _drive(WheelOdometry(DRIVE, np.eye(4), params), 10.0, 11.0)

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.allclose(run(3), run(4))


def test_without_errors_it_is_the_platforms_odometry() -> None:
    tick = 2 * math.pi / EXACT.ticks_per_rev
    rng = np.random.default_rng(7)
    ticks = np.cumsum(rng.integers(-20, 60, size=(300, 2)), axis=0)
    start = (0.4, -1.2, 0.3)
    c, s = math.cos(start[2]), math.sin(start[2])
    T0 = np.array([[c, -s, 0, start[0]], [s, c, 0, start[1]], [0, 0, 1, 0], [0, 0, 0, 1]])
    ours = WheelOdometry(DRIVE, T0, EXACT)
    theirs = Odometry(DRIVE, start)
    dt, previous = 0.01, np.zeros(2)
    for n in ticks:
        phi = n * tick
        ours.update(float(phi[0]), float(phi[1]))
        w = (phi - previous) / dt
        theirs.update(float(w[0]), float(w[1]), dt)
        previous = phi
    np.testing.assert_allclose(
        (ours.x, ours.y, ours.theta), (theirs.x, theirs.y, theirs.theta), atol=1e-12
    )
    assert abs(theirs.theta - start[2]) > 0.1  # the path turned: the comparison is not trivial


def test_encoders_quantise_the_wheel_angle() -> None:
    odo = WheelOdometry(DRIVE, np.eye(4), EXACT)
    tick = 2 * math.pi / EXACT.ticks_per_rev
    odo.update(0.4 * tick, 0.4 * tick)  # less than half a tick: no count
    np.testing.assert_array_equal(odo.pose, np.eye(4))
    odo.update(1.0 * tick, 1.0 * tick)
    assert odo.x == pytest.approx(DRIVE.radius * tick)


def test_a_nan_wheel_angle_is_ignored() -> None:
    odo = WheelOdometry(DRIVE, np.eye(4), ERRORS)
    odo.update(1.0, 1.0)
    before = odo.pose
    odo.update(math.nan, 2.0)
    np.testing.assert_array_equal(odo.pose, before)


@pytest.mark.parametrize(
    "bad", [{"ticks_per_rev": 0}, {"slip": -0.1}, {"radius_error": 1.0}, {"seed": -1}]
)
def test_bad_parameters_are_refused(bad: dict[str, float]) -> None:
    with pytest.raises(PerceptionParameterError):
        OdometryParameters(**bad)  # type: ignore[arg-type]
