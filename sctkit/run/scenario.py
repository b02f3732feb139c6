"""``sct run``: tasks and scenarios in simulation, checked before the first step.

A *scenario* file is YAML::

    scenario: kitchen          # its name
    world: kitchen             # a world of the library (name) or a world file
    tasks:                     # run in order, on one simulation
      - {task: pick, object: lab_bottle}
      - {task: pour, object: lab_bottle, target: red_mug}   # arguments by name (optional)

Everything is checked before the simulation starts (unknown tasks, objects, arguments, a task
the object's class does not offer, a target out of the arm's reach, a task whose PDDL
precondition cannot hold when its turn comes, a replay file of another template or with
corrupt rows), each problem one line (:class:`~sctkit.errors.UsageError`).

Before each task with an ``autostart`` the user reaches for it in direct control until task
inference starts it (:meth:`Simulation.reach`); a task that needs its object in the hand when
none is held starts with the object put in the hand at its first grasp.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sctkit.errors import DslError, UsageError
from sctkit.run.driving import DOCK_X, DOCK_Y
from sctkit.run.person import SimulatedUser, UserModel
from sctkit.run.simulation import Replay, Simulation, TaskResult
from sctkit.runtime import staging
from sctkit.runtime.inference import TaskInference, task_id
from sctkit.runtime.input_file import InputRow
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.sequence import first_unmet, scenario_arguments
from sctkit.runtime.staging import check_placed, holding_hand, needs_held_object
from sctkit.runtime.world_state import WorldState

__all__ = ["ARM_REACH", "TaskSpec", "load_scenario", "plan_tasks", "run_tasks"]

ARM_REACH = 1.15
"""How far (m) from the arm's base (the robot frame ``arm_base``) a task's target may be: the
arm's length. The wheelchair drives to a target beyond it (:meth:`Simulation.dock`), which
puts the target 0.8 m ahead of the arm's base: a target more than ``sqrt(1.15² - 0.8²)`` above
or below the arm's base is out of reach from anywhere."""


@dataclass(frozen=True)
class TaskSpec:
    """One task of a run: a template, its object and optional argument instances."""

    template: str
    object: str
    arguments: Mapping[str, str] = field(default_factory=dict)
    where: str = ""
    """Where the task is written (``file:line:col`` of a scenario), for messages."""


ARM_BASE_FRAME = "arm_base"
"""The robot frame the arm's reach is measured from (W of §2.3.2)."""


def load_scenario(path: Path, library: Path | None = None) -> tuple[str, str, list[TaskSpec]]:
    """``(name, world, tasks)`` of a scenario file, checked as ``sct validate`` checks it (in
    the context of ``library``, default the bundled one): its schema, and that its world,
    templates, objects and arguments exist and fit.

    Raises:
        DslError: Every problem of the file, each at its line.
    """
    from sctkit.dsl.check import check
    from sctkit.dsl.diagnostics import Diagnostic, Mark
    from sctkit.dsl.library import display_name

    result = check([path], context=library)
    shown, here = display_name(path), path.resolve()
    errors = [
        d for d in result.report.errors if d.mark is None or Path(d.mark.file).resolve() == here
    ]
    doc = next(
        (
            d
            for d in result.resolved.library.definitions["scenario"].values()
            if d.path.resolve() == path.resolve()
        ),
        None,
    )
    if doc is None and not errors:
        errors = [Diagnostic("E-kind", "not a scenario file", Mark(shown, 1, 1))]
    if errors or doc is None:
        raise DslError(errors)
    data = doc.data
    tasks = []
    for i, entry in enumerate(data["tasks"]):
        args = scenario_arguments(entry)
        tasks.append(TaskSpec(entry["task"], entry["object"], args, str(doc.mark(("tasks", i)))))
    return str(data["scenario"]), str(data["world"]), tasks


