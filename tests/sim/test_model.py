"""The robot model robot/edan.xml: it compiles, is physically plausible, agrees with
robot/edan.yaml, and pinocchio's model built from it agrees with MuJoCo's to 1e-9.

What is compared, on 20 random configurations (base anywhere in space with any orientation,
every other joint uniform within its range or over a turn when unlimited), over the whole
robot including the wheelchair's free joint: site poses (``mj_kinematics``), site Jacobians
(``mj_jacSite``), gravity torques (``mj_rne`` without acceleration at zero velocity) and the
mass matrix (``mj_crb`` then ``mj_fullM``, MuJoCo 4's ``mj_fullM(m, d, dst)``). The free
joint's velocity convention differs between the two libraries (MuJoCo: linear velocity in
world axes; pinocchio: in base axes); :class:`RobotKinematics` converts to MuJoCo's, so the full
matrices are comparable and no sub-block needs the base fixed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco  # the test extra includes the sim extra: no skipping when it is missing
import numpy as np
import pinocchio as pin
import pytest

from sctkit.control.kinematics import RobotKinematics
from sctkit.runtime.library import RuntimeLibrary
from sctkit.sim.model import RobotModelError, load_robot_model, robot_model_path

TOL = 1e-9
ARM = ("a1", "a2", "a3", "a4", "a5", "a6", "a7")
FINGERS = ("thumb", "finger_1", "finger_2")
SITES = ("ee", "elbow", "camera", "tof", "mouth", "mouth_facing")


def _home(m: Any) -> Any:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return d


def _random_qpos(m: Any, rng: np.random.Generator) -> np.ndarray:
    qpos = m.qpos0.copy()
    for j in range(m.njnt):
        adr = m.jnt_qposadr[j]
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            quat = rng.normal(size=4)
            qpos[adr : adr + 7] = [*rng.uniform(-3, 3, 3), *(quat / np.linalg.norm(quat))]
        elif m.jnt_limited[j]:
            qpos[adr] = rng.uniform(*m.jnt_range[j])
        else:
            qpos[adr] = rng.uniform(-np.pi, np.pi)
    return qpos


def _mass(m: Any, body: str) -> float:
    return float(m.body_subtreemass[m.body(body).id])


# --- The file ------------------------------------------------------------------------------


def test_compiles_with_the_expected_structure(m: Any) -> None:
    assert Path(robot_model_path()).name == "edan.xml"
    names = [m.joint(j).name for j in range(m.njnt)]
    assert names[0] == "floating_base" and m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    for name in (*ARM, *FINGERS, "wheel_l", "wheel_r"):
        assert name in names
    for side in "lr":
        assert f"caster_{side}_swivel" in names and f"caster_{side}_spin" in names
        swivel = m.joint(f"caster_{side}_swivel")
        assert np.allclose(swivel.axis, [0, 0, 1]) and m.jnt_type[swivel.id] == 3  # hinge
    for site in SITES:
        assert m.site(site).id >= 0
    actuators = {m.actuator(a).name for a in range(m.nu)}
    assert actuators == {*ARM, "hand", "wheel_l", "wheel_r"}
    # Torque actuators: a motor (gain 1, no bias) on each arm joint and each driven wheel.
    for name in (*ARM, "wheel_l", "wheel_r"):
        a = m.actuator(name)
        assert m.actuator_trntype[a.id] == mujoco.mjtTrn.mjTRN_JOINT
        assert m.actuator_gainprm[a.id][0] == 1 and not m.actuator_biasprm[a.id].any()
        assert m.joint(m.actuator_trnid[a.id][0]).name == name
    # Rangefinder on the tof site; the default shadows are off.
    tof = m.sensor("tof")
    assert m.sensor_type[tof.id] == mujoco.mjtSensor.mjSENS_RANGEFINDER
    assert m.sensor_objid[tof.id] == m.site("tof").id
    assert m.vis.quality.shadowsize == 0 and not m.light_castshadow.any()
    assert m.opt.timestep == pytest.approx(1e-3)


def test_masses_limits_and_damping_are_plausible(m: Any) -> None:
    total = float(m.body_subtreemass[0])
    arm_and_hand = _mass(m, "arm_base")
    hand = _mass(m, "hand")
    assert 10 <= arm_and_hand - hand <= 35  # links 0-7: LWR III 14 kg ... iiwa 14 30 kg
    assert 0.5 <= hand <= 2.5
    assert 60 <= total - arm_and_hand <= 200  # the wheelchair without its user
    for body in range(1, m.nbody):
        assert m.body_mass[body] > 0, m.body(body).name
        inertia = m.body_inertia[body]
        assert (inertia > 0).all() and (inertia <= inertia.sum() - inertia + 1e-12).all()
    limits = {name: np.degrees(m.joint(name).range) for name in ARM}
    for i, name in enumerate(ARM):
        j = m.joint(name)
        assert m.jnt_limited[j.id], name
        lo, hi = limits[name]
        assert lo == -hi and 90 <= hi <= 170 + 1e-9, name
        # Bending joints ±120°, twists ±170°.
        assert hi == pytest.approx(120 if i % 2 else 170), name
        assert m.dof_damping[j.dofadr[0]] > 0 and m.dof_armature[j.dofadr[0]] > 0, name
        torque = m.actuator(name).ctrlrange
        assert m.actuator_ctrllimited[m.actuator(name).id] and torque[0] == -torque[1]
        assert 30 <= torque[1] <= 200, name
    home = m.key("home").qpos
    for j in range(1, m.njnt):
        if m.jnt_limited[j]:
            lo, hi = m.jnt_range[j]
            assert lo <= home[m.jnt_qposadr[j]] <= hi, m.joint(j).name
    torques = [m.actuator(n).ctrlrange[1] for n in ARM]
    assert torques == sorted(torques, reverse=True)  # weaker towards the wrist
    for name in FINGERS:
        assert m.jnt_limited[m.joint(name).id]
        assert np.degrees(m.joint(name).range).tolist() == pytest.approx([0, 70])


def test_one_grasp_synergy(m: Any) -> None:
    """The fingers follow the thumb (two joint equalities): one DoF, driven through a tendon;
    a third equality, inactive, can hold the thumb still (``hand_lock``)."""
    couplings = {
        (
            m.joint(m.eq_obj1id[e]).name,
            m.joint(m.eq_obj2id[e]).name if m.eq_obj2id[e] >= 0 else None,
        )
        for e in range(m.neq)
        if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT
    }
    assert couplings == {("finger_1", "thumb"), ("finger_2", "thumb"), ("thumb", None)}
    assert not m.eq_active0[m.equality("hand_lock").id]
    hand = m.actuator("hand")
    assert m.actuator_trntype[hand.id] == mujoco.mjtTrn.mjTRN_TENDON
    d = _home(m)

    def spread() -> float:  # thumb tip beside the finger tips, along EE y
        rot = d.site_xmat[m.site("ee").id].reshape(3, 3)
        tip = {
            f: rot.T
            @ (
                d.xpos[m.body(f"{f}_link").id]
                + d.xmat[m.body(f"{f}_link").id].reshape(3, 3) @ [0.09, 0, 0]
            )
            for f in FINGERS
        }
        return float(tip["thumb"][1] - 0.5 * (tip["finger_1"][1] + tip["finger_2"][1]))

    open_spread = spread()
    d.ctrl[hand.id] = m.actuator_ctrlrange[hand.id][1]
    for _ in range(300):
        d.qfrc_applied[:] = 0
        d.qfrc_applied[6:] = d.qfrc_bias[6:]  # hold the arm: only the hand moves
        mujoco.mj_step(m, d)
    angles = [d.joint(n).qpos[0] for n in FINGERS]
    assert min(angles) > np.radians(30)  # closed some way
    assert max(angles) - min(angles) < np.radians(1)  # together
    assert open_spread > 0.12 and spread() < 0.5 * open_spread  # inwards, towards each other


# --- Frames ----------------------------------------------------------------------------------


def test_fixed_frames_agree_with_the_robot_file(m: Any) -> None:
    """arm_base, camera, mouth and mouth_facing where robot/edan.yaml puts them (as read)."""
    frames = RuntimeLibrary.bundled().robot_frames
    d = _home(m)
    assert np.allclose(d.qpos[:7], [0, 0, 0, 1, 0, 0, 0])  # base frame = world frame

    def pose(pos: np.ndarray, mat: np.ndarray) -> np.ndarray:
        out = np.eye(4)
        out[:3, :3], out[:3, 3] = mat.reshape(3, 3), pos
        return out

    body = m.body("arm_base").id
    np.testing.assert_allclose(
        pose(d.xpos[body], d.xmat[body]), frames["arm_base"], atol=TOL, rtol=0
    )
    for site in ("camera", "mouth", "mouth_facing"):
        sid = m.site(site).id
        np.testing.assert_allclose(
            pose(d.site_xpos[sid], d.site_xmat[sid]), frames[site], atol=TOL, rtol=0
        )
    assert set(frames) == {"base", "arm_base", "camera", "mouth", "mouth_facing"}  # ee, elbow move


def test_ee_convention(m: Any) -> None:
    """EE: palm centre, x the approach direction out of the palm, z up in a side grasp; the
    thumb on +y and the fingers on -y, closing in the palm's x-y plane."""
    d = _home(m)
    ee = m.site("ee").id
    rot = d.site_xmat[ee].reshape(3, 3)

    def to_local(point: np.ndarray) -> np.ndarray:
        return rot.T @ (point - d.site_xpos[ee])

    thumb = to_local(d.xpos[m.body("thumb_link").id])
    fingers = [to_local(d.xpos[m.body(f"{f}_link").id]) for f in ("finger_1", "finger_2")]
    assert thumb[1] > 0.02 and all(f[1] < -0.02 for f in fingers)
    palm = to_local(d.xpos[m.body("hand").id])
    assert palm[0] < -0.05  # the hand is behind the palm face, along -x
    tips = [
        to_local(
            d.xpos[m.body(f"{f}_link").id]
            + d.xmat[m.body(f"{f}_link").id].reshape(3, 3) @ [0.09, 0, 0]
        )
        for f in ("thumb", "finger_1", "finger_2")
    ]
    assert all(t[0] > 0.05 for t in tips)  # the fingers reach out along +x
    # The rangefinder looks along EE x; home: forward, the thumb up.
    np.testing.assert_allclose(
        d.site_xmat[m.site("tof").id].reshape(3, 3)[:, 2], rot[:, 0], atol=TOL
    )
    assert rot[0, 0] > 0.99 and rot[2, 2] > 0.99


