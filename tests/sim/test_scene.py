"""The MuJoCo scene of a world (sctkit.sim.scene): the kitchen, its joints, bad worlds."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any, cast

import mujoco
import numpy as np
import pytest

from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import UnknownObjectError, WorldState
from sctkit.sim.scene import Scene, SceneError, build_scene


@pytest.fixture(scope="module")
def lib() -> RuntimeLibrary:
    return RuntimeLibrary.bundled()


@pytest.fixture(scope="module")
def world(lib: RuntimeLibrary) -> WorldState:
    return WorldState.from_world(lib, "kitchen")


@pytest.fixture(scope="module")
def scene(lib: RuntimeLibrary, world: WorldState) -> Scene:
    return build_scene(lib, world)


def _doc(instances: dict[str, Any]) -> dict[str, Any]:
    return {"world": "test", "instances": instances}


def test_kitchen_compiles_with_every_placed_instance(scene: Scene, world: WorldState) -> None:
    placed = {n for n, o in world.objects.items() if o.pose is not None}
    assert set(scene.objects) == placed
    assert "edan_hand" not in scene.objects
    assert not [n for n in scene.notes if "left out" in n]
    m = scene.model
    # one floor only: the robot's
    planes = [g for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE]
    assert len(planes) == 1
    kinds = {n: o.kind for n, o in scene.objects.items()}
    assert kinds == {
        "table": "static",
        "red_mug": "free",
        "lab_bottle": "free",
        "kitchen_drawer": "articulated",
        "fridge": "articulated",
        "room_door": "articulated",
    }
    for name in ("red_mug", "lab_bottle"):
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{name}/geom")
        assert m.geom_condim[g] in (4, 6)
        assert m.body_mass[scene.objects[name].body_id] == pytest.approx(
            world.lib.objects[name]["attributes"]["mass"]
        )


def test_bodies_at_their_world_poses(scene: Scene, world: WorldState) -> None:
    data = scene.make_data()
    for name, so in scene.objects.items():
        pose = world.object(name).pose
        assert pose is not None
        np.testing.assert_allclose(data.xpos[so.body_id], pose[:3, 3], atol=1e-9)
        np.testing.assert_allclose(scene.object_pose(data, name), pose, atol=1e-9)
    base = scene.model.body("base").id
    np.testing.assert_allclose(data.xpos[base], world.T_world_base[:3, 3], atol=1e-9)


def test_geometry_stands_on_the_origin(scene: Scene) -> None:
    m = scene.model
    data = scene.make_data()
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "red_mug/geom")
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
    np.testing.assert_allclose(m.geom_size[g][:2], [0.04, 0.095 / 2])
    np.testing.assert_allclose(data.geom_xpos[g], [0.92, -0.10, 0.75 + 0.095 / 2], atol=1e-12)
    t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table/geom")
    np.testing.assert_allclose(m.geom_size[t], [0.4, 0.6, 0.375])
    np.testing.assert_allclose(data.geom_xpos[t], [1.10, 0, 0.375], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "jtype", "lo", "hi", "damping"),
    [
        ("kitchen_drawer", mujoco.mjtJoint.mjJNT_SLIDE, 0.0, 0.40, 15.0),
        ("fridge", mujoco.mjtJoint.mjJNT_HINGE, 0.0, np.deg2rad(100), 2.0),
        ("room_door", mujoco.mjtJoint.mjJNT_HINGE, 0.0, np.deg2rad(110), 5.0),
    ],
)
def test_articulations(
    scene: Scene, lib: RuntimeLibrary, name: str, jtype: Any, lo: float, hi: float, damping: float
) -> None:
    m = scene.model
    so = scene.objects[name]
    assert so.joint_id is not None and so.moving_body_id is not None
    assert m.jnt_type[so.joint_id] == jtype
    assert m.jnt_limited[so.joint_id]
    np.testing.assert_allclose(m.jnt_range[so.joint_id], [lo, hi], atol=1e-9)
    assert m.dof_damping[so.dof_adr] == pytest.approx(damping)
    assert so.joint_range == pytest.approx((lo, hi))
    # the moving part's origin is the joint frame, in the world
    data = scene.make_data()
    T_obj_joint = se3.from_json(lib.objects[name]["frames"][lib.objects[name]["joint"]["frame"]])
    expected = scene.object_pose(data, name) @ T_obj_joint
    np.testing.assert_allclose(data.xpos[so.moving_body_id], expected[:3, 3], atol=1e-9)
    # the handle is on the moving part
    h = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{name}/handle")
    assert h >= 0 and m.geom_bodyid[h] == so.moving_body_id
    assert m.geom_type[h] == mujoco.mjtGeom.mjGEOM_CAPSULE
    T_obj_handle = se3.from_json(lib.objects[name]["frames"]["handle"])
    expected = scene.object_pose(data, name) @ T_obj_handle
    np.testing.assert_allclose(data.geom_xpos[h], expected[:3, 3], atol=1e-9)


def test_resting_objects_stay_on_the_table(scene: Scene, world: WorldState) -> None:
    m, data = scene.model, scene.make_data()
    for _ in range(1000):  # 1 s at 1 kHz, zero control
        mujoco.mj_step(m, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    for name in ("red_mug", "lab_bottle"):
        pose = world.object(name).pose
        assert pose is not None
        pos = data.xpos[scene.objects[name].body_id]
        assert abs(pos[2] - 0.75) < 5e-3
        assert np.linalg.norm(pos[:2] - pose[:2, 3]) < 5e-3


@pytest.mark.parametrize("name", ["kitchen_drawer", "fridge", "room_door"])
def test_pushing_opens_within_range(scene: Scene, lib: RuntimeLibrary, name: str) -> None:
    m, data = scene.model, scene.make_data()
    so = scene.objects[name]
    assert so.dof_adr is not None and so.joint_range is not None and so.moving_body_id is not None
    start = np.array(data.xpos[so.moving_body_id])
    leaf = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{name}/leaf")
    leaf0 = np.array(data.geom_xpos[leaf])
    for _ in range(1000):
        data.qfrc_applied[so.dof_adr] = 40.0
        mujoco.mj_step(m, data)
    q = scene.joint_position(data, name)
    lo, hi = so.joint_range
    assert lo + 0.5 * (hi - lo) < q < hi + 0.01
    # it opens outwards: the leaf moves to the front (the object's +x), away from its carcass
    T = scene.object_pose(data, name)
    moved = se3.inverse(T)[:3, :3] @ (np.array(data.geom_xpos[leaf]) - leaf0)
    assert moved[0] > 0.05 if name != "room_door" else moved[0] < -0.05
    if m.jnt_type[so.joint_id] == mujoco.mjtJoint.mjJNT_HINGE:
        np.testing.assert_allclose(data.xpos[so.moving_body_id], start, atol=1e-6)


def test_robot_at_another_base_pose(lib: RuntimeLibrary, world: WorldState) -> None:
    pose = se3.make([0.1, -0.2, 0.0], se3.matrix_to_quat(se3.rpy_matrix(0, 0, 0.3)))
    sc = build_scene(lib, world, robot_pose_world=pose)
    data = sc.make_data()
    np.testing.assert_allclose(data.xpos[sc.model.body("base").id], pose[:3, 3], atol=1e-12)
    data = sc.make_data("home")
    np.testing.assert_allclose(data.qpos[:3], pose[:3, 3], atol=1e-12)
    np.testing.assert_allclose(data.xpos[sc.objects["table"].body_id], [1.1, 0, 0], atol=1e-12)


def test_objects_inside_each_other(lib: RuntimeLibrary) -> None:
    ws = WorldState.from_world(
        lib,
        _doc(
            {
                "table": {"pose": {"xyz": [1.10, 0, 0]}},
                "red_mug": {"pose": {"xyz": [1.10, 0, 0.5]}},
                "lab_bottle": {"pose": {"xyz": [1.10, 0.3, 0.75]}},  # on the table: fine
            }
        ),
    )
    with pytest.raises(SceneError, match=r"inside each other: red_mug and table") as exc:
        build_scene(lib, ws)
    assert "lab_bottle" not in str(exc.value) and "\n" not in str(exc.value)


def test_objects_side_by_side_touching_are_fine(lib: RuntimeLibrary) -> None:
    ws = WorldState.from_world(
        lib,
        _doc(
            {
                "red_mug": {"pose": {"xyz": [1.0, 0, 0]}},
                "lab_bottle": {"pose": {"xyz": [1.075, 0, 0]}},  # radii 0.04 + 0.035
            }
        ),
    )
    assert set(build_scene(lib, ws).objects) == {"red_mug", "lab_bottle"}


def test_object_out_of_reach(lib: RuntimeLibrary) -> None:
    ws = WorldState.from_world(
        lib,
        _doc(
            {"table": {"pose": {"xyz": [1.1, 0, 0]}}, "lab_bottle": {"pose": {"xyz": [30, 0, 0]}}}
        ),
    )
    with pytest.raises(SceneError, match=r"out of reach.*lab_bottle \(30\.0 m\)") as exc:
        build_scene(lib, ws)
    assert "table" not in str(exc.value)


def test_round_trip_through_mjcf(scene: Scene) -> None:
    xml = scene.spec.to_xml()
    again = mujoco.MjModel.from_xml_string(xml)
    m = scene.model
    assert (again.nbody, again.njnt, again.ngeom, again.nq, again.nu) == (
        m.nbody,
        m.njnt,
        m.ngeom,
        m.nq,
        m.nu,
    )
    # to_xml writes angles in radians and every number with 6 significant digits
    for field in ("jnt_range", "body_pos", "body_quat", "body_mass", "body_inertia", "key_qpos"):
        np.testing.assert_allclose(getattr(again, field), getattr(m, field), rtol=1e-5, atol=1e-6)
    data = mujoco.MjData(again)
    for _ in range(10):
        mujoco.mj_step(again, data)
    assert np.all(np.isfinite(data.qpos))


def test_object_inside_the_robot(lib: RuntimeLibrary) -> None:
    ws = WorldState.from_world(lib, _doc({"table": {"pose": {"xyz": [0.3, 0, 0]}}}))
    with pytest.raises(SceneError, match=r"^objects placed inside the robot: .*table"):
        build_scene(lib, ws)


def test_mesh_is_left_out_and_unknown_objects_refused(
    lib: RuntimeLibrary, world: WorldState
) -> None:
    objects = dict(lib.objects)
    objects["red_mug"] = {**objects["red_mug"], "geometry": {"type": "mesh", "file": "mug.obj"}}
    fake = cast(RuntimeLibrary, SimpleNamespace(objects=objects))
    sc = build_scene(fake, world)
    assert "red_mug" not in sc.objects
    assert any(n.startswith("red_mug: mesh geometry is not supported") for n in sc.notes)
    del objects["lab_bottle"]
    with pytest.raises(SceneError, match=r"instance 'lab_bottle': unknown object 'lab_bottle'"):
        build_scene(fake, world)


def test_world_state_refuses_unknown_objects(lib: RuntimeLibrary) -> None:
    with pytest.raises(UnknownObjectError):
        WorldState.from_world(lib, _doc({"teapot": {"pose": {"xyz": [1, 0, 0]}}}))
