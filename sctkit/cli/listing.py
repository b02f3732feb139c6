"""``sct list`` and ``sct show``: the library as people read it, or as JSON."""

from __future__ import annotations

import json
from typing import Any

from sctkit.dsl.diagnostics import did_you_mean
from sctkit.dsl.inheritance import ResolvedObject, Sourced
from sctkit.dsl.semantics import ResolvedLibrary
from sctkit.errors import UsageError


def _tree(rl: ResolvedLibrary) -> list[str]:
    lines: list[str] = []

    def walk(cls: str, prefix: str, last: bool, root: bool) -> None:
        objs = [o.name for o in rl.objects.values() if o.cls == cls]
        label = cls + (f"  [{', '.join(sorted(objs))}]" if objs else "")
        lines.append(label if root else prefix + ("└── " if last else "├── ") + label)
        kids = rl.children(cls)
        for i, kid in enumerate(kids):
            child_prefix = "" if root else prefix + ("    " if last else "│   ")
            walk(kid, child_prefix, i == len(kids) - 1, False)

    for root in sorted(c for c, p in rl.parents.items() if p is None):
        walk(root, "", True, True)
    return lines


def listing(rl: ResolvedLibrary, fmt: str) -> str:
    """Classes as a tree, objects and the templates they get, templates, worlds."""
    objects = {
        n: {"class": o.cls, "templates": list(o.task_names)} for n, o in sorted(rl.objects.items())
    }
    templates = {
        n: {
            "applies_to": d.data["applies_to"],
            "arguments": d.data.get("arguments") or {},
            "states": len(d.data["states"]),
            "objects": [o.name for o in rl.template_objects(n)],
        }
        for n, d in sorted(rl.templates.items())
    }
    if fmt == "json":
        data = {
            "classes": {c: p for c, p in sorted(rl.parents.items())},
            "objects": objects,
            "templates": templates,
            "worlds": sorted(rl.worlds),
            "predicates": sorted(rl.predicates),
        }
        return json.dumps(data, indent=2) + "\n"
    out = ["classes (objects in brackets):", *("  " + line for line in _tree(rl)), ""]
    out.append("objects and the templates they get:")
    width = max((len(n) for n in objects), default=0)
    for n, o in objects.items():
        out.append(f"  {n:<{width}}  {o['class']:<14} {', '.join(o['templates']) or '-'}")
    out += ["", "templates:"]
    width = max((len(n) for n in templates), default=0)
    for n, t in templates.items():
        args = "".join(f", {a}: {c}" for a, c in t["arguments"].items())
        out.append(
            f"  {n:<{width}}  ({t['applies_to']}{args}), {t['states']} states "
            f"-> {', '.join(t['objects']) or 'no objects'}"
        )
    out += [
        "",
        f"worlds: {', '.join(sorted(rl.worlds)) or '-'}",
        f"predicates: {', '.join(sorted(rl.predicates)) or '-'}",
    ]
    return "\n".join(out) + "\n"


def _flow(value: Any) -> str:
    """A value in YAML-like flow style, without its ``doc`` (shown by ``--format json``)."""
    if isinstance(value, dict):
        value = {k: v for k, v in value.items() if k != "doc"}
    return json.dumps(value, ensure_ascii=False).replace('"', "")


def _object_json(rl: ResolvedLibrary, obj: ResolvedObject) -> dict[str, Any]:
    def src(s: Sourced[Any]) -> dict[str, Any]:
        return {"value": s.value, "from": str(s.mark), "owner": s.owner}

    return {
        "name": obj.name,
        "kind": "class" if obj.is_class else "object",
        "defined_at": str(obj.mark),
        "lineage": list(obj.lineage),
        "attributes": {k: src(v) for k, v in obj.attributes.items()},
        "frames": {k: src(v) for k, v in obj.frames.items()},
        "grasps": {k: src(v) for k, v in obj.grasps.items()},
        "geometry": src(obj.geometry) if obj.geometry else None,
        "joint": src(obj.joint) if obj.joint else None,
        "state": {k: src(v) for k, v in obj.state.items()},
        "tasks": [src(t) for t in obj.tasks],
    }


