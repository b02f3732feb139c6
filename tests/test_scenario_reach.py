"""An edit of a template or world that stops a scenario of its library from running is said
where the scenario names the task, by ``sct validate FILE`` and by the editor alike: a warning
when the scenario is not among the files checked, an error when it is."""

from __future__ import annotations

import shutil
from pathlib import Path

from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.dsl.library import bundled_root


def _library(tmp_path: Path) -> Path:
    """The bundled library with its scenarios, drink_from_mug needing an empty mug (the
    kitchen scenario's pour fills it first)."""
    root = tmp_path / "lib"
    for sub in ("object_db", "domains", "robot", "worlds", "templates", "scenarios"):
        shutil.copytree(bundled_root() / sub, root / sub)
    drink = root / "templates" / "drink_from_mug.yaml"
    text = drink.read_text(encoding="utf-8")
    old = "precondition: [grasped object hand, filled object]"
    assert old in text
    drink.write_text(text.replace(old, old.replace("filled", "not filled")), encoding="utf-8")
    return root


def _validate(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(cli, ["validate", *args], catch_exceptions=False)
    return result.exit_code, result.stdout + result.stderr


def test_validating_the_template_warns_at_the_scenario_line(tmp_path: Path) -> None:
    root = _library(tmp_path)
    code, err = _validate("--library", str(root), str(root / "templates" / "drink_from_mug.yaml"))
    (line,) = [ln for ln in err.splitlines() if "W-scenario" in ln]
    assert code == 0, err
    where, _, rest = line.partition(":15:5: ")
    assert Path(where).resolve() == (root / "scenarios" / "kitchen.yaml").resolve(), line
    assert rest.startswith("warning[W-scenario]: ")
    assert "drink_from_mug(red_mug) cannot start after the tasks before it: filled red_mug" in line
    assert "the scenario runs drink_from_mug of the files checked" in line
    # with the scenario among the files checked it is the scenario's error
    code, err = _validate(str(root))
    assert code == 2 and "kitchen.yaml:15:5: error[E-precondition]" in err, err
    # a template no scenario's task needs differently: nothing
    code, err = _validate("--library", str(root), str(root / "templates" / "open_fridge.yaml"))
    assert code == 0 and "W-scenario" not in err, err


def test_the_editor_says_the_same(tmp_path: Path) -> None:
    from sctkit.edit.validation import Checker

    root = _library(tmp_path)
    path = root / "templates" / "drink_from_mug.yaml"
    checker = Checker(path, root)
    try:
        found = checker.check(path.read_text(encoding="utf-8"))
        (d,) = [d for d in found.diagnostics if d.code == "W-scenario"]
        assert d.mark is not None and d.mark.line == 15 and "filled red_mug" in d.message
        mended = path.read_text(encoding="utf-8").replace("not filled object", "filled object")
        assert not any(d.code == "W-scenario" for d in checker.check(mended).diagnostics)
    finally:
        checker.close()
