"""Task inference (§2.5): which tasks the world state allows, and when to start one.

At 10 Hz, :meth:`TaskInference.cycle` takes the EE pose (base frame) and, for every grounded
task of the world (a template, the instance it is bound to as ``object``, and one instance for
each further argument whose class fits), says

* whether its PDDL precondition holds in the world state, and if not *why not*: for each
  failing literal, what the world state says instead (``not free edan_hand`` when the
  precondition ``free hand`` fails, ``filled red_mug`` when ``not filled target`` fails);
* the distance from the EE to the task's target (the compiled FSM's ``target``: a frame of the
  bound object, of an argument, or of the robot), in the base frame;
* for an applicable task within twice its autostart distance, the residual of its first
  state's active constraints at the EE pose (the largest; metres, 0.1 m per radian; inf, with
  the reason, when a constraint cannot be evaluated, e.g. on an object without a pose);
* the offered tasks nearest first (``likely``), and the task to start automatically: the first
  of them closer than its ``autostart.distance`` with a residual below its
  ``autostart.residual`` (a template with ``autostart: false`` is started by hand only).

The grounded tasks are compiled once per world into flat arrays: a cycle is a few numpy
operations over all tasks (see ``tests/runtime/test_inference.py`` for the budget), target
positions are cached until a pose changes, and the fact vector follows the world's change
events. Texts (the why-nots) are built only when asked for.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from sctkit.dsl.diagnostics import did_you_mean
from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.constraints import ActiveConstraint, constraint_from_json
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array
from sctkit.runtime.world_state import Change, ChangeKind, Fact, WorldState, format_fact

__all__ = [
    "INFERENCE_RATE_HZ",
    "RESIDUAL_RANGE",
    "GroundedTask",
    "InferenceResult",
    "TaskInference",
    "TaskNotOfferedError",
    "TaskStatus",
    "task_id",
]

INFERENCE_RATE_HZ = 10.0
"""The rate of task inference in the spec (§2.5)."""

RESIDUAL_RANGE = 2.0
"""Constraints are checked only within this multiple of a task's autostart distance."""

BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]


def task_id(template: str, bindings: Mapping[str, str]) -> str:
    """A grounded task's id: ``template(object, argument, ...)`` in the bindings' order."""
    return f"{template}({', '.join(bindings.values())})"


class TaskNotOfferedError(UsageError):
    """A task that cannot be started: unknown, or its precondition does not hold."""


@dataclass(frozen=True)
class GroundedTask:
    """A template bound to instances of the world: one entry of the task list.

    Tasks compare and hash by :attr:`id`, which determines the rest.
    """

    id: str
    """``template(object, argument, ...)``, e.g. ``pick(red_mug, table, edan_hand)``."""
    template: str = field(compare=False)
    """The template."""
    object: str = field(compare=False)
    """The database object of the instance bound to ``object`` (the FSM's key)."""
    bindings: Mapping[str, str] = field(compare=False)
    """Parameter -> instance, in the PDDL action's parameter order (``object`` first)."""
    fsm: Mapping[str, Any] = field(repr=False, compare=False)
    """The compiled state machine of ``(template, object)``."""
    precondition: tuple[tuple[bool, Fact], ...] = field(compare=False)
    """The precondition, ground: ``(positive, fact)`` in the template's order."""

    @property
    def args(self) -> tuple[str, ...]:
        """The instances bound to the parameters, in order (the PDDL action's arguments)."""
        return tuple(self.bindings.values())

    @property
    def autostart(self) -> Mapping[str, float] | None:
        """``{"distance", "residual"}``, or None for a task started by hand only."""
        auto: Mapping[str, float] | None = self.fsm.get("autostart")
        return auto


class TaskStatus(NamedTuple):
    """What one cycle found about one task."""

    task: GroundedTask
    """The task."""
    applicable: bool
    """Whether its precondition holds (it is offered on the task list)."""
    distance: float
    """From the EE to the task's target, m (inf when the target has no position)."""
    residual: float | None
    """Of the first state's active constraints at the EE pose, or None when not checked."""
    why_not: tuple[str, ...]
    """Why it is not offered (failing precondition literals) or not started automatically;
    empty for the task that starts automatically."""


