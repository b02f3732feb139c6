"""Compilation: artefacts match their schema, PDDL is read back and solved, generated files
do not drift from their sources."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator

import sctkit
from sctkit.compile.artefacts import domain_text, problem_text
from sctkit.compile.pddl import solve_pddl
from sctkit.dsl.library import bundled_root, yaml_files
from sctkit.dsl.reference import render_reference

ROOT = bundled_root()


def test_compiled_state_machines_match_their_schema(bundled: sctkit.CheckResult) -> None:
    schema = json.loads((ROOT / "schemas" / "compiled_fsm.schema.json").read_text())
    validator = Draft202012Validator(schema)
    files = sctkit.compile_library(bundled.resolved)
    fsms = {k: json.loads(v) for k, v in files.items() if k.startswith("fsm/")}
    # every (template, object) pair the library defines
    expected = {
        f"fsm/{t}/{o.name}.json"
        for t in bundled.resolved.templates
        for o in bundled.resolved.template_objects(t)
    }
    assert set(fsms) == expected and len(expected) >= 10
    for key, fsm in fsms.items():
        errors = [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(fsm)]
        assert not errors, (key, errors[:3])


def test_object_frames_are_resolved_into_poses(bundled: sctkit.CheckResult) -> None:
    files = sctkit.compile_library(bundled.resolved)
    pick = json.loads(files["fsm/pick/red_mug.json"])
    target = pick["target"]
    mug = bundled.resolved.objects["red_mug"]
    assert target["object"] == "object" and target["frame"] in mug.frames
    xyz = [float(v) for v in mug.frames[target["frame"]].value["xyz"]]
    assert target["pose"]["xyz"] == pytest.approx(xyz)


def test_domain_and_kitchen_problem_round_trip_through_a_planner(
    bundled: sctkit.CheckResult,
) -> None:
    rl = bundled.resolved
    result = solve_pddl(domain_text(rl), problem_text(rl, "kitchen"))
    assert result.valid
    actions = [(a, args) for a, args in result.actions]
    names = [a for a, _ in actions]
    # bottle poured into the mug, bottle placed back, mug drunk from
    pour = names.index("pour")
    assert actions[pour][1][:2] == ("lab_bottle", "red_mug")
    assert names.index("pick") < pour < names.index("drink_from_mug")
    assert ("place", ("lab_bottle", "table", "edan_hand")) in actions[pour:]


def test_committed_domain_does_not_drift(bundled: sctkit.CheckResult) -> None:
    committed = (ROOT / "domains" / "edan.pddl").read_text()
    assert committed == domain_text(bundled.resolved), (
        "domains/edan.pddl is stale: run `sct pddl -o domains/edan.pddl`"
    )


def test_reference_does_not_drift() -> None:
    path = Path(__file__).resolve().parents[1] / "docs" / "reference.md"
    assert path.read_text() == render_reference(), (
        "docs/reference.md is stale: run `sct reference -o docs/reference.md`"
    )


def _walk(node: Any, path: str) -> list[str]:
    """Properties with no description (a ``$ref`` counts: its definition has one)."""
    missing = []
    if isinstance(node, dict):
        for key, sub in (node.get("properties") or {}).items():
            if isinstance(sub, dict) and "description" not in sub and "$ref" not in sub:
                missing.append(f"{path}.{key}")
        for key, sub in node.items():
            if key == "if":
                continue  # a condition, not properties a user writes
            if key != "properties":
                missing += _walk(sub, f"{path}/{key}")
            else:
                for k, s in sub.items():
                    missing += _walk(s, f"{path}.{k}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            missing += _walk(sub, f"{path}[{i}]")
    return missing


@pytest.mark.parametrize("schema", sorted(p.name for p in (ROOT / "schemas").glob("*.json")))
def test_every_property_is_described(schema: str) -> None:
    data = json.loads((ROOT / "schemas" / schema).read_text())
    Draft202012Validator.check_schema(data)
    assert data["$id"].endswith(schema)
    assert _walk(data, schema) == []


def test_every_bundled_file_names_its_schema() -> None:
    for sub in ("object_db", "templates", "domains", "robot", "worlds"):
        for path in yaml_files(ROOT / sub):
            first = path.read_text().splitlines()[0]
            assert first.startswith("# yaml-language-server: $schema="), path
            schema = (path.parent / first.split("=", 1)[1]).resolve()
            assert schema.is_file(), (path, schema)
