"""Platform motion (§2.3.2): h1, h2 on every branch, τ_b, the admittance, wheel PI, odometry."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.control.gains import PlatformGains, load_controller_config
from sctkit.control.impedance import ImpedanceController
from sctkit.control.platform import (
    DiffDrive,
    Odometry,
    PlatformController,
    WheelPI,
    elbow_force,
    h1,
    h2,
    platform_forces,
)
from sctkit.sim.model import load_robot_model

X_MIN, R_X, Y_MIN, Y_MAX = 0.35, 0.80, -0.35, 0.35


@pytest.mark.parametrize(
    ("x", "y", "expected"),
    [
        (0.90, 0.0, 0.10),  # beyond the arc: sqrt(x² + y²) − r_x
        (0.0, 0.80, 0.0),  # on the arc (≥): 0 from the first branch
        (0.48, 0.64, 0.0),  # on the arc off-axis: |(0.48, 0.64)| = 0.8
        (0.60, 0.80, 0.20),  # beyond the arc off-axis
        (0.20, 0.10, -0.15),  # behind the line: x − x_min
        (-0.90, 0.0, 0.10),  # behind the line but beyond the arc: the arc comes first
        (0.50, 0.20, 0.0),  # inside
        (0.35, 0.0, 0.0),  # on the line (not <)
    ],
)
def test_h1_branches(x: float, y: float, expected: float) -> None:
    assert h1(x, y, X_MIN, R_X) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize(
    ("y", "expected"),
    [(0.50, 0.15), (0.35, 0.0), (-0.50, -0.15), (-0.35, 0.0), (0.0, 0.0), (-0.349, 0.0)],
)
def test_h2_branches(y: float, expected: float) -> None:
    assert h2(y, Y_MIN, Y_MAX) == pytest.approx(expected, abs=1e-12)


def test_tau_b_is_k_wb_times_h() -> None:
    gains = PlatformGains(x_min=X_MIN, r_x=R_X, y_min=Y_MIN, y_max=Y_MAX, stiffness=(300.0, 150.0))
    tau = platform_forces(np.array([0.5, 0.9, 0.3]), gains)
    assert tau == pytest.approx([300.0 * (math.hypot(0.5, 0.9) - R_X), 150.0 * (0.9 - Y_MAX)])
    assert platform_forces(np.array([0.6, 0.0, 0.0]), gains) == pytest.approx([0.0, 0.0])


@pytest.mark.parametrize(
    ("q_deg", "expected_deg"),
    [
        (0.0, 0.0),  # straight: far from both limits
        (-95.0, 0.0),  # 25 degrees from the limit: outside a 20 degree margin
        (-100.0, 0.0),  # on the margin (not inside)
        (-110.0, 10.0),  # 10 degrees inside it
        (-120.0, 20.0),  # at the limit
        (115.0, 15.0),  # the other limit alike
    ],
)
def test_the_elbow_backs_the_chair_away_inside_its_margin(
    q_deg: float, expected_deg: float
) -> None:
    lo, hi, margin, k = math.radians(-120.0), math.radians(120.0), math.radians(20.0), 300.0
    f = elbow_force(math.radians(q_deg), lo, hi, margin, k)
    assert f == pytest.approx(-k * math.radians(expected_deg), abs=1e-12)
    assert elbow_force(math.radians(q_deg), lo, hi, 0.0, k) == 0.0  # no margin: off


def test_the_elbow_force_adds_to_h1_in_whole_body_mode_only() -> None:
    """The hand inside every boundary (h1 = 0, h2 = 0) with the elbow 5 degrees from its limit
    and a 20 degree margin: τ_b = (−K_e 15°, 0), so the chair backs away; without the margin,
    with whole-body mode off, or with a joystick command, the elbow adds nothing."""
    lo, hi = math.radians(-120.0), math.radians(120.0)
    elbow = (math.radians(-115.0), lo, hi)
    inside = np.array([0.6, 0.1, 0.25])
    pc = _controller()
    pc.set_boundaries(elbow_margin=math.radians(20.0))
    pc.step(inside, np.zeros(2), 1e-3, elbow=elbow)
    k = pc.gains.elbow_stiffness
    assert k > 0
    assert pc.tau_b == pytest.approx([-k * math.radians(15.0), 0.0], abs=1e-9)
    assert pc.eta[0] < 0.0  # the admittance backs the chair
    pc.step(inside, np.zeros(2), 1e-3)  # the elbow not measured
    assert np.array_equal(pc.tau_b, np.zeros(2))
    plain = _controller()
    plain.step(inside, np.zeros(2), 1e-3, elbow=elbow)
    assert np.array_equal(plain.tau_b, np.zeros(2))
    pc.enabled = False
    pc.step(inside, np.zeros(2), 1e-3, elbow=elbow)
    assert np.array_equal(pc.tau_b, np.zeros(2))


def _controller(gains: PlatformGains | None = None) -> PlatformController:
    return PlatformController(
        load_controller_config().platform if gains is None else gains, DiffDrive(0.17, 0.58)
    )


def test_admittance_converges_to_tau_over_d() -> None:
    pc = _controller()
    tau = np.array([20.0, 5.0])
    for _ in range(10_000):  # 10 s at 1 kHz; time constants M/D = 0.2 s, 0.17 s
        pc.admittance(tau, 1e-3)
    assert pc.eta == pytest.approx(tau / pc.damping, rel=1e-9)
    # One exact step of the first-order lag.
    pc.eta = np.zeros(2)
    pc.admittance(tau, 0.01)
    expected = tau / pc.damping * (1 - np.exp(-0.01 * pc.damping / pc.mass))
    assert pc.eta == pytest.approx(expected)


def test_admittance_adds_tau_ext_and_clamps() -> None:
    pc = _controller()
    for _ in range(5000):
        pc.step(np.array([0.5, 0.0, 0.2]), np.zeros(2), 1e-3, tau_ext=np.array([1e4, -1e4]))
    assert pc.eta == pytest.approx([pc.gains.max_linear, -pc.gains.max_angular])


def test_inside_the_boundaries_the_command_is_zero() -> None:
    pc = _controller()
    for _ in range(100):
        torques = pc.step(np.array([0.6, 0.1, 0.25]), np.zeros(2), 1e-3)
        assert np.array_equal(torques, np.zeros(2))
    assert np.array_equal(pc.eta, np.zeros(2)) and np.array_equal(pc.tau_b, np.zeros(2))


def test_diff_drive_and_odometry() -> None:
    drive = DiffDrive(0.17, 0.58)
    wl, wr = drive.wheel_velocities(0.3, 0.5)
    assert drive.twist(wl, wr) == pytest.approx((0.3, 0.5))
    assert wr > wl  # turning left: the right wheel is faster
    odo = Odometry(drive)
    for _ in range(1000):  # 1 s turning in place at 0.5 rad/s
        odo.update(*drive.wheel_velocities(0.0, 0.5), 1e-3)
    assert (odo.x, odo.y, odo.theta) == pytest.approx((0.0, 0.0, 0.5), abs=1e-12)
    odo = Odometry(drive)
    for _ in range(2000):  # a quarter circle of radius 1 m
        odo.update(*drive.wheel_velocities(math.pi / 4, math.pi / 4), 1e-3)
    assert (odo.x, odo.y, odo.theta) == pytest.approx((1.0, 1.0, math.pi / 2), abs=1e-6)


def test_drive_geometry_from_the_mjcf() -> None:
    pc = PlatformController.from_model(load_robot_model(), load_controller_config().platform)
    assert (pc.drive.radius, pc.drive.track) == pytest.approx((0.17, 0.58))
    assert pc.pi.hi == pytest.approx([60, 60])


def test_wheel_pi_anti_windup() -> None:
    pi = WheelPI(20.0, 100.0, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    for _ in range(1000):
        out = pi.step(np.array([10.0, -10.0]), np.zeros(2), 1e-3)
    assert out == pytest.approx([1.0, -1.0])
    assert np.abs(pi.integral).max() < 1e-2  # no wind-up while saturated


def _home(m: Any) -> Any:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return d


def test_pi_realizes_the_desired_chair_velocity() -> None:
    m = load_robot_model()
    d = _home(m)
    pc = PlatformController.from_model(m, load_controller_config().platform)
    arm = ImpedanceController(m)
    wheels = [m.actuator(n).id for n in ("wheel_l", "wheel_r")]
    sensors = [m.sensor(n).adr[0] for n in ("wheel_l_vel", "wheel_r_vel")]
    desired = pc.drive.wheel_velocities(0.3, 0.0)
    base = m.body("base").id
    ee = m.site("ee").id
    ee_in_c = np.eye(4)  # the home EE pose in C (the chair starts at the identity)
    ee_in_c[:3, :3] = d.site_xmat[ee].reshape(3, 3)
    ee_in_c[:3, 3] = d.site_xpos[ee]
    for _ in range(3000):
        c_pose = np.eye(4)
        c_pose[:3, :3] = d.xmat[base].reshape(3, 3)
        c_pose[:3, 3] = d.xpos[base]
        arm.set_target(c_pose @ ee_in_c, d.time)  # the arm rides along with the chair
        arm.apply(d)
        meas = d.sensordata[sensors]
        pc.odometry.update(float(meas[0]), float(meas[1]), m.opt.timestep)
        d.ctrl[wheels] = pc.pi.step(desired, meas, m.opt.timestep)
        mujoco.mj_step(m, d)
    assert pc.odometry.v == pytest.approx(0.3, abs=0.01)
    # The chair went where the odometry says (wheel-floor slip small).
    assert d.xpos[base][0] == pytest.approx(pc.odometry.x, abs=0.03)


def test_whole_body_loop_keeps_the_chair_still_inside() -> None:
    m = load_robot_model()
    d = _home(m)
    cfg = load_controller_config()
    pc = PlatformController.from_model(m, cfg.platform)
    arm = ImpedanceController(m, config=cfg)
    wheels = [m.actuator(n).id for n in ("wheel_l", "wheel_r")]
    sensors = [m.sensor(n).adr[0] for n in ("wheel_l_vel", "wheel_r_vel")]
    w = m.body("arm_base").id
    base = m.body("base").id
    c0 = d.xpos[base].copy()
    ee = m.site("ee").id
    target = np.eye(4)
    target[:3, :3] = d.site_xmat[ee].reshape(3, 3)
    target[:3, 3] = d.site_xpos[ee]
    for _ in range(2000):
        arm.set_target(target, d.time)
        arm.apply(d)
        ee_in_w = d.xmat[w].reshape(3, 3).T @ (d.site_xpos[ee] - d.xpos[w])
        d.ctrl[wheels] = pc.step(ee_in_w, d.sensordata[sensors], m.opt.timestep)
        mujoco.mj_step(m, d)
    assert np.array_equal(pc.tau_b, np.zeros(2))
    assert np.linalg.norm(d.xpos[base][:2] - c0[:2]) < 1e-3


def test_config_gains_are_dataclasses() -> None:
    gains = dataclasses.replace(load_controller_config().platform, r_x=1.0)
    assert gains.r_x == 1.0
