"""Compilation: from the checked, resolved library to deterministic artefacts.

Artefacts are kept as ``relative path -> text`` so that writing is one atomic step per file
and the same input gives byte-identical output (``sort_keys``, rounded floats, no times).

========================================  =============================================
artefact                                  what
========================================  =============================================
``fsm/<template>/<object>.json``          one compiled state machine per (template, object),
                                          ``schemas/compiled_fsm.schema.json``
``objects.json``                          every object, resolved, in SI units
``domain.pddl``                           the PDDL domain (unified-planning)
``problems/<world>.pddl``                 a PDDL problem per requested world
``index.json``                            what was compiled, and from which files
========================================  =============================================
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from sctkit.compile.pddl import ActionSpec, DomainSpec, Literal, ProblemSpec
from sctkit.dsl.diagnostics import Report
from sctkit.dsl.inheritance import ResolvedObject
from sctkit.dsl.semantics import ResolvedLibrary
from sctkit.dsl.templates import instantiate
from sctkit.dsl.values import ValueReader, parse_literal, pose_si
from sctkit.dsl.yaml_loader import Document

OBJECTS_FORMAT = "sctkit.objects/1"


def dumps(data: Any) -> str:
    """Canonical JSON: sorted keys, two-space indent, final newline."""
    return json.dumps(data, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def _source(rl: ResolvedLibrary, doc: Document) -> str:
    try:
        return doc.path.resolve().relative_to(rl.library.root).as_posix()
    except ValueError:
        return doc.path.name


def object_json(obj: ResolvedObject) -> dict[str, Any]:
    """A resolved object in SI units, for the runtime."""
    quiet = ValueReader(Document(Path(), "", {}), Report())
    geometry: dict[str, Any] | None = None
    if obj.geometry is not None:
        ((shape, spec),) = obj.geometry.value.items()
        geometry = {"type": shape}
        for k, v in spec.items():
            if k in {"radius", "height"}:
                geometry[k] = quiet.quantity((), "length", v)
            elif k == "size":
                geometry[k] = [quiet.quantity((), "length", x) for x in v]
            elif k != "doc":
                geometry[k] = v
    joint = None
    if obj.joint is not None:
        j = obj.joint.value
        kind = "length" if j["type"] == "prismatic" else "angle"
        joint = {
            "type": j["type"],
            "frame": j["frame"],
            "axis": j["axis"],
            "range": [quiet.quantity((), kind, v) for v in j["range"]],
            "damping": float(j.get("damping", 0.0)),
            "friction": float(j.get("friction", 0.0)),
        }
        if "stiffness" in j:  # absent: the compiled objects stay as they were
            stiffness = "stiffness" if j["type"] == "prismatic" else "rotational_stiffness"
            joint["stiffness"] = quiet.quantity((), stiffness, j["stiffness"])
            joint["rest"] = quiet.quantity((), kind, j.get("rest", 0.0))
    return {
        "name": obj.name,
        "class": obj.cls,
        "lineage": list(obj.lineage),
        "attributes": {k: v.value for k, v in sorted(obj.attributes.items())},
        "frames": {k: pose_si(v.value) for k, v in sorted(obj.frames.items())},
        "grasps": {
            k: {
                "frame": g.value["frame"],
                "closure": float(g.value["closure"]),
                "force": quiet.quantity((), "force", g.value.get("force", 0)),
            }
            for k, g in sorted(obj.grasps.items())
        },
        "geometry": geometry,
        "joint": joint,
        "state": {k: v.value for k, v in sorted(obj.state.items())},
        "tasks": list(obj.task_names),
    }


def _literal(text: str) -> Literal:
    lit = parse_literal(text)
    return Literal(lit.predicate, lit.args, lit.positive)


def domain_spec(rl: ResolvedLibrary) -> DomainSpec:
    """The PDDL domain: types = class hierarchy, predicates = vocabulary, one action a template."""
    actions = []
    for name, doc in sorted(rl.templates.items()):
        data = doc.data
        params = (("object", data["applies_to"]), *(data.get("arguments") or {}).items())
        pddl = data.get("pddl") or {}
        actions.append(
            ActionSpec(
                name=name,
                parameters=tuple(params),
                precondition=tuple(_literal(x) for x in pddl.get("precondition") or []),
                effect=tuple(_literal(x) for x in pddl.get("effect") or []),
            )
        )
    return DomainSpec(
        name=rl.vocabulary_name,
        classes=tuple((c, rl.parents[c]) for c in sorted(rl.classes)),
        predicates=tuple((p.name, p.parameters) for _, p in sorted(rl.predicates.items())),
        actions=tuple(actions),
    )


def problem_spec(rl: ResolvedLibrary, world: str) -> ProblemSpec:
    """The PDDL problem of a world: its instances, their symbolic state and facts, its goal."""
    data = rl.worlds[world].data
    objects = []
    init: set[Literal] = set()
    for iname, inst in sorted((data.get("instances") or {}).items()):
        obj = rl.objects[inst.get("object", iname)]
        objects.append((iname, obj.cls))
        state = {k: v.value for k, v in obj.state.items()} | (inst.get("state") or {})
        init.update(Literal(p, (iname,)) for p, holds in state.items() if holds)
    init.update(_literal(f) for f in data.get("facts") or [])
    return ProblemSpec(
        name=world,
        objects=tuple(objects),
        init=tuple(sorted(init, key=lambda lit: (lit.predicate, lit.args))),
        goal=tuple(_literal(g) for g in data.get("goal") or []),
    )


GENERATED = (
    "; Generated by sctkit from the library's classes, vocabulary and templates ({what}).\n"
    "; Do not edit: change the sources and run `{cmd}`.\n"
)


def domain_text(rl: ResolvedLibrary) -> str:
    """The PDDL domain text, with a header saying it is generated."""
    from sctkit.compile.pddl import write_domain

    header = GENERATED.format(what="domain", cmd="sct pddl -o domains/<name>.pddl")
    return header + write_domain(domain_spec(rl))


def problem_text(rl: ResolvedLibrary, world: str) -> str:
    """The PDDL problem text of a world, with a header saying it is generated."""
    from sctkit.compile.pddl import write_problem

    header = GENERATED.format(what=f"problem of world '{world}'", cmd="sct pddl --world NAME")
    return header + write_problem(domain_spec(rl), problem_spec(rl, world))


def fsm_pairs(rl: ResolvedLibrary) -> list[tuple[str, str]]:
    """Every (template, object) pair that has a state machine, in compile order."""
    return [(t, obj.name) for t in sorted(rl.templates) for obj in rl.template_objects(t)]


def compile_fsm(rl: ResolvedLibrary, template: str, obj: str) -> dict[str, Any]:
    """The state machine of one of :func:`fsm_pairs`."""
    doc = rl.templates[template]
    fsm = instantiate(rl, doc, rl.objects[obj], Report())
    fsm["source"] = _source(rl, doc)
    return fsm


def compile_fsms(rl: ResolvedLibrary) -> dict[str, dict[str, Any]]:
    """Every (template, object) state machine, keyed ``<template>/<object>``."""
    return {f"{t}/{o}": compile_fsm(rl, t, o) for t, o in fsm_pairs(rl)}


def compile_library(
    rl: ResolvedLibrary, *, worlds: Iterable[str] = (), pddl: bool = True
) -> dict[str, str]:
    """All artefacts as ``relative path -> text``; the library must have checked clean."""
    files: dict[str, str] = {}
    fsms = compile_fsms(rl)
    for key, fsm in fsms.items():
        files[f"fsm/{key}.json"] = dumps(fsm)
    files["objects.json"] = dumps(
        {
            "format": OBJECTS_FORMAT,
            "objects": {n: object_json(o) for n, o in sorted(rl.objects.items())},
        }
    )
    worlds = sorted(set(worlds))
    if pddl:
        files["domain.pddl"] = domain_text(rl)
        for w in worlds:
            files[f"problems/{w}.pddl"] = problem_text(rl, w)
    files["index.json"] = dumps(
        {
            "format": "sctkit.index/1",
            "fsm": sorted(fsms),
            "templates": {t: _source(rl, d) for t, d in sorted(rl.templates.items())},
            "worlds": worlds,
        }
    )
    return files


def write_artefacts(files: Mapping[str, str], out: Path) -> list[Path]:
    """Write every artefact below ``out``, all or none (:func:`sctkit.files.write_all`: a
    name from the user's files that leads outside ``out``, or onto something that is not a
    regular file, is refused before anything is written).

    Raises:
        sctkit.files.OutputError: A target is refused.
        OSError: The file system refused a write; nothing was replaced.
    """
    from sctkit.files import write_all

    return write_all(files, out)