def test_tof_measures_along_ee_x(m: Any) -> None:
    spec = mujoco.MjSpec.from_file(str(robot_model_path()))
    d0 = _home(m)
    ee = d0.site_xpos[m.site("ee").id]
    wall = spec.worldbody.add_geom()
    wall.type = mujoco.mjtGeom.mjGEOM_BOX
    wall.size = [0.02, 0.3, 0.3]
    wall.pos = [ee[0] + 0.25 + 0.02, ee[1], ee[2]]
    scene = spec.compile()
    d = _home(scene)
    assert d.sensor("tof").data[0] == pytest.approx(0.25, abs=2e-3)  # the home EE x is ~ +x


# --- pinocchio against MuJoCo ------------------------------------------------------------------


def test_pinocchio_agrees_with_mujoco(m: Any, kin: RobotKinematics) -> None:
    assert kin.nv == m.nv and list(kin.joints.dof_index) == list(range(m.nv))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(4)
    worst = dict.fromkeys(("pose", "jacobian", "gravity", "mass"), 0.0)
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    full = np.zeros((m.nv, m.nv))
    rne = np.zeros(m.nv)
    for _ in range(20):
        d.qpos[:] = _random_qpos(m, rng)
        d.qvel[:] = 0
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_crb(m, d)  # fills the sparse d.M
        kin.update(d.qpos)
        for site in SITES:
            sid = m.site(site).id
            pose = kin.frame_pose(site)
            worst["pose"] = max(
                worst["pose"],
                np.abs(pose[:3, 3] - d.site_xpos[sid]).max(),
                np.abs(pose[:3, :3] - d.site_xmat[sid].reshape(3, 3)).max(),
            )
            mujoco.mj_jacSite(m, d, jacp, jacr, sid)
            jac = kin.frame_jacobian(site)
            worst["jacobian"] = max(worst["jacobian"], np.abs(jac - np.vstack([jacp, jacr])).max())
        mujoco.mj_fullM(m, d, full)
        worst["mass"] = max(worst["mass"], np.abs(kin.mass_matrix() - full).max())
        mujoco.mj_rne(m, d, 0, rne)  # C(q, 0) + g(q) = g(q)
        worst["gravity"] = max(worst["gravity"], np.abs(kin.gravity() - rne).max())
    print("max |pinocchio - MuJoCo|:", {k: f"{v:.1e}" for k, v in worst.items()})
    assert all(v < TOL for v in worst.values()), worst


