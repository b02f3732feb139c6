"""The arm's impedance controller on robot/edan.xml (MuJoCo at 1 kHz, the chair on the floor).

The chair's wheel motors get zero torque; the EE target is in the world, and the controller
regulates the EE's world pose (its velocity includes the chair's), so drift and deflection
are measured in the world; the chair settles by < 1 mm on its contacts (reported, not used).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.control.gains import (
    ControllerConfigError,
    load_controller_config,
    parse_controller_config,
)
from sctkit.control.impedance import ImpedanceController, factorization_damping, pose_error
from sctkit.control.kinematics import RobotKinematics
from sctkit.control.null_space import null_space_projector
from sctkit.control.workspace import Cylinder, Plane, Sphere, WorkspaceBoundaries

K_TRANS = 800.0  # robot/controller.yaml


def _setup(m: Any, kin: RobotKinematics, **kw: Any) -> tuple[Any, ImpedanceController, np.ndarray]:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    c = ImpedanceController(m, kin, **kw)
    ee = m.site("ee").id
    target = np.eye(4)
    target[:3, :3] = d.site_xmat[ee].reshape(3, 3)
    target[:3, 3] = d.site_xpos[ee]
    return d, c, target


def _run(m: Any, d: Any, c: ImpedanceController, target: np.ndarray, steps: int) -> None:
    for _ in range(steps):
        c.set_target(target, d.time)
        c.apply(d)
        mujoco.mj_step(m, d)


def test_config_is_loaded_and_validated() -> None:
    cfg = load_controller_config()
    assert np.allclose(np.diag(cfg.impedance.stiffness)[:3], K_TRANS)
    base = {"impedance": {"stiffness": [800, 800, 800, 60, 60, 60]}}
    assert parse_controller_config(base).impedance.damping_ratio == 1.0


@pytest.mark.parametrize(
    ("data", "key"),
    [
        ({"impedance": {"stiffness": [800, -1, 800, 60, 60, 60]}}, "impedance.stiffness"),
        (
            {"impedance": {"stiffness": (np.eye(6) + np.triu(np.ones((6, 6)), 1)).tolist()}},
            "impedance.stiffness",
        ),
        ({"impedance": {"stiffness": [1] * 6, "damping_ratio": 0}}, "impedance.damping_ratio"),
        (
            {"impedance": {"stiffness": [1] * 6}, "null_space": {"stiffness": [1, -2, 1]}},
            "null_space.stiffness",
        ),
        ({"impedance": {"stiffness": [1] * 6}, "workspace": {"stiffness": -5}}, "workspace"),
        ({"impedance": {"stiffness": [1] * 6}, "platform": {"stiffness": [1, -1]}}, "platform"),
    ],
)
def test_bad_config_raises(data: dict[str, Any], key: str) -> None:
    with pytest.raises(ControllerConfigError, match=key.replace(".", r"\.")):
        parse_controller_config(data)


def test_bad_config_file_raises(tmp_path: Path) -> None:
    path = tmp_path / "controller.yaml"
    path.write_text("impedance:\n  stiffness: [[1, 2], [3, 4]]\n", encoding="utf-8")
    with pytest.raises(ControllerConfigError, match=r"impedance\.stiffness") as err:
        load_controller_config(path)
    assert "\n" not in str(err.value)


def test_pose_error_is_the_rotation_vector_for_small_angles() -> None:
    target = np.eye(4)
    pose = np.eye(4)
    angle = 1e-3
    pose[:3, :3] = [
        [1, 0, 0],
        [0, np.cos(angle), -np.sin(angle)],
        [0, np.sin(angle), np.cos(angle)],
    ]
    pose[:3, 3] = [0.1, 0, 0]
    err = pose_error(pose, target)
    assert np.allclose(err, [0.1, 0, 0, angle, 0, 0], atol=1e-9)


def test_null_space_projector_is_dynamically_consistent(m: Any, kin: RobotKinematics) -> None:
    d, c, _ = _setup(m, kin)
    kin.update(d.qpos)
    jac = kin.frame_jacobian("ee")[:, c.arm]
    m_inv = np.linalg.inv(kin.mass_matrix()[np.ix_(c.arm, c.arm)])
    lam = np.linalg.inv(jac @ m_inv @ jac.T)
    proj = null_space_projector(jac, m_inv, lam)
    assert np.abs(jac @ m_inv @ proj).max() < 1e-9  # no EE acceleration from N τ


def test_holds_home_against_gravity(m: Any, kin: RobotKinematics) -> None:
    d, c, target = _setup(m, kin)
    ee, base = m.site("ee").id, m.body("base").id
    p0 = d.site_xpos[ee].copy()
    c0 = d.xpos[base].copy()
    _run(m, d, c, target, 10_000)  # 10 s
    drift = float(np.linalg.norm(d.site_xpos[ee] - p0))
    chair = float(np.linalg.norm(d.xpos[base] - c0))
    print(f"EE drift over 10 s: {drift * 1e3:.4f} mm (chair moved {chair * 1e3:.3f} mm)")
    assert drift < 1e-3
    assert c.status.ok and not c.status.saturated


def test_static_force_deflects_by_f_over_k(m: Any, kin: RobotKinematics) -> None:
    d, c, target = _setup(m, kin)
    ee, hand = m.site("ee").id, m.body("hand").id
    force = np.array([0.0, 0.0, 20.0])
    p0 = d.site_xpos[ee].copy()
    for _ in range(3000):
        c.set_target(target, d.time)
        c.apply(d)
        # A pure force at the EE: the moment about the hand's centre of mass is added.
        d.xfrc_applied[hand, :3] = force
        d.xfrc_applied[hand, 3:] = np.cross(d.site_xpos[ee] - d.xipos[hand], force)
        mujoco.mj_step(m, d)
    ratio = (d.site_xpos[ee] - p0)[2] / (force[2] / K_TRANS)
    print(f"deflection / (F/K) = {ratio:.4f}")
    assert abs(ratio - 1.0) < 0.1


@pytest.mark.parametrize(("axis", "step"), [(0, 0.05), (1, 0.05), (2, -0.05)])
def test_step_settles_without_overshoot(
    m: Any, kin: RobotKinematics, axis: int, step: float
) -> None:
    d, c, target = _setup(m, kin)
    assert c.damping_ratio == 1.0
    ee = m.site("ee").id
    p0 = d.site_xpos[ee].copy()
    goal = target.copy()
    goal[axis, 3] += step
    progress = []
    for _ in range(3000):
        c.set_target(goal, d.time)
        c.apply(d)
        mujoco.mj_step(m, d)
        progress.append((d.site_xpos[ee][axis] - p0[axis]) / step)
    overshoot = max(progress) - 1.0
    print(f"axis {axis}: overshoot {overshoot * 100:.2f} %")
    assert overshoot < 0.05  # ζ = 1: critically damped
    assert abs(progress[-1] - 1.0) < 0.01


def test_null_space_moves_the_elbow_not_the_ee(m: Any, kin: RobotKinematics) -> None:
    d, c, target = _setup(m, kin)
    ee, elbow = m.site("ee").id, m.site("elbow").id
    e0 = d.site_xpos[elbow].copy()
    # 6 cm away, outwards and up in C (the 1-DoF null space reaches part of it), within the
    # joint limits (the named 'compact' target drives a2 into its 120° limit from home, and
    # the limit's constraint torque is not in the null space).
    c.null_space.set_target(e0 + np.array([0.0, -0.04, 0.045]))
    worst = 0.0
    for _ in range(4000):
        c.set_target(target, d.time)
        c.apply(d)
        mujoco.mj_step(m, d)
        worst = max(worst, float(np.linalg.norm(d.site_xpos[ee] - target[:3, 3])))
    moved = float(np.linalg.norm(d.site_xpos[elbow] - e0))
    print(f"elbow moved {moved * 1e3:.1f} mm, EE error at most {worst * 1e3:.3f} mm")
    assert moved > 0.01
    assert worst < 1e-3


def test_named_elbow_targets(m: Any, kin: RobotKinematics) -> None:
    _, c, _ = _setup(m, kin)
    c.null_space.set_named_target("compact")
    assert np.allclose(c.null_space.target_in_base, [0.05, -0.36, 0.95])
    with pytest.raises(ControllerConfigError, match="unknown elbow target"):
        c.null_space.set_named_target("sideways")


@pytest.mark.parametrize("mode", ["ramp", "step"])
def test_plane_stops_the_ee(m: Any, kin: RobotKinematics, mode: str) -> None:
    d, c, target = _setup(m, kin)
    ee = m.site("ee").id
    wall = target[0, 3] + 0.02
    c.workspace.boundaries.append(Plane(name="table", point=[wall, 0, 0], normal=[-1, 0, 0]))
    deepest = 0.0
    for _ in range(4000):
        goal = target.copy()
        goal[0, 3] += 0.15 if mode == "step" else min(0.1 * d.time, 0.15)
        c.set_target(goal, d.time)
        c.apply(d)
        mujoco.mj_step(m, d)
        deepest = max(deepest, float(d.site_xpos[ee][0] - wall))
    print(f"{mode}: deepest penetration {deepest * 1e3:.2f} mm")
    assert deepest < 0.01
    assert c.workspace.total_force[0] < 0  # f_V pushes out (along the plane normal)
    assert c.workspace.contacts and c.workspace.contacts[0].boundary == "table"


def test_boundary_shapes_and_elbow_points() -> None:
    ws = WorkspaceBoundaries(
        load_controller_config().workspace,
        [
            Sphere(name="face", center=[0, 0, 0], radius=0.2, points=("ee", "elbow")),
            Cylinder(name="user", center=[1, 0, 0], axis=[0, 0, 1], radius=0.1, half_length=0.5),
        ],
    )
    jac = np.hstack([np.eye(3), np.zeros((3, 4))])
    states = {
        "ee": (np.array([1.05, 0.0, 0.0]), np.zeros(3), jac),
        "elbow": (np.array([0.0, 0.1, 0.0]), np.zeros(3), jac),
    }
    tau = ws.torque(states, 7)
    k = ws.gains.stiffness
    assert np.allclose(ws.total_force, [k * 0.05, 0, 0])  # out of the cylinder's mantle
    assert np.allclose(tau[:3], [k * 0.05, k * 0.1, 0])  # elbow pushed out of the sphere
    assert {(ct.boundary, ct.point) for ct in ws.contacts} == {("face", "elbow"), ("user", "ee")}
    cyl = Cylinder(center=[0, 0, 0], axis=[0, 0, 1], radius=0.5, half_length=0.1)
    depth, normal = cyl.penetration(np.array([0.0, 0.0, 0.08]))
    assert depth == pytest.approx(0.02) and np.allclose(normal, [0, 0, 1])  # through the cap


def test_watchdog_stale_and_non_finite(m: Any, kin: RobotKinematics) -> None:
    d, c, target = _setup(m, kin)
    ee = m.site("ee").id
    goal = target.copy()
    goal[0, 3] += 0.05
    c.set_target(goal, 0.0)
    for _ in range(300):  # the target is never refreshed: stale after 100 ms
        c.apply(d)
        mujoco.mj_step(m, d)
    assert c.status.fault == "stale target" and not c.status.ok
    assert 0.1 < c.status.since < 0.102
    held = d.site_xpos[ee].copy()
    for _ in range(500):
        c.apply(d)
        mujoco.mj_step(m, d)
    assert np.linalg.norm(d.site_xpos[ee] - held) < 0.01  # holds where it was (coming to rest)
    bad = goal.copy()
    bad[0, 3] = np.nan
    assert not c.set_target(bad, d.time)
    assert c.status.fault == "non-finite target"
    assert c.set_target(goal, d.time) and c.status.ok
    qpos = d.qpos.copy()
    qpos[8] = np.inf
    tau = c.compute(qpos, d.qvel, d.time)
    assert np.isfinite(tau).all() and c.status.fault == "non-finite state"


def test_torques_are_clamped_to_the_motor_limits(m: Any, kin: RobotKinematics) -> None:
    cfg = load_controller_config()
    stiff = dataclasses.replace(cfg.impedance, stiffness=np.diag([1e6] * 3 + [1e4] * 3))
    d, c, target = _setup(m, kin, config=dataclasses.replace(cfg, impedance=stiff))
    assert np.allclose(c.tau_max, [176, 176, 110, 110, 110, 40, 40])
    goal = target.copy()
    goal[0, 3] += 0.3
    c.set_target(goal, 0.0)
    tau = c.compute(d.qpos, d.qvel, 0.0)
    assert c.status.saturated
    assert (np.abs(tau) <= c.tau_max + 1e-12).all()


def test_factorization_damping_design(m: Any, kin: RobotKinematics) -> None:
    lam, k = np.diag([4.0, 5.0, 6.0, 0.1, 0.2, 0.3]), np.diag([800.0] * 3 + [60.0] * 3)
    d_x = factorization_damping(lam, np.sqrt(k), 0.7)
    assert np.allclose(d_x, 2 * 0.7 * np.sqrt(k @ lam))  # commuting Λ, K: 2ζ sqrt(KΛ)
    d, c, target = _setup(m, kin)
    c.set_target(target, 0.0)
    c.compute(d.qpos, d.qvel, 0.0)
    kin.update(d.qpos)
    jac = kin.frame_jacobian("ee")[:, c.arm]
    m_inv = np.linalg.inv(kin.mass_matrix()[np.ix_(c.arm, c.arm)])
    lam = np.linalg.inv(jac @ m_inv @ jac.T)
    expected = factorization_damping(lam, np.sqrt(c.stiffness), 1.0)
    assert np.allclose(c.last["damping"], expected, rtol=1e-8)
    assert np.allclose(c.last["damping"], c.last["damping"].T)


@pytest.mark.parametrize("elbow", [True, False])
def test_compiled_tick_equals_the_numpy_statement(
    m: Any, kin: RobotKinematics, elbow: bool
) -> None:
    """The compiled algebra (numba) and the numpy path give the same torques and terms, over
    random arm states, chair poses and targets far from and near the current pose."""
    from sctkit.control import _kernel

    if not _kernel.AVAILABLE:
        pytest.skip("numba is not installed (or SCTKIT_NO_JIT is set): no compiled path")
    d, fast, target = _setup(m, kin)
    _, slow, _ = _setup(m, kin)
    slow.jit = False
    if not elbow:
        fast.null_space.target_in_base = slow.null_space.target_in_base = None
    rng = np.random.default_rng(7)
    arm = [m.joint(n).qposadr[0] for n in ("a1", "a2", "a3", "a4", "a5", "a6", "a7")]
    for k in range(40):
        qpos, qvel = d.qpos.copy(), rng.normal(scale=0.5, size=m.nv)
        qpos[arm] += rng.normal(scale=0.4, size=7)
        qpos[:2] += rng.normal(scale=1.0, size=2)  # the chair somewhere else in the world
        goal = target.copy()
        goal[:3, 3] += rng.normal(scale=0.1, size=3)
        axis = rng.normal(size=3)
        angle = rng.uniform(0, 3.0)  # up to 172°: every branch of the quaternion error
        goal[:3, :3] = _rotation(axis, angle) @ goal[:3, :3]
        for c in (fast, slow):
            c.set_target(goal, k * 1e-3)
            c.compute(qpos, qvel, k * 1e-3)
        for key in ("error", "imp", "null", "g", "tau", "ee_vel", "damping"):
            a, b = fast.last[key], slow.last[key]
            assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(b).max())), key
        assert np.allclose(fast.null_space.last_error, slow.null_space.last_error, atol=1e-12)
    assert fast.jit and not slow.jit


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' formula (an independent rotation for the test)."""
    x, y, z = axis / np.linalg.norm(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
