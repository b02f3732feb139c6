"""Write PDDL domains and problems from plain specs, and plan with them.

This module is the PDDL back end of ``sct compile``. It takes plain data (the dataclasses
below, built by the caller from templates, the object database and a world), builds a
:mod:`unified_planning` problem, writes it with :class:`unified_planning.io.PDDLWriter`, and
plans with pyperplan through unified-planning. It imports nothing else from sctkit, and it
imports unified-planning only inside the functions that need it, so importing this module is
cheap.

Names in the PDDL text:

* A class ``_mug`` becomes the PDDL type ``mug`` (the leading underscore, illegal in PDDL, is
  stripped; see :func:`pddl_type_name` and its inverse :func:`class_from_pddl_type`). A class
  whose stripped name is a reserved PDDL word gets the prefix ``sct-``: the root class
  ``_object`` becomes ``sct-object``, a type under PDDL's built-in ``object``. sctkit names
  never contain ``-``, so the mapping is one-to-one.
* Objects, predicates and actions keep their names; a parameter ``hand`` becomes ``?hand``.
  The writer's own renaming is switched off (it would turn ``_mug`` into ``x__mug`` and the
  parameter ``object`` of a second type into ``?object_0``, ``?object_1``, ...): every name
  is checked here instead. An object may share its name with a type (``table - table``):
  PDDL keeps the two apart.
* The domain is called ``DomainSpec.name`` and the problem ``ProblemSpec.name`` (the writer
  alone would write ``edan-domain`` and ``edan-problem``).

The text depends only on the spec: classes, objects and initial facts are sorted, while
predicates, actions, parameters, literals and goals keep the order they are given in. The
writer writes no header comment, date or version.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any, NamedTuple

if TYPE_CHECKING:
    from unified_planning.model import Problem

from sctkit.pddl_words import RESERVED

__all__ = [
    "ActionSpec",
    "DomainSpec",
    "Literal",
    "PlanResult",
    "PlanningError",
    "ProblemSpec",
    "build_problem",
    "class_from_pddl_type",
    "pddl_type_name",
    "solve",
    "solve_pddl",
    "write_domain",
    "write_problem",
]

#: Prefix of a PDDL type whose class name, without its underscore, is a reserved word.
RESERVED_TYPE_PREFIX = "sct-"

_RESERVED = RESERVED
_NAME = re.compile(r"[a-z][a-z0-9_]*")
_CLASS = re.compile(r"_[a-z][a-z0-9_]*")


class PlanningError(Exception):
    """No plan reaches the goal (or the planner failed)."""


@dataclass(frozen=True)
class Literal:
    """A possibly negated atom, ``grasped object hand`` or ``not free hand``.

    Attributes:
        predicate: The predicate name.
        args: Parameter names (in actions) or object names (in problems).
        positive: False for a negated atom.
    """

    predicate: str
    args: tuple[str, ...]
    positive: bool = True


@dataclass(frozen=True)
class ActionSpec:
    """One template as a PDDL action.

    Attributes:
        name: The template name, e.g. ``"pick"``.
        parameters: ``(parameter name, class name)`` pairs, e.g.
            ``(("object", "_graspable"), ("hand", "_hand"))``.
        precondition: Literals over the parameter names.
        effect: Literals over the parameter names.
    """

    name: str
    parameters: tuple[tuple[str, str], ...]
    precondition: tuple[Literal, ...]
    effect: tuple[Literal, ...]


@dataclass(frozen=True)
class DomainSpec:
    """A planning domain: the class hierarchy, the vocabulary and the templates.

    Attributes:
        name: The domain name, e.g. ``"edan"``.
        classes: ``(class, parent)`` pairs in any order; the parent of a root is None.
        predicates: ``(name, ((parameter, class), ...))`` pairs.
        actions: One action per template.
    """

    name: str
    classes: tuple[tuple[str, str | None], ...]
    predicates: tuple[tuple[str, tuple[tuple[str, str], ...]], ...]
    actions: tuple[ActionSpec, ...]


@dataclass(frozen=True)
class ProblemSpec:
    """A planning problem in a domain.

    Attributes:
        name: The problem name, e.g. ``"kitchen"``.
        objects: ``(object name, class name)`` pairs.
        init: Ground positive literals; every other atom is false (closed world).
        goal: Ground literals, positive or negative.
    """

    name: str
    objects: tuple[tuple[str, str], ...]
    init: tuple[Literal, ...]
    goal: tuple[Literal, ...]


class PlanResult(NamedTuple):
    """A plan and whether it is valid for the original problem.

    Attributes:
        actions: ``(action name, (object, ...))`` in execution order.
        valid: Whether unified-planning's plan validator accepts the plan.
    """

    actions: tuple[tuple[str, tuple[str, ...]], ...]
    valid: bool


# --- names ----------------------------------------------------------------------------------


def pddl_type_name(cls: str) -> str:
    """Return the PDDL type of a class.

    Args:
        cls: A class name, ``_`` and then a lowercase name (``_mug``).

    Returns:
        The name without the underscore (``mug``), or with the prefix ``sct-`` if that is a
        reserved PDDL word (``_object`` → ``sct-object``).

    Raises:
        ValueError: If ``cls`` is not a class name.
    """
    if not _CLASS.fullmatch(cls):
        raise ValueError(f"not a class name: {cls!r} (expected '_' and [a-z][a-z0-9_]*)")
    name = cls[1:]
    return RESERVED_TYPE_PREFIX + name if name in _RESERVED else name


def class_from_pddl_type(name: str) -> str:
    """Return the class of a PDDL type written by :func:`pddl_type_name` (its inverse).

    Args:
        name: A PDDL type name (``mug``, ``sct-object``).

    Returns:
        The class name (``_mug``, ``_object``).

    Raises:
        ValueError: If no class maps to ``name``.
    """
    base = name.removeprefix(RESERVED_TYPE_PREFIX)
    if _NAME.fullmatch(base) and (base in _RESERVED) == (base != name):
        return "_" + base
    raise ValueError(f"not a PDDL type written by sctkit: {name!r}")


def _check_name(kind: str, name: str, *, reserved_ok: bool = False) -> None:
    """Raise ValueError unless ``name`` can be written to PDDL as it is."""
    if not _NAME.fullmatch(name):
        raise ValueError(f"{kind} name {name!r} is not a PDDL name ([a-z][a-z0-9_]*)")
    if not reserved_ok and name in _RESERVED:
        raise ValueError(f"{kind} name {name!r} is a reserved PDDL word")


def _choices(names: Iterable[str]) -> str:
    return ", ".join(sorted(names)) or "(none)"


def _format_literal(literal: Literal) -> str:
    atom = " ".join((literal.predicate, *literal.args))
    return atom if literal.positive else f"not {atom}"


def _format_goal(goal: Iterable[Literal]) -> str:
    return ", ".join(_format_literal(g) for g in goal) or "(empty)"


# --- checks ---------------------------------------------------------------------------------


class _Checked:
    """The lookups of a checked domain."""

    def __init__(self, domain: DomainSpec) -> None:
        _check_name("domain", domain.name)
        self.parents: dict[str, str | None] = {}
        for cls, parent in domain.classes:
            pddl_type_name(cls)
            if cls in self.parents:
                raise ValueError(f"class {cls!r} is defined twice")
            self.parents[cls] = parent
        for cls, parent in domain.classes:
            if parent is not None and parent not in self.parents:
                raise ValueError(
                    f"unknown parent class {parent!r} of {cls!r}; "
                    f"known classes: {_choices(self.parents)}"
                )
        for cls in self.parents:
            self.ancestors(cls)  # rejects cycles
        self.predicates: dict[str, tuple[str, ...]] = {}
        for name, params in domain.predicates:
            _check_name("predicate", name)
            if name in self.predicates:
                raise ValueError(f"predicate {name!r} is defined twice")
            self._check_parameters(f"predicate {name!r}", params)
            self.predicates[name] = tuple(cls for _, cls in params)
        actions: set[str] = set()
        for action in domain.actions:
            _check_name("action", action.name)
            if action.name in actions or action.name in self.predicates:
                raise ValueError(f"action name {action.name!r} is used twice")
            actions.add(action.name)
            self._check_parameters(f"action {action.name!r}", action.parameters)
            bound = dict(action.parameters)
            for literal in (*action.precondition, *action.effect):
                self.check_literal(literal, bound, f"action {action.name!r}", "parameter")

    def ancestors(self, cls: str) -> list[str]:
        """Return ``cls`` and its ancestors, nearest first."""
        chain = [cls]
        parent = self.parents[cls]
        while parent is not None:
            if parent in chain:
                raise ValueError(f"class {cls!r} is its own ancestor")
            chain.append(parent)
            parent = self.parents[parent]
        return chain

    def check_class(self, cls: str, where: str) -> None:
        """Raise ValueError if ``cls`` is not a class of the domain."""
        if cls not in self.parents:
            raise ValueError(
                f"unknown class {cls!r} in {where}; known classes: {_choices(self.parents)}"
            )

    def _check_parameters(self, where: str, params: tuple[tuple[str, str], ...]) -> None:
        seen: set[str] = set()
        for name, cls in params:
            _check_name(f"parameter of {where}:", name, reserved_ok=True)
            if name in seen:
                raise ValueError(f"parameter {name!r} of {where} is defined twice")
            seen.add(name)
            self.check_class(cls, where)

    def check_literal(
        self, literal: Literal, bound: Mapping[str, str], where: str, kind: str
    ) -> None:
        """Raise ValueError unless ``literal`` fits the vocabulary, over names in ``bound``."""
        text = _format_literal(literal)
        signature = self.predicates.get(literal.predicate)
        if signature is None:
            raise ValueError(
                f"unknown predicate {literal.predicate!r} in {text!r} of {where}; "
                f"known predicates: {_choices(self.predicates)}"
            )
        if len(literal.args) != len(signature):
            raise ValueError(
                f"predicate {literal.predicate!r} takes {len(signature)} arguments, "
                f"got {len(literal.args)} in {text!r} of {where}"
            )
        for arg, expected in zip(literal.args, signature, strict=True):
            if arg not in bound:
                raise ValueError(
                    f"unknown {kind} {arg!r} in {text!r} of {where}; known: {_choices(bound)}"
                )
            if expected not in self.ancestors(bound[arg]):
                raise ValueError(
                    f"{kind} {arg!r} of class {bound[arg]!r} does not derive from "
                    f"{expected!r} in {text!r} of {where}"
                )

    def class_order(self) -> list[str]:
        """Return the classes parents first, each generation sorted by name."""
        return sorted(self.parents, key=lambda cls: (len(self.ancestors(cls)), cls))


# --- unified-planning -----------------------------------------------------------------------


def _environment() -> Any:
    """Return unified-planning's global environment, with its credits banner switched off."""
    from unified_planning.shortcuts import get_environment

    env = get_environment()
    env.credits_stream = None
    return env


