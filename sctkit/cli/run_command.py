"""The body of ``sct run`` (kept out of ``main.py`` so that ``sct validate`` never imports
MuJoCo or pinocchio)."""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from sctkit.errors import UsageError

OUTCOME_WORDS = {"ok": "yes", "failed": "NO", "done": "done"}
"""How the table shows a task's outcome (``done``: no success criterion declared)."""


def summary(rows: list[dict[str, Any]], planned: int) -> str:
    """``9/10 tasks succeeded`` and, where there are any, the tasks done without a declared
    success and those that failed, counted apart."""
    counts = {k: sum(r["outcome"] == k for r in rows) for k in OUTCOME_WORDS}
    out = f"{counts['ok']}/{planned} tasks succeeded"
    if counts["done"]:
        out += f", {counts['done']} done (no success criterion declared)"
    failed = planned - counts["ok"] - counts["done"]
    if failed and counts["done"]:
        out += f", {failed} failed"
    return out


def _table(rows: list[dict[str, Any]]) -> str:
    cols = [
        ("task", "task"),
        ("outcome", "ok"),
        ("duration_s", "time s"),
        ("path_m", "path m"),
        ("effort_s", "effort s"),
        ("max_residual", "residual"),
        ("max_penetration_m", "wall m"),
        ("person_contacts", "person"),
        ("reason", "result"),
    ]
    cells = [[h for _, h in cols]]
    for r in rows:
        cells.append([OUTCOME_WORDS[r[k]] if k == "outcome" else str(r[k]) for k, _ in cols])
    widths = [max(len(c[i]) for c in cells) for i in range(len(cols) - 1)]
    lines = []
    for c in cells:
        lines.append("  ".join(v.ljust(w) for v, w in zip(c, widths, strict=False)) + "  " + c[-1])
    return "\n".join(lines)


