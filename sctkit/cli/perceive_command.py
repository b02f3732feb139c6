"""``sct perceive``: the perception commands (§2.4). ``sct perceive dataset`` renders a COCO
training set for a detector (:mod:`sctkit.perception.dataset`).

The group lives here, registered by ``main.py`` in one line; MuJoCo and pycocotools load only
when a command runs. main.py imports this module, so its helpers are looked up when a command
runs, not at import (``python -m sctkit.cli.main`` would otherwise import in a circle).
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from sctkit.errors import UsageError

F = TypeVar("F", bound=Callable[..., Any])


def _handled(fn: F) -> F:
    """main.py's error handler (one line, the exit code), looked up when ``fn`` runs."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from sctkit.cli.main import _handle_errors

        return _handle_errors(fn)(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


def _check_seed(seed: int) -> None:
    if seed < 0:
        raise UsageError(f"--seed must be a non-negative integer, got {seed}")


@click.group(invoke_without_command=True)
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seeds noise and errors.")
@click.option(
    "--seconds",
    type=click.FloatRange(0.2, 60.0),
    default=4.0,
    show_default=True,
    help="How long to perceive (simulated; 5 cycles a second).",
)
@click.option(
    "--turn",
    type=click.FloatRange(-180.0, 180.0),
    default=40.0,
    show_default=True,
    help="How far the chair turns on the spot and back meanwhile (degrees).",
)
@click.option(
    "--record",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    help="Folder to write the annotated last view into (view.png).",
)
@click.option(
    "--library",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    help="Library the world and objects come from (default: the bundled one).",
)
@click.pass_context
@_handled
def perceive(
    ctx: click.Context,
    world: str,
    seed: int,
    seconds: float,
    turn: float,
    record: Path | None,
    library: Path | None,
) -> None:
    """Perception (§2.4). Alone: the robot's view of a world, perceived while the chair turns
    (the movable objects found, localized and anchored on odometry): a table of the anchored
    objects and their errors against the simulator's truth. ``sct perceive dataset``:
    synthetic training data for a detector."""
    if ctx.invoked_subcommand is not None:
        return
    from sctkit.cli.main import _runtime_library
    from sctkit.files import check_target
    from sctkit.perception.session import annotate, shortfalls
    from sctkit.perception.session import perceive as run

    _check_seed(seed)
    for option, value in (("--seconds", seconds), ("--turn", turn)):
        if not math.isfinite(value):  # FloatRange lets NaN through
            raise UsageError(f"{option} must be a finite number, got {value}")
    target = None
    if record is not None:
        record.mkdir(parents=True, exist_ok=True)
        target = check_target(record / "view.png", record)
    lib, name = _runtime_library(world, library)
    result = run(lib, name, seed=seed, seconds=seconds, turn_deg=turn)
    click.echo(f"{'object':<16} {'category':<16} {'error cm':>8} {'angle deg':>9} {'events':>6}")
    for row in result.rows:
        click.echo(
            f"{row.name:<16} {row.category:<16} {row.position_error * 100:8.2f} "
            f"{math.degrees(row.angle_error):9.2f} {row.detections:6d}"
        )
    for line in shortfalls(result):
        click.echo(f"  {line}")
    counts = ", ".join(f"{k} {v}" for k, v in result.counts.items()) or "none"
    click.echo(
        f"{result.cycles} cycles, {result.ms_per_cycle:.0f} ms each; anchoring events: {counts}; "
        f"odometry {result.odometry_error * 100:.2f} cm off the truth"
    )
    if target is not None:
        import tempfile

        from sctkit.files import write_atomic

        with tempfile.TemporaryDirectory() as tmp:
            png = Path(tmp) / "view.png"
            annotate(result, png)
            write_atomic(target, png.read_bytes(), record)
        click.echo(f"wrote {target}")


@perceive.command("dataset")
@click.argument("out", type=click.Path(path_type=Path))
@click.option(
    "--world", "world", default="kitchen", show_default=True, help="World name or world file."
)
@click.option("--images", type=int, default=200, show_default=True, help="Images to render.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the draws.")
@click.option("--force", is_flag=True, help="Replace OUT when it is a folder that is not empty.")
@click.option(
    "--library",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    help="Library the world and objects come from (default: the bundled one).",
)
@_handled
def dataset(
    out: Path, world: str, images: int, seed: int, force: bool, library: Path | None
) -> None:
    """Render randomised views of a world into the folder OUT as a COCO dataset (images,
    boxes, masks) to train a detector on; see docs/perception.md."""
    from sctkit.cli.main import _runtime_library
    from sctkit.perception.dataset import (
        MAX_IMAGES,
        DatasetError,
        check_output_folder,
        write_dataset,
    )
    from sctkit.runtime.world_state import WorldState

    _check_seed(seed)
    if not 1 <= images <= MAX_IMAGES:
        raise DatasetError(f"--images {images}: expected 1 to {MAX_IMAGES}")
    check_output_folder(out, force)  # before the library is checked and the scene built
    lib, name = _runtime_library(world, library)
    state = WorldState.from_world(lib, name)
    tty = sys.stderr.isatty()

    def progress(done: int) -> None:
        if tty:
            click.echo(f"\r{done}/{images} images", nl=False, err=True)

    summary = write_dataset(out, lib, state, images=images, seed=seed, force=force,
                            progress=progress)  # fmt: skip
    if tty:
        click.echo(err=True)
    per = ", ".join(f"{c} {n}" for c, n in summary.annotations.items())
    total = sum(summary.annotations.values())
    click.echo(
        f"wrote {summary.images} images, {total} annotations ({per}) to {summary.folder} "
        f"in {summary.seconds:.1f} s"
    )