@contextmanager
def _shared_names_allowed(env: Any) -> Iterator[None]:
    """Let an object share its name with a type (``table - table``), silently.

    PDDL keeps types and objects apart, but unified-planning raises (``error_used_name``) or,
    with that flag off, warns when a problem holds both. Only a problem read back from PDDL
    has such pairs: :func:`build_problem` names its types after the classes (``_table``).
    The flag belongs to the environment, so this is not thread-safe.
    """
    before = env.error_used_name
    env.error_used_name = False
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=r".*already (defined|used)")
            yield
    finally:
        env.error_used_name = before


def build_problem(domain: DomainSpec, problem: ProblemSpec | None = None) -> Problem:
    """Build the unified-planning problem of a domain (and of a problem in it).

    The user types are named after the classes (``_mug``); :func:`write_domain` and
    :func:`write_problem` write them as PDDL types (``mug``). Every fluent is false unless the
    problem's ``init`` makes it true.

    Args:
        domain: The domain.
        problem: The objects, initial state and goal; without it, the problem has none.

    Returns:
        The problem, named after ``problem`` (or after the domain without one), in
        unified-planning's global environment.

    Raises:
        ValueError: If a spec names an unknown class, predicate, parameter or object, gives
            a predicate the wrong number of arguments, or uses a name PDDL cannot hold.
    """
    from unified_planning.model import Fluent, InstantaneousAction, Object, Parameter
    from unified_planning.model import Problem as UPProblem

    checked = _Checked(domain)
    if problem is not None:
        _check_name("problem", problem.name)
    env = _environment()
    em = env.expression_manager
    tm = env.type_manager

    result = UPProblem(domain.name if problem is None else problem.name, env)
    types: dict[str, Any] = {}
    for cls in checked.class_order():
        parent = checked.parents[cls]
        types[cls] = tm.UserType(cls, None if parent is None else types[parent])
        # No public call declares a type that no fluent, action or object uses yet.
        result._add_user_type(types[cls])

    fluents: dict[str, Any] = {}
    for name, params in domain.predicates:
        signature = [Parameter(p, types[cls], env) for p, cls in params]
        fluents[name] = Fluent(name, tm.BoolType(), signature, env)
        result.add_fluent(fluents[name], default_initial_value=False)

    for spec in domain.actions:
        action = InstantaneousAction(spec.name, {p: types[cls] for p, cls in spec.parameters}, env)
        for literal in spec.precondition:
            atom = fluents[literal.predicate](*(action.parameter(a) for a in literal.args))
            action.add_precondition(atom if literal.positive else em.Not(atom))
        for literal in spec.effect:
            atom = fluents[literal.predicate](*(action.parameter(a) for a in literal.args))
            action.add_effect(atom, literal.positive)
        result.add_action(action)

    if problem is None:
        return result

    classes: dict[str, str] = {}
    for name, cls in problem.objects:
        _check_name("object", name)
        checked.check_class(cls, f"object {name!r}")
        if classes.setdefault(name, cls) != cls:
            raise ValueError(f"object {name!r} is given two classes: {classes[name]}, {cls}")
        if name in fluents or any(name == a.name for a in domain.actions):
            raise ValueError(f"object name {name!r} is also a predicate or action name")
    objects = {name: Object(name, types[cls], env) for name, cls in sorted(classes.items())}
    result.add_objects(objects.values())

    def ground(literal: Literal, where: str) -> Any:
        checked.check_literal(literal, classes, where, "object")
        return fluents[literal.predicate](*(objects[a] for a in literal.args))

    where = f"problem {problem.name!r}"
    for literal in sorted(set(problem.init), key=lambda lit: (lit.predicate, lit.args)):
        if not literal.positive:
            raise ValueError(
                f"initial fact {_format_literal(literal)!r} of {where} is negative; "
                "the initial state lists true facts only"
            )
        result.set_initial_value(ground(literal, f"the initial state of {where}"), True)
    for literal in problem.goal:
        atom = ground(literal, f"the goal of {where}")
        result.add_goal(atom if literal.positive else em.Not(atom))
    return result


