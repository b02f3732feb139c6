"""The ``sct`` command line: parse arguments, call the library, map errors to exit codes.

Exit codes (DESIGN.md): 0 clean; 1 warnings only, with ``--strict``; 2 errors in the user's
files or arguments; 3 internal failure (a bug in sctkit).
"""

from __future__ import annotations

import functools
import os
import sys
import traceback
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import click

from sctkit import __version__
from sctkit.cli.perceive_command import perceive
from sctkit.errors import DslError, SctError, UsageError

EXIT_OK, EXIT_WARNINGS, EXIT_ERRORS, EXIT_INTERNAL = 0, 1, 2, 3
ISSUES_URL = "the sctkit issue tracker"

F = TypeVar("F", bound=Callable[..., Any])


def _handle_errors(fn: F) -> F:
    """Map sctkit's exceptions to one clear line and an exit code, in one place."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except DslError as exc:
            for d in exc.diagnostics:
                click.echo(d.format(), err=True)
            sys.exit(EXIT_ERRORS)
        except SctError as exc:
            click.echo(f"sct: error: {exc}", err=True)
            sys.exit(EXIT_ERRORS)
        except BrokenPipeError:  # `sct ... | head`: the reader has gone, which is not an error
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            sys.exit(EXIT_OK)
        except (click.exceptions.Exit, click.ClickException, SystemExit, KeyboardInterrupt):
            raise
        except Exception as exc:  # a bug: say so, and how to report it
            click.echo(
                f"sct: internal error: {type(exc).__name__}: {exc}\n"
                f"This is a bug in sctkit {__version__}; please report it on {ISSUES_URL} with "
                "the command and the details below.\n" + traceback.format_exc(),
                err=True,
            )
            sys.exit(EXIT_INTERNAL)

    return wrapper  # type: ignore[return-value]


FORMAT = click.option(
    "--format",
    "fmt",
    type=click.Choice(["text", "json"]),
    default="text",
    show_default=True,
    help="Output as text lines or JSON.",
)
OUTPUT_FILE = click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    help="Write to this file (atomically) instead of standard output.",
)
PATHS = click.argument("paths", nargs=-1, type=click.Path(path_type=Path))
LIBRARY = click.option(
    "--library",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    help="Library that loose files are checked against (default: the bundled one).",
)


def _emit(text: str, output: Path | None) -> None:
    """Print ``text``, or write it atomically to ``output`` (a regular file or a new one)."""
    from sctkit.files import write_atomic

    if output is None:
        click.echo(text, nl=False)
        return
    try:
        write_atomic(output, text)
    except OSError as exc:
        raise UsageError(f"cannot write {output}: {exc.strerror or exc}") from exc


def _library_root(library: Path) -> Path:
    """``--library DIR``, refused in one line unless it is a folder laid out as a library."""
    from sctkit.dsl.library import LIBRARY_FOLDERS, is_library_root

    if not library.is_dir():
        raise UsageError(f"--library {library}: no such folder")
    if not is_library_root(library):
        raise UsageError(
            f"--library {library}: not a library (it has none of "
            f"{', '.join(f + '/' for f in LIBRARY_FOLDERS)} and no library.yaml)"
        )
    return library


def _lib(library: Path | None) -> tuple[Path, ...]:
    """The paths a command that reads one library checks: ``--library``'s root, or none (the
    bundled library)."""
    return () if library is None else (_library_root(library),)


def _check(paths: Sequence[Path], library: Path | None) -> Any:
    from sctkit.dsl.check import check

    if library is not None:
        _library_root(library)
    return check(tuple(paths), context=library)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="sct")
def cli() -> None:
    """Author, check and compile Shared Control Templates.

    With no PATH, commands work on the bundled library (object database, templates, domains,
    robot and worlds). A PATH that is a library folder is used alone (after the library its
    library.yaml extends, if any); loose files are checked against the bundled library,
    replacing its definitions of the same name.
    """


@cli.command()
@PATHS
@FORMAT
@LIBRARY
@click.option("--strict", is_flag=True, help="Exit 1 when there are warnings.")
@_handle_errors
def validate(paths: tuple[Path, ...], fmt: str, library: Path | None, strict: bool) -> None:
    """Check files against the schemas and every semantic rule; report all problems."""
    from sctkit.dsl.reporting import REPORTER_BY_NAME, summary

    result = _check(paths, library)
    report = result.report
    click.echo(REPORTER_BY_NAME[fmt](report), nl=False)
    if fmt == "text":
        click.echo(summary(report, len(result.resolved.library.user_paths)), err=True)
    if report.errors:
        sys.exit(EXIT_ERRORS)
    if strict and report.warnings:
        sys.exit(EXIT_WARNINGS)


def _checked(paths: Sequence[Path], library: Path | None, worlds: Sequence[str] = ()) -> Any:
    """Check, and raise with the diagnostics unless clean; load extra world files."""
    world_files = [Path(w) for w in worlds if w.endswith((".yaml", ".yml"))]
    result = _check((*paths, *world_files) if world_files or paths else (), library)
    if result.report.errors:
        raise DslError(result.report.errors)
    for d in result.report.warnings:
        click.echo(d.format(), err=True)
    return result.resolved


def _world_names(rl: Any, worlds: Sequence[str]) -> list[str]:
    from sctkit.dsl.diagnostics import did_you_mean
    from sctkit.dsl.yaml_loader import load_file

    names = []
    for w in worlds:
        if w.endswith((".yaml", ".yml")):
            doc, _ = load_file(Path(w), w)
            name = doc.data.get("world") if doc and isinstance(doc.data, dict) else None
            if not isinstance(name, str):
                raise UsageError(f"--world {w}: not a world file")
        else:
            name = w
        if name not in rl.worlds:
            hint = did_you_mean(name, rl.worlds) or "no worlds are defined"
            raise UsageError(f"--world {w}: unknown world '{name}'; {hint}")
        names.append(name)
    return names


@cli.command("compile")
@PATHS
@LIBRARY
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path, file_okay=False),
    default=Path("build"),
    show_default=True,
    help="Folder the artefacts are written to.",
)
@click.option(
    "--world",
    "worlds",
    multiple=True,
    help="Also write the PDDL problem of this world (name or file).",
)
@_handle_errors
def compile_(
    paths: tuple[Path, ...], library: Path | None, output: Path, worlds: tuple[str, ...]
) -> None:
    """Compile state machines (one per template and object) and the PDDL domain."""
    from sctkit.compile.artefacts import compile_library, write_artefacts

    rl = _checked(paths, library, worlds)
    files = compile_library(rl, worlds=_world_names(rl, worlds))
    try:
        written = write_artefacts(files, output)
    except OSError as exc:
        raise UsageError(f"cannot write to {output}: {exc.strerror or exc}") from exc
    n_fsm = sum(1 for k in files if k.startswith("fsm/"))
    click.echo(
        f"wrote {len(written)} files to {output}: {n_fsm} state machines, "
        f"domain.pddl, {len(worlds)} problem(s)"
    )


@cli.command()
@LIBRARY
@click.option("--world", "world", default=None, help="Print the problem of this world instead.")
@OUTPUT_FILE
@_handle_errors
def pddl(library: Path | None, world: str | None, output: Path | None) -> None:
    """Print the PDDL domain (or a world's problem) of the library."""
    from sctkit.compile.artefacts import domain_text, problem_text

    worlds = [world] if world else []
    rl = _checked(_lib(library), None, worlds)
    text = problem_text(rl, _world_names(rl, worlds)[0]) if world else domain_text(rl)
    _emit(text, output)


@cli.command()
@click.argument("world")
@LIBRARY
@FORMAT
@_handle_errors
def plan(world: str, library: Path | None, fmt: str) -> None:
    """Plan the tasks that reach a world's goal (pyperplan through unified-planning)."""
    import json

    from sctkit.compile.artefacts import domain_spec, problem_spec
    from sctkit.compile.pddl import PlanningError, solve

    rl = _checked(_lib(library), None, [world])
    name = _world_names(rl, [world])[0]
    spec = problem_spec(rl, name)
    if not spec.goal:
        raise UsageError(f"world '{name}' has no goal to plan for")
    try:
        result = solve(domain_spec(rl), spec)
    except PlanningError as exc:
        raise UsageError(str(exc)) from exc
    if fmt == "json":
        click.echo(
            json.dumps(
                {
                    "world": name,
                    "valid": result.valid,
                    "plan": [[a, list(args)] for a, args in result.actions],
                },
                indent=2,
            )
        )
        return
    goal = ", ".join(
        ("not " if not g.positive else "") + " ".join((g.predicate, *g.args)) for g in spec.goal
    )
    click.echo(f"goal of {name}: {goal}")
    for i, (action, args) in enumerate(result.actions, 1):
        click.echo(f"  {i}. {action}({', '.join(args)})")
    click.echo(f"plan of {len(result.actions)} tasks; validated: {'yes' if result.valid else 'NO'}")


@cli.command("list")
@LIBRARY
@FORMAT
@_handle_errors
def list_(library: Path | None, fmt: str) -> None:
    """List classes (as a tree), objects with the templates they get, templates, worlds."""
    from sctkit.cli.listing import listing

    rl = _checked(_lib(library), None)
    click.echo(listing(rl, fmt), nl=False)


@cli.command()
@click.argument("name")
@LIBRARY
@FORMAT
@_handle_errors
def show(name: str, library: Path | None, fmt: str) -> None:
    """Show a resolved object, class, template, predicate or world, with provenance."""
    from sctkit.cli.listing import show as show_

    rl = _checked(_lib(library), None)
    click.echo(show_(rl, name, fmt), nl=False)


@cli.command()
@OUTPUT_FILE
@_handle_errors
def reference(output: Path | None) -> None:
    """Print the key-by-key DSL reference, generated from the JSON Schemas (Markdown)."""
    from sctkit.dsl.reference import render_reference

    text = render_reference()
    _emit(text, output)


def _runtime_library(world: str, library: Path | None) -> tuple[Any, str]:
    """The runtime library (checked once), with a world given by name or file."""
    from sctkit.runtime.library import RuntimeLibrary

    rl = _checked(_lib(library), None, [world])
    return RuntimeLibrary.from_resolved(rl), _world_names(rl, [world])[0]


def _vector(text: str | None, n: int, what: str) -> list[float] | None:
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"{what} '{text}': expected {n} comma-separated numbers") from None
    if len(values) != n or not all(map(_finite, values)):
        raise UsageError(f"{what} '{text}': expected {n} finite comma-separated numbers")
    return values


