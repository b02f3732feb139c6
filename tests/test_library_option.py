"""``--library DIR``: a folder that is not a library is refused in one line by every command
that takes it, and a library's own robot and controller files take effect in ``sct run``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli


def _sct(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


@pytest.mark.parametrize(
    "command",
    [["list"], ["show", "pick"], ["tasks"], ["plan", "kitchen"], ["validate"], ["pddl"]],
    ids=lambda c: c[0],
)
def test_a_folder_that_is_not_a_library_is_one_line_and_exit_2(
    command: list[str], tmp_path: Path
) -> None:
    (tmp_path / "notes.txt").write_text("not a library")
    code, out, err = _sct(*command, "--library", str(tmp_path))
    assert code == 2, out + err
    assert err.strip() == (
        f"sct: error: --library {tmp_path}: not a library (it has none of object_db/, "
        "templates/, domains/, robot/, worlds/, scenarios/ and no library.yaml)"
    )


def test_compile_refuses_it_before_writing(tmp_path: Path) -> None:
    out = tmp_path / "build"
    code, _, err = _sct("compile", "-o", str(out), "--library", str(tmp_path / "missing"))
    assert code == 2 and "no such folder" in err
    assert not out.exists()


def test_a_robot_file_without_the_arm_base_is_refused_by_run_in_one_line(
    library_copy: Path,
) -> None:
    robot = library_copy / "robot" / "edan.yaml"
    text = robot.read_text()
    start, end = text.index("  arm_base:"), text.index("  ee:")
    robot.write_text(text[:start] + text[end:])
    code, _, err = _sct("run", "pick", "--object", "red_mug", "--library", str(library_copy))
    assert code == 2, err
    (line,) = err.strip().splitlines()
    assert line.startswith("sct: error: the robot file declares no fixed frame 'arm_base'")


def _residual(library: Path | None) -> float:
    extra = ["--library", str(library)] if library else []
    code, out, err = _sct("run", "pick", "--object", "red_mug", "--format", "json", *extra)
    assert code == 0, err
    return float(json.loads(out)["results"][0]["max_residual"])


def test_the_librarys_controller_file_takes_effect(library_copy: Path) -> None:
    """A 5 N/m translational stiffness (the states set their own once the task runs) leaves
    the hand lagging the reach: the run differs from the bundled controller's."""
    ctl = library_copy / "robot" / "controller.yaml"
    text = ctl.read_text()
    ctl.write_text(
        text.replace("stiffness: [800, 800, 800, 60, 60, 60]", "stiffness: [5, 5, 5, 60, 60, 60]")
    )
    assert _residual(library_copy) != pytest.approx(_residual(None), abs=1e-3)


def test_a_template_without_a_hand_argument_runs(library_copy: Path) -> None:
    pick = library_copy / "templates" / "pick.yaml"
    text = pick.read_text()
    for old, new in (
        ("arguments: {surface: _surface, hand: _hand}", "arguments: {surface: _surface}"),
        ("precondition: [free hand, on object surface]", "precondition: [on object surface]"),
        ("effect: [grasped object hand, not free hand, not on object surface]",
         "effect: [not on object surface]"),
        ("effects: [grasped object hand, not free hand, not on object surface]",
         "effects: [not on object surface]"),
    ):  # fmt: skip
        assert old in text
        text = text.replace(old, new)
    pick.write_text(text)
    code, _, err = _sct("run", "pick", "--object", "red_mug", "--library", str(library_copy))
    assert code == 0, err
    assert "pick(red_mug): ok (held, lifted" in err


def test_an_instance_without_a_pose_is_named_in_step_and_run(library_copy: Path) -> None:
    world = library_copy / "worlds" / "kitchen.yaml"
    text = world.read_text()
    old = """  red_mug:
    pose: {xyz: [0.92, -0.10, 0.75]}
    vary: {x: [-3cm, 3cm], y: [-3cm, 3cm], yaw: [-15deg, 15deg]}
"""
    assert old in text
    world.write_text(text.replace(old, "  red_mug:\n"))
    inputs = library_copy / "in.csv"
    inputs.write_text("t,u0,u1,u2\n0.1,0,0,0\n")
    want = (
        "sct: error: pick(red_mug): 'red_mug' (its 'object') has no pose in the world, but the "
        "template refers to its frames; give 'red_mug' a pose in the world file"
    )
    lib = ("--library", str(library_copy))
    for args in (
        ("step", "pick", "--object", "red_mug", "--input", str(inputs), *lib),
        ("run", "pick", "--object", "red_mug", *lib),
    ):
        code, _, err = _sct(*args)
        assert code == 2 and err.strip() == want, err


def test_the_same_file_named_twice_is_read_once(tmp_path: Path) -> None:
    cup = tmp_path / "cup.yaml"
    cup.write_text("object: tall_cup\nclass: _mug\n")
    code, out, err = _sct("validate", str(cup), str(cup), str(tmp_path / "." / "cup.yaml"))
    assert code == 0, out + err
    assert "checked 1 file: no problems" in err