@cache
def _writer_class() -> type[Any]:
    """Return a PDDLWriter that writes names as they are (they are checked beforehand)."""
    from unified_planning.io import PDDLWriter
    from unified_planning.model import Parameter, Type

    class SctkitPDDLWriter(PDDLWriter):  # type: ignore[misc]
        """PDDLWriter without its renaming; user types become :func:`pddl_type_name`."""

        def _get_mangled_name(self, item: Any) -> str:
            # PDDLWriter names every type, fluent, action, parameter and object through this
            # (private) method; its own version makes names unique across all of them.
            name = self.otn_renamings.get(item)
            if name is None:
                if isinstance(item, Type):
                    name = pddl_type_name(item.name)
                elif isinstance(item, Parameter):
                    name = f"?{item.name}"
                else:
                    name = str(item.name)
                self.otn_renamings[item] = name
                self.nto_renamings.setdefault(name, item)
            return str(name)

    return SctkitPDDLWriter


def _clean(text: str) -> str:
    """Drop the trailing spaces the writer leaves on some lines."""
    return "".join(line.rstrip() + "\n" for line in text.splitlines())


def _replace_header(text: str, old: str, new: str) -> str:
    if old not in text:
        raise RuntimeError(f"unexpected PDDLWriter output: no {old!r} in:\n{text}")
    return text.replace(old, new, 1)