def _finite(v: float) -> bool:
    import math

    return math.isfinite(v)


@cli.command()
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@click.option("--ee", default=None, help="EE position x,y,z in the base frame (m).")
@LIBRARY
@FORMAT
@_handle_errors
def tasks(world: str, ee: str | None, library: Path | None, fmt: str) -> None:
    """Task inference once: offered tasks with distances and residuals, and why not the rest."""
    import json

    import numpy as np

    from sctkit.runtime import se3
    from sctkit.runtime.inference import TaskInference
    from sctkit.runtime.world_state import WorldState

    lib, name = _runtime_library(world, library)
    ws = WorldState.from_world(lib, name)
    xyz = _vector(ee, 3, "--ee") or [0.55, -0.25, 0.85]
    result = TaskInference(lib, ws).cycle(se3.make(np.array(xyz)))
    statuses = result.statuses
    if fmt == "json":
        click.echo(
            json.dumps(
                {
                    "world": name,
                    "ee": xyz,
                    "autostart": result.autostart.id if result.autostart else None,
                    "tasks": [
                        {
                            "task": s.task.id,
                            "offered": s.applicable,
                            "distance": None
                            if np.isnan(s.distance)
                            else round(float(s.distance), 4),
                            "residual": None
                            if s.residual is None or np.isnan(s.residual)
                            else round(float(s.residual), 4),
                            "why_not": list(s.why_not),
                        }
                        for s in statuses
                    ],
                },
                indent=2,
            )
        )
        return
    offered = [s for s in statuses if s.applicable]
    offered.sort(key=lambda s: s.distance)
    click.echo(f"world {name}, EE at ({', '.join(f'{v:g}' for v in xyz)}) m in the base frame")
    click.echo(f"offered ({len(offered)}), most likely first:")
    width = max((len(s.task.id) for s in offered), default=0)
    for s in offered:
        res = "-" if s.residual is None or np.isnan(s.residual) else f"{s.residual:.3f}"
        auto = (
            "  <- autostart" if result.autostart is not None and s.task == result.autostart else ""
        )
        note = f"  ({'; '.join(s.why_not)})" if s.why_not else ""
        click.echo(
            f"  {s.task.id:<{width}}  distance {s.distance:.3f} m  residual {res}{auto}{note}"
        )
    rest = [s for s in statuses if not s.applicable]
    click.echo(f"not offered ({len(rest)}):")
    for s in rest:
        click.echo(f"  {s.task.id}: {'; '.join(s.why_not)}")


