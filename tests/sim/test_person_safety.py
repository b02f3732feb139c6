"""The person in the chair (issue 24): the body in the scene, the workspace boundaries always
on around it (§2.3.3) in the compiled and the Python ticks alike, and the robot's contacts with
the body counted as safety events."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import pytest

from sctkit.control.workspace import Capsule, Cylinder, Plane, Sphere, boundary_file
from sctkit.runtime import se3
from sctkit.sim._tick import zone_penetration
from sctkit.sim.runner import _pack_zones


def _ee_in_chair(plant: Any) -> np.ndarray:
    return (se3.inverse(plant.base_pose()) @ plant.ee_pose())[:3, 3]


def _push_into_torso(plant: Any, seconds: float = 5.0) -> np.ndarray:
    """Command the EE 12 cm into the torso's keep-out (a point in front of the chest, inside
    the hand's clearance) at 0.3 m/s and hold it there; the EE's final position in the chair
    frame."""
    target = plant.base_pose() @ se3.make([0.05, -0.05, 0.88], [1.0, 0.0, 0.0, 0.0])
    pose = plant.ee_pose()
    pose[:3, 3] = target[:3, 3]
    plant.interpolator.set_limits(0.3, 1.0)
    plant.interpolator.set_target(pose, plant.time)
    plant.advance(plant.time + seconds)
    return _ee_in_chair(plant)


def _deepest(lib: Any, plant: Any) -> float:
    """The deepest any robot point is in any zone, its clearance included (m)."""
    to_chair = se3.inverse(plant.base_pose())
    worst = -np.inf
    for b in boundary_file(lib.boundaries).active():
        for name in b.points:
            site = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_SITE, name)
            x = to_chair[:3, :3] @ plant.data.site_xpos[site] + to_chair[:3, 3]
            worst = max(worst, b.depth(x, name)[0])
    return float(worst)


def test_the_person_sits_in_the_scene(lib: Any, ws: Any) -> None:
    """Every segment of the boundary file is a massless geom of the chair, and the robot file's
    mouth frame lies on the head's surface."""
    from sctkit.sim.plant import Plant

    plant = Plant(lib, ws)
    m = plant.model
    bf = boundary_file(lib.boundaries)
    for seg in bf.person:
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"person/{seg.name}")
        assert g >= 0, seg.name
        assert int(m.geom_bodyid[g]) == plant._base
    assert np.isclose(float(m.body_mass[plant._base]), 110.0)  # the person adds no mass
    head = next(b for b in bf.person if b.name == "head")
    assert isinstance(head, Sphere)
    mouth = lib.robot_frames["mouth"][:3, 3]
    assert abs(float(np.linalg.norm(mouth - head.center)) - head.radius) < 0.005


@pytest.mark.parametrize("fast", [True, False], ids=["compiled", "python"])
def test_the_boundaries_stop_the_hand_before_the_person(lib: Any, ws: Any, fast: bool) -> None:
    """A target inside the torso's keep-out: the boundaries hold every point of the arm within
    1 cm of their zones, with no contact with the body, in the compiled ticks and the Python
    ones."""
    from sctkit.sim.plant import Plant

    plant = Plant(lib, ws)
    plant.loop.fast = fast
    _push_into_torso(plant)
    assert plant.controller.workspace.boundaries  # always on
    assert _deepest(lib, plant) < 0.01
    touched, _, _ = plant.take_person_contacts()
    assert touched == 0


def test_without_the_boundaries_the_hand_reaches_into_the_person(lib: Any, ws: Any) -> None:
    """The same command with the boundaries off takes the arm into the lap: a counted contact,
    named by segment and robot geom, that take_person_contacts then clears."""
    from sctkit.sim.plant import Plant

    plant = Plant(lib, ws)
    plant.loop.set_zones([])
    _push_into_torso(plant)
    assert _deepest(lib, plant) > 0.03
    touched, deepest, where = plant.take_person_contacts()
    assert touched >= 1 and deepest > 0.0
    segments = {b.name for b in boundary_file(lib.boundaries).person}
    assert where.partition(" by ")[0] in segments and " by " in where
    assert plant.take_person_contacts()[0] == 0
    assert plant.person_total == touched