def write_domain(domain: DomainSpec) -> str:
    """Write the PDDL domain.

    Args:
        domain: The domain.

    Returns:
        The PDDL text, identical for identical specs.

    Raises:
        ValueError: If the spec is inconsistent (see :func:`build_problem`).
    """
    writer = _writer_class()(build_problem(domain))
    text = writer.get_domain()
    return _clean(
        _replace_header(text, f"(domain {domain.name}-domain)", f"(domain {domain.name})")
    )


def write_problem(domain: DomainSpec, problem: ProblemSpec) -> str:
    """Write the PDDL problem (its ``:domain`` is ``domain.name``).

    Args:
        domain: The domain.
        problem: The problem.

    Returns:
        The PDDL text, identical for identical specs.

    Raises:
        ValueError: If a spec is inconsistent (see :func:`build_problem`).
    """
    writer = _writer_class()(build_problem(domain, problem))
    text = writer.get_problem()
    text = _replace_header(
        text,
        f"(define (problem {problem.name}-problem)\n (:domain {problem.name}-domain)",
        f"(define (problem {problem.name})\n (:domain {domain.name})",
    )
    return _clean(text)


def _format_up_goal(problem: Any) -> str:
    def fmt(node: Any) -> str:
        if node.is_fluent_exp():
            return " ".join((node.fluent().name, *(str(a) for a in node.args)))
        if node.is_not():
            return f"not {fmt(node.arg(0))}"
        if node.is_and():
            return ", ".join(fmt(a) for a in node.args)
        return str(node)

    return ", ".join(fmt(goal) for goal in problem.goals) or "(empty)"


