"""Class inheritance of the object database, resolved by one pure function.

The rules, in one place (``docs/dsl.md`` repeats this table for authors):

Lookup order: the object itself, then its class, then that class's parents up to the root
(single inheritance, so this chain is the whole linearisation).

============  ==========================================================================
field         rule
============  ==========================================================================
attributes    merged by key; a subclass may replace a value but not change its type
              (number, string, boolean, list)
frames        merged by key; a frame is replaced whole
grasps        merged by key; a grasp is replaced whole
geometry      replaced whole
joint         replaced whole; its ``type`` must not change once set
state         merged by key
tasks         extended: inherited tasks first, in order; a subclass can only add
doc, names    not inherited
============  ==========================================================================

Every resolved value keeps where it was written (:class:`Sourced`), so ``sct show`` can print
the provenance of each field and later errors can point at the line that set it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from sctkit.dsl.diagnostics import Diagnostic, Mark
from sctkit.dsl.yaml_loader import Document

T = TypeVar("T")

MERGED = ("attributes", "frames", "grasps", "state")
"""Fields merged key by key."""
REPLACED = ("geometry", "joint")
"""Fields replaced whole."""
EXTENDED = ("tasks",)
"""Fields a subclass can only add to."""


@dataclass(frozen=True, slots=True)
class Sourced(Generic[T]):
    """A resolved value and where it was written."""

    value: T
    """The value as written (units not yet converted)."""
    mark: Mark
    """Position of the value in its file."""
    owner: str
    """The class or object that defined it."""


@dataclass(frozen=True)
class ResolvedObject:
    """A class or object with everything it inherits, each field with its provenance."""

    name: str
    """The object's (or class's) name."""
    is_class: bool
    """True for an abstract class, False for a concrete object."""
    lineage: tuple[str, ...]
    """Its class and the class's ancestors, most specific first (for a class: itself first)."""
    attributes: Mapping[str, Sourced[Any]]
    frames: Mapping[str, Sourced[Mapping[str, Any]]]
    grasps: Mapping[str, Sourced[Mapping[str, Any]]]
    state: Mapping[str, Sourced[bool]]
    tasks: tuple[Sourced[str], ...]
    geometry: Sourced[Mapping[str, Any]] | None
    joint: Sourced[Mapping[str, Any]] | None
    mark: Mark
    """Where the object (or class) is defined."""

    @property
    def cls(self) -> str:
        """The most specific class: for an object its class, for a class itself."""
        return self.lineage[0]

    def derives_from(self, cls: str) -> bool:
        """Whether this object's class is ``cls`` or a subclass of it."""
        return cls in self.lineage

    @property
    def task_names(self) -> tuple[str, ...]:
        return tuple(t.value for t in self.tasks)


def _category(value: object) -> str:
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int | float):
        return "number"
    if isinstance(value, list):
        return "list"
    return "string"


def resolve(chain: Sequence[Document]) -> tuple[ResolvedObject, list[Diagnostic]]:
    """Apply the inheritance rules along ``chain``, from the root class to the most specific.

    Args:
        chain: The root class's document first, the object's (or class's) own document last.

    Returns:
        The resolved object, and the problems found (breaches of the overriding rules), each at
        the line of the subclass that breaks the rule.
    """
    problems: list[Diagnostic] = []
    leaf = chain[-1]
    merged: dict[str, dict[str, Sourced[Any]]] = {f: {} for f in MERGED}
    replaced: dict[str, Sourced[Any] | None] = {f: None for f in REPLACED}
    tasks: list[Sourced[str]] = []
    for doc in chain:
        data = doc.data
        owner = data.get("object") or data.get("class")
        for fld in MERGED:
            for key, value in (data.get(fld) or {}).items():
                mark = doc.mark((fld, key))
                old = merged[fld].get(key)
                if fld == "attributes" and old is not None:
                    was, now = _category(old.value), _category(value)
                    if was != now:
                        problems.append(
                            Diagnostic(
                                "E-override",
                                f"attribute '{key}' is a {was} in {old.owner} and cannot become "
                                f"a {now} in {owner}",
                                mark,
                                f"inherited from {old.mark}",
                            )
                        )
                        continue
                merged[fld][key] = Sourced(value, mark, owner)
        for fld in REPLACED:
            if fld in data:
                value = data[fld]
                old = replaced[fld]
                if (
                    fld == "joint"
                    and old is not None
                    and old.value.get("type") != value.get("type")
                ):
                    problems.append(
                        Diagnostic(
                            "E-override",
                            f"joint type '{old.value.get('type')}' of {old.owner} cannot become "
                            f"'{value.get('type')}' in {owner}",
                            doc.mark(("joint", "type")),
                            f"set at {old.mark}",
                        )
                    )
                    continue
                replaced[fld] = Sourced(value, doc.mark((fld,)), owner)
        for i, task in enumerate(data.get("tasks") or []):
            if task not in {t.value for t in tasks}:
                tasks.append(Sourced(task, doc.mark(("tasks", i)), owner))
    kind = leaf.kind or "object"
    is_class = kind == "class"
    classes = [d.data["class"] for d in chain if d.kind == "class"]
    resolved = ResolvedObject(
        name=leaf.data[kind],
        is_class=is_class,
        lineage=tuple(reversed(classes)),
        attributes=merged["attributes"],
        frames=merged["frames"],
        grasps=merged["grasps"],
        state=merged["state"],
        tasks=tuple(tasks),
        geometry=replaced["geometry"],
        joint=replaced["joint"],
        mark=leaf.mark((kind,)),
    )
    return resolved, problems
