"""The command line, as users run it: exit codes, output forms, and what it must not do."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.dsl.library import bundled_root

BAD_TEMPLATE = """\
template: pick
applies_to: _graspable
arguments: {surface: _surface, hand: _hand}
start: a
end: b
states:
  a: {transitions: [{to: c, when: {trigger: true}}]}
  b: {}
"""


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def test_validate_bundled_is_clean() -> None:
    code, out, err = run("validate")
    assert code == 0 and out == "" and "no problems" in err


def test_validate_reports_every_problem_with_position(tmp_path: Path) -> None:
    path = tmp_path / "pick.yaml"
    path.write_text(BAD_TEMPLATE)
    code, out, _ = run("validate", str(path))
    assert code == 2
    lines = out.splitlines()
    assert any(":7:" in line and "error[E-state]" in line and "'c'" in line for line in lines)
    assert any("error[E-dead-end]" in line for line in lines)
    for line in lines:
        head, _, rest = line.partition(": ")
        file, lineno, col = head.rsplit(":", 2)
        assert file.endswith("pick.yaml") and lineno.isdigit() and col.isdigit()
        assert rest.startswith(("error[", "warning["))
    code, out_json, _ = run("validate", "--format", "json", str(path))
    entries = json.loads(out_json)
    assert code == 2 and len(entries) == len(lines)
    assert {e["code"] for e in entries} >= {"E-state", "E-dead-end"}


def test_warnings_exit_1_only_with_strict(tmp_path: Path) -> None:
    path = tmp_path / "pick.yaml"
    text = (
        BAD_TEMPLATE.replace("to: c", "to: b") + "  lonely: {transitions: [{to: b, when: "
        "{trigger: true}}]}\n"
    )
    path.write_text(text)
    assert run("validate", str(path))[0] == 0
    code, out, _ = run("validate", "--strict", str(path))
    assert code == 1 and "W-unreachable" in out


def test_unknown_path_is_one_clean_line(tmp_path: Path) -> None:
    code, out, err = run("validate", str(tmp_path / "nope.yaml"))
    assert code == 2 and "E-io" in out and "Traceback" not in out + err


def test_show_prints_provenance() -> None:
    code, out, _ = run("show", "red_mug")
    assert code == 0
    line = next(x for x in out.splitlines() if x.strip().startswith("color"))
    assert "red" in line and "red_mug.yaml:" in line
    data = json.loads(run("show", "red_mug", "--format", "json")[1])
    assert data["attributes"]["mass"]["owner"] == "_mug"
    code, _, err = run("show", "red_mugg")
    assert code == 2 and "did you mean 'red_mug'" in err


def test_list_shows_tree_and_templates() -> None:
    code, out, _ = run("list")
    assert code == 0 and "└── " in out
    data = json.loads(run("list", "--format", "json")[1])
    assert "pick" in data["objects"]["red_mug"]["templates"]
    assert data["classes"]["_mug"] == "_container"


def tree_hash(root: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        if p.is_file() and "__pycache__" not in p.parts:
            h.update(str(p.relative_to(root)).encode() + p.read_bytes())
    return h.hexdigest()


def test_compile_is_deterministic_and_touches_no_source(tmp_path: Path) -> None:
    root = bundled_root()
    before = {sub: tree_hash(root / sub) for sub in ("templates", "object_db", "domains", "worlds")}
    outs = []
    for i in range(2):  # two processes: no dict-order or hash-seed dependence
        out = tmp_path / f"out{i}"
        proc = subprocess.run(
            [sys.executable, "-m", "sctkit", "compile", "-o", str(out), "--world", "kitchen"],
            capture_output=True,
            text=True,
            env={"PYTHONHASHSEED": str(i + 1), "PATH": ""},
            check=False,
        )
        assert proc.returncode == 0, proc.stderr
        outs.append(out)
    a = {p.relative_to(outs[0]): p.read_bytes() for p in outs[0].rglob("*") if p.is_file()}
    b = {p.relative_to(outs[1]): p.read_bytes() for p in outs[1].rglob("*") if p.is_file()}
    assert a == b and Path("domain.pddl") in a and Path("problems/kitchen.pddl") in a
    after = {sub: tree_hash(root / sub) for sub in before}
    assert before == after


def test_compile_refuses_invalid_input(tmp_path: Path) -> None:
    path = tmp_path / "pick.yaml"
    path.write_text(BAD_TEMPLATE)
    code, _, err = run("compile", "-o", str(tmp_path / "out"), str(path))
    assert code == 2 and "E-state" in err
    assert not (tmp_path / "out").exists()


def test_unknown_world_is_a_usage_error(tmp_path: Path) -> None:
    code, _, err = run("compile", "-o", str(tmp_path), "--world", "kitchn")
    assert code == 2 and "did you mean 'kitchen'" in err


def test_plan_kitchen() -> None:
    code, out, _ = run("plan", "kitchen", "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["valid"]
    actions = [a for a, _ in data["plan"]]
    assert actions.index("pour") < actions.index("drink_from_mug")


@pytest.mark.parametrize("command", ["validate", "compile"])
def test_light_commands_import_nothing_heavy(command: str, tmp_path: Path) -> None:
    code = (
        "import sys\nfrom sctkit.cli.main import main\n"
        f"sys.argv = ['sct', '{command}'"
        + (f", '-o', r'{tmp_path}'" if command == "compile" else "")
        + "]\ntry:\n    main()\nexcept SystemExit as e:\n    assert e.code in (0, None), e.code\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('mujoco', 'pinocchio', 'viser', 'mink', 'torch'))\nprint(heavy)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]"