def test_body_frames_agree(m: Any, kin: RobotKinematics) -> None:
    """Every body pinocchio knows sits where MuJoCo puts it (the root-pose pitfall)."""
    d = mujoco.MjData(m)
    rng = np.random.default_rng(5)
    for _ in range(5):
        d.qpos[:] = _random_qpos(m, rng)
        mujoco.mj_kinematics(m, d)
        kin.update(d.qpos)
        for b in range(1, m.nbody):
            pose = kin.frame_pose(m.body(b).name)
            np.testing.assert_allclose(pose[:3, 3], d.xpos[b], atol=TOL, rtol=0)
            np.testing.assert_allclose(pose[:3, :3], d.xmat[b].reshape(3, 3), atol=TOL, rtol=0)


def test_jacobians_match_finite_differences(m: Any, kin: RobotKinematics) -> None:
    """Columns of J are the frame's twist for a unit step of each dof, as mj_integratePos
    steps it (MuJoCo's convention, free joint included)."""
    rng = np.random.default_rng(6)
    eps = 1e-6
    for _ in range(5):
        qpos = _random_qpos(m, rng)
        kin.update(qpos)
        jacobians = {s: kin.frame_jacobian(s) for s in ("ee", "elbow")}
        for k in range(m.nv):
            poses = []
            for sign in (1, -1):
                q = qpos.copy()
                step = np.zeros(m.nv)
                step[k] = sign * eps
                mujoco.mj_integratePos(m, q, step, 1)
                kin.update(q)
                poses.append({s: kin.frame_pose(s) for s in jacobians})
            for site, jac in jacobians.items():
                plus, minus = poses[0][site], poses[1][site]
                linear = (plus[:3, 3] - minus[:3, 3]) / (2 * eps)
                angular = pin.log3(plus[:3, :3] @ minus[:3, :3].T) / (2 * eps)
                np.testing.assert_allclose(jac[:3, k], linear, atol=1e-6)
                np.testing.assert_allclose(jac[3:, k], angular, atol=1e-6)


