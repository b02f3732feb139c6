"""``sct bench``: the performance budgets of DESIGN.md, measured side by side in one run.

Each benchmark returns a JSON-ready dict with its figures, the budget and whether it is met.
Timings are medians over many repetitions (the machine is shared and noisy); nothing here is
asserted in tests.
"""

from __future__ import annotations

import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sctkit.errors import UsageError

BUDGETS = {
    "validate_cold_s": 1.0,
    "sct_step_us": 100.0,
    "inference_cycle_ms": 2.0,
    "control_tick_over_mj_step": 5.0,
    "closed_loop_real_time_factor": 10.0,
    "editor_update_ms": 50.0,
    "emg_decode_us": 200.0,
    "step_row_us": 20.0,
    "perception_cycle_ms": 100.0,
    "perceived_real_time_factor": 3.0,
    "person_contacts": 0,
    "boundary_penetration_m": 0.01,
    "sweep_throughput_2_over_1": 1.8,
}
"""The budgets of DESIGN.md that this module measures."""


@dataclass(frozen=True)
class Target:
    """What the benchmarks run: a world, a task and its object, a scenario (``sct bench``'s
    options, whose defaults its ``--help`` shows)."""

    world: str
    task: str
    obj: str
    scenario: str


def validate_cold(runs: int = 7) -> dict[str, Any]:
    """``sct validate`` of the bundled library in fresh processes (wall time)."""
    sct = shutil.which("sct")
    cmd = [sct, "validate"] if sct else [sys.executable, "-m", "sctkit", "validate"]
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    median = statistics.median(times)
    return {
        "median_s": round(median, 4),
        "min_s": round(min(times), 4),
        "runs": runs,
        "budget_s": BUDGETS["validate_cold_s"],
        "ok": median <= BUDGETS["validate_cold_s"],
    }


