"""``open_door``: the door open, the wheelchair through its frame, nothing touching the door.

The criterion is checked on poses put into the simulation (no user, no controller): the chair
through the opening, beside it, against the hinge post. The slow test drives the whole task
from where the kitchen scenario leaves the chair after the fridge.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.run.person import USER_MODELS
from sctkit.run.scenario import TaskSpec, run_tasks
from sctkit.run.simulation import Simulation
from sctkit.run.success import NoContact, Success
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState

BINDINGS = {"object": "room_door", "hand": "edan_hand"}


def _pose(x: float, y: float, yaw_deg: float) -> np.ndarray:
    t = np.eye(4)
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    t[:2, :2] = [[c, -s], [s, c]]
    t[0, 3], t[1, 3] = x, y
    return t


def _door_world(yaw_deg: float = 0.0) -> tuple[Simulation, TaskRun]:
    """The kitchen with the chair on the door's centre line, 0.9 m before the door, facing it
    (the door at (-3.20, 0.60), its x axis towards the kitchen)."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen", T_world_base=_pose(-2.30, 0.60, 180.0))
    sim = Simulation(lib, world)
    run = TaskRun(lib, world, "open_door", BINDINGS)
    return sim, run


def _success(sim: Simulation, run: TaskRun) -> Success:
    """open_door's declared success checks, on this simulation."""
    return Success(run.fsm["success"], sim.plant_view, run.bindings)


def _at(sim: Simulation, t: float) -> None:
    """The clock at ``t`` (contacts name the time they happened)."""
    sim.data.time = t


def _open(sim: Simulation, degrees: float) -> None:
    adr = sim.scene.objects["room_door"].qpos_adr
    assert adr is not None
    sim.data.qpos[adr] = math.radians(degrees)
    mujoco.mj_forward(sim.model, sim.data)


def _put_chair(sim: Simulation, x: float, y: float, yaw_deg: float) -> None:
    """Teleport the chair (its free joint) keeping its height."""
    m, d = sim.model, sim.data
    base = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base"))
    adr = int(m.jnt_qposadr[m.body_jntadr[base]])
    d.qpos[adr : adr + 2] = [x, y]
    d.qpos[adr + 3 : adr + 7] = se3.matrix_to_quat(_pose(0, 0, yaw_deg)[:3, :3])
    mujoco.mj_forward(m, d)


def test_through_the_open_door_without_touching_it_succeeds() -> None:
    sim, run = _door_world()
    criterion = _success(sim, run)
    _open(sim, 100.0)
    _put_chair(sim, -3.70, 0.60, 180.0)  # 0.5 m past the door plane, on its centre line
    criterion.update(1 / 30, "approach")
    outcome, why = criterion.result()
    assert outcome == "ok", why
    assert why.startswith("open 100°, no contact with 'room_door'")
    assert why.endswith("the robot's 'base' through 'room_door'")


def test_a_chair_that_stays_before_the_door_did_not_pass() -> None:
    sim, run = _door_world()
    criterion = _success(sim, run)
    _open(sim, 100.0)
    criterion.update(1 / 30, "approach")
    outcome, why = criterion.result()
    assert outcome == "failed"
    assert "the robot's 'base' did not get 30.0 cm past 'room_door' between its sides" in why


def test_past_the_door_plane_beside_the_opening_is_not_through() -> None:
    sim, run = _door_world()
    criterion = _success(sim, run)
    _open(sim, 100.0)
    _put_chair(sim, -3.70, -0.60, 180.0)  # around the frame, 1.2 m to the side
    criterion.update(1 / 30, "approach")
    assert criterion.result().outcome == "failed"


def test_a_wheel_against_the_door_post_is_a_collision_named_in_the_reason() -> None:
    sim, run = _door_world()
    criterion = _success(sim, run)
    _open(sim, 100.0)
    # 0.18 m right of the centre line: the right armrest and rear wheel (0.30 and 0.32 m right
    # of the centre) in the hinge post (0.45-0.50 m right of the centre line)
    _put_chair(sim, -3.40, 0.78, 180.0)
    _at(sim, 2.5)
    criterion.update(1 / 30, "approach")
    _put_chair(sim, -3.70, 0.60, 180.0)  # and on through the opening
    criterion.update(1 / 30, "approach")
    outcome, why = criterion.result()
    assert outcome == "failed"
    assert "the robot collided with 'room_door': " in why
    what = why.split("collided with 'room_door': ", 1)[1]
    part, _, rest = what.partition(" touched ")
    assert rest == "room_door/carcass_1 at 2.5 s (state 'approach')"
    assert part in ("armrest_right", "a geom of wheel_right")  # the chair's right side


