"""Staging a task without physics: its bindings, an object put in the hand, a started run.

Used by ``sct run`` (a task that needs its object in the hand when none is held), ``sct step``
and the benchmarks; no MuJoCo here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState

__all__ = [
    "check_placed",
    "holding_hand",
    "needs_held_object",
    "put_in_hand",
    "start_scripted",
    "task_bindings",
]


def task_bindings(
    lib: RuntimeLibrary,
    world: WorldState,
    template: str,
    obj: str,
    arguments: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """``object`` -> ``obj`` and each argument -> the instance given, or the world's first of
    its class (other than ``obj``).

    Raises:
        UsageError: An unknown instance, a template the object does not offer, an unknown
            argument, an instance of the wrong class, or no instance of an argument's class.
    """
    arguments = arguments or {}
    inst = world.object(obj)  # raises a one-line error for an unknown instance
    if (template, inst.object) not in lib.fsms:
        lib.fsm(template, inst.object)  # a one-line error for a template it does not offer
    params = lib.templates[template].parameters[1:]
    names = [n for n, _ in params]
    for key in arguments:
        if key not in names:
            raise UsageError(f"{template}: no argument '{key}'; its arguments: {', '.join(names)}")
    out = {"object": obj}
    for name, cls in params:
        given = arguments.get(name)
        if given is not None:
            if not world.object(given).derives_from(cls):
                raise UsageError(f"{template}: argument {name}='{given}' is not a {cls}")
            out[name] = given
            continue
        choices = [o.name for o in world.objects_of(cls) if o.name != obj]
        if not choices:
            raise UsageError(f"the world has no {cls} for {template}'s argument '{name}'")
        out[name] = choices[0]
    return out


def holding_hand(lib: RuntimeLibrary, template: str) -> str | None:
    """The template's parameter that must hold its object when it starts (the hand of a
    ``grasped object <hand>`` precondition), or None when the object need not be held."""
    for lit in lib.templates[template].precondition:
        if lit.predicate == "grasped" and lit.positive and lit.args[0] == "object":
            return lit.args[1]
    return None


def needs_held_object(lib: RuntimeLibrary, template: str) -> bool:
    """Whether the template's precondition has the hand holding its object."""
    return holding_hand(lib, template) is not None


def put_in_hand(lib: RuntimeLibrary, world: WorldState, obj: str, hand: str) -> None:
    """Put ``obj`` in the hand at its first grasp, as a pick would have left it."""
    data = lib.objects[world.object(obj).object]
    grasp = next(iter(data["grasps"].values()))
    t_obj_grasp = se3.from_json(data["frames"][grasp["frame"]])
    world.attach(obj, hand, se3.inverse(t_obj_grasp))
    world.apply({"predicate": "grasped", "args": [obj, hand], "positive": True})
    world.apply({"predicate": "free", "args": [hand], "positive": False})
    for fact in [f for f in world.facts_about(obj) if f[0] == "on"]:
        world.remove_fact(fact)


def _bindings_referred(value: Any) -> set[str]:
    """Every binding whose frames a compiled state machine refers to (``{"object": b}``)."""
    out: set[str] = set()
    if isinstance(value, Mapping):
        ref = value.get("object")
        if isinstance(ref, str) and "frame" in value:
            out.add(ref)
        for v in value.values():
            out |= _bindings_referred(v)
    elif isinstance(value, list | tuple):
        for v in value:
            out |= _bindings_referred(v)
    return out


def check_placed(
    lib: RuntimeLibrary, world: WorldState, template: str, bindings: Mapping[str, str]
) -> None:
    """Every instance whose frames the template refers to has a pose in the world (a hand,
    whose pose is the EE's, need not, as long as the template names none of its frames).

    Raises:
        UsageError: Naming the instance and the frame that needs it.
    """
    obj = bindings["object"]
    fsm = lib.fsm(template, world.object(obj).object)
    for binding in sorted(_bindings_referred(dict(fsm))):
        inst = bindings.get(binding)
        if inst is None or (binding == "object" and holding_hand(lib, template)):
            continue  # the held object's pose comes from the hand
        if world.object(inst).pose is None:
            raise UsageError(
                f"{template}({obj}): '{inst}' (its '{binding}') has no pose in the world, but "
                f"the template refers to its frames; give '{inst}' a pose in the world file"
            )


def start_scripted(lib: RuntimeLibrary, template: str, obj: str, world: WorldState) -> TaskRun:
    """A started :class:`TaskRun` in ``world``: a held object for tasks that need one, else
    the EE 15 cm back from the task's target along the approach axis (EE x).

    Raises:
        UsageError: An instance the template refers to has no pose (:func:`check_placed`).
    """
    bindings = task_bindings(lib, world, template, obj)
    check_placed(lib, world, template, bindings)
    hand = holding_hand(lib, template)
    held = hand is not None
    if hand is not None:
        put_in_hand(lib, world, obj, bindings[hand])
    run = TaskRun(lib, world, template, bindings)
    x0: Any
    if held:
        pose = world.pose_in_base(obj)
        if pose is None:
            raise ValueError(f"'{obj}' has no pose in the world")
        x0 = pose @ se3.inverse(run.ctx.held["object"])
    else:
        target = run.ctx.resolve(run.fsm["target"], np.eye(4))
        x0 = target.copy()
        x0[:3, 3] -= 0.15 * target[:3, 0]
    run.start(x0)
    return run