def _solve_up(problem: Any, goal: str) -> PlanResult:
    """Plan with pyperplan on ``problem`` without negative conditions, and validate."""
    from unified_planning.engines import (
        CompilationKind,
        PlanGenerationResultStatus,
        ValidationResultStatus,
    )

    env = _environment()
    kind = CompilationKind.NEGATIVE_CONDITIONS_REMOVING
    with _shared_names_allowed(env):
        with env.factory.Compiler(problem_kind=problem.kind, compilation_kind=kind) as compiler:
            compiled = compiler.compile(problem, kind)
        with env.factory.OneshotPlanner(name="pyperplan") as planner:
            generated = planner.solve(compiled.problem)
        solved = (
            PlanGenerationResultStatus.SOLVED_SATISFICING,
            PlanGenerationResultStatus.SOLVED_OPTIMALLY,
        )
        if generated.status not in solved or generated.plan is None:
            # up-pyperplan 1.1 reports every failed search as UNSOLVABLE_INCOMPLETELY.
            raise PlanningError(
                f"no plan reaches the goal {goal} of problem {problem.name!r} "
                f"(pyperplan status: {generated.status.name})"
            )
        plan = generated.plan.replace_action_instances(compiled.map_back_action_instance)
        with env.factory.PlanValidator(problem_kind=problem.kind, plan_kind=plan.kind) as validator:
            validation = validator.validate(problem, plan)
    actions = tuple(
        (ai.action.name, tuple(str(p.object().name) for p in ai.actual_parameters))
        for ai in plan.actions
    )
    return PlanResult(actions, validation.status == ValidationResultStatus.VALID)


def solve(domain: DomainSpec, problem: ProblemSpec) -> PlanResult:
    """Find a plan for a problem with pyperplan, and validate it.

    Negative conditions are compiled away first (pyperplan has none); the plan is mapped
    back to the original problem and validated on it.

    Args:
        domain: The domain.
        problem: The problem.

    Returns:
        The plan, with object names of the problem.

    Raises:
        PlanningError: If no plan reaches the goal.
        ValueError: If a spec is inconsistent (see :func:`build_problem`).
    """
    return _solve_up(build_problem(domain, problem), _format_goal(problem.goal))


def solve_pddl(domain_text: str, problem_text: str) -> PlanResult:
    """Read a PDDL domain and problem back with PDDLReader, plan and validate.

    Args:
        domain_text: The PDDL domain, e.g. from :func:`write_domain`.
        problem_text: The PDDL problem, e.g. from :func:`write_problem`.

    Returns:
        The plan, with the (lowercase) names of the PDDL text.

    Raises:
        PlanningError: If no plan reaches the goal.
    """
    from unified_planning.io import PDDLReader

    env = _environment()
    with _shared_names_allowed(env):
        problem = PDDLReader(env).parse_problem_string(domain_text, problem_text)
    return _solve_up(problem, _format_up_goal(problem))
