"""τ_ext (§2.3.2) against a known wrench: 30 N pushed on the EE of the arm holding its pose
on the chair; the estimate of the joint torques, of the wrench and of the platform's forces."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from sctkit.control.external import ee_wrench, external_joint_torques, platform_forces_of
from sctkit.runtime import se3


def _held(lib: Any, ws: Any) -> Any:
    """The plant at home with its chair braked (no platform motion), the arm's impedance
    holding the home pose."""
    from sctkit.sim.plant import Plant

    plant = Plant(lib, ws)
    plant.advance(0.5)
    return plant


def _estimate(plant: Any) -> tuple[np.ndarray, np.ndarray]:
    m, d = plant.model, plant.data
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "ee")
    dofs = plant.loop.arm_dof_index
    tau = external_joint_torques(m, d, dofs)
    return tau, ee_wrench(m, d, site, dofs, tau)


def _push(plant: Any, force: np.ndarray) -> None:
    """``force`` (world, N) at the EE site, as a wrench on the hand body's centre of mass."""
    m, d = plant.model, plant.data
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "ee")
    body = int(m.site_bodyid[site])
    d.xfrc_applied[body, :3] = force
    d.xfrc_applied[body, 3:] = np.cross(d.site_xpos[site] - d.xipos[body], force)


def test_a_hand_at_rest_feels_nothing_external(lib: Any, ws: Any) -> None:
    plant = _held(lib, ws)
    tau, w = _estimate(plant)
    assert np.abs(tau).max() < 0.5, tau  # N m: the model explains the arm's own torques
    assert np.linalg.norm(w[:3]) < 2.0, w


def test_thirty_newtons_on_the_ee_are_found_in_the_joints_the_wrench_and_the_platform(
    lib: Any, ws: Any
) -> None:
    plant = _held(lib, ws)
    m, d = plant.model, plant.data
    forward = plant.base_pose()[:3, 0]
    push = 30.0 * forward
    _push(plant, push)
    plant.advance(plant.time + 1.0)  # the impedance yields and holds against it
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "ee")
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jacp, jacr, site)
    dofs = plant.loop.arm_dof_index
    expected = jacp[:, dofs].T @ push  # τ = Jᵀ f of the applied force
    tau, w = _estimate(plant)
    np.testing.assert_allclose(tau, expected, atol=1.0)  # N m, of up to ~25
    np.testing.assert_allclose(w[:3], push, atol=2.0)
    assert np.linalg.norm(w[3:]) < 1.0
    tau_b = platform_forces_of(w, d.site_xpos[site], plant.base_pose())
    assert abs(tau_b[0] - 30.0) < 2.0  # the chair is pushed forward with it
    lever = d.site_xpos[site] - plant.base_pose()[:3, 3]
    assert abs(tau_b[1] - float(np.cross(lever, push) @ plant.base_pose()[:3, 2])) < 1.0


def test_the_platform_forces_are_the_dual_of_its_twist() -> None:
    """``τ_b·(v, ω) = f·ẋ_ee`` for every platform twist: the generalised forces do the same
    work as the wrench on the EE velocity the twist gives (the definition of J_bᵀ)."""
    rng = np.random.default_rng(3)
    t = se3.make([1.0, -0.5, 0.0], se3.matrix_to_quat(se3.rpy_matrix(0.0, 0.0, 0.7)))
    p_ee = np.array([1.6, -0.9, 0.9])
    for _ in range(20):
        w = rng.normal(size=6)
        v, om = rng.normal(size=2)
        x_dot = v * t[:3, 0] + np.cross(om * t[:3, 2], p_ee - t[:3, 3])
        work = float(w[:3] @ x_dot + w[3:] @ (om * t[:3, 2]))
        assert np.isclose(platform_forces_of(w, p_ee, t) @ [v, om], work)


def _pushed_for(
    lib: Any, ws: Any, seconds: float, *, whole_body: bool, on: bool = True, yields: bool = True
) -> float:
    """How far (m, forward) the chair goes while 30 N push the hand forward (``on``: the
    controller file's ``platform.external_force``; ``yields``: the state's
    ``whole_body.yields``, through the state's robot parameters)."""
    import dataclasses

    plant = _held(lib, ws)
    # the home EE is inside the boundaries: h1 = 0
    plant._apply_robot({"whole_body": {"enabled": whole_body, "yields": yields}})
    plant.platform.gains = dataclasses.replace(plant.platform.gains, external_force=on)
    start = plant.base_pose()
    _push(plant, 30.0 * start[:3, 0])
    for _ in range(int(seconds * 30)):
        plant.advance(plant.time + 1 / 30)
    return float((plant.base_pose()[:3, 3] - start[:3, 3]) @ start[:3, 0])


def test_a_push_on_the_hand_makes_the_chair_yield_in_whole_body_mode(lib: Any, ws: Any) -> None:
    """With ``platform.external_force`` on (the bundled controller file's), τ_b^ext is added
    to τ_b (beyond the deadband, 20 N): 30 N on the hand drive the chair forward in whole-body
    mode; with whole-body motion off, the observer off, or a state that does not yield
    (``whole_body.yields: false``, a push of its own), the wheels hold it."""
    from sctkit.sim.plant import Plant

    gains = Plant(lib, ws).platform.gains
    assert gains.external_deadband == (20.0, 8.0) and gains.external_force
    yielded = _pushed_for(lib, ws, 2.0, whole_body=True)
    held = _pushed_for(lib, ws, 2.0, whole_body=False)
    off = _pushed_for(lib, ws, 2.0, whole_body=True, on=False)
    stands = _pushed_for(lib, ws, 2.0, whole_body=True, yields=False)
    assert yielded > 0.03, yielded
    assert abs(held) < 0.01, held
    assert abs(off) < 0.01, off
    assert abs(stands) < 0.01, stands


def test_a_state_that_does_not_yield_compiles_so_and_the_plant_follows_it(
    lib: Any, ws: Any
) -> None:
    """``whole_body.yields: false`` reaches the compiled state and, entered, the plant: no
    ``τ_b^ext`` while in it; a state without it (or a rest) yields again."""
    from sctkit.sim.plant import Plant

    states = lib.fsm("close_drawer", "kitchen_drawer")["states"]
    pushing = [s["robot"]["whole_body"] for s in states.values() if "whole_body" in s["robot"]]
    assert any(wb.get("yields") is False for wb in pushing)
    plant = Plant(lib, ws)
    plant._apply_robot({"whole_body": next(wb for wb in pushing if wb.get("yields") is False)})
    assert not plant.yields and plant.platform.enabled
    plant._apply_robot({"whole_body": {"enabled": True}})
    assert plant.yields
    plant._apply_robot({"whole_body": {"enabled": True, "yields": False}})
    plant._rest_platform()
    assert plant.yields