def test_the_compiled_and_python_ticks_hold_the_hand_alike(lib: Any, ws: Any) -> None:
    from sctkit.sim.plant import Plant

    """The compiled ticks stop where a point enters a zone and the Python tick applies the
    boundary: the two ways end where the other does."""
    ends = []
    for fast in (True, False):
        plant = Plant(lib, ws)
        plant.loop.fast = fast
        ends.append(_push_into_torso(plant, seconds=3.0))
        assert plant.loop.compiled_ticks > 0 if fast else plant.loop.compiled_ticks == 0
    np.testing.assert_allclose(ends[0], ends[1], atol=2e-3)


def test_the_compiled_zone_penetration_is_the_boundarys() -> None:
    """:func:`zone_penetration` on the packed zones gives each shape's own penetration and
    normal."""
    rng = np.random.default_rng(3)
    zones = [
        Plane(name="p", point=np.array([0.1, 0, 0]), normal=np.array([1.0, 0.5, 0])),
        Sphere(name="s", center=np.array([0, 0.2, 1.0]), radius=0.1),
        Capsule(name="c", start=np.array([0, 0, 0.5]), end=np.array([0.3, 0.1, 0.6]), radius=0.07),
        Cylinder(
            name="y", center=np.zeros(3), axis=np.array([0, 1.0, 1.0]), radius=0.1, half_length=0.2
        ),
        Cylinder(name="u", center=np.zeros(3), axis=np.array([1.0, 0, 0]), radius=0.2),
    ]
    kind, geo, _, _, _ = _pack_zones(zones, {})
    for x in rng.uniform(-0.5, 1.2, size=(200, 3)):
        for i, b in enumerate(zones):
            depth, normal = b.penetration(x)
            got, *n = zone_penetration(int(kind[i]), geo[i], *x)
            assert got == pytest.approx(depth)
            np.testing.assert_allclose(n, normal, atol=1e-12)


def test_a_person_pushing_at_their_body_is_stopped_short_of_it(lib: Any, ws: Any) -> None:
    """``stubborn:push=always`` drives the EE at the nearest part of the person while reaching:
    it comes to rest at the hand's clearance (its radius and the margin, 0.14 m), with no
    contact, the boundary penetrated by less than 1 cm; and direct control's wall term
    (c(f_V, ẋ_d), §2.3.4) holds the commanded pose where it was when the hand met the wall
    (the interpolator's lag ahead of the hand) instead of running on into the body."""
    from sctkit.run.person import parse_user_model
    from sctkit.run.scenario import TaskSpec, run_tasks

    user = parse_user_model("stubborn:push=always")
    assert user.push == "always"
    sim, _ = run_tasks(lib, ws, [TaskSpec("pick", "lab_bottle")], model=user, seed=0, timeout=12)
    last = sim.samples[-1]
    to_base = se3.inverse(sim.base_pose())
    ee = to_base @ last.ee
    assert abs(sim.body_distance(ee) - 0.14) < 0.01
    lag = se3.norm((to_base @ last.x_sct)[:3, 3] - ee[:3, 3])
    assert lag < 0.15, lag  # 0.21 m without the wall term
    assert sim.worst_penetration < 0.01
    assert sim.take_person_contacts()[0] == 0 and sim.person_total == 0


def test_push_is_task_body_or_always() -> None:
    from sctkit.errors import UsageError
    from sctkit.run.person import parse_user_model

    assert parse_user_model("tremor:push=body").tremor == 0.25
    with pytest.raises(UsageError, match="push must be task, body or always"):
        parse_user_model("stubborn:push=face")


def test_the_safety_benchmark_covers_every_template(lib: Any) -> None:
    """``sct bench --only person_safety`` in small: every template with an object in the
    kitchen takes part (the facts a fresh world lacks set), and four episodes of users who push
    at their body on two processes end with no contact and no boundary 1 cm deep."""
    from sctkit import bench

    out = bench.person_safety(
        lib, bench.Target("kitchen", "pick", "red_mug", "kitchen"), episodes=4, jobs=2, timeout=4
    )
    assert {t.split("(")[0] for t in out["tasks"]} == set(lib.templates)
    assert out["facts_set"]["close_drawer(kitchen_drawer)"] == ["open kitchen_drawer"]
    assert out["episodes"] == 4 and out["person_contacts"] == 0
    assert out["episodes_over_1cm"] == 0 and out["ok"]
    assert out["worst"][0]["reproduce"].startswith("sct run ")