@cli.command()
@click.argument("template")
@click.option("--object", "obj", required=True, help="The object the template runs for.")
@click.option(
    "--input",
    "input_file",
    required=True,
    type=click.Path(path_type=Path, dir_okay=False),
    help="CSV of timed user commands and readings (see docs/runtime.md).",
)
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@OUTPUT_FILE
@LIBRARY
@_handle_errors
def step(
    template: str, obj: str, input_file: Path, world: str, output: Path | None, library: Path | None
) -> None:
    """Run the SCT interpreter alone over an input file (no physics): states and X_sct.

    Writes CSV (t, state, entered, x, y, z, qw, qx, qy, qz, problems) to standard output or
    ``-o``; the EE starts 15 cm back from the task's target, or holding the object for tasks
    that need it held.
    """
    from sctkit.runtime.stepping import StepStream

    lib, name = _runtime_library(world, library)
    stream = StepStream(lib, template, obj, name, input_file)
    run = stream.run
    steps = _stream(stream.lines(), output) - 1
    click.echo(
        f"{template}({obj}): {steps} steps, final state {run.interpreter.state}"
        f"{' (end)' if run.finished else ''}",
        err=True,
    )


def _stream(lines: Iterable[str], output: Path | None) -> int:
    """Write ``lines`` as they come, to standard output or atomically to ``output`` (the file
    is replaced only once every line is written); how many there were."""
    from sctkit.files import atomic_writer

    count = 0
    if output is None:
        out = sys.stdout
        for line in lines:
            out.write(line)
            count += 1
        out.flush()
        return count
    try:
        with atomic_writer(output) as fh:
            for line in lines:
                fh.write(line)
                count += 1
    except OSError as exc:
        raise UsageError(f"cannot write {output}: {exc.strerror or exc}") from exc
    return count


