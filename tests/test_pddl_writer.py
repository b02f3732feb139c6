"""Tests of the PDDL back end (sctkit.compile.pddl) on a small kitchen domain built here."""

from __future__ import annotations

import dataclasses
import os
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest

from sctkit.compile.pddl import (
    ActionSpec,
    DomainSpec,
    Literal,
    PlanningError,
    ProblemSpec,
    build_problem,
    class_from_pddl_type,
    pddl_type_name,
    solve,
    solve_pddl,
    write_domain,
    write_problem,
)

REPO = Path(__file__).resolve().parents[1]


def lit(text: str) -> Literal:
    """Parse a DSL literal, ``grasped object hand`` or ``not free hand``."""
    words = text.split()
    if words[0] == "not":
        return Literal(words[1], tuple(words[2:]), positive=False)
    return Literal(words[0], tuple(words[1:]))


def lits(*texts: str) -> tuple[Literal, ...]:
    return tuple(lit(t) for t in texts)


CLASSES: tuple[tuple[str, str | None], ...] = (
    ("_object", None),
    ("_graspable", "_object"),
    ("_container", "_graspable"),
    ("_mug", "_container"),
    ("_bottle", "_container"),
    ("_surface", "_object"),
    ("_table", "_surface"),
    ("_hand", "_object"),
)


def kitchen_domain() -> DomainSpec:
    """The kitchen domain: pick, place, pour and drink_from_mug, with negative preconditions."""
    carry = (("object", "_graspable"), ("surface", "_surface"), ("hand", "_hand"))
    return DomainSpec(
        name="edan",
        classes=CLASSES,
        predicates=(
            ("free", (("hand", "_hand"),)),
            ("grasped", (("object", "_graspable"), ("hand", "_hand"))),
            ("on", (("object", "_graspable"), ("surface", "_surface"))),
            ("filled", (("container", "_container"),)),
            ("drunk", (("object", "_mug"),)),
        ),
        actions=(
            ActionSpec(
                "pick",
                carry,
                lits("free hand", "on object surface", "not grasped object hand"),
                lits("grasped object hand", "not free hand", "not on object surface"),
            ),
            ActionSpec(
                "place",
                carry,
                lits("grasped object hand"),
                lits("on object surface", "free hand", "not grasped object hand"),
            ),
            ActionSpec(
                "pour",
                (("object", "_bottle"), ("target", "_container"), ("hand", "_hand")),
                lits("grasped object hand", "filled object", "not filled target"),
                lits("filled target"),
            ),
            ActionSpec(
                "drink_from_mug",
                (("object", "_mug"), ("hand", "_hand")),
                lits("grasped object hand", "filled object", "not drunk object"),
                lits("drunk object", "not filled object"),
            ),
        ),
    )


def kitchen_problem() -> ProblemSpec:
    """Drink from the (initially empty) red mug and leave mug and bottle on the table."""
    return ProblemSpec(
        name="kitchen",
        objects=(
            ("red_mug", "_mug"),
            ("lab_bottle", "_bottle"),
            ("table", "_table"),
            ("edan_hand", "_hand"),
        ),
        init=lits("on red_mug table", "on lab_bottle table", "free edan_hand", "filled lab_bottle"),
        goal=lits("drunk red_mug", "on lab_bottle table", "on red_mug table"),
    )


def kitchen_text() -> str:
    """The domain and the problem text, as compared across processes."""
    return write_domain(kitchen_domain()) + write_problem(kitchen_domain(), kitchen_problem())


# --- names ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("cls", "pddl"),
    [
        ("_mug", "mug"),
        ("_lab_bottle", "lab_bottle"),
        ("_object", "sct-object"),
        ("_and", "sct-and"),
    ],
)
def test_type_names_round_trip(cls: str, pddl: str) -> None:
    assert pddl_type_name(cls) == pddl
    assert class_from_pddl_type(pddl) == cls


@pytest.mark.parametrize("cls", ["mug", "_Mug", "__mug", "_", "_1mug", "_mug-x"])
def test_pddl_type_name_rejects_non_class_names(cls: str) -> None:
    with pytest.raises(ValueError, match="not a class name"):
        pddl_type_name(cls)