@dataclass(frozen=True, eq=False)
class _Tables:
    """The grounded tasks of one world, as flat arrays (rebuilt when objects come and go)."""

    tasks: tuple[GroundedTask, ...]
    by_id: Mapping[str, int]
    facts: Mapping[Fact, int]
    """Fact -> index, for every fact a precondition names."""
    lit_task: IntArray
    lit_fact: IntArray
    lit_positive: BoolArray
    lit_reason: tuple[str, ...]
    """What the world says when the literal fails (``not free edan_hand``)."""
    auto_distance: NDArray[np.float64]
    """Autostart distance, nan for a manual-only task."""
    auto_residual: NDArray[np.float64]
    instances: tuple[str, ...]
    """The world's instances when the tasks were grounded."""
    task_target: IntArray
    """Per task: its target, an index into the distinct targets below (tasks share them)."""
    target_object: IntArray
    """Per target: the index in :attr:`instances` of the object it is a frame of, or
    ``len(instances)`` for a robot frame."""
    target_offset: NDArray[np.float64]
    """Per target: its position in its object's frame, (U, 3)."""
    target_robot: tuple[tuple[int, str], ...]
    """``(target, robot frame)`` of the targets that are robot frames."""
    target_frame: tuple[tuple[int, str], ...]
    """``(target, frame name)`` of the targets that are named frames of an object: where the
    world state has seen such a frame elsewhere (:attr:`AnchoredObject.frames`), that pose
    stands in for :attr:`target_offset`'s."""


@dataclass(frozen=True, eq=False)
class InferenceResult:
    """The outcome of one inference cycle; texts are built on first access."""

    tasks: tuple[GroundedTask, ...]
    """Every grounded task of the world, in a stable order."""
    applicable: BoolArray = field(repr=False)
    """Per task: the precondition holds."""
    distance: NDArray[np.float64] = field(repr=False)
    """Per task: EE to target, m (inf: no position)."""
    residual: NDArray[np.float64] = field(repr=False)
    """Per task: residual of the first state's constraints, nan when not checked."""
    likely: tuple[GroundedTask, ...]
    """The offered (applicable) tasks, nearest target first."""
    autostart: GroundedTask | None
    """The task to start now, or None."""
    _tables: _Tables = field(repr=False)
    _failing: IntArray = field(repr=False)
    _problems: Mapping[int, str] = field(repr=False)

    @property
    def offered(self) -> tuple[GroundedTask, ...]:
        """The task list of the tablet: the applicable tasks, nearest first."""
        return self.likely

    @cached_property
    def statuses(self) -> tuple[TaskStatus, ...]:
        """A :class:`TaskStatus` per task, in the order of :attr:`tasks`."""
        reasons = self._reasons
        distance = self.distance.tolist()
        residual = self.residual.tolist()
        applicable = self.applicable.tolist()
        return tuple(
            self._status(i, reasons[i], distance[i], residual[i], applicable[i])
            for i in range(len(self.tasks))
        )

    def status(self, task_id: str) -> TaskStatus:
        """The status of one task, by id.

        Raises:
            TaskNotOfferedError: If the world has no such task.
        """
        i = _index(self._tables, task_id)
        return self._status(
            i,
            self._reasons[i],
            float(self.distance[i]),
            float(self.residual[i]),
            bool(self.applicable[i]),
        )

    @cached_property
    def _reasons(self) -> list[list[str]]:
        """Per task: what the world says instead of each failing precondition literal."""
        reasons: list[list[str]] = [[] for _ in self.tasks]
        lit_task = self._tables.lit_task.tolist()
        lit_reason = self._tables.lit_reason
        for lit in self._failing.tolist():
            reasons[lit_task[lit]].append(lit_reason[lit])
        return reasons

    def _status(
        self, i: int, reasons: list[str], d: float, r: float, applicable: bool
    ) -> TaskStatus:
        task = self.tasks[i]
        residual = None if math.isnan(r) else r
        if not applicable:
            return TaskStatus(task, False, d, residual, tuple(reasons))
        why: list[str] = []
        auto = task.autostart
        if auto is None:
            why.append("started by hand only (autostart is off)")
        elif math.isinf(d):
            why.append("its target has no position: constraints not checked")
        elif d >= RESIDUAL_RANGE * auto["distance"]:
            why.append(
                f"{d:.3f} m from its target, beyond {RESIDUAL_RANGE:g} × the autostart "
                f"distance {auto['distance']:.3f} m: constraints not checked"
            )
        else:
            if d >= auto["distance"]:
                why.append(f"{d:.3f} m from its target, not below {auto['distance']:.3f} m")
            if i in self._problems:
                why.append(self._problems[i])
            elif residual is not None and residual >= auto["residual"]:
                why.append(f"constraint residual {residual:.3f} not below {auto['residual']:.3f}")
            if not why and self.autostart is not None and self.autostart is not task:
                why.append(f"{self.autostart.id} is nearer and starts instead")
        return TaskStatus(task, True, d, residual, tuple(why))