@cli.command()
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@OUTPUT_FILE
@LIBRARY
@_handle_errors
def scene(world: str, output: Path | None, library: Path | None) -> None:
    """Build the MuJoCo scene of a world (robot + objects) and print it as MJCF.

    Overlapping, unreachable or unknown objects are refused here, before any simulation step.
    """
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.scene import build_scene

    lib, name = _runtime_library(world, library)
    built = build_scene(lib, WorldState.from_world(lib, name))
    m = built.model
    _emit(built.spec.to_xml(), output)
    click.echo(
        f"scene of world '{name}': {m.nbody} bodies, {m.njnt} joints, nq {m.nq}, nv {m.nv}"
        + "".join(f"\nnote: {n}" for n in built.notes),
        err=True,
    )


@cli.command()
@click.option(
    "--only",
    multiple=True,
    type=click.Choice(
        [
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
        ]
    ),
    help="Run only these benchmarks.",
)
@click.option("--world", default="kitchen", show_default=True, help="World of the benchmarks.")
@click.option("--task", default="pick", show_default=True, help="Template of the task benchmarks.")
@click.option("--object", "obj", default="red_mug", show_default=True, help="Its object.")
@click.option(
    "--scenario", default="kitchen", show_default=True, help="Bundled scenario of seed_sweep."
)
@OUTPUT_FILE
@_handle_errors
def bench(
    only: tuple[str, ...], output: Path | None, world: str, task: str, obj: str, scenario: str
) -> None:
    """Measure the performance budgets side by side in one run; print JSON."""
    import json

    from sctkit.bench import Target, run_all

    result = run_all(
        Target(world, task, obj, scenario),
        set(only) or None,
        progress=lambda n: click.echo(f"bench: {n} ...", err=True),
    )
    _emit(json.dumps(result, indent=2) + "\n", output)