def _object_text(obj: ResolvedObject) -> str:
    kind = "class" if obj.is_class else f"object of class {obj.cls}"
    lines = [f"{obj.name}: {kind}, defined at {obj.mark}", f"lineage: {' → '.join(obj.lineage)}"]
    rows: list[tuple[str, str, str]] = []
    for section in ("attributes", "frames", "grasps", "state"):
        items: dict[str, Sourced[Any]] = getattr(obj, section)
        if items:
            rows.append((f"{section}:", "", ""))
            rows += [(f"  {k}", _flow(v.value), f"{v.mark}") for k, v in sorted(items.items())]
    for section in ("geometry", "joint"):
        s: Sourced[Any] | None = getattr(obj, section)
        if s is not None:
            rows.append((f"{section}:", _flow(s.value), f"{s.mark}"))
    if obj.tasks:
        rows.append(("tasks:", "", ""))
        rows += [(f"  {t.value}", "", f"{t.mark}") for t in obj.tasks]
    w1 = max(len(r[0]) for r in rows) if rows else 0
    w2 = min(max((len(r[1]) for r in rows), default=0), 56)
    for a, b, c in rows:
        lines.append(f"{a:<{w1}}  {b:<{w2}}  {c}".rstrip() if c else a + (f"  {b}" if b else ""))
    return "\n".join(lines) + "\n"


def _template_text(rl: ResolvedLibrary, name: str) -> str:
    doc = rl.templates[name]
    d = doc.data
    args = "".join(f", {a}: {c}" for a, c in (d.get("arguments") or {}).items())
    lines = [f"{name}: template ({d['applies_to']}{args}), defined at {doc.mark(('template',))}"]
    if d.get("doc"):
        lines.append(f"  {d['doc']}")
    pddl = d.get("pddl") or {}
    lines.append(f"precondition: {', '.join(pddl.get('precondition') or []) or '-'}")
    lines.append(f"effect: {', '.join(pddl.get('effect') or []) or '-'}")
    checks = d.get("success")
    if checks:
        lines.append("success (all of):")
        lines += [f"  {_flow(c)}" for c in checks]
    else:
        lines.append("success: none declared (its runs end 'done', never 'ok')")
    lines.append(f"states (start {d['start']}, end {d['end']}):")
    for s, sd in d["states"].items():
        sd = sd or {}
        n_im, n_ac = len(sd.get("input_mappings") or []), len(sd.get("active_constraints") or [])
        lines.append(
            f"  {s}: {n_im} input mappings, {n_ac} active constraints  "
            f"{doc.mark(('states', s), key=True)}"
        )
        for kind, value in (sd.get("user") or {}).items():
            lines.append(f"    the simulated person's {kind}: {_flow(value)}")
        for t in sd.get("transitions") or []:
            lines.append(f"    -> {t['to']} when {_flow(t['when'])}")
    objs = [o.name for o in rl.template_objects(name)]
    lines.append(f"instantiated for: {', '.join(objs) or 'no objects'}")
    return "\n".join(lines) + "\n"


def show(rl: ResolvedLibrary, name: str, fmt: str) -> str:
    """One definition, resolved, with the file and line every field came from."""
    if name in rl.objects or name in rl.classes:
        obj = rl.objects.get(name) or rl.classes[name]
        if fmt == "json":
            return json.dumps(_object_json(rl, obj), indent=2, ensure_ascii=False) + "\n"
        return _object_text(obj)
    if name in rl.templates:
        if fmt == "json":
            return json.dumps(rl.templates[name].data, indent=2, ensure_ascii=False) + "\n"
        return _template_text(rl, name)
    if name in rl.predicates:
        p = rl.predicates[name]
        if fmt == "json":
            return (
                json.dumps(
                    {
                        "predicate": p.name,
                        "parameters": p.parameters,
                        "doc": p.doc,
                        "defined_at": str(p.mark),
                    },
                    indent=2,
                )
                + "\n"
            )
        sig = " ".join(f"?{a} - {c}" for a, c in p.parameters)
        return f"({p.name} {sig}): predicate, defined at {p.mark}\n  {p.doc}\n"
    if name in rl.worlds:
        data = rl.worlds[name].data
        if fmt == "json":
            return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
        return (
            f"{name}: world with {len(data['instances'])} instances, "
            f"goal: {', '.join(data.get('goal') or []) or '-'}\n"
        )
    known = [*rl.objects, *rl.classes, *rl.templates, *rl.predicates, *rl.worlds]
    raise UsageError(f"nothing is named '{name}'; {did_you_mean(name, known)}")