def test_on_the_passage_line_the_chair_clears_the_posts_and_the_open_leaf_by_9_cm() -> None:
    """The chair's footprint (chassis, wheels, the arm's base: 0.39 m to the arm's side, 0.32 m
    to the other) on the ``passage`` line, from 0.3 m before the door plane to 0.6 m past it,
    the leaf pushed past square (95 deg, flush with the hinge post): at least 9 cm to the leaf
    and to the posts (``_door.yaml``: 9.5 cm to spare on either side). 2 cm further to one side
    it was 7.5 cm; the chair touched the leaf 8.5 cm off the line (kitchen seed 15)."""
    sim, _ = _door_world()
    _open(sim, 95.0)
    m, d = sim.model, sim.data
    lib = RuntimeLibrary.bundled()
    door = sim.world.object("room_door")
    assert door.pose is not None
    passage = door.pose @ se3.from_json(lib.objects[door.object]["frames"]["passage"])
    yaw = math.degrees(math.atan2(passage[1, 0], passage[0, 0]))
    footprint = {"base", "arm_base", "wheel_left", "wheel_right", "caster_left", "caster_right"}
    footprint |= {"caster_left_wheel", "caster_right_wheel"}
    chair = [g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name in footprint]
    leaf = [m.geom("room_door/leaf").id]
    posts = [m.geom(f"room_door/carcass_{k}").id for k in (0, 1)]
    fromto = np.zeros(6)
    for along in (-0.3, -0.15, 0.0, 0.15, 0.3, 0.45, 0.6):
        p = passage[:3, 3] + along * passage[:3, 0]
        _put_chair(sim, float(p[0]), float(p[1]), yaw)
        gaps = [
            min(mujoco.mj_geomDistance(m, d, g, o, 1.0, fromto) for g in chair for o in others)
            for others in (leaf, posts)
        ]
        assert min(gaps) > 0.09, (along, gaps)  # measured 0.095 (posts), 0.100 (leaf) at least


def test_the_hand_may_touch_the_leaf_and_the_frame_until_it_let_go_and_moved_off() -> None:
    sim, run = _door_world()
    (criterion,) = (c for c in _success(sim, run).checks if isinstance(c, NoContact))
    m, d = sim.model, sim.data
    leaf = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "room_door/leaf"))
    palm = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "palm"))
    criterion.update(1 / 30, "approach")
    assert criterion.collision is None  # nothing touches the closed door yet
    # the chair forward until the palm (arm in its home posture) is in the closed leaf: the
    # criterion reads contacts only, so a teleported palm is as good as a pushing one
    base = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base"))
    adr = int(m.jnt_qposadr[m.body_jntadr[base]])
    d.qpos[adr] += float(d.geom_xpos[leaf][0] - d.geom_xpos[palm][0])
    mujoco.mj_forward(m, d)
    pairs = {frozenset((int(c.geom1), int(c.geom2))) for c in d.contact[: d.ncon]}
    assert frozenset((palm, leaf)) in pairs, "the palm could not be put against the leaf"
    sim.held = "room_door"  # holding it (the grasp weld is not needed to read contacts)
    _at(sim, 1.0)
    criterion.update(1 / 30, "approach")
    assert criterion.collision is None  # the hand at work on the door: allowed
    sim.held = None  # let go, the palm still on the leaf: opening the hand takes a moment
    _at(sim, 1.5)
    criterion.update(1 / 30, "approach")
    assert criterion.collision is None
    d.qpos[adr] += 0.3  # the chair backs off: the hand is off the door
    mujoco.mj_forward(m, d)
    _at(sim, 2.0)
    criterion.update(1 / 30, "approach")
    d.qpos[adr] -= 0.3  # ... and back onto the leaf: still the hand's work (it holds it open)
    mujoco.mj_forward(m, d)
    _at(sim, 2.5)
    criterion.update(1 / 30, "approach")
    assert criterion.collision is None
    # the palm into a door post: the frame only the hand at work may touch; by now a collision
    post = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "room_door/carcass_1"))
    d.qpos[adr : adr + 2] += d.geom_xpos[post][:2] - d.geom_xpos[palm][:2]
    mujoco.mj_forward(m, d)
    pairs = {frozenset((int(c.geom1), int(c.geom2))) for c in d.contact[: d.ncon]}
    assert frozenset((palm, post)) in pairs, "the palm could not be put into the post"
    _at(sim, 3.0)
    criterion.update(1 / 30, "approach")
    assert criterion.collision is not None
    assert criterion.collision.endswith(" touched room_door/carcass_1 at 3.0 s (state 'approach')")