def plan_tasks(
    lib: RuntimeLibrary, world: WorldState, specs: Sequence[TaskSpec]
) -> list[dict[str, str]]:
    """The bindings of every task, checked (unknown names, reach) before anything runs."""
    from sctkit.runtime.task import TaskRun

    if not specs:
        raise UsageError("nothing to run: no tasks")
    if ARM_BASE_FRAME not in lib.robot_frames:
        raise UsageError(
            f"the robot file declares no fixed frame '{ARM_BASE_FRAME}' (the arm's base W, with a "
            "pose): sct run measures the arm's reach and whole-body motion from it; add it"
        )
    arm_base = lib.robot_frames[ARM_BASE_FRAME][:3, 3]
    out = []
    for spec in specs:
        bindings = staging.task_bindings(lib, world, spec.template, spec.object, spec.arguments)
        check_placed(lib, world, spec.template, bindings)
        pose = world.pose_in_base(spec.object)
        if pose is not None and not needs_held_object(lib, spec.template):
            run = TaskRun(lib, world.copy(), spec.template, bindings)
            target = run.ctx.resolve(run.fsm["target"], np.eye(4))
            # the chair drives to a target out of the arm's reach (Simulation.dock), but
            # cannot lift the arm: the target must be within reach from a dock
            ahead = float(np.hypot(DOCK_X - arm_base[0], DOCK_Y[1] - arm_base[1]))
            rise = abs(float(target[2, 3] - arm_base[2]))
            if math.hypot(ahead, rise) > ARM_REACH:
                raise UsageError(
                    f"{spec.template}({spec.object}): its target is {rise:.2f} m above or "
                    f"below the arm's base, beyond the arm's reach of {ARM_REACH:.2f} m from "
                    "wherever the wheelchair stands"
                )
        out.append(bindings)
    unmet = first_unmet(lib, world, [(s.template, s.object) for s in specs], out)
    if unmet is not None:
        i, why = unmet
        spec = specs[i]
        where = f"{spec.where}: " if spec.where else f"task {i + 1}, " if len(specs) > 1 else ""
        raise UsageError(f"{where}{why}")
    return out


def run_tasks(
    lib: RuntimeLibrary,
    world: WorldState,
    specs: Sequence[TaskSpec],
    *,
    model: UserModel,
    seed: int = 0,
    replay: Sequence[InputRow] | None = None,
    timeout: float = 60.0,
    progress: Callable[[str, bool], None] | None = None,
    sim: Simulation | None = None,
    bindings: Sequence[Mapping[str, str]] | None = None,
    interface: Any = None,
    wrap: Callable[[Any], Any] | None = None,
) -> tuple[Simulation, list[TaskResult]]:
    """Run the tasks in order on one simulation.

    Args:
        sim: The simulation to run on; built here (after the checks) when ``None``.
        progress: Called with a status line about once a simulated second, and with
            ``done=True`` and the outcome when a task ends.
        bindings: :func:`plan_tasks`'s result, when the caller has checked the tasks already.
        interface: A :class:`~sctkit.emg.source.SemgInterface` the simulated user's commands
            go through (``--user semg``); ``None``: the user's device gives them directly.
        wrap: Puts each task's simulated user behind another source (``--user tablet``: a
            person who selects the task on the tablet, :class:`~sctkit.gui.person.TabletUser`).

    After a task fails, the next ones still run while their PDDL precondition holds in the
    world state (what task inference would offer now, as a user would go on); one that is not
    possible any more is reported as failed, with why, without running.
    """
    from sctkit.runtime.staging import put_in_hand

    all_bindings = plan_tasks(lib, world, specs) if bindings is None else bindings
    sim = sim or Simulation(lib, world)
    inference = TaskInference(lib, world)
    results: list[TaskResult] = []
    spots: dict[str, Any] = {}
    shared = Replay(replay) if replay is not None else None
    try:
        for spec, task_bindings in zip(specs, all_bindings, strict=True):
            n = int(lib.fsm(spec.template, world.object(spec.object).object)["inputs"])
            user: Any = shared or SimulatedUser(
                model, n, 1.0 / SCT_RATE_HZ, seed=seed + 7919 * len(results)
            )
            if interface is not None and shared is None:
                from sctkit.emg.source import SemgUser

                user = SemgUser(user, interface)
            if wrap is not None and shared is None:
                user = wrap(user)
            label = f"{spec.template}({spec.object})"

            def failed(
                why: str,
                outcome: str,
                label: str = label,
                template: str = spec.template,
                bindings: Mapping[str, str] = task_bindings,
            ) -> None:
                touched, deepest, where = sim.take_person_contacts()
                if touched:
                    why = (
                        f"the robot touched the person ({touched}, "
                        f"{deepest * 1000:.0f} mm: {where}); {why}"
                    )
                result = TaskResult(
                    label,
                    template,
                    bindings,
                    "failed",
                    why,
                    person_contacts=touched,
                    person_penetration=deepest,
                    person_where=where,
                )
                sim.results.append(result)
                results.append(result)
                if progress is not None:
                    progress(f"{label}: {outcome} ({why})", True)

            if any(r.failed for r in results):
                why_not = _not_possible(inference, spec.template, task_bindings)
                if why_not:
                    failed(why_not, "not run")
                    continue
            elif (hand := holding_hand(lib, spec.template)) and sim.held != spec.object:
                sim.release()
                put_in_hand(lib, world, spec.object, task_bindings[hand])
                t_ee_obj = world.object(spec.object).T_ee_obj
                if t_ee_obj is None:  # put_in_hand attaches it at the first grasp
                    raise UsageError(f"'{spec.object}' has no grasp to hold it by")
                sim.put_in_hand(spec.object, t_ee_obj)
                if sim.perceived is not None:  # put there at the database's grasp: known
                    sim.perceived.grasped.add(spec.object)
            # the home button between tasks: with the hand free, or after a task whose template
            # asks for it (park_after: drinking leaves the wrist turned half round); a held
            # object rides along
            free = sim.held is None and not needs_held_object(lib, spec.template)
            if results and (free or _parks_after(lib, world, results[-1])):
                sim.park()
            # where each free object stands before a task picks it up: putting it down later,
            # the simulated person aims there (the 'spot' measure)
            so = sim.scene.objects.get(spec.object)
            if so is not None and so.kind == "free" and sim.held != spec.object:
                spots[spec.object] = sim.scene.object_pose(sim.data, spec.object)[:3, 3].copy()
            planned = task_id(spec.template, task_bindings)
            while True:
                started, why = sim.reach(
                    spec.template, task_bindings, user=user, inference=inference, timeout=timeout
                )
                chosen = sim.coordinator.state.task
                if not started or chosen in (None, planned):
                    break
                # the user started another task on the tablet: it runs, then the plan goes on
                other = inference.task(chosen)
                _run_one(
                    sim, other.template, dict(other.bindings), user, timeout, spots, progress,
                    inference, results,
                )  # fmt: skip
            if not started:
                failed(why, "FAILED")
                continue
            _run_one(
                sim, spec.template, task_bindings, user, timeout, spots, progress, inference,
                results,
            )  # fmt: skip
    finally:
        inference.close()
    return sim, results