def main(argv: Sequence[str] | None = None) -> None:
    """Console entry point."""
    cli.main(args=list(argv) if argv is not None else None, prog_name="sct")


@cli.command()
@click.argument("task", required=False)
@click.option("--object", "obj", help="The object the task runs for.")
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@click.option(
    "--user",
    "user_model",
    default="default",
    show_default=True,
    help="Simulated user: default, ideal, tremor, sluggish, idle, stubborn [:key=value,...]; "
    "semg or hybrid: the default user through the sEMG (or joystick + sEMG) interface; "
    "tablet: the default user selecting every task on the tablet with the 2-DoF input.",
)
@click.option(
    "--replay",
    type=click.Path(path_type=Path, dir_okay=False),
    help="Feed a recorded inputs.csv instead of the simulated user.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the user model.")
@click.option(
    "--record",
    type=click.Path(path_type=Path, file_okay=False),
    help="Write the time series, events, inputs and summary into this folder.",
)
@click.option(
    "--scenario",
    type=click.Path(path_type=Path, dir_okay=False),
    help="Scenario file, or the name of a bundled one (table, kitchen).",
)
@click.option(
    "--timeout", type=float, default=60.0, show_default=True, help="Simulated s per task."
)
@click.option("--viewer", is_flag=True, help="Show the MuJoCo viewer (needs a display).")
@click.option(
    "--perception",
    type=click.Choice(["sim", "truth"]),
    default="sim",
    show_default=True,
    help="Where the world state comes from: 'sim', as the robot perceives it (the chair from "
    "odometry, the objects from the camera, detection, localization and anchoring), or the "
    "simulator's ground 'truth' (about 4x faster).",
)
@click.option(
    "--gui",
    is_flag=True,
    help="Serve the tablet view (§2.1.2, Fig. 5) at 127.0.0.1; URL on stderr.",
)
@click.option(
    "--port",
    type=int,
    default=0,
    show_default=True,
    help="The tablet view's port with --gui (0: any free one).",
)
@click.option(
    "--wait",
    is_flag=True,
    help="With --gui: hold the simulation until a browser has the tablet view open.",
)
@click.option(
    "--set",
    "sets",
    multiple=True,
    metavar="NAME=VALUE",
    help="Run with a template parameter replaced (TEMPLATE.NAME for one template's), as "
    "sct sweep --set does; repeatable.",
)
@click.option(
    "--vary",
    is_flag=True,
    help="Move the world's instances within their vary ranges (the world file's) by --seed, "
    "as sct sweep --vary does.",
)
@FORMAT
@LIBRARY
@_handle_errors
def run(**options: Any) -> None:
    """Run a task (or a scenario of tasks) in simulation with a simulated user.

    Prints a table (task, success, duration, path length, input effort, largest constraint
    residual and boundary penetration, and why) and exits 1 when a task fails.
    """
    from sctkit.cli.run_command import run_command  # MuJoCo and pinocchio load there

    ctx = click.get_current_context()
    given = {
        name
        for name in ("perception", "seed")
        if ctx.get_parameter_source(name) not in (None, click.core.ParameterSource.DEFAULT)
    }
    sys.exit(run_command(runtime_library=_runtime_library, given=given, **options))