def _fingers_on_handle(sim: Simulation, run: TaskRun, back: float, degrees: float) -> set[str]:
    """The finger bodies touching the door's handle bar with the palm (the arm in its home
    posture, the chair teleported) ``back`` metres before the handle frame, aligned with it,
    and the fingers closed by ``degrees``."""
    m, d = sim.model, sim.data
    # the handle frame in the world (the world state keeps the chair where it started)
    handle = sim.world.T_world_base @ run.ctx.resolve(run.fsm["target"], np.eye(4))
    t_base_ee = se3.inverse(sim.base_pose()) @ sim.ee_pose()
    want = handle @ se3.make([-back, 0.0, 0.0]) @ se3.inverse(t_base_ee)
    base = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base"))
    adr = int(m.jnt_qposadr[m.body_jntadr[base]])
    d.qpos[adr : adr + 3] = want[:3, 3]
    d.qpos[adr + 3 : adr + 7] = se3.matrix_to_quat(want[:3, :3])
    for name in ("thumb", "finger_1", "finger_2"):
        j = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name))
        d.qpos[m.jnt_qposadr[j]] = math.radians(degrees)
    mujoco.mj_forward(m, d)
    bar = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "room_door/handle"))
    out = set()
    for c in d.contact[: d.ncon]:
        for g, other in ((int(c.geom1), int(c.geom2)), (int(c.geom2), int(c.geom1))):
            if other == bar:
                out.add(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g])))
    return out


def test_the_closing_hand_wraps_the_door_handle_with_thumb_and_fingers() -> None:
    """Where the fingertips meet the leaf (the palm 4-5 cm before the handle frame) the closing
    fingers wrap the vertical bar: thumb and a finger on it, a grasp (two fingers). A bar
    along the palm's y (the other handles) met only the thumb there."""
    sim, run = _door_world()
    for back in (0.04, 0.05):
        touching = _fingers_on_handle(sim, run, back, 60.0)
        assert "thumb_link" in touching, (back, touching)
        assert touching & {"finger_1_link", "finger_2_link"}, (back, touching)