def test_velocity_conversion(m: Any, kin: RobotKinematics) -> None:
    """pinocchio's frame velocity from the converted velocity = J qvel = MuJoCo's site velocity."""
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    vel = np.zeros(6)
    for _ in range(5):
        d.qpos[:] = _random_qpos(m, rng)
        d.qvel[:] = rng.normal(size=m.nv)
        mujoco.mj_forward(m, d)
        kin.update(d.qpos)
        v = kin.pin_velocity(d.qpos, d.qvel)
        pin.forwardKinematics(kin.model, kin.data, kin.pin_configuration(d.qpos), v)
        for site in ("ee", "elbow"):
            twist = kin.frame_jacobian(site) @ d.qvel
            pin_twist = pin.getFrameVelocity(
                kin.model, kin.data, kin.frame_id(site), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
            ).vector
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, m.site(site).id, vel, 0)
            np.testing.assert_allclose(twist, pin_twist, atol=TOL)
            np.testing.assert_allclose(twist, np.r_[vel[3:], vel[:3]], atol=TOL)  # mj: rot first


def test_joint_map(kin: RobotKinematics) -> None:
    arm = kin.joints.dofs(ARM)
    assert list(arm) == list(range(6, 13))
    assert list(kin.joints.dofs(["floating_base"])) == list(range(6))
    with pytest.raises(RobotModelError, match=r"unknown robot joint 'a8'.*a7"):
        kin.joints.dofs(["a8"])
    with pytest.raises(RobotModelError, match=r"no site or body 'hand_centre'.*ee"):
        kin.frame_id("hand_centre")