@pytest.mark.parametrize("name", ["object", "sct-mug", "Mug", "_mug", "sct-", "x-y"])
def test_class_from_pddl_type_rejects_foreign_types(name: str) -> None:
    with pytest.raises(ValueError, match="not a PDDL type written by sctkit"):
        class_from_pddl_type(name)


def test_module_imports_without_unified_planning() -> None:
    code = (
        "import sys, sctkit.compile.pddl\n"
        "assert 'unified_planning' not in sys.modules, 'unified_planning imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO, env=_child_env("0"))


# --- the PDDL text --------------------------------------------------------------------------


def test_domain_text_is_clean() -> None:
    text = write_domain(kitchen_domain())
    assert text.startswith("(define (domain edan)\n")
    assert " (:requirements :strips :typing :negative-preconditions)\n" in text
    assert "    sct-object - object\n" in text
    assert "    bottle mug - container\n" in text
    # One parameter name for different types across actions: the writer alone would write
    # ?object_0, ?object_1, ... and the types as x__mug.
    assert "( ?object - bottle ?target - container ?hand - hand)" in text
    assert "( ?object - mug ?hand - hand)" in text
    assert "(drunk ?object - mug)" in text
    assert "_0" not in text
    assert "x_" not in text
    assert all(line == line.rstrip() for line in text.splitlines())


def test_problem_text_names_domain_and_keeps_object_names() -> None:
    text = write_problem(kitchen_domain(), kitchen_problem())
    assert text.startswith("(define (problem kitchen)\n (:domain edan)\n")
    assert "   table - table\n" in text  # objects and types are separate namespaces in PDDL
    assert "(on red_mug table)" in text
    assert "(filled red_mug)" not in text  # closed world: false facts are left out
    assert all(line == line.rstrip() for line in text.splitlines())


def test_domain_parses_back_with_types_hierarchy() -> None:
    from unified_planning.io import PDDLReader

    parsed = PDDLReader().parse_problem_string(write_domain(kitchen_domain()))
    hierarchy = {
        (
            class_from_pddl_type(t.name),
            None if t.father is None else class_from_pddl_type(t.father.name),
        )
        for t in parsed.user_types
    }
    assert hierarchy == set(CLASSES)
    assert [f.name for f in parsed.fluents] == ["free", "grasped", "on", "filled", "drunk"]
    pour = parsed.action("pour")
    assert [(p.name, p.type.name) for p in pour.parameters] == [
        ("object", "bottle"),
        ("target", "container"),
        ("hand", "hand"),
    ]
    assert [a.name for a in parsed.actions] == ["pick", "place", "pour", "drink_from_mug"]


def test_build_problem_names_types_after_classes() -> None:
    problem = build_problem(kitchen_domain(), kitchen_problem())
    assert problem.name == "kitchen"
    assert {t.name for t in problem.user_types} == {cls for cls, _ in CLASSES}
    assert {o.name for o in problem.all_objects} == {"red_mug", "lab_bottle", "table", "edan_hand"}
    assert len(problem.goals) == 3


def _child_env(seed: str) -> dict[str, str]:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)
    return env


def test_text_is_identical_across_processes() -> None:
    code = (
        "import importlib.util, sys\n"
        f"spec = importlib.util.spec_from_file_location('kitchen', {str(Path(__file__))!r})\n"
        "module = importlib.util.module_from_spec(spec)\n"
        "spec.loader.exec_module(module)\n"
        "sys.stdout.write(module.kitchen_text())\n"
    )
    # Different string hashes, so any set order would differ; the two run side by side.
    children = [
        subprocess.Popen(
            [sys.executable, "-c", code],
            stdout=subprocess.PIPE,
            text=True,
            cwd=REPO,
            env=_child_env(seed),
        )
        for seed in ("1", "2")
    ]
    outputs = [child.communicate(timeout=60)[0] for child in children]
    assert [child.returncode for child in children] == [0, 0]
    assert outputs[0] == outputs[1] == kitchen_text()


def test_text_does_not_depend_on_class_object_and_init_order() -> None:
    shuffle = random.Random(7).sample
    domain = kitchen_domain()
    problem = kitchen_problem()
    domain2 = dataclasses.replace(domain, classes=tuple(shuffle(CLASSES, len(CLASSES))))
    problem2 = dataclasses.replace(
        problem,
        objects=tuple(reversed(problem.objects)),
        init=tuple(reversed(problem.init)) + problem.init[:1],  # a duplicate fact, too
    )
    assert write_domain(domain2) == write_domain(domain)
    assert write_problem(domain2, problem2) == write_problem(domain, problem)