@pytest.mark.slow
def test_the_chair_docks_on_the_centre_line_opens_the_door_and_drives_through() -> None:
    """From where the kitchen scenario leaves the chair after opening the fridge (facing the
    fridge, its door open): the chair drives to the door's dock, the user pushes the door open
    and leads the hand through; the chair follows through the frame without touching it."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen", T_world_base=_pose(-1.31, -0.10, 86.0))
    sim = Simulation(lib, world)
    fridge = sim.scene.objects["fridge"].qpos_adr
    assert fridge is not None
    sim.data.qpos[fridge] = math.radians(65.0)
    mujoco.mj_forward(sim.model, sim.data)
    specs = [TaskSpec("open_door", "room_door")]
    _, results = run_tasks(
        lib, world, specs, model=USER_MODELS["default"], seed=9 * 7919, sim=sim, timeout=90.0
    )
    (r,) = results
    assert r.success, r.reason
    assert "no contact with 'room_door' but those allowed" in r.reason
    assert r.reason.endswith("the robot's 'base' through 'room_door'")
    door = world.object("room_door").pose
    assert door is not None
    local = se3.inverse(door) @ sim.base_pose()
    assert local[0, 3] < -0.3  # the chair's centre past the door plane
    assert abs(local[1, 3]) < 0.1  # ... on the opening's centre line
    assert world.holds("passed", "room_door") and world.holds("open", "room_door")
    # while the hand moves onto the centre line the chair backs straight off the frame, by
    # 5-30 cm, the hand held 0.6 m or more past the door plane; in the pass it comes on no
    # faster than the hand leads it (8 cm/s), not in a surge towards the posts
    inv = se3.inverse(door)

    def along(s: Any) -> float:  # the chair's centre along the door's x (towards the user)
        return float((inv @ np.array([s.base[0], s.base[1], 0.0, 1.0]))[0])

    lined = [s for s in sim.samples if s.task == 0 and s.state == "line_up"]
    passing = [s for s in sim.samples if s.task == 0 and s.state == "pass"]
    assert lined and passing
    backed = along(lined[-1]) - along(lined[0])
    assert 0.05 < backed < 0.30, backed
    turned = math.degrees(abs(math.remainder(lined[-1].base[2] - lined[0].base[2], math.tau)))
    assert turned < 3.0, turned
    assert max(float((inv @ s.ee)[0, 3]) for s in lined[len(lined) // 2 :]) < -0.55
    speeds = [(along(a) - along(b)) / (b.t - a.t) for a, b in itertools.pairwise(passing[::15])]
    assert max(speeds) < 0.12, speeds


def test_the_person_judges_the_door_angle_about_the_hinge_where_it_is_now() -> None:
    """The simulated person's angle of the door, from a hand pose on the handle's arc, after
    the chair has driven 0.6 m forward and turned 10 degrees: about the hinge where it is in
    the base frame now (``observe(..., base_motion)``), not where it was at the start."""
    from sctkit.run.person import IntentModel

    sim, run = _door_world()
    t_world_b0 = sim.base_pose()
    b0_world = se3.inverse(t_world_b0)
    hinge_w = TaskRun(sim.lib, sim.world, "open_door", BINDINGS).ctx.resolve(
        {"object": "object", "frame": "hinge"}, np.eye(4)
    )
    hinge_w = t_world_b0 @ hinge_w  # the hinge in the world
    handle_w = t_world_b0 @ run.ctx.resolve({"object": "object", "frame": "handle"}, np.eye(4))
    run.start(b0_world @ handle_w)
    frames = sim._joint_frames(run, b0_world)
    intent = IntentModel(run.interpreter, joints=frames)
    turned = se3.make(hinge_w[:3, 3]) @ _rot_z(hinge_w[:3, 2], 0.7) @ se3.make(-hinge_w[:3, 3])
    x_w = turned @ handle_w  # the handle 0.7 rad open, in the world
    t_world_b = t_world_b0 @ _pose(0.6, 0.05, 10.0)
    b_world = se3.inverse(t_world_b)
    intent.observe(b_world @ x_w, {})  # without base motion: the start's frames
    stale = intent._joint_value("object", b_world @ x_w)
    intent.observe(b_world @ x_w, {}, b_world @ t_world_b0)
    now = intent._joint_value("object", b_world @ x_w)
    assert now == pytest.approx(0.7, abs=1e-9)
    assert abs(stale - 0.7) > 0.1


def _rot_z(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation by ``angle`` about the unit ``axis`` (Rodrigues), as a 4x4."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)
    return t


@pytest.mark.parametrize("seed", [3, 11])
def test_the_person_docks_on_the_door_line_and_the_chair_comes_to_rest_on_its_heading(
    seed: int,
) -> None:
    """The user drives the chair onto the door's dock, 1 m before the leaf, from beside it and
    turned away (the lead-in stop 0.4 m behind it, then the dock). The last turn ends with the
    chair at rest within 2 degrees of the dock's heading, not coasting on past it (10 degrees
    when the person let go at the first step inside the tolerance), and within 10 cm of the
    dock (the chair has 9.5 cm to spare either side in the frame; the lateral error is the
    part of docking left to improve: 6-9 cm on these seeds)."""
    from sctkit.run.driving import TURN_TOLERANCE
    from sctkit.run.person import SimulatedUser
    from sctkit.sim.plant import _yaw

    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen", T_world_base=_pose(-1.40, 0.20, 120.0))
    sim = Simulation(lib, world)
    run = TaskRun(lib, world, "open_door", BINDINGS)
    x = se3.inverse(sim.base_pose()) @ sim.ee_pose()
    dock = sim.base_pose() @ run.ctx.resolve(run.fsm["dock"], x)
    stops = sim.stand(dock)
    assert len(stops) == 2  # off the line: the lead-in stop first
    user = SimulatedUser(USER_MODELS["default"], 3, 1.0 / 30, seed=seed)
    for k, stop in enumerate(stops):
        ok, why = sim._drive(run, stop, user=user, timeout=60.0, on_line=True, careful=k == 1)
        assert ok, why
    local = se3.inverse(dock) @ sim.base_pose()
    heading = abs(math.degrees(_yaw(local)))
    assert heading < math.degrees(TURN_TOLERANCE) + 0.5, heading
    assert abs(local[1, 3]) < 0.10, local[:3, 3]
    assert abs(local[0, 3]) < 0.10, local[:3, 3]
