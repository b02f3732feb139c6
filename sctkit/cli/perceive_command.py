"""``sct perceive``: the perception commands (§2.4). ``sct perceive dataset`` renders a COCO
training set for a detector (:mod:`sctkit.perception.dataset`).

The group lives here, registered by ``main.py`` in one line; MuJoCo and pycocotools load only
when a command runs. main.py imports this module, so its helpers are looked up when a command
runs, not at import (``python -m sctkit.cli.main`` would otherwise import in a circle).
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

F = TypeVar("F", bound=Callable[..., Any])


def _handled(fn: F) -> F:
    """main.py's error handler (one line, the exit code), looked up when ``fn`` runs."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from sctkit.cli.main import _handle_errors

        return _handle_errors(fn)(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


@click.group(invoke_without_command=False)
def perceive() -> None:
    """Perception (§2.4): synthetic training data for the object detector."""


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
