"""A library root's ``library.yaml``: ``extends`` loads a base library first (issue 21).

The bad ``extends`` cases (a missing path, a folder that is not a library, a cycle, a base
with errors of its own) are corpus cases (``tests/corpus/invalid/lib_extends_*``); here the
command line sees the union, and the user is told only of what their files cause.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest

from sctkit.dsl.check import check
from sctkit.dsl.library import bundled_root
from tests.test_cli import run

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "light_switch"
CORPUS = REPO / "tests" / "corpus" / "invalid"


def test_example_library_is_clean_and_counts_only_its_files() -> None:
    code, out, err = run("validate", str(EXAMPLE))
    assert code == 0 and out == ""
    n = sum(1 for _ in EXAMPLE.rglob("*.yaml"))  # its scenarios are checked files too
    assert f"checked {n} files: no problems" in err


def test_list_show_and_tasks_see_the_union() -> None:
    code, out, _ = run("list", "--library", str(EXAMPLE), "--format", "json")
    assert code == 0
    listed = json.loads(out)
    text = json.dumps(listed)
    for name in ("wall_switch", "blue_cup", "red_mug", "press_switch", "open_door", "_switch"):
        assert name in text, name
    code, out, _ = run("show", "blue_cup", "--library", str(EXAMPLE))
    assert code == 0 and "_mug" in out and "0.14" in out
    code, out, _ = run("show", "switched_on", "--library", str(EXAMPLE))
    assert code == 0 and "_switch" in out
    code, out, _ = run("show", "kitchen", "--library", str(EXAMPLE))
    assert code == 0 and "9 instances" in out  # the example's kitchen replaces the bundled one
    code, out, _ = run("tasks", "--library", str(EXAMPLE), "--format", "json")
    assert code == 0 and "press_switch" in out


def test_a_definition_replaces_the_bases_one() -> None:
    result = check([EXAMPLE])
    assert result.ok, [d.format() for d in result.report]
    world = result.resolved.worlds["kitchen"]
    assert world.path == EXAMPLE / "worlds" / "kitchen.yaml"
    assert result.resolved.templates["pick"].path == bundled_root() / "templates" / "pick.yaml"
    assert "switched_on" in result.resolved.predicates and "grasped" in result.resolved.predicates


def test_a_problem_the_users_file_causes_in_a_base_file_is_reported(tmp_path: Path) -> None:
    """A robot file of the user's without the frame ``tof`` that bundled templates name:
    reported at the bundled templates' lines (the user's file caused it), as for loose files."""
    lib = tmp_path / "lib"
    (lib / "robot").mkdir(parents=True)
    (lib / "library.yaml").write_text("library: mine\nextends: bundled\n")
    robot = (bundled_root() / "robot" / "edan.yaml").read_text()
    (lib / "robot" / "edan.yaml").write_text(robot.replace("\n  tof:", "\n  tof_sensor:"))
    code, out, _ = run("validate", str(lib))
    assert code == 2
    lines = out.splitlines()
    assert lines and all("error[E-sensor]" in line for line in lines), out
    assert any(f"templates{os.sep}pick.yaml" in line for line in lines), out


def test_a_chain_of_bases_and_a_relative_path(tmp_path: Path) -> None:
    """mid extends bundled, top extends ../mid: top sees both, mid's definitions replace the
    bundled ones and top's replace mid's."""
    mid, top = tmp_path / "mid", tmp_path / "top"
    shutil.copytree(EXAMPLE, mid, ignore=shutil.ignore_patterns("scenarios"))
    (top / "object_db" / "objects").mkdir(parents=True)
    (top / "library.yaml").write_text("library: top\nextends: ../mid\n")
    (top / "object_db" / "objects" / "blue_cup.yaml").write_text(
        "object: blue_cup\nclass: _mug\nattributes: {color: green}\nstate: {filled: true}\n"
    )
    result = check([top])
    assert result.ok, [d.format() for d in result.report]
    cup = result.resolved.objects["blue_cup"]
    assert cup.attributes["color"].value == "green"
    assert "height" in cup.attributes and cup.attributes["height"].value == 0.10  # _mug's
    assert "wall_switch" in result.resolved.objects and "red_mug" in result.resolved.objects


@pytest.mark.parametrize(
    "case", ["lib_extends_missing", "lib_extends_not_a_library", "lib_extends_cycle"]
)
def test_bad_extends_is_one_line_exit_2(case: str) -> None:
    for args in (("validate", str(CORPUS / case)), ("list", "--library", str(CORPUS / case))):
        code, out, err = run(*args)
        lines = [line for line in (out + err).splitlines() if "error[" in line]
        assert code == 2 and len(lines) == 1, out + err
        assert "library.yaml:4:10: error[E-extends]" in lines[0]
        assert "Traceback" not in out + err


def test_a_library_of_a_manifest_alone_is_the_base() -> None:
    """A root holding only ``library.yaml`` is a library: the bundled one under another name."""
    result = check([CORPUS / "lib_extends_broken_base" / "base"])
    codes = [d.code for d in result.report]
    assert codes == ["E-class"]  # its own error, in its own file