# --- planning -------------------------------------------------------------------------------


def _assert_kitchen_plan(actions: tuple[tuple[str, tuple[str, ...]], ...]) -> None:
    # One hand: the bottle must be picked, poured and put back before the mug is picked,
    # drunk from and put back. Six steps are the fewest.
    assert len(actions) == 6, actions
    order = {step: index for index, step in enumerate(actions)}
    chain = [
        ("pick", ("lab_bottle", "table", "edan_hand")),
        ("pour", ("lab_bottle", "red_mug", "edan_hand")),
        ("place", ("lab_bottle", "table", "edan_hand")),
        ("pick", ("red_mug", "table", "edan_hand")),
        ("drink_from_mug", ("red_mug", "edan_hand")),
        ("place", ("red_mug", "table", "edan_hand")),
    ]
    assert all(step in order for step in chain), actions
    assert [order[step] for step in chain] == sorted(order[step] for step in chain)


def test_multi_step_goal_through_pddl_text() -> None:
    domain_text = write_domain(kitchen_domain())
    problem_text = write_problem(kitchen_domain(), kitchen_problem())
    result = solve_pddl(domain_text, problem_text)
    assert result.valid
    _assert_kitchen_plan(result.actions)


def test_multi_step_goal_in_memory() -> None:
    result = solve(kitchen_domain(), kitchen_problem())
    assert result.valid
    _assert_kitchen_plan(result.actions)


def test_negative_goal() -> None:
    problem = dataclasses.replace(kitchen_problem(), goal=lits("not on red_mug table"))
    result = solve(kitchen_domain(), problem)
    assert result.valid
    assert result.actions == (("pick", ("red_mug", "table", "edan_hand")),)


def test_unsolvable_goal_raises_planning_error() -> None:
    # One hand cannot hold both.
    problem = dataclasses.replace(
        kitchen_problem(), goal=lits("grasped red_mug edan_hand", "grasped lab_bottle edan_hand")
    )
    goal = "grasped red_mug edan_hand, grasped lab_bottle edan_hand"
    with pytest.raises(PlanningError, match=re.escape(f"goal {goal} of problem 'kitchen'")):
        solve(kitchen_domain(), problem)
    with pytest.raises(PlanningError, match=re.escape(f"goal {goal} of problem 'kitchen'")):
        solve_pddl(write_domain(kitchen_domain()), write_problem(kitchen_domain(), problem))


# --- spec errors ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("goal", "message"),
    [
        ("drunkk red_mug", "unknown predicate 'drunkk' .* known predicates: drunk, filled, free"),
        ("on red_mug", "predicate 'on' takes 2 arguments, got 1"),
        ("drunk blue_mug", "unknown object 'blue_mug' .* known: edan_hand, lab_bottle"),
        ("drunk lab_bottle", "class '_bottle' does not derive from '_mug'"),
    ],
)
def test_bad_goal_raises_value_error(goal: str, message: str) -> None:
    problem = dataclasses.replace(kitchen_problem(), goal=lits(goal))
    with pytest.raises(ValueError, match=message):
        write_problem(kitchen_domain(), problem)


def test_unknown_class_raises_value_error() -> None:
    problem = dataclasses.replace(kitchen_problem(), objects=(("cup", "_cup"),))
    with pytest.raises(ValueError, match=r"unknown class '_cup' .* known classes: _bottle"):
        write_problem(kitchen_domain(), problem)


def test_bad_action_raises_value_error() -> None:
    domain = kitchen_domain()
    bad = dataclasses.replace(domain.actions[0], precondition=lits("free arm"))
    with pytest.raises(ValueError, match=r"unknown parameter 'arm' .* known: hand, object"):
        write_domain(dataclasses.replace(domain, actions=(bad,)))


def test_negative_initial_fact_raises_value_error() -> None:
    problem = dataclasses.replace(kitchen_problem(), init=lits("not free edan_hand"))
    with pytest.raises(ValueError, match=r"'not free edan_hand' .* is negative"):
        write_problem(kitchen_domain(), problem)