def writable_folder(folder: Path) -> None:
    """Refuse a recording folder that cannot be written before the run, not after it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".sct-write-test"
        probe.write_text("", encoding="utf-8")
        probe.unlink()
    except OSError as exc:
        raise UsageError(f"--record {folder}: cannot write there: {exc.strerror or exc}") from exc


def _scenario_path(scenario: Path) -> Path:
    """A scenario file, or the name of a bundled one (``scenarios/NAME.yaml``)."""
    if scenario.suffix or scenario.exists():
        return scenario
    from sctkit.dsl.library import bundled_root

    bundled = bundled_root() / "scenarios" / f"{scenario}.yaml"
    if bundled.is_file():
        return bundled
    names = sorted(p.stem for p in (bundled_root() / "scenarios").glob("*.yaml"))
    raise UsageError(
        f"--scenario {scenario}: no such file or bundled scenario; bundled: " + ", ".join(names)
    )


def run_command(
    *,
    task: str | None,
    obj: str | None,
    world: str,
    user_model: str,
    replay: Path | None,
    seed: int,
    record: Path | None,
    scenario: Path | None,
    timeout: float,
    viewer: bool,
    fmt: str,
    gui: bool = False,
    port: int = 0,
    wait: bool = False,
    perception: str = "sim",
    sets: tuple[str, ...] = (),
    vary: bool = False,
    given: frozenset[str] | set[str] = frozenset(),
    library: Path | None,
    runtime_library: Callable[[str, Path | None], tuple[Any, str]],
) -> int:
    """Run, print the table, write the recording; the exit code (0 ok, 1 a task failed).

    ``given``: the options set on the command line; a replay takes the recording's
    ``perception`` and ``seed`` for those not given (its world state as recorded)."""
    from sctkit.run import users
    from sctkit.run.scenario import TaskSpec, load_scenario, plan_tasks, run_tasks
    from sctkit.runtime.input_file import open_input_file
    from sctkit.runtime.world_state import WorldState

    if scenario is not None:
        if task or obj:
            raise UsageError("give either TASK --object NAME or --scenario FILE, not both")
        name, world, specs = load_scenario(_scenario_path(scenario), library)
        if replay is not None:
            raise UsageError("--replay replays one task; a scenario runs with --user")
    else:
        if not task or not obj:
            raise UsageError("sct run needs TASK --object NAME, or --scenario FILE")
        specs = [TaskSpec(task, obj)]
        name = f"{task}({obj})"
    if seed < 0:
        raise UsageError(f"--seed must be a non-negative integer, got {seed}")
    if not 0 <= port <= 65535:
        raise UsageError(f"--port {port}: not a port number (0-65535)")
    if port and not gui:
        raise UsageError("--port is the tablet view's: add --gui")
    if wait and not gui:
        raise UsageError("--wait holds the run for the tablet view's browser: add --gui")
    if not (timeout > 0 and timeout < 1e6):
        raise UsageError(f"--timeout must be a positive number of seconds, got {timeout}")
    # semg|hybrid: the default person through the sEMG interface; tablet: selecting each
    # task on the tablet (sctkit.run.users)
    kind, model = users.user_model(user_model)
    interface_kind = kind if kind in ("semg", "hybrid") else None
    on_tablet = kind == "tablet"
    if on_tablet and replay is not None:
        raise UsageError("--user tablet selects tasks with a simulated person; --replay replays")
    lib, world_name = runtime_library(world, library)
    if sets:  # template parameters replaced, checked as sct sweep checks them
        from sctkit.cli.sweep_command import check_params
        from sctkit.run.sweep import library_with, parse_sets

        params = parse_sets(sets)
        for key, values in params.items():
            if len(values) != 1:
                raise UsageError(f"--set {key}: sct run takes one value (sct sweep takes several)")
        check_params(library, {s.template for s in specs}, params)
        lib = library_with(
            None if library is None else str(library.resolve()),
            {k: v[0] for k, v in params.items()},
            world_files=(world,) if world.endswith((".yaml", ".yml")) else (),
        )
    if vary:
        from sctkit.cli.sweep_command import require_variations

        if replay is not None:
            raise UsageError("--vary moves the world by --seed; --replay replays it as recorded")
        require_variations(lib, world_name)
    ws = WorldState.from_world(lib, world_name, vary=seed if vary else None)
    rows = None
    if replay is not None:
        recorded = open_input_file(replay)
        meta = recorded.metadata
        for key, want in (("template", specs[0].template), ("object", specs[0].object)):
            if key in meta and meta[key] != want:
                raise UsageError(
                    f"{replay}: recorded for {key} '{meta[key]}', not '{want}'; "
                    "replay it with the task and object it was recorded with"
                )
        # a replay runs on the world state it was recorded on (one from before perception
        # existed, on the truth): the same inputs on another world state make another run
        was = str(meta.get("perception", "truth"))
        if was not in ("sim", "truth"):
            raise UsageError(
                f"{replay}: recorded with an unknown perception '{was}' (sim or truth); "
                "fix its '# perception:' line"
            )
        if "perception" in given and was != perception:
            raise UsageError(
                f"{replay}: recorded with --perception {was}; replay it with --perception {was} "
                "(or leave the option out)"
            )
        perception = was
        if "seed" not in given and str(meta.get("seed", "")).isdigit():
            seed = int(meta["seed"])  # the camera's noise and the detector's errors drawn again
        n = int(lib.fsm(specs[0].template, ws.object(specs[0].object).object)["inputs"])
        rows = recorded.rows(n)
    if viewer and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform == "darwin"
    ):
        raise UsageError(
            "--viewer needs a display (DISPLAY is not set): run headless and look at the "
            "figures of sct plot, or use --gui for the tablet view in a browser"
        )
    bindings = plan_tasks(lib, ws, specs)  # every check before the scene is even built
    if record is not None:
        writable_folder(record)
    tty = sys.stderr.isatty()

    def progress(line: str, done: bool) -> None:
        if tty:  # one line, rewritten in place; a finished task's line stays
            click.echo("\r" + line.ljust(70), nl=done, err=True)
        elif done:
            click.echo(line, err=True)

    meta_out = {
        "run": name,
        "template": specs[0].template if len(specs) == 1 else "scenario",
        "object": specs[0].object if len(specs) == 1 else "",
        "world": world_name,
        "user": user_model if replay is None else f"replay of {replay}",
        "seed": seed,
        "perception": perception,
    }
    from sctkit.run.simulation import Simulation

    sim = Simulation(lib, ws)
    if perception == "sim":
        from sctkit.run.perceived import PerceivedWorld

        try:
            sim.perceived = PerceivedWorld(sim, seed=seed)
        except ImportError as exc:
            raise UsageError(
                f"sct run --perception sim needs {exc.name or 'open3d'}: "
                "pip install 'sctkit[sim]', or run on the ground truth with --perception truth"
            ) from exc
    if gui:  # the tablet view of §2.1.2, fed by the simulation's observer hook
        try:
            from sctkit.gui.tablet import TabletServer
        except ImportError as exc:
            raise UsageError(
                f"sct run --gui needs {exc.name or 'viser'}: pip install 'sctkit[edit]'"
            ) from exc

        tablet = TabletServer(sim, port=port)
        sim.observers.append(tablet)
        click.echo(f"sct run: tablet view at {tablet.url}", err=True)
        if wait:
            click.echo("sct run: waiting for a browser to open the tablet view ...", err=True)
            try:
                tablet.wait_for_browser()
            except KeyboardInterrupt:
                tablet.close()
                click.echo("sct run: interrupted before the run", err=True)
                return 130
    # the person reads the tablet (the page's, or one nobody sees)
    wrap = users.tablet_wrap(sim, tablet.model if gui else None) if on_tablet else None
    interface = None
    if interface_kind is not None and rows is None:
        click.echo(
            f"sct run: training the {interface_kind} decoder (synthetic session) ...", err=True
        )
        interface = users.decoder(interface_kind, seed)
    if viewer:  # MuJoCo's interactive viewer, synced at every SCT step (30 Hz)
        import mujoco.viewer

        window = mujoco.viewer.launch_passive(sim.model, sim.data)
        sim.observers.append(lambda _sim, _status: window.sync())
    interrupted = False
    results: list[Any] = []
    try:
        sim, results = run_tasks(
            lib,
            ws,
            specs,
            model=model,
            seed=seed,
            replay=rows,
            timeout=timeout,
            progress=progress,
            sim=sim,
            bindings=bindings,
            interface=interface,
            wrap=wrap,
        )
    except KeyboardInterrupt:
        interrupted = True
        results = list(sim.results)
    finally:
        if record is not None:
            from sctkit.run.record import write_recording

            n_inputs = max((len(s.u) for s in sim.samples), default=3)
            write_recording(
                record,
                sim.samples,
                sim.events,
                sim.results,
                n_inputs=n_inputs,
                meta=meta_out,
                interrupted=interrupted,
            )
    table = [r.row() for r in results]
    rtf = sim.time / sim.wall if sim.wall > 0 else float("nan")
    seen: dict[str, Any] = {}
    if sim.perceived is not None:
        seen = {
            "objects": sim.perceived.errors(),
            "anchoring_events": sim.perceived.events(),
            "cycles": sim.perceived.cycles,
            "ms_per_cycle": round(sim.perceived.ms / max(1, sim.perceived.cycles), 1),
        }
    if fmt == "json":
        click.echo(
            json.dumps(
                {
                    **meta_out,
                    "results": table,
                    "outcomes": {k: sum(r["outcome"] == k for r in table) for k in OUTCOME_WORDS},
                    "real_time_factor": round(rtf, 2),
                    # the mode, and under perception what it saw (the summary's table)
                    "perception": {"mode": perception, **seen},
                    "safety": _safety(sim),
                },
                indent=2,
            )
        )
    else:
        click.echo(_table(table))
        click.echo(
            f"{summary(table, max(len(specs), len(table)))}; "
            f"{sim.time:.1f} s simulated in {sim.wall:.1f} s ({rtf:.1f}x real time)"
            + (f"; recorded in {record}" if record else ""),
            err=True,
        )
        if seen:
            click.echo(_perception_table(seen), err=True)
        click.echo(_safety_line(_safety(sim)), err=True)
    ok = len(table) >= len(specs) and not any(r["outcome"] == "failed" for r in table)
    if gui and not interrupted:  # the page stays up with the summary until Ctrl-C
        tablet.finish(
            f"{summary(table, max(len(specs), len(table)))}; {sim.time:.1f} s simulated"
            + "".join(f"  \n- {r['task']}: {r['outcome']} ({r['reason']})" for r in table)
        )
        click.echo(f"sct run: the tablet view stays at {tablet.url}; Ctrl-C to end", err=True)
        try:
            while True:
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            tablet.close()
    if interrupted:
        click.echo("sct run: interrupted; the recording holds the run so far", err=True)
        return 130
    return 0 if ok else 1


def _safety(sim: Any) -> dict[str, Any]:
    """The run's safety events: the robot's contacts with the person (the last park's too)
    and the deepest penetration of a workspace boundary."""
    sim.take_person_contacts()  # what came after the last task
    return {
        "person_contacts": sim.person_total,
        "person_penetration_m": round(sim.person_worst, 4),
        "person_where": [f"{seg} by {geom}" for seg, geom in sim.person_met.items()],
        "boundary_penetration_m": round(sim.worst_penetration, 4),
    }


def _safety_line(safety: dict[str, Any]) -> str:
    wall = f"deepest into a workspace boundary {safety['boundary_penetration_m'] * 1000:.1f} mm"
    if not safety["person_contacts"]:
        return f"safety: no contact with the person; {wall}"
    return (
        f"safety: {safety['person_contacts']} contacts with the person, "
        f"{safety['person_penetration_m'] * 1000:.0f} mm deep "
        f"({', '.join(safety['person_where'])}); " + wall
    )


def _perception_table(seen: dict[str, Any]) -> str:
    """The anchored objects' pose errors and the anchoring events of a perceived run."""
    import math

    lines = [f"{'anchored':<14} {'mean cm':>8} {'worst cm':>8} {'mean deg':>8} {'worst deg':>9}"]
    for name, e in seen["objects"].items():
        lines.append(
            f"{name:<14} {e['position_mean_m'] * 100:8.2f} {e['position_worst_m'] * 100:8.2f} "
            f"{math.degrees(e['angle_mean_rad']):8.2f} {math.degrees(e['angle_worst_rad']):9.2f}"
        )
    events = ", ".join(f"{k} {v}" for k, v in seen["anchoring_events"].items()) or "none"
    lines.append(
        f"perception: {seen['cycles']} cycles, {seen['ms_per_cycle']} ms each; "
        f"anchoring events: {events}"
    )
    return "\n".join(lines)
