"""``robot/boundaries.yaml``: the virtual workspace around the seated person (§2.3.3) read into
zones in the chair frame; gates open them; the zones move with the chair."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from sctkit.control.workspace import Capsule, Sphere, boundary_file
from sctkit.runtime import se3


def _bundled(lib: Any) -> Any:
    assert lib.boundaries is not None, "the bundled library has robot/boundaries.yaml"
    return boundary_file(lib.boundaries)


def test_the_bundled_file_reads_with_its_units_and_gates(lib: Any) -> None:
    bf = _bundled(lib)
    zones = {b.name: b for b in bf.zones}
    assert {"head", "torso", "behind_backrest"} <= set(zones) and len(zones) == 11
    assert {b.name for b in bf.person} == set(zones) - {"behind_backrest"}
    head = zones["head"]
    assert isinstance(head, Sphere) and np.isclose(head.radius, 0.095)  # written as 9.5cm
    torso = zones["torso"]
    assert isinstance(torso, Capsule) and np.isclose(torso.radius, 0.13)
    np.testing.assert_allclose(torso.end - torso.start, [0, 0, 0.30])
    assert isinstance(zones["behind_backrest"], Capsule)
    points = ("ee", "elbow", "forearm", "wrist")
    assert all(b.points == points for b in bf.zones)
    # each point is kept its part's radius plus the 2 cm margin outside every zone
    want = {"ee": 0.14, "elbow": 0.10, "forearm": 0.09, "wrist": 0.09}
    assert all(b.clearance == pytest.approx(want) for b in bf.zones)
    assert bf.gates == {"mouth": ("head",)}


def test_the_mouth_is_behind_the_face_until_the_mouth_gate_opens(lib: Any) -> None:
    """The robot file's mouth frame lies inside the head zone: the EE is kept out of the face,
    unless a state opens the mouth gate (drinking); the rest of the body stays closed."""
    bf = _bundled(lib)
    mouth = lib.robot_frames["mouth"][:3, 3]

    def inside(zones: list[Any], x: np.ndarray) -> set[str]:
        return {b.name for b in zones if b.depth(x, "ee")[0] > 0}

    assert "head" in inside(bf.active(), mouth)
    assert "head" not in inside(bf.active(["mouth"]), mouth)
    chest = np.array([0.0, 0.0, 0.80])
    assert inside(bf.active(["mouth"]), chest) == {"torso"}


def test_where_the_arm_works_is_outside_every_zone(lib: Any) -> None:
    """The home pose's palm and the table ahead are free for every point: the zones are the
    person's, not the arm's workspace."""
    bf = _bundled(lib)
    for x in ([0.95, -0.32, 0.95], [0.92, -0.10, 0.80]):
        assert all(b.depth(np.array(x), p)[0] <= 0 for b in bf.active() for p in b.points), x


def test_the_zones_move_with_the_chair(lib: Any) -> None:
    """In the world, a zone is where the chair has taken it: a point fixed to the chair is in
    the same zones however the chair stands."""
    bf = _bundled(lib)
    t = se3.make([2.0, -1.0, 0.0], se3.matrix_to_quat(se3.rpy_matrix(0.0, 0.0, 1.2)))
    for x_c in ([0.0, 0.0, 0.8], [0.05, 0.0, 1.2], [-0.5, 0.3, 1.0], [0.2, -0.1, 0.6]):
        x_c = np.array(x_c)
        x_w = t[:3, :3] @ x_c + t[:3, 3]
        in_c = {b.name for b in bf.active() if b.penetration(x_c)[0] > 0}
        in_w = {b.name for b in bf.in_frame(t) if b.penetration(x_w)[0] > 0}
        assert in_c == in_w, x_c
        for b, moved in zip(bf.active(), bf.in_frame(t), strict=True):
            assert np.isclose(b.penetration(x_c)[0], moved.penetration(x_w)[0])


def test_the_drinking_states_open_the_mouth_gate_and_the_plant_knows(lib: Any, ws: Any) -> None:
    """drink_from_mug's states open ``mouth`` (compiled into the state machine); a state's
    robot parameters set the plant's open gates, and a state that lists none closes them."""
    from sctkit.sim.plant import Plant

    fsm = lib.fsm("drink_from_mug", "red_mug")
    opened = {s: (d.get("robot") or {}).get("gates") for s, d in fsm["states"].items()}
    assert opened == {"bring": ["mouth"], "sip": ["mouth"], "lower": ["mouth"], "done": None}
    plant = Plant(lib, ws)
    plant._apply_robot(fsm["states"]["sip"]["robot"])
    assert plant.open_gates == ("mouth",)
    bf = boundary_file(lib.boundaries)
    assert "head" not in {b.name for b in bf.active(plant.open_gates)}
    plant._apply_robot(fsm["states"]["done"].get("robot") or {})
    assert plant.open_gates == ()