def _run_one(
    sim: Simulation,
    template: str,
    bindings: Mapping[str, str],
    user: Any,
    timeout: float,
    spots: Mapping[str, Any],
    progress: Callable[[str, bool], None] | None,
    inference: TaskInference,
    results: list[TaskResult],
) -> None:
    """Run one started task, reporting its progress and result."""
    label = f"{template}({bindings['object']})"

    def tick(t: float) -> None:
        if progress is not None:
            state = sim.samples[-1].state if sim.samples else ""
            progress(f"{label}: {t:4.0f} s  {state}", False)

    result = sim.run_task(
        template,
        bindings,
        user=user,
        timeout=timeout,
        spots={b: spots[i] for b, i in bindings.items() if i in spots},
        progress=tick,
        inference=inference,
    )
    results.append(result)
    if progress is not None:
        word = {"ok": "ok", "done": "done"}.get(result.outcome, "FAILED")
        progress(f"{label}: {word} ({result.reason})", True)


def _parks_after(lib: RuntimeLibrary, world: WorldState, result: TaskResult) -> bool:
    """Whether the template of a task that ran asks for the arm home after it."""
    cls = world.object(result.bindings["object"]).object
    return bool(lib.fsm(result.template, cls).get("park_after"))


def _not_possible(inference: TaskInference, template: str, bindings: Mapping[str, str]) -> str:
    """Why a task cannot be started now (its precondition fails), or ``""``."""
    for task in inference.tasks:
        if task.template == template and dict(task.bindings) == dict(bindings):
            status = inference.cycle(np.eye(4)).status(task.id)
            if status.applicable:
                return ""
            return "not possible after the failure: " + "; ".join(status.why_not)
    return "not possible after the failure: the world offers no such task"