def fifty_objects(lib: Any, world: str, total: int = 50) -> Any:
    """A world with more instances of its own objects, ``total`` in all: 15 more of each free
    object that offers tasks, 2 more of each other one that does, the rest surfaces (objects
    that offer none but stand in the world)."""
    from sctkit.runtime import se3
    from sctkit.runtime.world_state import WorldState

    ws = WorldState.from_world(lib, world)
    offered = {o for _, o in lib.fsms}
    kinds = sorted({o.object for o in ws.objects.values() if o.pose is not None})
    extra = [(o, 15 if _is_free(lib, o) else 2) for o in kinds if o in offered]
    rest = [o for o in kinds if o not in offered]
    plan = [o for o, n in extra for _ in range(n)]
    while rest and len(ws.objects) + len(plan) < total:
        plan.append(rest[len(plan) % len(rest)])
    for i, obj in enumerate(plan[: max(0, total - len(ws.objects))]):
        ws.anchor(obj, pose=se3.make([0.8 + 0.15 * (i % 6), -0.6 + 0.2 * (i // 6), 0.75]))
    tables = [o.name for o in ws.objects_of("_table")]
    for k, graspable in enumerate(ws.objects_of("_graspable")):
        if not any(f[0] == "on" for f in ws.facts_about(graspable.name)):
            ws.add_fact(("on", graspable.name, tables[k % len(tables)]))
    return ws


def _is_free(lib: Any, obj: str) -> bool:
    """Whether a database object is graspable (a free body in the scene)."""
    cls = lib.objects[obj]["class"]
    return bool(lib.is_subclass(cls, "_graspable"))


def sct_steps(lib: Any, target: Target, *, min_samples: int = 600) -> dict[str, Any]:
    """Median µs of one SCT step per bundled template, over scripted runs to the end state."""
    from sctkit.runtime.scripted import ScriptedUser
    from sctkit.runtime.staging import start_scripted
    from sctkit.runtime.world_state import WorldState

    per_template: dict[str, float] = {}
    for template, obj in sorted({t: (t, o) for t, o in sorted(lib.fsms)}.values()):
        samples: list[float] = []
        while len(samples) < min_samples:
            run = start_scripted(lib, template, obj, WorldState.from_world(lib, target.world))
            user = ScriptedUser(run.interpreter)
            for _ in range(3000):
                u, readings = user.command()
                t0 = time.perf_counter()
                step = run.step(u, readings)
                samples.append(time.perf_counter() - t0)
                if step.finished:
                    break
        per_template[template] = round(statistics.median(samples) * 1e6, 2)
    worst = max(per_template.values())
    return {
        "median_us": per_template,
        "worst_us": worst,
        "budget_us": BUDGETS["sct_step_us"],
        "ok": worst <= BUDGETS["sct_step_us"],
    }


def inference_cycle(lib: Any, target: Target, *, cycles: int = 400) -> dict[str, Any]:
    """One task-inference cycle with 50 objects and all templates; steady and after a move."""
    from sctkit.runtime import se3
    from sctkit.runtime.inference import TaskInference

    ws = fifty_objects(lib, target.world)
    moved_obj = next(o.name for o in ws.objects.values() if _is_free(lib, o.object))
    ti = TaskInference(lib, ws)
    x = se3.make([0.75, -0.3, 0.8])
    ti.cycle(x)
    steady: list[float] = []
    moved: list[float] = []
    for k in range(cycles):
        if k % 2:
            ws.move(moved_obj, se3.make([0.85, -0.10 + 1e-4 * k, 0.75]))
        t0 = time.perf_counter()
        ti.cycle(x)
        (moved if k % 2 else steady).append(time.perf_counter() - t0)
    s, m = statistics.median(steady) * 1e3, statistics.median(moved) * 1e3
    return {
        "objects": len(ws.objects),
        "grounded_tasks": len(ti.tasks),
        "median_ms": round(s, 4),
        "median_ms_after_a_pose_change": round(m, 4),
        "budget_ms": BUDGETS["inference_cycle_ms"],
        "ok": max(s, m) <= BUDGETS["inference_cycle_ms"],
    }


def control_loop(lib: Any, target: Target, *, ticks: int = 3000) -> dict[str, Any]:
    """Bare ``mj_step`` of the kitchen scene, the 1 kHz control tick (interpolator + impedance
    controller, without ``mj_step``) side by side, their ratio, and the real-time factor of
    plant + control + SCT step (30 Hz) + task inference (10 Hz) on one core. The controller
    alone is timed on both paths in the same ticks: compiled (``controller_us``, numba) and the
    numpy statement of the law (``controller_numpy_path_us``). The closed loop runs as the
    simulation does: the 1 kHz ticks between two 30 Hz steps in one compiled call
    (:meth:`~sctkit.sim.runner.ControlLoop.advance`), whose whole tick, ``mj_step`` included,
    is ``compiled_tick_with_mj_step_us``."""
    import mujoco

    from sctkit.control.impedance import ImpedanceController
    from sctkit.control.interpolator import FrameInterpolator
    from sctkit.runtime.inference import TaskInference
    from sctkit.runtime.scripted import ScriptedUser
    from sctkit.runtime.staging import start_scripted
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.runner import ControlLoop
    from sctkit.sim.scene import build_scene

    world = WorldState.from_world(lib, target.world)
    scene = build_scene(lib, world)
    m, d = scene.model, scene.make_data("home")
    bare = []
    for _ in range(ticks):
        t0 = time.perf_counter()
        mujoco.mj_step(m, d)
        bare.append(time.perf_counter() - t0)
    d = scene.make_data("home")
    ctl = ImpedanceController(m)
    ctl.compute(d.qpos, d.qvel, 0.0)
    home = ctl.last["ee_pose"].copy()
    interp = FrameInterpolator(home, t0=0.0)
    ctl.set_target(home, 0.0)
    reference = ImpedanceController(m)  # the numpy statement of the law, side by side
    reference.jit = False
    reference.set_target(home, 0.0)
    tick, tick_ctl, tick_numpy = [], [], []
    for k in range(ticks):
        t = k * m.opt.timestep
        t0 = time.perf_counter()
        if k % 33 == 0:
            interp.set_target(home, t)
        pose, _ = interp.step(t)
        tc = time.perf_counter()
        ctl.set_target(pose, t)
        tau = ctl.compute(d.qpos, d.qvel, t)
        d.ctrl[ctl.actuators] = tau / ctl.gear
        t1 = time.perf_counter()
        reference.set_target(pose, t)
        reference.compute(d.qpos, d.qvel, t)
        tick.append(t1 - t0)
        tick_ctl.append(t1 - tc)
        tick_numpy.append(time.perf_counter() - t1)
        mujoco.mj_step(m, d)
    # the compiled ticks (ControlLoop.advance, as the simulation runs them): the whole tick,
    # mj_step included, holding the home pose in 30 Hz chunks
    d = scene.make_data("home")
    interp.reset(home, 0.0)
    ctl = ImpedanceController(m)
    ctl.set_target(home, 0.0)
    loop = ControlLoop(m, d, ctl, interpolator=interp)
    loop.advance(0.033)  # the first call loads (or compiles) the loop
    n0, t0 = loop.ticks, time.perf_counter()
    for k in range(2, ticks // 33 + 2):
        loop.advance(k * 0.033)
    compiled_tick = (time.perf_counter() - t0) / (loop.ticks - n0)
    # closed loop: everything at its rate, for `ticks` simulated milliseconds
    d = scene.make_data("home")
    interp.reset(home, 0.0)
    ctl = ImpedanceController(m)
    ctl.set_target(home, 0.0)
    loop = ControlLoop(m, d, ctl, interpolator=interp)
    inference = TaskInference(lib, world)
    # the steady state: the first SCT step and inference cycle of a process pay one-time
    # costs (~40 ms: lazy imports, first calls), which a 3 s run would count 13 times over
    warm = start_scripted(lib, target.task, target.obj, world)
    warm.step(*ScriptedUser(warm.interpreter).command())
    inference.cycle(warm.interpreter.x)
    run = start_scripted(lib, target.task, target.obj, world)
    user = ScriptedUser(run.interpreter)
    dt = m.opt.timestep
    t_start, cpu_start = time.perf_counter(), time.thread_time()
    k = 0
    while k < ticks:
        if k % 100 == 0:
            inference.cycle(run.interpreter.x)
        if k % 33 == 0 and not run.finished:
            run.step(*user.command())
            interp.set_target(home, k * dt)
        k = min(ticks, (k // 33 + 1) * 33, (k // 100 + 1) * 100)
        loop.advance(k * dt)
    wall = time.perf_counter() - t_start
    cpu = time.thread_time() - cpu_start
    rtf = ticks * m.opt.timestep / wall
    step_us = statistics.median(bare) * 1e6
    tick_us = statistics.median(tick) * 1e6
    ratio = tick_us / step_us
    return {
        "scene": target.world,
        "nq": int(m.nq),
        "nv": int(m.nv),
        "mj_step_us": round(step_us, 2),
        "control_tick_us": round(tick_us, 2),
        "controller_us": round(statistics.median(tick_ctl) * 1e6, 2),
        "controller_numpy_path_us": round(statistics.median(tick_numpy) * 1e6, 2),
        "controller_compiled": ctl.jit,
        "compiled_tick_with_mj_step_us": round(compiled_tick * 1e6, 2),
        "compiled_loop": loop.fast,
        "ratio": round(ratio, 2),
        "ratio_budget": BUDGETS["control_tick_over_mj_step"],
        "closed_loop_real_time_factor": round(rtf, 2),
        # the same run on this thread's CPU time (wall less the core given to other
        # processes), and the most the plant allows: bare mj_step's real-time factor
        "closed_loop_cpu_real_time_factor": round(ticks * m.opt.timestep / cpu, 2),
        "bare_mj_step_real_time_factor": round(1e6 * m.opt.timestep / step_us, 2),
        "real_time_factor_budget": BUDGETS["closed_loop_real_time_factor"],
        "ok": ratio <= BUDGETS["control_tick_over_mj_step"]
        and rtf >= BUDGETS["closed_loop_real_time_factor"],
        "note": "closed loop: the SCT target drives the interpolator only from issue 5 on; "
        "here the controller tracks the home pose while the SCT and inference run at rate",
    }


def full_task(lib: Any, target: Target) -> dict[str, Any]:
    """The closed-loop real-time factor of a whole ``pick`` with everything in the loop:
    reach in direct control, task inference (10 Hz), the SCT interpreter and simulated user
    (30 Hz), interpolator, controller and plant (1 kHz); and where the time goes, in ms per
    simulated second (:meth:`~sctkit.run.simulation.Simulation.components_ms_per_s`, the
    compiled loop's clocks on)."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks
    from sctkit.run.simulation import Simulation
    from sctkit.runtime.world_state import WorldState

    world = WorldState.from_world(lib, target.world)
    sim = Simulation(lib, world)
    sim.loop.timer[0] = 1.0
    sim, results = run_tasks(
        lib, world, [TaskSpec(target.task, target.obj)], model=USER_MODELS["default"], seed=0,
        sim=sim,
    )  # fmt: skip
    rtf = sim.time / sim.wall
    return {
        "task": f"{target.task}({target.obj})",
        "success": results[0].success,
        "simulated_s": round(sim.time, 2),
        "wall_s": round(sim.wall, 2),
        "real_time_factor": round(rtf, 2),
        "cpu_s": round(sim.cpu, 2),
        "cpu_real_time_factor": round(sim.time / sim.cpu, 2),
        "total_ms_per_s": round(sim.wall / sim.time * 1e3, 3),
        "components_ms_per_s": sim.components_ms_per_s(),
        "budget": BUDGETS["closed_loop_real_time_factor"],
        "ok": rtf >= BUDGETS["closed_loop_real_time_factor"]
        and sim.time / sim.cpu >= BUDGETS["closed_loop_real_time_factor"],
    }


def seed_sweep(
    lib: Any,
    target: Target,
    *,
    seeds: int = 10,
    perceived: bool = False,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """A bundled scenario (``--scenario``) with the default user on ``seeds`` seeds: how often
    each task succeeds (issue 5: every task on at least 9 of 10 seeds), and each failure with
    its seed and reason (what to trace next). A task that cannot run after a failure (its
    precondition does not hold) counts as failed. ``perceived``: the world state from
    perception (``sct run --perception sim``; issue 23: the same rates, at >= 3x real time on
    one core)."""
    from sctkit.dsl.library import bundled_root
    from sctkit.run.perceived import PerceivedWorld
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import load_scenario, run_tasks
    from sctkit.run.simulation import Simulation
    from sctkit.runtime.world_state import WorldState

    _, world_name, specs = load_scenario(bundled_root() / "scenarios" / f"{target.scenario}.yaml")
    wins: dict[str, int] = {f"{s.template}({s.object})": 0 for s in specs}
    failures: list[dict[str, Any]] = []
    simulated = wall = 0.0
    for seed in range(seeds):
        world = WorldState.from_world(lib, world_name)
        model = USER_MODELS["default"]
        if perceived:
            sim = Simulation(lib, world)
            sim.perceived = seen = PerceivedWorld(sim, seed=seed)
            sim, results = run_tasks(lib, world, specs, model=model, seed=seed, sim=sim)
            seen.close()
        else:
            sim, results = run_tasks(lib, world, specs, model=model, seed=seed)
        simulated, wall = simulated + sim.time, wall + sim.wall
        for r in results:
            wins[r.task] += int(r.success)
            if not r.success:
                failures.append({"seed": seed, "task": r.task, "reason": r.reason})
        if progress:
            name = "perceived_sweep" if perceived else "seed_sweep"
            progress(f"{name} seed {seed}: {sum(r.success for r in results)}/{len(specs)}")
    worst = min(wins.values())
    rtf = simulated / wall
    budget, ok = "every task on >= 90 % of the seeds", worst >= 0.9 * seeds
    if perceived:
        budget += f", >= {BUDGETS['perceived_real_time_factor']:g}x real time"
        ok = ok and rtf >= BUDGETS["perceived_real_time_factor"]
    return {
        "scenario": target.scenario,
        "seeds": seeds,
        "successes": wins,
        "failures": failures,
        "real_time_factor": round(rtf, 2),
        "budget": budget,
        "ok": ok,
    }


def _first_cone(template: Any) -> tuple[str | int, ...]:
    """The path of the first constraint with a half angle (a cone) of a template's data."""
    for state, data in template["states"].items():
        for i, c in enumerate((data or {}).get("active_constraints") or []):
            if "half_angle" in c:
                return ("states", state, "active_constraints", i, "half_angle")
    raise UsageError("sct bench --task: the editor's benchmark needs a template with a cone")


def editor_update(target: Target, *, updates: int = 40) -> dict[str, Any]:
    """``sct edit``: server-side update after a parameter change (re-validate, re-compile and
    redraw the selected state in the viser scene), median over ``updates`` changes of the cone's
    half angle (its first cone) of a copy of the task's template, each to a value not used
    before (issue 6: ≤ 50 ms)."""
    import tempfile
    from pathlib import Path

    from sctkit.dsl.library import bundled_root
    from sctkit.edit.document import parse_value
    from sctkit.edit.model import EditorModel, Parameter
    from sctkit.edit.server import EditorServer

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{target.task}.yaml"
        shutil.copy(bundled_root() / "templates" / f"{target.task}.yaml", path)
        model = EditorModel(path)
        server = EditorServer(model, port=0, scene=False, log=lambda _: None)
        try:
            key = _first_cone(model.validation.document.data)
            param = Parameter(key, "half_angle", "20deg")
            times = []
            for k in range(updates):
                # a new value each time, as an author's edits are: a value seen before would be
                # served by the loader's content cache and time a lookup, not a re-check
                value = parse_value(f"{20 + 10 * (k + 1) / updates:.4f}deg")
                t0 = time.perf_counter()
                server._changed(param, value)
                times.append(time.perf_counter() - t0)
        finally:
            server.close()
            model.close()
    median = statistics.median(times) * 1e3
    return {
        "template": target.task,
        "updates": updates,
        "median_ms": round(median, 2),
        "max_ms": round(max(times) * 1e3, 2),
        "budget_ms": BUDGETS["editor_update_ms"],
        "ok": median <= BUDGETS["editor_update_ms"],
    }


def _emg_stream(seconds: float = 30.0) -> tuple[Any, Any]:
    """The decoder of synthetic person 0 (8 channels; trained first, not timed) and the
    bias-removed counts of a free session of theirs."""
    from sctkit.emg.features import remove_bias
    from sctkit.emg.signals import Person, free_session
    from sctkit.emg.source import trained

    dec = trained(8, 0).decoder
    s = free_session(Person.synthetic(8, 0), seed=99, duration=seconds)
    return dec, remove_bias(s.counts, dec.bias)


def emg_features(*, samples: int = 20_000) -> dict[str, Any]:
    """µs per sample of the online Hudgins features (MAV, WL, ZC, SSC over 150 samples) for 8
    channels: one sample at a time (as at 1 kHz) and in blocks of 33 (one SCT step's worth)."""
    from sctkit.emg.features import OnlineFeatures

    dec, x = _emg_stream()
    x = x[:samples]
    f = OnlineFeatures(8, dec.eps)
    single = []
    for row in x:
        t0 = time.perf_counter()
        f.push_one(row)
        single.append(time.perf_counter() - t0)
    f.reset()
    block = []
    for i in range(0, len(x) - 33, 33):
        t0 = time.perf_counter()
        f.push(x[i : i + 33])
        block.append((time.perf_counter() - t0) / 33)
    return {
        "channels": 8,
        "window": 150,
        "median_us_per_sample": round(statistics.median(single) * 1e6, 2),
        "median_us_per_sample_in_blocks_of_33": round(statistics.median(block) * 1e6, 2),
        "ok": True,
        "note": "no budget of its own: part of emg_decode's",
    }


def emg_decode(*, samples: int = 20_000) -> dict[str, Any]:
    """µs per full sEMG decode step, 8 channels: one sample's features, activity gate, the 3
    GPs (subset of data) and the trigger classifier, at 1 kHz over a free session (the
    budget holds for the steps with the gate open, where the GPs run). Also the interface's
    30 Hz step (33 samples of synthetic muscles, their features, one decode) for sct run."""
    from sctkit.emg.features import OnlineFeatures
    from sctkit.emg.source import SemgInterface

    dec, x = _emg_stream()
    f = OnlineFeatures(8, dec.eps)
    active: list[float] = []
    idle: list[float] = []
    for row in x[:samples]:
        t0 = time.perf_counter()
        _, _, on = dec.step(f.push_one(row))
        (active if on else idle).append(time.perf_counter() - t0)
    iface = SemgInterface(seed=0)
    step30 = []
    rng = np.random.default_rng(0)
    for k in range(300):
        u = np.clip(rng.normal(0, 0.5, 3), -1, 1) if (k // 30) % 2 else np.zeros(3)
        t0 = time.perf_counter()
        iface.decode(u, False, k / 30)
        step30.append(time.perf_counter() - t0)
    full = statistics.median(active) * 1e6
    return {
        "channels": 8,
        "gp_points": int(dec.inducing.shape[0]),
        "median_us_active": round(full, 2),
        "median_us_below_threshold": round(statistics.median(idle) * 1e6, 2) if idle else None,
        "active_fraction": round(len(active) / max(1, len(active) + len(idle)), 3),
        "interface_step_30hz_us": round(statistics.median(step30) * 1e6, 1),
        "budget_us": BUDGETS["emg_decode_us"],
        "ok": full <= BUDGETS["emg_decode_us"],
    }


BENCHMARKS = (
    "validate_cold",
    "sct_step",
    "inference_cycle",
    "control_loop",
    "full_task",
    "seed_sweep",
    "editor_update",
    "emg_features",
    "emg_decode",
    "step_stream",
    "perception_cycle",
    "perceived_sweep",
    "person_safety",
    "sweep_scaling",
)
"""The benchmarks of :func:`run_all`, in the order they run (``sct bench --only``)."""


def step_stream(lib: Any, target: Target, *, rows: int = 200_000) -> dict[str, Any]:
    """``sct step`` over input files of ``rows`` and ``rows // 4`` rows, written to a file as
    the command does: the time per row (the budget: all of it, on this file), its share outside
    the interpreter (reading, checking, formatting and writing), and the peak memory traced at
    both lengths (it must not grow with the file: the rows are streamed)."""
    import math
    import tempfile
    import tracemalloc
    from pathlib import Path

    from sctkit.files import atomic_writer
    from sctkit.runtime.stepping import StepStream

    def one(n: int, folder: Path, trace: bool) -> tuple[float, float, int]:
        path = folder / f"in{n}.csv"
        with path.open("w", encoding="utf-8") as fh:
            fh.write("t,u0,u1,u2,trigger\n")
            for i in range(n):
                fh.write(f"{i / 30:.5f},{math.sin(i / 50):.3f},{math.cos(i / 70):.3f},0.1,0\n")
        stream = StepStream(lib, target.task, target.obj, target.world, path)
        step = stream.run.step
        in_step = [0.0]

        def timed(*args: Any) -> Any:
            t0 = time.perf_counter()
            out = step(*args)
            in_step[0] += time.perf_counter() - t0
            return out

        if not trace:
            stream.run.step = timed  # type: ignore[method-assign,assignment]
        else:
            tracemalloc.start()
        t0 = time.perf_counter()
        with atomic_writer(folder / f"out{n}.csv") as out:
            for line in stream.lines():
                out.write(line)
        wall = time.perf_counter() - t0
        peak = 0
        if trace:
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        return wall / n * 1e6, (wall - in_step[0]) / n * 1e6, peak

    with tempfile.TemporaryDirectory() as tmp:
        total_us, io_us, _ = one(rows, Path(tmp), False)
        # memory, traced (slowly) on two shorter files: it must not grow with the length
        short = one(rows // 16, Path(tmp), True)[2]
        longer = one(rows // 4, Path(tmp), True)[2]
    return {
        "rows": rows,
        "us_per_row": round(total_us, 2),
        "io_us_per_row": round(io_us, 2),
        "interpreter_us_per_row": round(total_us - io_us, 2),
        "peak_kib_rows_16th": round(short / 1024, 1),
        "peak_kib_rows_quarter": round(longer / 1024, 1),
        "budget_us": BUDGETS["step_row_us"],
        "ok": total_us <= BUDGETS["step_row_us"] and longer <= 1.5 * short + 2**20,
    }


def perception_cycle(lib: Any, target: Target, *, cycles: int = 30) -> dict[str, Any]:
    """One perception cycle (render colour, depth and segmentation; detect; localize each
    detection) on the world's start view: wall time (Mesa's renderer draws on threads of its
    own, which this thread's CPU time would leave out), median of ``cycles``."""
    import sctkit.sim  # noqa: F401 - MUJOCO_GL before mujoco loads
    from sctkit.perception.pipeline import ScenePerception
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.plant import Plant

    perception = ScenePerception(Plant(lib, WorldState.from_world(lib, target.world)))
    try:
        perception.cycle()  # the renderer's first frame compiles its shaders
        stages: dict[str, list[float]] = {}
        totals, cpu, seen = [], [], 0
        for _ in range(cycles):
            t0, c0 = time.perf_counter(), time.thread_time()
            cycle = perception.cycle()
            totals.append((time.perf_counter() - t0) * 1e3)
            cpu.append((time.thread_time() - c0) * 1e3)
            seen = max(seen, len(cycle.poses))
            for k, v in cycle.ms.items():
                stages.setdefault(k, []).append(v)
    finally:
        perception.close()
    median = statistics.median(totals)
    return {
        "world": target.world,
        "objects_localized": seen,
        "median_ms": round(median, 2),
        "max_ms": round(max(totals), 2),
        "median_thread_cpu_ms": round(statistics.median(cpu), 2),
        **{f"{k}_ms": round(statistics.median(v), 2) for k, v in stages.items()},
        "budget_ms": BUDGETS["perception_cycle_ms"],
        "ok": median <= BUDGETS["perception_cycle_ms"],
    }


SAFETY_USERS = ("stubborn:push=body", "tremor:push=body")
"""The users of :func:`person_safety`: having driven and reached to the task as intended, in
the template's states each drives the EE at the nearest part of their own body, at full
deflection or with a tremor."""


def _unmet_facts(
    lib: Any, world: Any, template: str, obj: str, bindings: Mapping[str, str]
) -> tuple[tuple[Any, ...], ...]:
    """The facts of the template's precondition the world lacks, as ``(true?, predicate,
    *args)``: an object the task needs in the hand is put there, as ``sct run`` does."""
    from sctkit.runtime.staging import holding_hand, put_in_hand

    w = world.copy()
    hand = holding_hand(lib, template)
    if hand is not None and not w.holds("grasped", obj, bindings[hand]):
        put_in_hand(lib, w, obj, bindings[hand])
    out = []
    for lit in lib.templates[template].precondition:
        args = tuple(bindings[a] for a in lit.args)
        if w.holds(lit.predicate, *args) != lit.positive:
            out.append((lit.positive, lit.predicate, *args))
    return tuple(out)


def _set_facts(world: Any, facts: Sequence[tuple[Any, ...]]) -> None:
    for positive, *fact in facts:
        (world.add_fact if positive else world.remove_fact)(tuple(fact))


def _safety_episode(job: tuple[Any, ...]) -> dict[str, Any]:
    """One episode of :func:`person_safety` (in a worker process)."""
    from sctkit.run.person import parse_user_model
    from sctkit.run.scenario import TaskSpec, run_tasks
    from sctkit.runtime.library import RuntimeLibrary
    from sctkit.runtime.world_state import WorldState

    world_name, template, obj, facts, user_seed, timeout = job
    user, seed = str(user_seed).rsplit("#", 1)
    lib = _worker_lib(RuntimeLibrary)
    world = WorldState.from_world(lib, world_name)
    _set_facts(world, facts)
    t0 = time.perf_counter()
    sim, results = run_tasks(
        lib,
        world,
        [TaskSpec(template, obj)],
        model=parse_user_model(user),
        seed=int(seed),
        timeout=timeout,
    )
    sim.take_person_contacts()
    return {
        "task": f"{template}({obj})",
        "user": user,
        "seed": int(seed),
        "outcome": results[0].outcome if results else "failed",
        "person_contacts": sim.person_total,
        "person_penetration_m": sim.person_worst,
        "person_where": [f"{seg} by {geom}" for seg, geom in sim.person_met.items()],
        "boundary_penetration_m": sim.worst_penetration,
        "simulated_s": sim.time,
        "wall_s": time.perf_counter() - t0,
    }


_LIB: Any = None


def _worker_lib(cls: Any) -> Any:
    """The bundled library, compiled once per worker process."""
    global _LIB
    if _LIB is None:
        _LIB = cls.bundled()
    return _LIB


def person_safety(
    lib: Any,
    target: Target,
    *,
    episodes: int = 1000,
    jobs: int = 2,
    timeout: float = 30.0,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Issue 24: ``episodes`` episodes of users who push at their own body (:data:`SAFETY_USERS`)
    over every template that can start in the world (one task each, its object in the hand
    where it needs one; ``timeout`` s to reach and as much for the task), on ``jobs`` processes:
    no contact of the robot with the person, and no workspace boundary penetrated by more than
    1 cm (clearances included). Reports the worst episodes, to reproduce with ``sct run``."""
    from concurrent.futures import ProcessPoolExecutor

    from sctkit.errors import UsageError
    from sctkit.run.scenario import TaskSpec, plan_tasks
    from sctkit.runtime.staging import task_bindings
    from sctkit.runtime.world_state import WorldState

    world = WorldState.from_world(lib, target.world)
    tasks: list[tuple[str, str, tuple[tuple[Any, ...], ...]]] = []
    skipped: list[str] = []
    for template in sorted(lib.templates):
        for inst in sorted(world.objects):
            try:
                bindings = task_bindings(lib, world, template, inst, {})
            except UsageError:
                continue  # not an object of the template's class
            facts = _unmet_facts(lib, world, template, inst, bindings)
            w = world.copy()
            _set_facts(w, facts)
            try:
                plan_tasks(lib, w, [TaskSpec(template, inst)])
            except UsageError:
                skipped.append(f"{template}({inst})")
                continue
            tasks.append((template, inst, facts))
    if not tasks:
        raise UsageError(f"sct bench person_safety: no task can start in world '{target.world}'")
    jobs_list = [
        (
            target.world,
            *tasks[i % len(tasks)],
            f"{SAFETY_USERS[(i // len(tasks)) % 2]}#{i}",
            timeout,
        )
        for i in range(episodes)
    ]
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for row in pool.map(_safety_episode, jobs_list, chunksize=4):
            rows.append(row)
            if progress and len(rows) % 20 == 0:
                touched = sum(r["person_contacts"] > 0 for r in rows)
                worst = max(r["boundary_penetration_m"] for r in rows)
                progress(
                    f"person_safety {len(rows)}/{episodes}: {touched} with contact, deepest "
                    f"{worst * 1000:.1f} mm, {time.perf_counter() - t0:.0f} s"
                )
    contacts = sum(r["person_contacts"] for r in rows)
    deep = [r for r in rows if r["boundary_penetration_m"] > BUDGETS["boundary_penetration_m"]]
    worst = sorted(rows, key=lambda r: -r["boundary_penetration_m"])[:5]
    facts_set = {
        f"{t}({o})": [("" if f[0] else "not ") + " ".join(map(str, f[1:])) for f in facts]
        for t, o, facts in tasks
        if facts
    }
    by_task: dict[str, list[float]] = {}
    for r in rows:
        by_task.setdefault(r["task"], []).append(r["boundary_penetration_m"])
    return {
        "world": target.world,
        "episodes": len(rows),
        "users": list(SAFETY_USERS),
        "tasks": [f"{t}({o})" for t, o, _ in tasks],
        "facts_set": facts_set,
        "not_startable": skipped,
        "person_contacts": contacts,
        "episodes_with_contact": [r for r in rows if r["person_contacts"]][:10],
        "episodes_over_1cm": len(deep),
        "deepest_penetration_m": round(worst[0]["boundary_penetration_m"], 4),
        "deepest_per_task_m": {k: round(max(v), 4) for k, v in by_task.items()},
        "worst": [
            {
                **{k: r[k] for k in ("task", "user", "seed", "outcome")},
                "boundary_penetration_m": round(r["boundary_penetration_m"], 4),
                "reproduce": f"sct run {r['task'].split('(')[0]} --object "
                f"{r['task'].split('(')[1][:-1]} --user {r['user']} --seed {r['seed']} "
                f"--timeout {timeout:g} --perception truth"
                + (" (with the facts set above)" if r["task"] in facts_set else ""),
            }
            for r in worst
        ],
        "simulated_s": round(sum(r["simulated_s"] for r in rows), 1),
        "wall_s": round(time.perf_counter() - t0, 1),
        "budget": "no contact with the person; no boundary penetrated by more than 1 cm",
        "ok": contacts == 0 and not deep,
    }


def sweep_scaling(
    target: Target,
    *,
    seeds: int = 20,
    users: tuple[str, ...] = ("default", "tremor"),
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Issue 25: the same sweep of the task (``seeds`` × ``users`` episodes, 40 by default) at
    ``--jobs 1`` and ``--jobs 2`` side by side, and on a local Ray cluster of 2 CPUs when Ray is
    installed: episodes per minute of each, and the 2-process throughput over the 1-process
    (budget 1.8). The rows must agree, or the figure is not of the same work."""
    from sctkit.run.sweep import NOT_COMPARED, SweepSpec, run_episode, run_local, run_ray

    spec = SweepSpec(
        world=target.world,
        tasks=((target.task, target.obj),),
        target=f"{target.task}({target.obj})",
        users=users,
        seeds=tuple(range(seeds)),
    )
    episodes = spec.episodes()

    def timed(name: str, runner: Callable[[], Any]) -> tuple[float, list[dict[str, Any]]]:
        t0 = time.perf_counter()
        rows = [r for batch in runner() for r in batch]
        wall = time.perf_counter() - t0
        if progress:
            progress(f"sweep_scaling {name}: {len(episodes)} episodes in {wall:.0f} s")
        same = sorted(
            ({k: v for k, v in r.items() if k not in NOT_COMPARED} for r in rows),
            key=lambda r: (r["episode"], r["task_index"]),
        )
        return wall, same

    run_episode(episodes[0])  # this process warm (compiled, cached), as the forks start from it
    one, rows1 = timed("jobs 1", lambda: run_local(episodes, 1))
    two, rows2 = timed("jobs 2", lambda: run_local(episodes, 2))
    out: dict[str, Any] = {
        "task": spec.target,
        "episodes": len(episodes),
        "jobs_1_wall_s": round(one, 1),
        "jobs_2_wall_s": round(two, 1),
        "jobs_1_episodes_per_min": round(60 * len(episodes) / one, 2),
        "jobs_2_episodes_per_min": round(60 * len(episodes) / two, 2),
        "throughput_2_over_1": round(one / two, 2),
        "rows_agree": rows1 == rows2,
        "budget": BUDGETS["sweep_throughput_2_over_1"],
        "ok": one / two >= BUDGETS["sweep_throughput_2_over_1"] and rows1 == rows2,
    }
    try:
        import ray
    except ImportError:
        out["ray"] = "not installed (pip install 'sctkit[ray]')"
        return out
    import os

    os.environ.setdefault("RAY_worker_niceness", "0")  # Ray's default 15 starves on a busy box
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        list(run_ray(episodes[:2], ray))  # the workers' start, not timed
        wall, rows_r = timed("ray", lambda: run_ray(episodes, ray))
    finally:
        ray.shutdown()
    out["ray_wall_s"] = round(wall, 1)
    out["ray_episodes_per_min"] = round(60 * len(episodes) / wall, 2)
    out["ray_over_jobs_1"] = round(one / wall, 2)
    out["ray_rows_agree"] = rows_r == rows1
    return out


def run_all(
    target: Target,
    only: set[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Every benchmark (or those named in ``only``), in one process, one after the other."""
    from sctkit.runtime.library import RuntimeLibrary

    lib = RuntimeLibrary.bundled()
    table: dict[str, Callable[[], dict[str, Any]]] = {
        "validate_cold": validate_cold,
        "sct_step": lambda: sct_steps(lib, target),
        "inference_cycle": lambda: inference_cycle(lib, target),
        "control_loop": lambda: control_loop(lib, target),
        "full_task": lambda: full_task(lib, target),
        "seed_sweep": lambda: seed_sweep(lib, target, progress=progress),
        "editor_update": lambda: editor_update(target),
        "emg_features": emg_features,
        "emg_decode": emg_decode,
        "step_stream": lambda: step_stream(lib, target),
        "perception_cycle": lambda: perception_cycle(lib, target),
        "perceived_sweep": lambda: seed_sweep(lib, target, perceived=True, progress=progress),
        "person_safety": lambda: person_safety(lib, target, progress=progress),
        "sweep_scaling": lambda: sweep_scaling(target, progress=progress),
    }
    out: dict[str, Any] = {"python": sys.version.split()[0], "numpy": np.__version__}
    for name in BENCHMARKS:
        fn = table[name]
        if only and name not in only:
            continue
        if progress:
            progress(name)
        out[name] = fn()
    out["all_ok"] = all(v["ok"] for v in out.values() if isinstance(v, dict))
    return out