@cli.command()
@click.argument("task", required=False)
@click.option("--object", "obj", help="The object the task runs for.")
@click.option(
    "--scenario",
    type=click.Path(path_type=Path, dir_okay=False),
    help="Sweep a scenario's tasks (a file, or the name of a bundled one) instead of one task.",
)
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@click.option(
    "--seeds", default="0-9", show_default=True, help="Seeds: a range, a list, or both (0-4,9)."
)
@click.option(
    "--users",
    multiple=True,
    help="Simulated users, comma-separated, each as --user takes it "
    "(default,tremor:push=body,sluggish). Default: default.",
)
@click.option(
    "--set",
    "sets",
    multiple=True,
    metavar="NAME=V1,V2",
    help="Sweep a template parameter over these values (TEMPLATE.NAME for one template's); "
    "repeatable: the values' product is swept.",
)
@click.option(
    "--vary",
    is_flag=True,
    help="Move the world's instances within their vary ranges (the world file's), by each "
    "episode's seed.",
)
@click.option("--jobs", type=int, help="Local processes (default: every core).")
@click.option(
    "--ray",
    "ray_address",
    is_flag=False,
    flag_value="auto",
    default=None,
    metavar="[ADDRESS]",
    help="Run on a Ray cluster: auto (this machine's, or RAY_ADDRESS), or HOST:PORT.",
)
@click.option(
    "-o",
    "--out",
    type=click.Path(path_type=Path, file_okay=False),
    help="The results folder (a Parquet table; default sweep-TASK-OBJECT). Rerunning the "
    "sweep skips the episodes it holds.",
)
@click.option(
    "--perception",
    type=click.Choice(["sim", "truth"]),
    default="truth",
    show_default=True,
    help="Where each episode's world state comes from (as sct run's).",
)
@click.option(
    "--timeout", type=float, default=60.0, show_default=True, help="Simulated s per task."
)
@FORMAT
@LIBRARY
@_handle_errors
def sweep(**options: Any) -> None:
    """Run a task (or a scenario) over seeds, users and parameter values, on every core or a
    Ray cluster, into a resumable Parquet table; print the success rates with 95 % Wilson
    intervals and the failures grouped by reason, each with the sct run that reproduces it."""
    from sctkit.cli.sweep_command import sweep_command

    sys.exit(sweep_command(runtime_library=_runtime_library, **options))


@cli.command()
@click.argument("folder", type=click.Path(path_type=Path, file_okay=False))
@_handle_errors
def plot(folder: Path) -> None:
    """Draw the figures of a recorded run (sct run --record FOLDER) as PNG into FOLDER:
    trajectory.png (the EE path in 3D coloured by state) and timeseries.png (input, state,
    residuals); of a sweep (sct sweep --out FOLDER), rates.png (each task and user's success
    rate with its 95 % interval)."""
    if (folder / "sweep.json").is_file():
        from sctkit.run.sweep_plot import plot_sweep

        click.echo(f"wrote {plot_sweep(folder)}", err=True)
        return
    from sctkit.run.plot import plot_run

    for path in plot_run(folder):
        click.echo(f"wrote {path}", err=True)


@cli.command()
@click.argument("template", required=False)
@click.option("--object", "obj", default=None, help="The object to preview the template for.")
@click.option("--world", "world", default=None, help="The world the object is placed in.")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to serve on.")
@click.option("--port", type=int, default=8080, show_default=True, help="Port (0: any free).")
@LIBRARY
@_handle_errors
def edit(**options: Any) -> None:
    """Edit a template in the browser with a live 3D preview of its constraints (viser).

    TEMPLATE is a file (or a template's name in --library); Save writes it back, keeping
    comments and formatting. See docs/editor.md.
    """
    from sctkit.cli.edit_command import edit_command  # viser and ruamel.yaml load there

    edit_command(**options)


