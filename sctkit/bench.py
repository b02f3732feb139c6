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
from collections.abc import Callable
from typing import Any

import numpy as np

BUDGETS = {
    "validate_cold_s": 1.0,
    "sct_step_us": 100.0,
    "inference_cycle_ms": 2.0,
    "control_tick_over_mj_step": 5.0,
    "closed_loop_real_time_factor": 10.0,
}
"""The budgets of DESIGN.md that this module measures."""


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


def fifty_objects(lib: Any) -> Any:
    """The kitchen world with 43 more instances of the bundled objects: 50 objects."""
    from sctkit.runtime import se3
    from sctkit.runtime.world_state import WorldState

    ws = WorldState.from_world(lib, "kitchen")
    extra = [
        ("red_mug", 15),
        ("lab_bottle", 15),
        ("table", 5),
        ("kitchen_drawer", 4),
        ("fridge", 2),
        ("room_door", 2),
    ]
    i = 0
    for obj, n in extra:
        for _ in range(n):
            ws.anchor(obj, pose=se3.make([0.8 + 0.15 * (i % 6), -0.6 + 0.2 * (i // 6), 0.75]))
            i += 1
    tables = [o.name for o in ws.objects_of("_table")]
    for k, graspable in enumerate(ws.objects_of("_graspable")):
        if not any(f[0] == "on" for f in ws.facts_about(graspable.name)):
            ws.add_fact(("on", graspable.name, tables[k % len(tables)]))
    return ws


def sct_steps(lib: Any, *, min_samples: int = 600) -> dict[str, Any]:
    """Median µs of one SCT step per bundled template, over scripted runs to the end state."""
    from sctkit.runtime.scripted import ScriptedUser
    from sctkit.testing import start_scripted

    per_template: dict[str, float] = {}
    for template, obj in sorted({t: (t, o) for t, o in sorted(lib.fsms)}.values()):
        samples: list[float] = []
        while len(samples) < min_samples:
            run = start_scripted(lib, template, obj)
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


def inference_cycle(lib: Any, *, cycles: int = 400) -> dict[str, Any]:
    """One task-inference cycle with 50 objects and all templates; steady and after a move."""
    from sctkit.runtime import se3
    from sctkit.runtime.inference import TaskInference

    ws = fifty_objects(lib)
    ti = TaskInference(lib, ws)
    x = se3.make([0.75, -0.3, 0.8])
    ti.cycle(x)
    steady: list[float] = []
    moved: list[float] = []
    for k in range(cycles):
        if k % 2:
            ws.move("red_mug", se3.make([0.85, -0.10 + 1e-4 * k, 0.75]))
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


def control_loop(lib: Any, *, ticks: int = 3000) -> dict[str, Any]:
    """Bare ``mj_step`` of the kitchen scene, the 1 kHz control tick (interpolator + impedance
    controller, without ``mj_step``) side by side, their ratio, and the real-time factor of
    plant + control + SCT step (30 Hz) + task inference (10 Hz) on one core."""
    import mujoco

    from sctkit.control.impedance import ImpedanceController
    from sctkit.control.interpolator import FrameInterpolator
    from sctkit.runtime.inference import TaskInference
    from sctkit.runtime.scripted import ScriptedUser
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.scene import build_scene
    from sctkit.testing import start_scripted

    world = WorldState.from_world(lib, "kitchen")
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
    tick = []
    for k in range(ticks):
        t = k * m.opt.timestep
        t0 = time.perf_counter()
        if k % 33 == 0:
            interp.set_target(home, t)
        pose, _ = interp.step(t)
        ctl.set_target(pose, t)
        tau = ctl.compute(d.qpos, d.qvel, t)
        d.ctrl[ctl.actuators] = tau / ctl.gear
        tick.append(time.perf_counter() - t0)
        mujoco.mj_step(m, d)
    # closed loop: everything at its rate, for `ticks` simulated milliseconds
    d = scene.make_data("home")
    interp.reset(home, 0.0)
    ctl = ImpedanceController(m)
    ctl.set_target(home, 0.0)
    run = start_scripted(lib, "pick", "red_mug", world)
    user = ScriptedUser(run.interpreter)
    inference = TaskInference(lib, world)
    t_start = time.perf_counter()
    for k in range(ticks):
        t = k * m.opt.timestep
        if k % 100 == 0:
            inference.cycle(run.interpreter.x)
        if k % 33 == 0 and not run.finished:
            run.step(*user.command())
            interp.set_target(home, t)
        pose, _ = interp.step(t)
        ctl.set_target(pose, t)
        d.ctrl[ctl.actuators] = ctl.compute(d.qpos, d.qvel, t) / ctl.gear
        mujoco.mj_step(m, d)
    wall = time.perf_counter() - t_start
    rtf = ticks * m.opt.timestep / wall
    step_us = statistics.median(bare) * 1e6
    tick_us = statistics.median(tick) * 1e6
    ratio = tick_us / step_us
    return {
        "scene": "kitchen",
        "nq": int(m.nq),
        "nv": int(m.nv),
        "mj_step_us": round(step_us, 2),
        "control_tick_us": round(tick_us, 2),
        "ratio": round(ratio, 2),
        "ratio_budget": BUDGETS["control_tick_over_mj_step"],
        "closed_loop_real_time_factor": round(rtf, 2),
        "real_time_factor_budget": BUDGETS["closed_loop_real_time_factor"],
        "ok": ratio <= BUDGETS["control_tick_over_mj_step"]
        and rtf >= BUDGETS["closed_loop_real_time_factor"],
        "note": "closed loop: the SCT target drives the interpolator only from issue 5 on; "
        "here the controller tracks the home pose while the SCT and inference run at rate",
    }


def full_task(lib: Any) -> dict[str, Any]:
    """The closed-loop real-time factor of a whole ``pick`` with everything in the loop:
    reach in direct control, task inference (10 Hz), the SCT interpreter and simulated user
    (30 Hz), interpolator, controller and plant (1 kHz)."""
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.run import TaskSpec, run_tasks
    from sctkit.sim.user import USER_MODELS

    world = WorldState.from_world(lib, "kitchen")
    sim, results = run_tasks(
        lib, world, [TaskSpec("pick", "red_mug")], model=USER_MODELS["default"], seed=0
    )
    rtf = sim.time / sim.wall
    return {
        "task": "pick(red_mug)",
        "success": results[0].success,
        "simulated_s": round(sim.time, 2),
        "wall_s": round(sim.wall, 2),
        "real_time_factor": round(rtf, 2),
        "budget": BUDGETS["closed_loop_real_time_factor"],
        "ok": rtf >= BUDGETS["closed_loop_real_time_factor"],
    }


def seed_sweep(
    lib: Any, *, seeds: int = 10, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """The bundled ``table`` scenario with the default user on ``seeds`` seeds: how often each
    task succeeds (issue 5: every task on at least 9 of 10 seeds). A task after a failed one
    does not run and counts as failed."""
    from sctkit.dsl.library import bundled_root
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.run import load_scenario, run_tasks
    from sctkit.sim.user import USER_MODELS

    _, world_name, specs = load_scenario(bundled_root() / "scenarios" / "table.yaml")
    wins: dict[str, int] = {f"{s.template}({s.object})": 0 for s in specs}
    simulated = wall = 0.0
    for seed in range(seeds):
        world = WorldState.from_world(lib, world_name)
        sim, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=seed)
        simulated, wall = simulated + sim.time, wall + sim.wall
        for r in results:
            wins[r.task] += int(r.success)
        if progress:
            progress(f"seed_sweep seed {seed}: {sum(r.success for r in results)}/{len(specs)}")
    worst = min(wins.values())
    return {
        "scenario": "table",
        "seeds": seeds,
        "successes": wins,
        "real_time_factor": round(simulated / wall, 2),
        "budget": "every task on >= 90 % of the seeds",
        "ok": worst >= 0.9 * seeds,
    }


BENCHMARKS = (
    "validate_cold",
    "sct_step",
    "inference_cycle",
    "control_loop",
    "full_task",
    "seed_sweep",
)
"""The benchmarks of :func:`run_all`, in the order they run (``sct bench --only``)."""


def run_all(
    only: set[str] | None = None, progress: Callable[[str], None] | None = None
) -> dict[str, Any]:
    """Every benchmark (or those named in ``only``), in one process, one after the other."""
    from sctkit.runtime.library import RuntimeLibrary

    lib = RuntimeLibrary.bundled()
    table: dict[str, Callable[[], dict[str, Any]]] = {
        "validate_cold": validate_cold,
        "sct_step": lambda: sct_steps(lib),
        "inference_cycle": lambda: inference_cycle(lib),
        "control_loop": lambda: control_loop(lib),
        "full_task": lambda: full_task(lib),
        "seed_sweep": lambda: seed_sweep(lib, progress=progress),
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
