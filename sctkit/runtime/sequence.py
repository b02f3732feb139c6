"""Whether a sequence of tasks can run: each task's PDDL precondition when its turn comes.

Used by ``sct run`` (before the simulation) and by ``sct validate`` for scenario files (a
scenario whose task cannot start is an error at its line). No MuJoCo here: the world state
and the compiled library only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from sctkit.dsl.diagnostics import Diagnostic
from sctkit.dsl.semantics import ResolvedLibrary
from sctkit.dsl.yaml_loader import Document
from sctkit.errors import UsageError
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.staging import holding_hand, put_in_hand, task_bindings
from sctkit.runtime.world_state import WorldState, format_fact

__all__ = ["first_unmet", "scenario_arguments", "scenario_diagnostics"]


def first_unmet(
    lib: RuntimeLibrary,
    world: WorldState,
    tasks: Sequence[tuple[str, str]],
    all_bindings: Sequence[Mapping[str, str]],
) -> tuple[int, str] | None:
    """The first task whose PDDL precondition does not hold when its turn comes, every task
    before it having succeeded (its effects applied to a copy of the world state; a task that
    needs its object in the hand starts with it there, as ``sct run`` does), and why; None
    when every task can start. ``tasks``: ``(template, object)`` each."""
    w = world.copy()
    for i, ((template, obj), bindings) in enumerate(zip(tasks, all_bindings, strict=True)):
        action = lib.templates[template]
        hand = holding_hand(lib, template)
        if hand is not None and not w.holds("grasped", obj, bindings[hand]):
            put_in_hand(lib, w, obj, bindings[hand])
        unmet: list[str] = []
        makers: set[str] = set()
        for lit in action.precondition:
            args = tuple(bindings[a] for a in lit.args)
            if w.holds(lit.predicate, *args) != lit.positive:
                unmet.append(format_fact((lit.predicate, *args), not lit.positive))
                makers.update(_makers(lib, w, lit.predicate, lit.positive, args))
        if unmet:
            after = "after the tasks before it" if i else "in this world"
            hint = (
                f"run {' or '.join(sorted(makers))} before it"
                if makers
                else "the world file sets the facts the world starts with"
            )
            return i, f"{template}({obj}) cannot start {after}: {'; '.join(unmet)}; {hint}"
        for lit in action.effect:
            w.apply(lit, bindings)
    return None


def _makers(
    lib: RuntimeLibrary, world: WorldState, predicate: str, positive: bool, args: tuple[str, ...]
) -> list[str]:
    """The templates whose effect makes ``predicate args`` true (false: ``positive`` False)
    for these instances: their parameters' classes are the instances' classes or above."""
    out = []
    for name, action in lib.templates.items():
        classes = dict(action.parameters)
        for e in action.effect:
            if (e.predicate, e.positive, len(e.args)) == (predicate, positive, len(args)) and all(
                world.object(inst).derives_from(classes[a])
                for a, inst in zip(e.args, args, strict=True)
            ):
                out.append(name)
                break
    return out


def scenario_arguments(task: Mapping[str, str]) -> dict[str, str]:
    """A scenario task's arguments (its keys other than task, object and doc)."""
    return {k: v for k, v in task.items() if k not in ("task", "object", "doc")}


def scenario_diagnostics(resolved: ResolvedLibrary, docs: Sequence[Document]) -> list[Diagnostic]:
    """For each scenario document (its names checked already), the first task that cannot
    start after the ones before it, at its line (E-precondition)."""
    lib = RuntimeLibrary.from_resolved(resolved)
    out = []
    for doc in docs:
        try:
            world = WorldState.from_world(lib, str(doc.data["world"]))
            tasks = [(str(t["task"]), str(t["object"])) for t in doc.data["tasks"]]
            bindings = [
                task_bindings(lib, world, template, obj, scenario_arguments(t))
                for (template, obj), t in zip(tasks, doc.data["tasks"], strict=True)
            ]
        except UsageError:
            continue  # a name that does not fit is reported by the semantic checks
        unmet = first_unmet(lib, world, tasks, bindings)
        if unmet is not None:
            i, why = unmet
            out.append(Diagnostic("E-precondition", why, doc.mark(("tasks", i))))
    return out