@cli.command()
@click.option(
    "--interface",
    default=None,
    help="Input device: hybrid (x-y joystick, z sEMG, as in the spec's test), semg, or "
    "joystick (3-DoF).  [default: hybrid]",
)
@click.option(
    "--user",
    "user_model",
    default="default",
    show_default=True,
    help="Simulated user: default, ideal, tremor, sluggish, idle, stubborn [:key=value,...].",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of user and sEMG.")
@click.option("--width", type=float, default=0.06, show_default=True, help="Target width W (m).")
@click.option("--goals", type=int, default=None, help="Run only the first N of the 32 goals.")
@click.option(
    "--timeout", type=float, default=20.0, show_default=True, help="Simulated s per goal."
)
@click.option(
    "--record",
    type=click.Path(path_type=Path, file_okay=False),
    help="Write fitts.png, fitts.json and timeseries.csv into this folder.",
)
@FORMAT
@_handle_errors
def fitts(**options: Any) -> None:
    """Run the 3D Fitts' law test of the spec's §1.3 (32 goals, 4 distances) in simulation.

    Prints per distance D: ID = log2(D/W + 1), mean motion time MT and n; the index of
    performance (mean ID/MT) overall and for the two z bins. Exits 1 when a goal is not
    reached. See docs/fitts.md.
    """
    from sctkit.cli.fitts_command import fitts_command  # MuJoCo loads there

    sys.exit(fitts_command(**options))


@cli.group()
def emg() -> None:
    """The sEMG interface (§2.1.1): synthetic sessions, decoder training and evaluation.

    Session files are CSV with integer 12-bit counts at 1 kHz; see docs/emg.md.
    """


@emg.command("synth")
@click.argument("output", type=click.Path(path_type=Path, dir_okay=False))
@click.option(
    "--kind",
    type=click.Choice(["training", "free"]),
    default="training",
    show_default=True,
    help="training: 5 s rest, 4 cycles of 6 directions, trigger set; free: random commands.",
)
@click.option("--person", type=int, default=0, show_default=True, help="Synthetic person.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the recording.")
@click.option("--channels", type=int, default=8, show_default=True, help="Sensors (1-8).")
@click.option("--duration", type=float, default=60.0, show_default=True, help="s (free only).")
@_handle_errors
def emg_synth(**options: Any) -> None:
    """Write a synthetic sEMG session (CSV) of a simulated person."""
    from sctkit.cli.emg_command import synth_command  # scipy loads there

    synth_command(**options)


@emg.command("train")
@click.argument("session", type=click.Path(path_type=Path, dir_okay=False))
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    help="Write the decoder (.npz) here.",
)
@FORMAT
@_handle_errors
def emg_train(**options: Any) -> None:
    """Train the decoder (threshold, 3 GPs, trigger) on a session; report it and its figures
    on the held-out first cycle."""
    from sctkit.cli.emg_command import train_command  # scikit-learn loads there

    train_command(**options)


@emg.command("eval")
@click.argument("decoder", type=click.Path(path_type=Path, dir_okay=False))
@click.argument("session", type=click.Path(path_type=Path, dir_okay=False))
@FORMAT
@_handle_errors
def emg_eval(**options: Any) -> None:
    """Decode SESSION with DECODER (a file of `sct emg train -o`, or a session .csv to train
    on first): per-axis R², direction accuracy, false activations at rest, trigger precision
    and recall."""
    from sctkit.cli.emg_command import eval_command

    eval_command(**options)


cli.add_command(perceive)  # sct perceive dataset (sctkit/cli/perceive_command.py)

if __name__ == "__main__":
    main()