def _index(tables: _Tables, task_id: str) -> int:
    i = tables.by_id.get(task_id)
    if i is None:
        hint = did_you_mean(task_id, tables.by_id) or "the world offers no tasks"
        raise TaskNotOfferedError(f"unknown task '{task_id}'; {hint}")
    return i


def _reason(positive: bool, fact: Fact) -> str:
    """What the world says when the literal ``(positive, fact)`` fails: its negation."""
    return format_fact(fact, not positive)


class TaskInference:
    """Task inference over one world state (§2.5); see the module docstring."""

    def __init__(self, lib: RuntimeLibrary, world: WorldState) -> None:
        """Ground every task of ``world`` and follow its changes.

        Args:
            lib: The library (state machines, templates' PDDL, object frames).
            world: The world state; objects anchored or removed later re-ground the tasks.
        """
        self.lib = lib
        self.world = world
        self._constraints: dict[tuple[str, str], tuple[ActiveConstraint, ...]] = {}
        self._contexts: dict[str, tuple[FrameContext, int]] = {}
        self._pose_version = 0
        self._T_base_world = se3.inverse(world.T_world_base)
        self._tables = self._ground()
        self._state = self._fact_vector()
        self._poses_dirty = True
        self._static = np.empty((0, 3))
        self._ee_offset = np.empty((0, 3))
        self._held = np.zeros(0, dtype=bool)
        self._unsubscribe = world.subscribe(self._on_change)

    def close(self) -> None:
        """Stop following the world state's changes."""
        self._unsubscribe()

    # --- the grounded tasks -----------------------------------------------------------

    @property
    def tasks(self) -> tuple[GroundedTask, ...]:
        """Every grounded task of the world."""
        return self._tables.tasks

    def task(self, task_id: str) -> GroundedTask:
        """The grounded task ``task_id``.

        Raises:
            TaskNotOfferedError: If the world has no such task; names the closest one.
        """
        return self._tables.tasks[_index(self._tables, task_id)]

    def _ground(self) -> _Tables:
        world, lib = self.world, self.lib
        tasks: list[GroundedTask] = []
        for inst in world.objects.values():
            for template in lib.objects[inst.object]["tasks"]:
                action = lib.templates[template]
                fsm = lib.fsm(template, inst.object)
                (_, applies), *arguments = action.parameters
                if not inst.derives_from(applies):
                    continue
                choices = [[o.name for o in world.objects_of(cls)] for _, cls in arguments]
                for combo in itertools.product(*choices):
                    bindings = {"object": inst.name}
                    bindings.update(zip((p for p, _ in arguments), combo, strict=True))
                    precondition = tuple(
                        (lit.positive, (lit.predicate, *(bindings[a] for a in lit.args)))
                        for lit in action.precondition
                    )
                    tasks.append(
                        GroundedTask(
                            task_id(template, bindings),
                            template,
                            inst.object,
                            MappingProxyType(bindings),
                            fsm,
                            precondition,
                        )
                    )
        tasks.sort(key=lambda t: (t.template, t.args))
        facts: dict[Fact, int] = {}
        lit_task: list[int] = []
        lit_fact: list[int] = []
        lit_positive: list[bool] = []
        lit_reason: list[str] = []
        for i, task in enumerate(tasks):
            for positive, fact in task.precondition:
                lit_task.append(i)
                lit_fact.append(facts.setdefault(fact, len(facts)))
                lit_positive.append(positive)
                lit_reason.append(_reason(positive, fact))
        nan = float("nan")
        auto = [t.autostart for t in tasks]
        instances = tuple(world.objects)
        number = {name: k for k, name in enumerate(instances)}
        # (object index, robot frame, object frame, position in the object's frame)
        targets: dict[tuple[int, str, str, tuple[float, ...]], int] = {}
        task_target = np.zeros(len(tasks), dtype=np.intp)
        for i, task in enumerate(tasks):
            ref = task.fsm["target"]
            key: tuple[int, str, str, tuple[float, ...]]
            if "robot" in ref:
                key = (len(instances), str(ref["robot"]), "", (0.0, 0.0, 0.0))
            else:
                instance = task.bindings[ref["object"]]
                frame = ref.get("frame")
                pose = ref.get("pose")
                if pose is None and frame is not None:
                    pose = lib.objects[world.objects[instance].object]["frames"][frame]
                xyz = (0.0, 0.0, 0.0) if pose is None else tuple(map(float, pose["xyz"]))
                key = (number[instance], "", str(frame or ""), xyz)
            task_target[i] = targets.setdefault(key, len(targets))
        return _Tables(
            tasks=tuple(tasks),
            by_id=MappingProxyType({t.id: i for i, t in enumerate(tasks)}),
            facts=MappingProxyType(facts),
            lit_task=np.array(lit_task, dtype=np.intp),
            lit_fact=np.array(lit_fact, dtype=np.intp),
            lit_positive=np.array(lit_positive, dtype=bool),
            lit_reason=tuple(lit_reason),
            auto_distance=np.array([nan if a is None else a["distance"] for a in auto]),
            auto_residual=np.array([nan if a is None else a["residual"] for a in auto]),
            instances=instances,
            task_target=task_target,
            target_object=np.array([k for k, _, _, _ in targets], dtype=np.intp),
            target_offset=np.array([xyz for _, _, _, xyz in targets]).reshape(-1, 3),
            target_robot=tuple((u, robot) for u, (_, robot, _, _) in enumerate(targets) if robot),
            target_frame=tuple((u, frame) for u, (_, _, frame, _) in enumerate(targets) if frame),
        )

    # --- following the world state ----------------------------------------------------

    def _fact_vector(self) -> BoolArray:
        state = np.zeros(len(self._tables.facts), dtype=bool)
        index = self._tables.facts
        for fact in self.world.facts:
            i = index.get(fact)
            if i is not None:
                state[i] = True
        return state

    def _on_change(self, change: Change) -> None:
        kind = change.kind
        if kind in (ChangeKind.FACT_ADDED, ChangeKind.FACT_REMOVED):
            assert isinstance(change.subject, tuple)  # a fact, by ChangeKind's contract
            i = self._tables.facts.get(change.subject)
            if i is not None:
                self._state[i] = kind is ChangeKind.FACT_ADDED
        elif kind in (ChangeKind.ANCHORED, ChangeKind.REMOVED):
            self._tables = self._ground()
            self._state = self._fact_vector()
            self._contexts.clear()
            self._poses_dirty = True
        else:  # UPDATED, BASE_MOVED
            self._poses_dirty = True
            self._pose_version += 1

    def _update_targets(self) -> None:
        """Target positions: in the base frame, or in the EE frame for held objects."""
        tables, world = self._tables, self.world
        n = len(tables.instances)
        T_base_world = self._T_base_world = se3.inverse(world.T_world_base)
        # per instance (and one more row, all nan, for robot targets): the pose in the base
        # frame, or for a held object its pose in the EE frame
        in_base = np.full((n + 1, 4, 4), np.nan)
        in_ee = np.full((n + 1, 4, 4), np.nan)
        held = np.zeros(n + 1, dtype=bool)
        objects = world.objects
        for k, name in enumerate(tables.instances):
            obj = objects[name]
            if obj.held_by is not None and obj.T_ee_obj is not None:
                held[k] = True
                in_ee[k] = obj.T_ee_obj
            elif obj.pose is not None:
                in_base[k] = obj.pose
        in_base[:n] = T_base_world @ in_base[:n]
        index = tables.target_object
        offset = tables.target_offset
        for u, frame in tables.target_frame:  # seen elsewhere (a pulled-out handle)
            seen = objects[tables.instances[index[u]]].frames.get(frame)
            if seen is not None:
                if offset is tables.target_offset:  # copied once, on the first one
                    offset = offset.copy()
                offset[u] = seen[:3, 3]
        static = np.einsum("uij,uj->ui", in_base[index, :3, :3], offset) + in_base[index, :3, 3]
        is_ee = held[index]
        ee_offset = np.zeros_like(static)
        if is_ee.any():
            ee_offset = np.einsum("uij,uj->ui", in_ee[index, :3, :3], offset)
            ee_offset += in_ee[index, :3, 3]
        robot = {**self.lib.robot_frames, "world": T_base_world}
        for u, frame in tables.target_robot:
            if frame == "ee":
                is_ee[u] = True
                ee_offset[u] = 0.0
            elif frame in robot:
                static[u] = robot[frame][:3, 3]
        self._static, self._ee_offset, self._held = static, ee_offset, is_ee
        self._poses_dirty = False

    # --- one cycle --------------------------------------------------------------------

    def cycle(self, x_ee_base: Array) -> InferenceResult:
        """One inference cycle at the EE pose ``x_ee_base`` (4x4, base frame).

        Raises:
            ValueError: If ``x_ee_base`` is not a 4x4 matrix.
        """
        x = np.asarray(x_ee_base, dtype=float)
        if x.shape != (4, 4):
            raise ValueError(f"the EE pose must be a 4x4 matrix, got shape {x.shape}")
        if self._poses_dirty:
            self._update_targets()
        tables = self._tables
        # applicability: a literal fails when the fact's truth differs from its sign
        failing = np.flatnonzero(self._state[tables.lit_fact] != tables.lit_positive)
        n = len(tables.tasks)
        applicable = np.bincount(tables.lit_task[failing], minlength=n) == 0
        # distances, all tasks at once
        positions = self._static
        if self._held.any():
            moving = self._ee_offset @ x[:3, :3].T + x[:3, 3]
            positions = np.where(self._held[:, None], moving, positions)
        to_target = np.linalg.norm(positions - x[:3, 3], axis=1)
        to_target[np.isnan(to_target)] = np.inf
        distance = to_target[tables.task_target]
        # residuals of the few tasks near enough
        residual = np.full(n, np.nan)
        near = np.flatnonzero(applicable & (distance < RESIDUAL_RANGE * tables.auto_distance))
        problems: dict[int, str] = {}
        for i in near.tolist():
            try:
                residual[i] = self._residual(tables.tasks[i], x)
            except (LookupError, ValueError, ArithmeticError) as exc:  # e.g. a frame without pose
                residual[i] = np.inf
                problems[i] = f"constraints cannot be evaluated: {exc}"
        offered = np.flatnonzero(applicable)
        order = offered[np.argsort(distance[offered], kind="stable")]
        starts = (distance[order] < tables.auto_distance[order]) & (
            residual[order] < tables.auto_residual[order]
        )
        first = np.flatnonzero(starts)
        tasks = tables.tasks
        return InferenceResult(
            tasks=tasks,
            applicable=applicable,
            distance=distance,
            residual=residual,
            likely=tuple(tasks[i] for i in order.tolist()),
            autostart=tasks[int(order[first[0]])] if first.size else None,
            _tables=tables,
            _failing=failing,
            _problems=problems,
        )

    def _residual(self, task: GroundedTask, x: Array) -> float:
        """The largest residual of the first state's active constraints at ``x`` (0: none)."""
        key = (task.template, task.object)
        constraints = self._constraints.get(key)
        if constraints is None:
            start = task.fsm["states"][task.fsm["start"]]
            constraints = tuple(
                constraint_from_json(c) for c in start.get("active_constraints", [])
            )
            self._constraints[key] = constraints
        if not constraints:
            return 0.0
        ctx = self._frame_context(task)
        return max(float(c.residual(x, ctx)) for c in constraints)

    def _frame_context(self, task: GroundedTask) -> FrameContext:
        """The task's frames: built once per task, its poses refreshed after changes."""
        cached = self._contexts.get(task.id)
        world = self.world
        if cached is None:
            objects = [world.objects[i] for i in task.bindings.values()]
            ctx = FrameContext.for_task(
                task.bindings,
                {o.name: self.lib.objects[o.object] for o in objects},
                {o.name: o.pose for o in objects if o.pose is not None},
                self._T_base_world,
                self.lib.robot_frames,
            )
        else:
            ctx, version = cached
            if version == self._pose_version:
                return ctx
        # what for_task does with poses, plus the held objects, on the current world
        T_base_world = self._T_base_world
        ctx.robot["world"] = T_base_world
        for binding, instance in task.bindings.items():
            obj = world.objects[instance]
            if obj.pose is None:
                ctx.objects.pop(binding, None)
            else:
                ctx.objects[binding] = T_base_world @ obj.pose
            ctx.see_frames(binding, obj.frames)  # a pulled-out handle
            if obj.held_by is not None and obj.T_ee_obj is not None:
                ctx.held[binding] = obj.T_ee_obj
            else:
                ctx.held.pop(binding, None)
        self._contexts[task.id] = (ctx, self._pose_version)
        return ctx

    # --- manual start -----------------------------------------------------------------

    def start(self, task: str | GroundedTask) -> GroundedTask:
        """Start a task by hand (from the tablet), even if it is not the most likely one.

        Whether it is offered is decided on the world state now (the precondition does not
        depend on the EE pose).

        Returns:
            The grounded task.

        Raises:
            TaskNotOfferedError: If the world has no such task, or its precondition does not
                hold; the message says which literals fail.
        """
        task_id = task if isinstance(task, str) else task.id
        grounded = self.task(task_id)
        facts = self.world.facts
        failing = [
            _reason(positive, fact)
            for positive, fact in grounded.precondition
            if (fact in facts) != positive
        ]
        if failing:
            raise TaskNotOfferedError(f"task '{task_id}' is not offered: {', '.join(failing)}")
        return grounded
