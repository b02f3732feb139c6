"""Semantic checks across files, and the resolved library they produce.

After every file passed its schema, :func:`check_library` resolves class inheritance, checks
every cross-file reference (parents, classes, predicates, templates, frames, sensors) and
instantiates every template for every object it applies to. All problems are collected; the
result is usable by the compiler only when the report has no errors.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sctkit.dsl.diagnostics import Mark, Report, did_you_mean
from sctkit.dsl.inheritance import ResolvedObject, resolve
from sctkit.dsl.library import Library
from sctkit.dsl.units import UNITS, parse_quantity
from sctkit.dsl.values import LiteralRef, ValueReader, format_literal, parse_literal
from sctkit.dsl.yaml_loader import Document

if TYPE_CHECKING:
    from sctkit.dsl.templates import TemplateMemo


@dataclass(frozen=True)
class Predicate:
    """A predicate of the vocabulary."""

    name: str
    parameters: tuple[tuple[str, str], ...]
    """(name, class) in order."""
    doc: str
    mark: Mark


@dataclass(frozen=True)
class RobotInfo:
    """What templates may name on the robot."""

    frames: frozenset[str]
    sensors: dict[str, str]
    """sensor -> kind of quantity."""
    hand_commands: frozenset[str]
    elbow_targets: frozenset[str]
    parts: frozenset[str] = frozenset({"robot"})
    """Robot parts success checks may name (``robot``, the whole of it, always)."""
    gates: frozenset[str] = frozenset()
    """Workspace boundary gates a state may open (the boundary files')."""
    max_force: float | None = None
    """The hand's largest force at each fingertip (N; the robot file's ``hand.max_force``)."""


@dataclass
class ResolvedLibrary:
    """The library after inheritance, with everything the compiler needs."""

    library: Library
    parents: dict[str, str | None] = field(default_factory=dict)
    """class -> parent class (None for a root, and for classes in a cycle)."""
    classes: dict[str, ResolvedObject] = field(default_factory=dict)
    objects: dict[str, ResolvedObject] = field(default_factory=dict)
    predicates: dict[str, Predicate] = field(default_factory=dict)
    robot: RobotInfo = field(
        default_factory=lambda: RobotInfo(frozenset(), {}, frozenset(), frozenset())
    )
    templates: dict[str, Document] = field(default_factory=dict)
    worlds: dict[str, Document] = field(default_factory=dict)
    broken: set[str] = field(default_factory=set)
    """Classes in an inheritance cycle or with an invalid file, and their subclasses."""
    vocabulary_name: str = "sct"

    def lineage(self, cls: str) -> tuple[str, ...]:
        """``cls`` and its ancestors, most specific first."""
        out: list[str] = []
        c: str | None = cls
        while c is not None and c not in out and c in self.parents:
            out.append(c)
            c = self.parents[c]
        return tuple(out)

    def is_subclass(self, cls: str, ancestor: str) -> bool:
        return ancestor in self.lineage(cls)

    def objects_of(self, cls: str) -> list[ResolvedObject]:
        """Objects whose class is ``cls`` or derives from it, by name."""
        return [o for _, o in sorted(self.objects.items()) if o.derives_from(cls)]

    def template_objects(self, template: str) -> list[ResolvedObject]:
        """Objects that get ``template``: those whose resolved tasks list it and whose class
        derives from the class it applies to (a class that lists it wrongly is reported as
        E-applies, and does not get it)."""
        doc = self.templates.get(template)
        applies = doc.data.get("applies_to") if doc is not None else None
        return [
            o
            for _, o in sorted(self.objects.items())
            if template in o.task_names and (applies is None or o.derives_from(applies))
        ]

    def children(self, cls: str) -> list[str]:
        return sorted(c for c, p in self.parents.items() if p == cls)


def _class_graph(lib: Library, report: Report, lib_broken: set[str]) -> dict[str, str | None]:
    docs = lib.definitions["class"]
    parents: dict[str, str | None] = {}
    for name, doc in sorted(docs.items()):
        parent = doc.data.get("extends")
        if not isinstance(parent, str):
            parent = None  # missing (a root) or mistyped (reported by the schema)
        if parent is not None and parent not in docs:
            report.error(
                "E-parent",
                f"class '{name}' extends unknown class '{parent}'",
                doc.mark(("extends",)),
                did_you_mean(parent, docs),
            )
            parent = None
        parents[name] = parent
    # cycles: follow parents; a chain that comes back to itself is reported once
    reported: set[str] = set()
    for start in sorted(parents):
        chain = [start]
        c = parents[start]
        while c is not None and c not in chain:
            chain.append(c)
            c = parents[c]
        if c is not None and c == start and start not in reported:
            cycle = chain[chain.index(c) :]
            reported.update(cycle)
            # report where the user can fix it: a member from the user's files if any
            mine = [c for c in cycle if docs[c].path in lib.user_files]
            first = min(mine or cycle)
            i = cycle.index(first)
            ordered = cycle[i:] + cycle[:i] + [first]
            report.error(
                "E-cycle",
                "inheritance cycle: " + " → ".join(ordered),
                docs[first].mark(("extends",)),
                "one class of the cycle must extend another class",
            )
    for c in reported:
        parents[c] = None
    extra_roots = _extra_roots(lib, docs, parents, report)
    # broken: in a cycle or invalid, and everything below; their objects are not resolved and
    # no type check involves them (their problems are reported where they are)
    broken = reported | extra_roots | {c for c, d in docs.items() if d.path in lib.invalid}
    for c in list(parents):
        line: list[str] = []
        up: str | None = c
        while up is not None and up not in line:
            line.append(up)
            up = parents.get(up)
        if any(x in broken for x in line):
            broken.add(c)
    lib_broken.update(broken)
    return parents


def _extra_roots(
    lib: Library, docs: dict[str, Document], parents: dict[str, str | None], report: Report
) -> set[str]:
    """The classes that extend nothing (a missing ``extends``) beside the library's one root,
    the root with the most classes below it: each is reported at its own file (the types of
    everything that uses it would be wrong too, but that follows from this one mistake)."""
    roots = [c for c, d in docs.items() if parents[c] is None and "extends" not in d.data]
    if len(roots) < 2:
        return set()

    def below(root: str) -> int:
        n = 0
        for c in parents:
            up: str | None = c
            seen: set[str] = set()
            while up is not None and up not in seen:
                seen.add(up)
                up = parents.get(up)
            n += root in seen
        return n

    main = max(roots, key=lambda r: (below(r), docs[r].path not in lib.user_files, r))
    extra = {r for r in roots if r != main}
    for r in sorted(extra):
        report.error(
            "E-parent",
            f"class '{r}' extends no class, but the object database's root is '{main}'",
            docs[r].mark(("class",), key=True),
            "every class but the root names its parent class: add 'extends: <class>'",
        )
    return extra


def _chain(lib: Library, parents: dict[str, str | None], cls: str) -> list[Document]:
    docs = lib.definitions["class"]
    chain: list[Document] = []
    c: str | None = cls
    while c is not None and c in docs and docs[c] not in chain:
        chain.append(docs[c])
        c = parents.get(c)
    return list(reversed(chain))


def _user_last(lib: Library, docs: dict[str, Document]) -> list[tuple[str, Document]]:
    """Definitions with the user's files last, so a clash is reported in the user's file."""
    return sorted(docs.items(), key=lambda kv: (kv[1].path in lib.user_files, kv[0]))


def _mapping(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _vocabulary(lib: Library, rl: ResolvedLibrary, report: Report) -> None:
    # an invalid vocabulary file still declares the predicates it writes well (its schema
    # errors are reported already): no follow-on "unknown predicate" everywhere else
    for vname, doc in _user_last(lib, lib.definitions["vocabulary"]):
        valid = doc.path not in lib.invalid
        if valid:
            rl.vocabulary_name = vname
        for pname, spec in _mapping(doc.data.get("predicates")).items():
            raw = _mapping(spec).get("parameters")
            if not isinstance(raw, dict) or not all(isinstance(c, str) for c in raw.values()):
                continue
            params = tuple((str(p), c) for p, c in raw.items())
            for p, c in params if valid else ():
                if c not in rl.parents:
                    report.error(
                        "E-class",
                        f"predicate '{pname}': parameter '{p}' has unknown class '{c}'",
                        doc.mark(("predicates", pname, "parameters", p)),
                        did_you_mean(c, rl.parents),
                    )
            if pname in rl.predicates:
                report.error(
                    "E-duplicate",
                    f"predicate '{pname}' is defined twice",
                    doc.mark(("predicates", pname), key=True),
                    f"first defined at {rl.predicates[pname].mark}",
                )
                continue
            rl.predicates[pname] = Predicate(
                pname,
                params,
                str(_mapping(spec).get("doc", "")),
                doc.mark(("predicates", pname), key=True),
            )


def _robot(lib: Library, rl: ResolvedLibrary, report: Report) -> None:
    """Every robot file is checked; templates may name what any of them declares (an invalid
    file's names count too, so its schema errors are not followed by unknown-name errors)."""
    frames: set[str] = set()
    sensors: dict[str, str] = {}
    commands: set[str] = set()
    elbows: set[str] = set()
    parts: set[str] = {"robot"}
    max_force: float | None = None
    for _name, doc in _user_last(lib, lib.definitions["robot"]):
        data = doc.data
        if doc.path not in lib.invalid:
            reader = ValueReader(doc, report)
            for name in data.get("frames") or {}:
                reader.pose(("frames", name))
            for name in data.get("elbow_targets") or {}:
                reader.quantities(("elbow_targets", name, "xyz"), "length")
            if "max_force" in _mapping(data.get("hand")):
                max_force = reader.positive(("hand", "max_force"), "force")
        frames.update(_mapping(data.get("frames")))
        sensors.update(
            {k: str(_mapping(v).get("kind", "")) for k, v in _mapping(data.get("sensors")).items()}
        )
        hand_commands = _mapping(data.get("hand")).get("commands")
        if isinstance(hand_commands, list):
            commands.update(c for c in hand_commands if isinstance(c, str))
        elbows.update(_mapping(data.get("elbow_targets")))
        parts.update(_mapping(data.get("parts")))
    from sctkit.dsl.units import UNITS

    rl.robot = RobotInfo(
        frames=frozenset(frames),
        # "": a sensor whose kind is invalid (reported by the schema): thresholds go unchecked
        sensors={k: (v if v in UNITS else "") for k, v in sensors.items()},
        hand_commands=frozenset(commands),
        elbow_targets=frozenset(elbows),
        parts=frozenset(parts),
        # an invalid file's gates count too: its schema errors are not followed by unknown-name
        # errors in the templates that open them
        gates=frozenset(
            g
            for doc in lib.definitions["boundaries"].values()
            for g in _mapping(doc.data.get("gates"))
        ),
        max_force=max_force,
    )


def check_state_map(
    rl: ResolvedLibrary, doc: Document, path: tuple[str | int, ...], cls: str, report: Report
) -> None:
    """A ``state: {predicate: bool}`` map: unary predicates whose parameter fits ``cls``."""
    for key in _at(doc.data, path) or {}:
        mark = doc.mark((*path, key), key=True)
        pred = rl.predicates.get(key)
        if pred is None:
            report.error(
                "E-predicate", f"unknown predicate '{key}'", mark, did_you_mean(key, rl.predicates)
            )
        elif len(pred.parameters) != 1:
            report.error(
                "E-arity",
                f"predicate '{key}' takes {len(pred.parameters)} arguments; a state lists "
                "only unary predicates",
                mark,
                "give it as a fact of the world instead",
            )
        elif (
            cls in rl.parents
            and not {cls, pred.parameters[0][1]} & rl.broken
            and not rl.is_subclass(cls, pred.parameters[0][1])
        ):
            report.error(
                "E-ptype",
                f"predicate '{key}' applies to {pred.parameters[0][1]}, not to {cls}",
                mark,
            )


def _at(data: Any, path: tuple[str | int, ...]) -> Any:
    for k in path:
        data = data.get(k) if isinstance(data, dict) else None
    return data


def _check_odb_entry(
    rl: ResolvedLibrary, doc: Document, obj: ResolvedObject, report: Report
) -> None:
    """Checks of one class or object file, on what it writes itself."""
    data = doc.data
    reader = ValueReader(doc, report)
    for name in data.get("frames") or {}:
        reader.pose(("frames", name))
    mass = (data.get("attributes") or {}).get("mass")
    if isinstance(mass, int | float) and not isinstance(mass, bool):  # the body's mass (kg)
        reader.positive(("attributes", "mass"), "mass")  # (another type: E-override)
    for gname, grasp in (data.get("grasps") or {}).items():
        if grasp.get("frame") not in obj.frames:
            report.error(
                "E-frame",
                f"grasp '{gname}' uses frame '{grasp.get('frame')}', which {obj.name} does not "
                "define",
                doc.mark(("grasps", gname, "frame")),
                did_you_mean(str(grasp.get("frame")), obj.frames),
            )
        closure = reader.quantity(("grasps", gname, "closure"), "ratio")
        if closure is not None and not 0 <= closure <= 1:
            report.error(
                "E-value",
                f"closure must be between 0 and 1, got {closure:g}",
                doc.mark(("grasps", gname, "closure")),
            )
        if "force" in grasp:
            force = reader.positive(("grasps", gname, "force"), "force", allow_zero=True)
            most = rl.robot.max_force
            if force is not None and most is not None and force > most:
                report.warning(
                    "W-grasp-force",
                    f"grasp '{gname}' asks {force:g} N at each fingertip; the hand presses "
                    f"with at most {most:g} N",
                    doc.mark(("grasps", gname, "force")),
                    "it grips with that (the robot file's hand.max_force)",
                )
    geometry = data.get("geometry") or {}
    for shape, spec in geometry.items():
        for key in ("radius", "height"):
            if key in spec:
                reader.positive(("geometry", shape, key), "length")
        if "size" in spec:
            for i in range(len(spec["size"])):
                reader.positive(("geometry", shape, "size", i), "length")
        if shape == "mesh":
            _check_mesh(rl.library.allowed_roots, doc, spec["file"], report)
    if not obj.is_class and "_graspable" in obj.lineage:
        shape = next(iter(obj.geometry.value), None) if obj.geometry is not None else None
        if shape is None or shape == "mesh":
            what = "no geometry" if shape is None else "a mesh geometry"
            report.warning(
                "W-geometry",
                f"{obj.name} has {what}: perception cannot register a model of it "
                "(not localizable), and the simulation leaves it out",
                doc.mark(("geometry",), key=True) if shape else doc.mark(("object",), key=True),
                "give it a cylinder, box or sphere (or its class one)",
            )
    joint = data.get("joint")
    if joint:
        if joint["frame"] not in obj.frames:
            report.error(
                "E-frame",
                f"joint frame '{joint['frame']}' is not defined for {obj.name}",
                doc.mark(("joint", "frame")),
                did_you_mean(joint["frame"], obj.frames),
            )
        kind = "length" if joint["type"] == "prismatic" else "angle"
        lo = reader.quantity(("joint", "range", 0), kind)
        hi = reader.quantity(("joint", "range", 1), kind)
        if lo is not None and hi is not None and lo >= hi:
            report.error(
                "E-value",
                "joint range must be [lower, upper] with lower < upper",
                doc.mark(("joint", "range")),
            )
        if "stiffness" in joint:
            stiffness = "stiffness" if joint["type"] == "prismatic" else "rotational_stiffness"
            reader.positive(("joint", "stiffness"), stiffness, allow_zero=True)
        rest = reader.quantity(("joint", "rest"), kind) if "rest" in joint else None
        if rest is not None and lo is not None and hi is not None and not lo <= rest <= hi:
            report.error(
                "E-value",
                f"joint rest {rest:g} is outside its range [{lo:g}, {hi:g}]",
                doc.mark(("joint", "rest")),
            )
    if "state" in data:
        check_state_map(rl, doc, ("state",), obj.cls, report)
    for i, task in enumerate(data.get("tasks") or []):
        if task not in rl.library.definitions["template"]:  # invalid ones are reported already
            report.error(
                "E-template",
                f"unknown template '{task}'",
                doc.mark(("tasks", i)),
                did_you_mean(task, rl.templates),
            )


def _check_mesh(roots: list[Path], doc: Document, file: str, report: Report) -> None:
    mark = doc.mark(("geometry", "mesh", "file"))
    try:
        target = (doc.path.parent / file).resolve()
        exists = target.is_file()
    except (OSError, ValueError) as exc:  # a NUL byte, a name too long for the file system
        report.error("E-path", f"mesh file name '{file}' cannot be used: {exc}", mark)
        return
    if not any(target.is_relative_to(r) for r in roots):
        report.error(
            "E-path",
            f"mesh '{file}' is outside the library",
            mark,
            f"keep meshes inside {' or '.join(str(r) for r in roots)}",
        )
    elif not exists:
        report.error("E-path", f"mesh file '{file}' does not exist", mark)


def _applies(rl: ResolvedLibrary, report: Report) -> None:
    """A template is listed exactly by the subtree of its ``applies_to`` class."""
    for tname, tdoc in sorted(rl.templates.items()):
        applies = tdoc.data.get("applies_to")
        if applies not in rl.classes:
            continue
        if tname not in rl.classes[applies].task_names:
            listing = sorted(c for c, r in rl.classes.items() if tname in r.task_names)
            hint = (
                f"it is listed by {', '.join(listing)}; list it in {applies}'s tasks or set "
                f"applies_to to the class that lists it"
                if listing
                else f"add it to the tasks of {applies}"
            )
            report.error(
                "E-applies",
                f"template '{tname}' applies to {applies}, but {applies} does not list it in "
                "its tasks",
                tdoc.mark(("applies_to",)),
                hint,
            )
    for name, obj in sorted({**rl.classes, **rl.objects}.items()):
        for task in obj.tasks:
            listed = rl.templates.get(task.value)
            if listed is None or task.owner != name:
                continue
            applies = listed.data.get("applies_to")
            if applies in rl.parents and not obj.derives_from(applies):
                report.error(
                    "E-applies",
                    f"{name} lists template '{task.value}', which applies to {applies}; "
                    f"{obj.cls} does not derive from it",
                    task.mark,
                )


def iter_literals(
    doc: Document, path: tuple[str | int, ...]
) -> Iterator[tuple[LiteralRef, Mark, tuple[str | int, ...]]]:
    """The literals of a list at ``path``, parsed, with their positions."""
    for i, text in enumerate(_at(doc.data, path) or []):
        yield parse_literal(text), doc.mark((*path, i)), (*path, i)


def check_literal(
    rl: ResolvedLibrary,
    lit: LiteralRef,
    mark: Mark,
    bindings: dict[str, str],
    report: Report,
    *,
    what: str = "argument",
) -> bool:
    """A literal's predicate exists, its arity fits, and each argument's class fits."""
    pred = rl.predicates.get(lit.predicate)
    if pred is None:
        report.error(
            "E-predicate",
            f"unknown predicate '{lit.predicate}'",
            mark,
            did_you_mean(lit.predicate, rl.predicates),
        )
        return False
    if len(lit.args) != len(pred.parameters):
        sig = " ".join(f"{p}:{c}" for p, c in pred.parameters)
        report.error(
            "E-arity",
            f"'{format_literal(lit)}': predicate '{pred.name}' takes {len(pred.parameters)} "
            f"arguments, got {len(lit.args)}",
            mark,
            f"({pred.name} {sig})",
        )
        return False
    ok = True
    for arg, (pname, pcls) in zip(lit.args, pred.parameters, strict=True):
        cls = bindings.get(arg)
        if cls == "":
            continue  # an instance whose class is unknown because its file is invalid
        if cls is None:
            report.error(
                "E-reference" if what == "argument" else "E-object",
                f"'{format_literal(lit)}': unknown {what} '{arg}'",
                mark,
                did_you_mean(arg, bindings),
            )
            ok = False
        elif (
            cls in rl.parents
            and pcls in rl.parents
            and not {cls, pcls} & rl.broken
            and not rl.is_subclass(cls, pcls)
        ):
            report.error(
                "E-ptype",
                f"'{format_literal(lit)}': '{arg}' is a {cls}, but parameter '{pname}' of "
                f"'{pred.name}' takes a {pcls}",
                mark,
            )
            ok = False
    return ok


def _reserved_names(lib: Library, report: Report) -> None:
    """Every name that becomes a PDDL name (templates, predicates, the vocabulary, worlds and
    their instances, database objects) is none of :data:`~sctkit.pddl_words.RESERVED`."""
    from sctkit.pddl_words import RESERVED

    def refuse(doc: Document, path: tuple[str | int, ...], name: str, what: str) -> None:
        report.error(
            "E-reserved",
            f"{what} '{name}' is a reserved word of PDDL",
            doc.mark(path, key=len(path) > 1),
            "rename it",
        )

    for kind, table in sorted(lib.definitions.items()):
        for name, doc in sorted(table.items()):
            if kind in ("template", "vocabulary", "world", "object") and name in RESERVED:
                refuse(doc, (kind,), name, f"the {kind} name")
            if kind == "vocabulary":
                for pname in _mapping(doc.data.get("predicates")):
                    if pname in RESERVED:
                        refuse(doc, ("predicates", pname), pname, "the predicate")
            if kind == "world":
                for iname in _mapping(doc.data.get("instances")):
                    if iname in RESERVED:
                        refuse(doc, ("instances", iname), iname, "the instance")


def _worlds(rl: ResolvedLibrary, report: Report) -> None:
    for _wname, doc in sorted(rl.worlds.items()):
        reader = ValueReader(doc, report)
        bindings: dict[str, str] = {}
        for iname, inst in (doc.data.get("instances") or {}).items():
            oname = inst.get("object", iname)
            obj = rl.objects.get(oname)
            if obj is None and oname in rl.library.definitions["object"]:
                bindings[iname] = ""  # defined, but its file or class is invalid: said there
                continue
            if obj is None:
                report.error(
                    "E-object",
                    f"instance '{iname}': unknown object '{oname}'",
                    doc.mark(
                        ("instances", iname, "object")
                        if "object" in inst
                        else ("instances", iname),
                        key="object" not in inst,
                    ),
                    did_you_mean(oname, rl.objects),
                )
                continue
            bindings[iname] = obj.cls
            if "pose" in inst:
                reader.pose(("instances", iname, "pose"))
            _check_vary(doc, reader, iname, inst, report)
            if "state" in inst:
                check_state_map(rl, doc, ("instances", iname, "state"), obj.cls, report)
        for key in ("facts", "goal"):
            for lit, mark, _ in iter_literals(doc, (key,)):
                if key == "facts" and not lit.positive:
                    report.error(
                        "E-value",
                        "facts are positive (closed world)",
                        mark,
                        "leave the fact out instead of negating it",
                    )
                    continue
                check_literal(rl, lit, mark, bindings, report, what="instance")


VARY_LIMITS = {"x": ("length", 1.0), "y": ("length", 1.0), "yaw": ("angle", math.pi)}
"""A ``vary`` range's kind and the largest offset it may reach (1 m, 180 deg)."""


def _check_vary(
    doc: Document, reader: ValueReader, iname: str, inst: Mapping[str, Any], report: Report
) -> None:
    """An instance's ``vary``: it has a pose to vary, and each range runs upwards within
    :data:`VARY_LIMITS`."""
    vary = inst.get("vary")
    if not isinstance(vary, dict):
        return
    if "pose" not in inst:
        report.error(
            "E-value",
            f"instance '{iname}' varies a pose it does not have",
            doc.mark(("instances", iname, "vary"), key=True),
            "give it a pose, or leave vary out",
        )
    for key, (kind, most) in VARY_LIMITS.items():
        if key not in vary:
            continue
        path = ("instances", iname, "vary", key)
        values = reader.quantities(path, kind)
        if values is None or len(values) != 2:
            continue
        lo, hi = values
        if lo > hi:
            report.error(
                "E-value",
                f"the range {key} runs backwards ({lo:g} > {hi:g})",
                doc.mark(path),
                f"write [{vary[key][1]}, {vary[key][0]}]",
            )
        elif max(abs(lo), abs(hi)) > most:
            unit = "m" if kind == "length" else "rad"
            report.error(
                "E-value",
                f"the range {key} reaches {max(abs(lo), abs(hi)):g} {unit}; "
                f"a variation stays within {most:g} {unit}",
                doc.mark(path),
            )


def _scenarios(rl: ResolvedLibrary, report: Report) -> None:
    """Each scenario's world, and each task's template, object and arguments: known, and fit
    (the template is one the object's class offers; an argument's instance is of its class).
    Whether each task's precondition holds when its turn comes is checked after these, by
    :func:`sctkit.runtime.sequence.scenario_diagnostics`. Only the user's scenarios are checked."""
    for _sname, doc in sorted(rl.library.valid("scenario").items()):
        if doc.path not in rl.library.user_files:
            continue  # a scenario of the context library: how it uses the user's files is
            # checked when it is run (sct run --scenario checks it as the user's file)
        wname = doc.data["world"]
        world = rl.worlds.get(wname)
        if world is None:
            report.error(
                "E-reference",
                f"unknown world '{wname}'",
                doc.mark(("world",)),
                did_you_mean(wname, rl.worlds),
            )
        instances: dict[str, str] = {}  # instance -> its database object
        for iname, inst in _mapping(world.data.get("instances") if world else None).items():
            instances[iname] = _mapping(inst).get("object", iname)
        for i, task in enumerate(doc.data["tasks"]):
            _scenario_task(rl, doc, i, task, instances if world else None, report)


def _scenario_task(
    rl: ResolvedLibrary,
    doc: Document,
    i: int,
    task: dict[str, Any],
    instances: dict[str, str] | None,
    report: Report,
) -> None:
    tname, iname = task["task"], task["object"]
    tdoc = rl.templates.get(tname)
    if tdoc is None and tname not in rl.library.definitions["template"]:
        report.error(
            "E-reference",
            f"unknown template '{tname}'",
            doc.mark(("tasks", i, "task")),
            did_you_mean(tname, rl.templates),
        )

    def instance(key: str) -> str | None:
        """The database object of the instance at ``key``, reported when unknown."""
        name = task[key]
        if instances is None:
            return None  # the world is unknown: reported above
        if name not in instances:
            report.error(
                "E-object",
                f"'{name}' is no instance of world '{doc.data['world']}'",
                doc.mark(("tasks", i, key)),
                did_you_mean(name, instances),
            )
            return None
        return instances[name]

    oname = instance("object")
    obj = rl.objects.get(oname) if oname else None
    applies = tdoc.data.get("applies_to") if tdoc is not None else None
    if tdoc is None or applies not in rl.parents or applies in rl.broken:
        return  # the template's own errors are reported at the template
    if obj is not None and obj.name not in {o.name for o in rl.template_objects(tname)}:
        report.error(
            "E-applies",
            f"'{iname}' (object {obj.name}, class {obj.cls}) does not offer '{tname}'",
            doc.mark(("tasks", i, "task")),
            f"it offers: {', '.join(sorted(obj.task_names)) or 'nothing'}",
        )
    arguments = _mapping(tdoc.data.get("arguments"))
    for key in task:
        if key in ("task", "object", "doc"):
            continue
        if key not in arguments:
            report.error(
                "E-reference",
                f"'{tname}' has no argument '{key}'",
                doc.mark(("tasks", i, key), key=True),
                did_you_mean(key, arguments) or f"its arguments: {', '.join(arguments) or 'none'}",
            )
            continue
        aname = instance(key)
        arg = rl.objects.get(aname) if aname else None
        if arg is not None and not arg.derives_from(str(arguments[key])):
            report.error(
                "E-ptype",
                f"argument {key}='{task[key]}' is a {arg.cls}, "
                f"but '{tname}' takes a {arguments[key]}",
                doc.mark(("tasks", i, key)),
            )


def _cholesky_ok(m: list[list[float]], *, strict: bool) -> bool:
    """Whether a symmetric matrix is positive definite (``strict``) or semi-definite."""
    n = len(m)
    eps = 1e-12
    a = [[float(v) for v in row] for row in m]
    for j in range(n):
        d = a[j][j] - sum(a[j][k] ** 2 for k in range(j))
        if d < -eps or (strict and d <= eps):
            return False
        root = max(d, 0.0) ** 0.5
        for i in range(j + 1, n):
            if root > eps:
                a[i][j] = (a[i][j] - sum(a[i][k] * a[j][k] for k in range(j))) / root
            else:
                a[i][j] = 0.0
    return True


def _check_stiffness(
    doc: Document, path: tuple[str, str], n: int, strict: bool, report: Report
) -> None:
    value = _at(doc.data, path)
    if value is None:
        return
    mark = doc.mark(path)
    what = "positive definite" if strict else "positive semi-definite"
    if all(isinstance(v, int | float) for v in value):
        sign = "positive" if strict else "non-negative"
        if len(value) != n or any(v < 0 or (strict and v == 0) for v in value):
            report.error("E-value", f"{'.'.join(path)}: expected {n} {sign} diagonal entries", mark)
        return
    if len(value) != n or any(not isinstance(r, list) or len(r) != n for r in value):
        report.error("E-value", f"{'.'.join(path)}: expected {n} numbers or a {n}×{n} matrix", mark)
        return
    if any(
        abs(value[i][j] - value[j][i]) > 1e-9 * (1 + abs(value[i][j]))
        for i in range(n)
        for j in range(n)
    ):
        report.error("E-value", f"{'.'.join(path)} must be symmetric", mark)
    elif not _cholesky_ok(value, strict=strict):
        report.error("E-value", f"{'.'.join(path)} must be {what}", mark)


def _controllers(lib: Library, rl: ResolvedLibrary, report: Report) -> None:
    """Controller files: stiffnesses symmetric and positive (semi-)definite, the elbow target
    one of the robot's, the platform's y_min below y_max."""
    for _name, doc in sorted(lib.valid("controller").items()):
        _check_stiffness(doc, ("impedance", "stiffness"), 6, True, report)
        _check_stiffness(doc, ("null_space", "stiffness"), 3, False, report)
        target = _mapping(doc.data.get("null_space")).get("elbow_target")
        if isinstance(target, str) and target not in rl.robot.elbow_targets:
            report.error(
                "E-reference",
                f"unknown elbow target '{target}'",
                doc.mark(("null_space", "elbow_target")),
                did_you_mean(target, rl.robot.elbow_targets),
            )
        platform = _mapping(doc.data.get("platform"))
        lo, hi = platform.get("y_min"), platform.get("y_max")
        if isinstance(lo, int | float) and isinstance(hi, int | float) and lo >= hi:
            report.error("E-value", "platform: y_min must be below y_max", doc.mark(("platform",)))


_BOUNDS: dict[str, tuple[Callable[[float, float], bool], str]] = {
    "minimum": (lambda v, b: v >= b, "at least"),
    "exclusiveMinimum": (lambda v, b: v > b, "above"),
    "maximum": (lambda v, b: v <= b, "at most"),
    "exclusiveMaximum": (lambda v, b: v < b, "below"),
}
"""JSON Schema's numeric bounds: the test, and how a message says it."""


def _boundary_files(lib: Library, rl: ResolvedLibrary, report: Report) -> None:
    """Workspace boundary files: every length converts; no shape is degenerate (a radius not
    above zero, a plane's zero normal, a cylinder or capsule whose ends coincide); every point
    is a frame of the robot file; no zone is named like a body segment; every gate opens at
    least one zone, and only zones or segments that exist."""
    frames = rl.robot.frames if rl.robot is not None else frozenset()
    for _name, doc in sorted(lib.valid("boundaries").items()):
        reader = ValueReader(doc, report)
        data = doc.data
        segments = _mapping(_mapping(data.get("person")).get("segments"))
        zones = _mapping(data.get("zones"))

        def known(
            path: tuple[str | int, ...], names: list[Any], keyed: bool = False, doc: Document = doc
        ) -> None:
            for i, point in enumerate(names):
                if frames and point not in frames:
                    report.error(
                        "E-frame",
                        f"'{point}' is not a frame of the robot file",
                        doc.mark((*path, point), key=True) if keyed else doc.mark((*path, i)),
                        did_you_mean(str(point), frames),
                    )

        written = data.get("points")
        if isinstance(written, dict):
            known(("points",), list(written), keyed=True)
            for point in written:
                reader.positive(("points", point), "length", allow_zero=True)
        elif written:
            known(("points",), list(written))
        if "margin" in data:
            reader.positive(("margin",), "length", allow_zero=True)
        shapes: list[tuple[tuple[str, ...], str, Any]] = [
            (("person", "segments", n), n, z) for n, z in segments.items()
        ]
        shapes += [(("zones", n), n, z) for n, z in zones.items()]
        for where, zname, zone in shapes:
            if where[0] == "zones" and zname in segments:
                report.error(
                    "E-duplicate",
                    f"zone '{zname}' has the name of a body segment",
                    doc.mark(where, key=True),
                    "segments are zones already; give this one another name",
                )
            known((*where, "points"), list(_mapping(zone).get("points") or []))
            for shape, spec in _mapping(zone).items():
                if shape not in ("sphere", "capsule", "cylinder", "plane"):
                    continue
                points = {
                    key: reader.quantities((*where, shape, key), "length")
                    for key in ("centre", "from", "to", "point")
                    if key in spec
                }
                if "radius" in spec:
                    reader.positive((*where, shape, "radius"), "length")
                if shape == "plane" and not any(float(v) != 0.0 for v in spec["normal"]):
                    report.error(
                        "E-value",
                        f"zone '{zname}': a plane's normal must not be zero",
                        doc.mark((*where, shape, "normal")),
                        "give the direction pointing out of the forbidden side",
                    )
                if shape in ("cylinder", "capsule"):
                    ends = points.get("from"), points.get("to")
                    if None not in ends and ends[0] == ends[1]:
                        report.error(
                            "E-value",
                            f"zone '{zname}': a {shape}'s two ends are the same point",
                            doc.mark((*where, shape, "to")),
                            "'to' is the centre of the other end face"
                            if shape == "cylinder"
                            else "'to' is the other end of its axis (a ball is a sphere)",
                        )
            if "stiffness" in _mapping(zone):
                reader.positive((*where, "stiffness"), "stiffness")
        for gname, gate in _mapping(data.get("gates")).items():
            opens = _mapping(gate).get("opens") or []
            if not opens:
                report.error(
                    "E-value",
                    f"gate '{gname}' opens no zone",
                    doc.mark(("gates", gname, "opens")),
                    "list the zones it opens",
                )
            for i, zname in enumerate(opens):
                if zname not in zones and zname not in segments:
                    report.error(
                        "E-reference",
                        f"gate '{gname}' opens '{zname}', which is not a zone or body segment",
                        doc.mark(("gates", gname, "opens", i)),
                        did_you_mean(str(zname), [*segments, *zones]),
                    )


def _perceptions(lib: Library, rl: ResolvedLibrary, report: Report) -> None:
    """Perception files: every quantity written with a unit converts and keeps the bounds its
    schema gives plain numbers (the schema's bounds are the only ones); ``match_distance`` is
    not below ``min_distance``."""
    from sctkit.dsl.schema import schema_of

    schema = schema_of("perception")["properties"]
    for _name, doc in sorted(lib.valid("perception").items()):
        si: dict[tuple[str, str], float] = {}
        for block, spec in schema.items():
            values = doc.data.get(block)
            if not isinstance(values, dict) or "properties" not in spec:
                continue
            for key, value in values.items():
                prop = spec["properties"].get(key, {})
                kind = prop.get("$ref", "").rpartition("/")[2]
                if kind not in UNITS:
                    continue
                mark = doc.mark((block, key))
                q = parse_quantity(value, kind)
                if q.value is None:
                    report.error(q.code, f"{block}.{key}: {q.error}", mark, q.hint)
                    continue
                si[block, key] = q.value
                for bound, (ok, words) in _BOUNDS.items():
                    if bound in prop and not ok(q.value, prop[bound]):
                        report.error(
                            "E-value",
                            f"{block}.{key} is {q.value:g}, must be {words} {prop[bound]:g}",
                            mark,
                        )
        lo, hi = si.get(("anchoring", "min_distance")), si.get(("anchoring", "match_distance"))
        if lo is not None and hi is not None and hi < lo:
            report.error(
                "E-value",
                f"anchoring: match_distance {hi:g} m is below min_distance {lo:g} m",
                doc.mark(("anchoring", "match_distance")),
                "a detection nearer than min_distance to an anchor must be able to match it",
            )


def check_library(
    lib: Library, report: Report, *, memo: TemplateMemo | None = None
) -> ResolvedLibrary:
    """Resolve inheritance and check every cross-file reference; problems go to ``report``.

    ``memo``: a :class:`~sctkit.dsl.templates.TemplateMemo` kept between checks of the same
    library (the editor's), so that unchanged templates are not checked again.
    """
    from sctkit.dsl.templates import check_templates

    rl = ResolvedLibrary(library=lib)
    rl.parents = _class_graph(lib, report, rl.broken)
    rl.templates = dict(sorted(lib.valid("template").items()))
    rl.worlds = dict(sorted(lib.valid("world").items()))
    _vocabulary(lib, rl, report)
    _reserved_names(lib, report)
    _robot(lib, rl, report)
    valid_classes = lib.valid("class")
    for cname in sorted(rl.parents):
        chain = _chain(lib, rl.parents, cname)
        if cname not in rl.broken:
            resolved, problems = resolve(chain)
            report.extend(problems)
            rl.classes[cname] = resolved
    for oname, odoc in sorted(lib.valid("object").items()):
        cls = odoc.data["class"]
        if cls not in rl.parents:
            report.error(
                "E-class",
                f"object '{oname}' has unknown class '{cls}'",
                odoc.mark(("class",)),
                did_you_mean(cls, rl.parents),
            )
            continue
        if cls not in rl.classes:
            continue  # its class or an ancestor is invalid: reported there
        chain = [*_chain(lib, rl.parents, cls), odoc]
        resolved, problems = resolve(chain)
        report.extend(problems)
        rl.objects[oname] = resolved
    for cname, cdoc in sorted(valid_classes.items()):
        if cname in rl.classes:
            _check_odb_entry(rl, cdoc, rl.classes[cname], report)
    for oname, odoc in sorted(lib.valid("object").items()):
        if oname in rl.objects:
            _check_odb_entry(rl, odoc, rl.objects[oname], report)
    _applies(rl, report)
    _worlds(rl, report)
    _scenarios(rl, report)
    _controllers(lib, rl, report)
    _perceptions(lib, rl, report)
    _boundary_files(lib, rl, report)
    check_templates(rl, report, memo)
    return rl
