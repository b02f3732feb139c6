"""The DSL reference page, generated from the JSON Schemas so that it cannot drift from them.

``sct reference -o docs/reference.md`` writes it; a test fails when the committed page differs
from what the schemas give.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sctkit.dsl.diagnostics import CODES
from sctkit.dsl.schema import FILE_KINDS, schemas_dir
from sctkit.dsl.units import UNITS

_FOLDERS = {
    "class": "object_db/classes/",
    "object": "object_db/objects/",
    "template": "templates/",
    "vocabulary": "domains/",
    "robot": "robot/",
    "world": "worlds/",
    "scenario": "scenarios/",
    "controller": "robot/",
    "perception": "robot/",
    "boundaries": "robot/",
    "library": "library.yaml",
}


class _Schemas:
    def __init__(self, folder: Path) -> None:
        self.by_file = {
            p.name: json.loads(p.read_text(encoding="utf-8"))
            for p in sorted(folder.glob("*.schema.json"))
        }

    def resolve(self, node: dict[str, Any], current: str) -> tuple[dict[str, Any], str, str | None]:
        """Follow ``$ref``; returns the target, its file, and the definition's name."""
        ref = node.get("$ref")
        if not ref:
            return node, current, None
        file, _, pointer = ref.partition("#")
        file = file or current
        target: Any = self.by_file[file]
        for part in pointer.strip("/").split("/"):
            target = target[part]
        merged = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
        return merged, file, pointer.rsplit("/", 1)[-1]


def _type_label(node: dict[str, Any], name: str | None) -> str:
    if "enum" in node:
        return "one of " + ", ".join(f"`{v}`" for v in node["enum"])
    if "const" in node:
        return f"`{json.dumps(node['const'])}`"
    if name and name not in {"pose", "geometry", "joint", "grasp", "state", "attributes"}:
        return name.replace("_", " ")
    t = node.get("type")
    if isinstance(t, list):
        return " or ".join(t)
    if t == "object":
        return "mapping"
    if t == "array":
        return "list"
    if t:
        return str(t)
    if "anyOf" in node:
        return "see below"
    return "any"


def _rows(
    s: _Schemas,
    node: dict[str, Any],
    file: str,
    path: str,
    seen: tuple[str, ...],
    out: list[tuple[str, str, str]],
) -> None:
    node, file, name = s.resolve(node, file)
    if name and name in seen:
        out.append((path, _type_label(node, name), "(recursive: as above)"))
        return
    seen = (*seen, name) if name else seen
    desc = " ".join(node.get("description", "").split())
    if path:
        out.append((path, _type_label(node, name), desc))
    for key, sub in node.get("properties", {}).items():
        if key == "doc" and path:
            continue  # every nested mapping takes a `doc`; said once in the intro
        _rows(s, sub, file, f"{path}.{key}" if path else key, seen, out)
    extra = node.get("additionalProperties")
    if isinstance(extra, dict) and (extra.get("properties") or extra.get("$ref")):
        target, _, _ = s.resolve(extra, file)
        if target.get("properties") or target.get("allOf"):
            _rows(s, extra, file, f"{path}.<name>", seen, out)
    items = node.get("items")
    if isinstance(items, dict):
        target, _, _ = s.resolve(items, file)
        if target.get("properties") or target.get("allOf"):
            _rows(s, items, file, f"{path}[]", seen, out)
    for alt in node.get("anyOf", []):
        target, _, _alt_name = s.resolve(alt, file)
        if target.get("properties"):
            _rows(s, alt, file, path, seen, out)
    for branch in node.get("allOf", []):
        cond = branch.get("if", {}).get("properties", {}).get("type", {}).get("const")
        then = branch.get("then", {})
        if cond:
            out.append(
                (f"{path} (type: {cond})", "", " ".join(then.get("description", "").split()))
            )
            for key, sub in then.get("properties", {}).items():
                if key not in {"type", "doc"}:
                    _rows(s, sub, file, f"{path}.{key}", seen, out)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def render_reference(folder: Path | None = None) -> str:
    """The whole reference page as Markdown."""
    s = _Schemas(folder or schemas_dir())
    lines = [
        "# sctkit DSL reference",
        "",
        "<!-- Generated from schemas/*.schema.json by `sct reference -o docs/reference.md`;"
        " do not edit by hand (a test fails when this page drifts from the schemas). -->",
        "",
        "What the files mean is explained in [dsl.md](dsl.md). Here: every key of every file "
        "kind, its type and its description. `<name>` stands for a name you choose; `[]` for "
        "the items of a list. Every mapping also takes a `doc` string, for people reading it.",
        "",
    ]
    for kind, what in FILE_KINDS.items():
        schema = s.by_file[f"{kind}.schema.json"]
        lines += [
            f"## `{kind}:` — {what}",
            "",
            f"Files in `{_FOLDERS[kind]}`, schema `schemas/{kind}.schema.json`. "
            + " ".join(schema.get("description", "").split()),
            "",
            "| key | type | description |",
            "| --- | --- | --- |",
        ]
        rows: list[tuple[str, str, str]] = []
        _rows(s, schema, f"{kind}.schema.json", "", (), rows)
        lines += [f"| `{p}` | {t} | {_cell(d)} |" for p, t, d in rows]
        lines.append("")
    lines += ["## Units", "", "| kind | units (a plain number is the first, SI) |", "| --- | --- |"]
    lines += [
        f"| {k.replace('_', ' ')} | {', '.join(f'`{u}`' for u in us) or 'none'} |"
        for k, us in UNITS.items()
    ]
    lines += ["", "## Diagnostic codes", "", "| code | meaning |", "| --- | --- |"]
    lines += [f"| `{c}` | {m} |" for c, m in CODES.items()]
    return "\n".join(lines) + "\n"
