"""Success declared in the template (``success:``), judged from the plant: a template a user
writes gets what a bundled one gets, a template without checks ends ``done``, and a check that
cannot hold fails with what was measured."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.run.success import Contact, Success
from sctkit.runtime import se3


def _sct(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def _edit(path: Path, old: str, new: str, count: int = 1) -> None:
    text = path.read_text()
    assert text.count(old) >= count, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new))


PICK_SUCCESS = """success:
  - held: object                      # in the hand at the end ...
  - lifted: {object: object, by: 3cm}  # ... and clear of where it stood
"""


def test_a_renamed_copy_of_pick_is_judged_by_its_own_success(library_copy: Path) -> None:
    """A user's copy of pick, renamed ``grab`` with its ``lift`` state renamed ``raise``: the
    simulated person still raises the mug (the goal is in the state) and the run reports the
    physics (the mug held and lifted), not the end state."""
    pick = (library_copy / "templates" / "pick.yaml").read_text()
    grab = pick.replace("template: pick", "template: grab")
    grab = grab.replace("  lift:\n", "  raise:\n").replace("to: lift,", "to: raise,")
    assert "lift:" not in grab.replace("lift_gain", "")
    (library_copy / "templates" / "grab.yaml").write_text(grab)
    _edit(
        library_copy / "object_db/classes/_graspable.yaml", "[pick, place]", "[pick, place, grab]"
    )
    code, out, err = _sct("run", "grab", "--object", "red_mug", "--library", str(library_copy))
    assert code == 0, out + err
    assert re.search(r"grab\(red_mug\): ok \(held, lifted (\d+\.\d) cm\)", err), err
    lifted = float(re.findall(r"lifted (\d+\.\d) cm", err)[0])
    assert lifted >= 7.0  # the goal's 8 cm, as the person sees it


def test_a_template_without_success_is_done_never_ok(library_copy: Path) -> None:
    pick = library_copy / "templates" / "pick.yaml"
    _edit(pick, PICK_SUCCESS, "")
    code, out, _ = _sct("validate", "--strict", str(library_copy))
    assert code == 1
    assert re.search(r"pick\.yaml:\d+:1: warning\[W-success\]: template 'pick' declares no", out)
    code, out, err = _sct(
        "run", "pick", "--object", "red_mug", "--library", str(library_copy), "--format", "json"
    )
    assert code == 0, err  # not a failure either
    report = json.loads(out)
    (row,) = report["results"]
    assert row["outcome"] == "done" and row["success"] is False
    assert row["reason"] == "no success criterion declared"
    assert report["outcomes"] == {"ok": 0, "failed": 0, "done": 1}
    assert "pick(red_mug): done (no success criterion declared)" in err
    code, out, err = _sct("run", "pick", "--object", "red_mug", "--library", str(library_copy))
    assert re.search(r"^pick\(red_mug\)\s+done\s", out, re.M), out
    assert "0/1 tasks succeeded, 1 done (no success criterion declared)" in err


def test_a_check_that_cannot_hold_fails_with_the_measured_value(library_copy: Path) -> None:
    _edit(library_copy / "templates" / "pick.yaml", "by: 3cm}", "by: 2m}")
    code, _, err = _sct("run", "pick", "--object", "red_mug", "--library", str(library_copy))
    assert code == 1
    found = re.search(r"pick\(red_mug\): FAILED \(held, 'red_mug' lifted only (\d+\.\d) cm", err)
    assert found, err
    assert 5.0 < float(found.group(1)) < 20.0  # what the physics showed, not the bound
    assert "(needs 200.0 cm)" in err


# --- the checks on a plant of our own ------------------------------------------------------


class FakePlant:
    """A world of poses set by the test (the :class:`~sctkit.run.success.Plant` protocol)."""

    def __init__(self) -> None:
        self.time = 0.0
        self.held: str | None = None
        self.poses: dict[str, Any] = {}
        self.frames: dict[tuple[str, str], Any] = {}
        self.robot: dict[str, Any] = {"base": np.eye(4)}
        self.joints: dict[str, float] = {}
        self.speeds: dict[str, float] = {}
        self.attributes: dict[tuple[str, str], Any] = {}
        self.contacts: list[Contact] = []

    def object_pose(self, instance: str) -> Any:
        return self.poses[instance]

    def frame_pose(self, instance: str, frame: str) -> Any:
        return self.poses[instance] @ self.frames[instance, frame]

    def robot_frame_pose(self, name: str) -> Any:
        return self.robot[name]

    def joint_position(self, instance: str) -> float:
        return self.joints[instance]

    def object_speed(self, instance: str) -> float:
        return self.speeds.get(instance, 0.0)

    def attribute(self, instance: str, name: str) -> Any:
        return self.attributes.get((instance, name))

    def robot_contacts(self, instance: str) -> Iterable[Contact]:
        return list(self.contacts)


OBJ = {"object": "object", "frame": None}


def test_joint_for_a_duration_counts_the_time_beyond_the_value_in_all() -> None:
    plant = FakePlant()
    plant.joints["button"] = 0.0
    check = [{"joint": {"of": "object", "type": "prismatic", "above": 0.004, "for": 0.3}}]
    success = Success(check, plant, {"object": "button"})
    for v in [0.0, 0.005, 0.006, 0.0, 0.005] * 2:  # 6 of 10 steps past 4 mm
        plant.joints["button"] = v
        success.update(0.04, "push")
    outcome, why = success.result()
    assert outcome == "failed"
    assert why == "'button' beyond 0.4 cm for only 0.2 s (needs 0.3 s; furthest 0.6 cm)"
    for _ in range(3):
        plant.joints["button"] = 0.005
        success.update(0.04, "push")
    assert success.result() == ("ok", "'button' beyond 0.4 cm for 0.4 s")


def test_near_counts_only_the_steps_within_the_distance() -> None:
    plant = FakePlant()
    plant.poses["mug"] = se3.make([0.3, 0.0, 1.0])
    plant.frames["mug", "opening"] = se3.make([0.0, 0.0, 0.1])
    plant.robot["mouth"] = se3.make([0.3, 0.0, 1.15])  # 5 cm from the opening
    check = [
        {
            "near": {
                "from": {"object": "object", "frame": "opening"},
                "to": {"robot": "mouth"},
                "within": 0.08,
                "for": 0.5,
            }
        }
    ]
    success = Success(check, plant, {"object": "mug"})
    for _ in range(10):
        success.update(0.1, "sip")
    plant.poses["mug"] = se3.make([0.0, 0.0, 1.0])  # away: 30 cm
    success.update(0.1, "lower")
    outcome, why = success.result()
    assert outcome == "ok" and why.endswith("for 1.0 s"), why


def test_a_stream_flows_only_past_the_tilt_and_lands_by_the_ballistic_model() -> None:
    plant = FakePlant()
    plant.poses["mug"] = se3.make([0.0, 0.0, 0.7])
    plant.frames["mug", "opening"] = se3.make([0.0, 0.0, 0.1])
    plant.attributes["mug", "radius"] = 0.04
    tilted = se3.make(
        [0.0, 0.0, 0.0], se3.matrix_to_quat(se3.rpy_matrix(0.0, math.radians(100), 0.0))
    )
    # the tip 10 cm beside the axis and 20 cm above the rim: the stream lands 10 cm - 0.5 m/s
    # * sqrt(2 * 0.2 / 9.81) = 0.1 cm off the axis
    tilted[:3, 3] = [-0.10, 0.0, 0.9]
    plant.poses["bottle"] = tilted
    plant.frames["bottle", "tip"] = np.eye(4)
    check = [
        {
            "stream": {
                "from": {"object": "object", "frame": "tip"},
                "into": {"object": "target", "frame": "opening"},
                "within": None,
                "tilt": math.pi / 2,
                "for": 1.0,
            }
        }
    ]
    success = Success(check, plant, {"object": "bottle", "target": "mug"})
    for _ in range(20):
        success.update(0.1, "tilt")
    assert success.result().outcome == "ok"
    upright = se3.make([-0.10, 0.0, 0.9])  # not tilted: nothing flows
    plant.poses["bottle"] = upright
    success = Success(check, plant, {"object": "bottle", "target": "mug"})
    for _ in range(20):
        success.update(0.1, "tilt")
    assert success.result() == (
        "failed",
        "poured into 'mug' for only 0.0 s (needs 1 s)",
    )


def test_no_contact_allows_the_hand_on_the_moving_part_and_elsewhere_until_it_let_go() -> None:
    plant = FakePlant()
    hand = frozenset({"robot", "hand", "arm"})
    chair = frozenset({"robot"})
    check = [
        {
            "no_contact": {
                "with": "object",
                "robot": "robot",
                "allow": [
                    {"robot": "hand", "on": "moving", "until": None},
                    {"robot": "hand", "on": "any", "until": "let_go"},
                ],
            }
        }
    ]
    success = Success(check, plant, {"object": "door"})
    on_leaf = Contact("palm", hand, "door/leaf", True)
    on_post = Contact("palm", hand, "door/post", False)
    plant.contacts = [on_post]  # reaching for the handle beside the post
    success.update(0.1, "approach")
    plant.held = "door"
    plant.contacts = [on_leaf]
    success.update(0.1, "push")
    plant.held = None  # let go, still on the leaf
    success.update(0.1, "release")
    plant.contacts = [on_post]  # still on the door: the let-go allowance holds
    success.update(0.1, "release")
    assert success.result().outcome == "ok"
    plant.contacts = []  # moved off it
    success.update(0.1, "retreat")
    plant.contacts = [on_leaf]  # back on the leaf: always allowed
    success.update(0.1, "retreat")
    assert success.result().outcome == "ok"
    plant.time = 4.0
    plant.contacts = [on_post, Contact("armrest", chair, "door/post", False)]
    success.update(0.1, "pass")
    outcome, why = success.result()
    assert outcome == "failed"
    assert why == "the robot collided with 'door': palm touched door/post at 4.0 s (state 'pass')"


def test_passed_needs_the_frame_past_the_plane_between_its_sides() -> None:
    plant = FakePlant()
    plant.poses["door"] = se3.make([0.0, 0.0, 0.0])
    check = [
        {
            "passed": {
                "frame": {"robot": "base"},
                "plane": {"object": "object", "frame": None},
                "past": 0.3,
                "width": 0.9,
            }
        }
    ]
    success = Success(check, plant, {"object": "door"})
    for x, y in [(0.5, 0.0), (-0.5, 0.6), (-0.2, 0.0)]:  # before; beside the posts; not far
        plant.robot["base"] = se3.make([x, y, 0.0])
        success.update(0.1, "pass")
    outcome, why = success.result()
    assert outcome == "failed" and why.endswith("furthest 20.0 cm"), why
    plant.robot["base"] = se3.make([-0.4, 0.1, 0.0])
    success.update(0.1, "pass")
    assert success.result() == ("ok", "the robot's 'base' through 'door'")


@pytest.mark.parametrize(
    ("z", "tilt_deg", "speed", "held", "why"),
    [
        (0.75, 0.0, 0.0, False, "standing on the top of 'table' (+0 mm, 0°)"),
        (0.77, 0.0, 0.0, False, "'mug' is 2.0 cm from the height of the top of 'table'"),
        (0.75, 15.0, 0.0, False, "'mug' stands tilted by 15°"),
        (0.75, 0.0, 0.2, False, "'mug' is still moving (0.20 m/s)"),
        (0.75, 0.0, 0.0, True, "'mug' is still in the hand"),
    ],
)
def test_at_rest(z: float, tilt_deg: float, speed: float, held: bool, why: str) -> None:
    plant = FakePlant()
    plant.poses["mug"] = se3.make(
        [0.5, 0.0, z], se3.matrix_to_quat(se3.rpy_matrix(math.radians(tilt_deg), 0.0, 0.0))
    )
    plant.poses["table"] = se3.make([0.5, 0.0, 0.0])
    plant.frames["table", "top"] = se3.make([0.0, 0.0, 0.75])
    plant.speeds["mug"] = speed
    plant.held = "mug" if held else None
    check = [
        {
            "at_rest": {
                "object": "object",
                "on": {"object": "surface", "frame": "top"},
                "within": 0.01,
                "upright": math.radians(10),
                "speed": 0.05,
            }
        }
    ]
    outcome, reason = Success(check, plant, {"object": "mug", "surface": "table"}).result()
    assert reason == why
    assert (outcome == "ok") == why.startswith("standing")
