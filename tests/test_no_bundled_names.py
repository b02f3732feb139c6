"""The DSL is the source of truth: no module of sctkit keys behaviour on the name of a bundled
template, state, object, world or scenario. A template a user writes, and a renamed state of a
bundled one, get everything the bundled ones get.

Every string constant in sctkit's code (docstrings aside) is checked against the bundled names,
read from the library's own files. Allowed: a default argument value (a function parameter's
default, or click's ``default=``: shown in ``--help``), and the words the DSL itself defines
(keys and values of its schemas, such as the mapping type ``tilt``) or sct run's outcomes
(``done``), which bundled states happen to share.
"""

from __future__ import annotations

import ast
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parents[1]
OUTCOMES = {"ok", "failed", "done"}
HOMONYMS = {("sctkit/fitts/analysis.py", "table"): "the Fitts report's table of its trials"}
"""Constants that spell a bundled name and mean something else, with what they mean."""


def _bundled_names() -> set[str]:
    names: set[str] = set()
    for f in (REPO / "templates").glob("*.yaml"):
        data = yaml.safe_load(f.read_text())
        names.add(data["template"])
        names.update(data["states"])
    for folder, key in (
        ("object_db/objects", "object"),
        ("worlds", "world"),
        ("scenarios", "scenario"),
    ):
        for f in (REPO / folder).glob("*.yaml"):
            names.add(yaml.safe_load(f.read_text())[key])
    return names


def _schema_words(value: Any) -> Iterator[str]:
    """Every key and string value of the schemas (property names, enums, consts)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield k
            yield from _schema_words(v)
    elif isinstance(value, list):
        for v in value:
            yield from _schema_words(v)
    elif isinstance(value, str):
        yield value


def _allowed(tree: ast.AST) -> set[int]:
    """ids of constants that are docstrings or default argument values."""
    out: set[int] = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(node, ast.Module | ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)
            and body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
        ):
            out.add(id(body[0].value))
        if isinstance(node, ast.arguments):
            for d in [*node.defaults, *node.kw_defaults]:
                for sub in ast.walk(d) if d is not None else ():
                    out.add(id(sub))
        if isinstance(node, ast.keyword) and node.arg == "default":
            out.add(id(node.value))
    return out


def test_no_module_keys_behaviour_on_a_bundled_name() -> None:
    words = set(OUTCOMES)
    for schema in (REPO / "schemas").glob("*.schema.json"):
        words.update(_schema_words(json.loads(schema.read_text())))
    names = _bundled_names() - words
    assert {"pick", "lift", "sip", "red_mug", "kitchen", "open_door", "line_up"} <= names
    found = []
    for path in sorted((REPO / "sctkit").rglob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        allowed = _allowed(tree)
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and node.value in names
                and id(node) not in allowed
                and (str(path.relative_to(REPO)), node.value) not in HOMONYMS
            ):
                found.append(f"{path.relative_to(REPO)}:{node.lineno}: {node.value!r}")
    assert not found, "bundled names in sctkit's code:\n" + "\n".join(found)
