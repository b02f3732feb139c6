"""The ``sct`` command line: parse arguments, call the library, map errors to exit codes.

Exit codes (DESIGN.md): 0 clean; 1 warnings only, with ``--strict``; 2 errors in the user's
files or arguments; 3 internal failure (a bug in sctkit).
"""

from __future__ import annotations

import functools
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import click

from sctkit import __version__
from sctkit.errors import DslError, SctError, UsageError

EXIT_OK, EXIT_WARNINGS, EXIT_ERRORS, EXIT_INTERNAL = 0, 1, 2, 3
ISSUES_URL = "https://github.com/sctkit/sctkit/issues"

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
        except (click.exceptions.Exit, click.ClickException, SystemExit, KeyboardInterrupt):
            raise
        except Exception as exc:  # a bug: say so, and how to report it
            click.echo(
                f"sct: internal error: {type(exc).__name__}: {exc}\n"
                f"This is a bug in sctkit {__version__}; please report it at {ISSUES_URL} with "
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
PATHS = click.argument("paths", nargs=-1, type=click.Path(path_type=Path))
LIBRARY = click.option(
    "--library",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    help="Library that loose files are checked against (default: the bundled one).",
)


def _check(paths: Sequence[Path], library: Path | None) -> Any:
    from sctkit.dsl.check import check

    if library is not None and not library.is_dir():
        raise UsageError(f"--library {library}: no such folder")
    return check(tuple(paths), context=library)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="sct")
def cli() -> None:
    """Author, check and compile Shared Control Templates.

    With no PATH, commands work on the bundled library (object database, templates, domains,
    robot and worlds). A PATH that is a library folder is used alone; loose files are checked
    against the bundled library, replacing its definitions of the same name.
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
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    help="Write to this file instead of standard output.",
)
@_handle_errors
def pddl(library: Path | None, world: str | None, output: Path | None) -> None:
    """Print the PDDL domain (or a world's problem) of the library."""
    from sctkit.compile.artefacts import domain_text, problem_text, write_artefacts

    worlds = [world] if world else []
    rl = _checked((library,) if library else (), None, worlds)
    text = problem_text(rl, _world_names(rl, worlds)[0]) if world else domain_text(rl)
    if output is None:
        click.echo(text, nl=False)
    else:
        write_artefacts({output.name: text}, output.parent)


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

    rl = _checked((library,) if library else (), None, [world])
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

    rl = _checked((library,) if library else (), None)
    click.echo(listing(rl, fmt), nl=False)


@cli.command()
@click.argument("name")
@LIBRARY
@FORMAT
@_handle_errors
def show(name: str, library: Path | None, fmt: str) -> None:
    """Show a resolved object, class, template, predicate or world, with provenance."""
    from sctkit.cli.listing import show as show_

    rl = _checked((library,) if library else (), None)
    click.echo(show_(rl, name, fmt), nl=False)


@cli.command()
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path, dir_okay=False),
    default=None,
    help="Write to this file instead of standard output.",
)
@_handle_errors
def reference(output: Path | None) -> None:
    """Print the key-by-key DSL reference, generated from the JSON Schemas (Markdown)."""
    from sctkit.compile.artefacts import write_artefacts
    from sctkit.dsl.reference import render_reference

    text = render_reference()
    if output is None:
        click.echo(text, nl=False)
    else:
        write_artefacts({output.name: text}, output.parent)


def main(argv: Sequence[str] | None = None) -> None:
    """Console entry point."""
    cli.main(args=list(argv) if argv is not None else None, prog_name="sct")


if __name__ == "__main__":
    main()