# --- Behaviour --------------------------------------------------------------------------------


def test_gravity_compensation_holds_the_arm(m: Any, kin: RobotKinematics) -> None:
    """τ_g from pinocchio on the arm's motors holds it while the chair settles on its wheels."""
    d = _home(m)
    arm = kin.joints.dofs(ARM)
    start = d.qpos[7:14].copy()
    motors = [m.actuator(n).id for n in ARM]
    for _ in range(500):
        kin.update(d.qpos)
        d.ctrl[motors] = kin.gravity()[arm]
        mujoco.mj_step(m, d)
    assert np.abs(d.qpos[7:14] - start).max() < np.radians(0.2)
    assert abs(d.qpos[2]) < 5e-3 and d.qpos[3] > 0.9999  # standing, level


def test_wheels_roll_the_chair(m: Any, kin: RobotKinematics) -> None:
    """Equal wheel torques drive the chair forward at the wheels' rolling speed (odometry)."""
    d = _home(m)
    arm = kin.joints.dofs(ARM)
    motors = [m.actuator(n).id for n in ARM]
    for _ in range(1000):
        kin.update(d.qpos)
        d.ctrl[motors] = kin.gravity()[arm]
        d.ctrl[[m.actuator("wheel_l").id, m.actuator("wheel_r").id]] = 8.0
        mujoco.mj_step(m, d)
    wheel = 0.5 * (d.sensor("wheel_l_vel").data[0] + d.sensor("wheel_r_vel").data[0]) * 0.17
    rot = d.xmat[m.body("base").id].reshape(3, 3)
    forward = float(rot[:, 0] @ d.qvel[:3])
    assert forward > 0.2
    assert forward == pytest.approx(wheel, rel=0.05)


def test_kinematics_refuses_a_model_it_reads_differently(tmp_path: Path) -> None:
    """pinocchio 4.1 drops the pose of a first jointless body: caught, never silently used."""
    path = tmp_path / "fixed.xml"
    path.write_text(
        '<mujoco><worldbody><body name="root" pos="1 2 3" euler="0 0 30">'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        '<body name="link" pos="0.5 0 0"><joint name="j" axis="0 0 1"/>'
        '<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><site name="tip" pos="0.1 0 0"/>'
        "</body></body></worldbody></mujoco>"
    )
    try:
        kin = RobotKinematics(path=path)
    except RobotModelError as exc:
        assert "pinocchio places" in str(exc)
    else:  # a pinocchio that reads it right: then it must agree
        mj = load_robot_model(path)
        d = mujoco.MjData(mj)
        mujoco.mj_kinematics(mj, d)
        kin.update(d.qpos)
        np.testing.assert_allclose(kin.frame_pose("tip")[:3, 3], d.site_xpos[0], atol=TOL)
