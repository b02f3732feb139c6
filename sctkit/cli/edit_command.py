"""The body of ``sct edit`` (kept out of ``main.py`` so that ``sct validate`` never imports viser
or ruamel.yaml)."""

from __future__ import annotations

import contextlib
import importlib.util
import signal
import threading
from collections.abc import Iterator
from pathlib import Path

import click

from sctkit.errors import UsageError


def _template_path(template: str | None, library: Path | None) -> Path:
    """A template file, or the file of a template of the library by name."""
    from sctkit.dsl.library import bundled_root, yaml_files

    if template is None:
        raise UsageError(
            "sct edit needs a TEMPLATE file (copy a bundled one first: the editor writes to it)"
        )
    path = Path(template)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise UsageError(f"{template}: no such file")
        return path
    if library is None:  # the bundled library is never edited in place
        names = sorted(f.stem for f in yaml_files(bundled_root() / "templates"))
        raise UsageError(
            f"{template}: no such file or template (a name is looked up in --library DIR; to "
            f"edit a bundled template, copy its file first); bundled: {', '.join(names)}"
        )
    for f in yaml_files(library / "templates"):
        if f.stem == template:
            return f
    names = sorted(f.stem for f in yaml_files(library / "templates"))
    raise UsageError(f"{template}: no such file or template; templates: {', '.join(names)}")


def _world(world: str | None, context: Path | None) -> tuple[str | None, Path | None]:
    """``--world NAME|FILE``: the world's name, and its file when it is not in the library the
    template is checked against (then it is checked with it)."""
    from sctkit.dsl.library import bundled_root, yaml_files

    if world is None:
        return None, None
    path = Path(world)
    if path.suffix not in (".yaml", ".yml") and not path.is_file():
        return world, None
    if not path.is_file():
        raise UsageError(f"--world {world}: no such file")
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise UsageError(f"--world {world}: cannot read: {str(exc).splitlines()[0]}") from None
    name = data.get("world") if isinstance(data, dict) else None
    if not isinstance(name, str):
        raise UsageError(f"--world {world}: not a world file (it has no 'world: NAME')")
    in_library = {f.resolve() for f in yaml_files((context or bundled_root()) / "worlds")}
    return name, None if path.resolve() in in_library else path


def _enclosing_library(path: Path) -> Path | None:
    """The library root a file sits in (``ROOT/templates/x.yaml``), if any."""
    from sctkit.dsl.library import is_library_root

    parent = path.resolve().parent
    if parent.name == "templates" and is_library_root(parent.parent):
        return parent.parent
    return None


def edit_command(
    *,
    template: str | None,
    obj: str | None,
    world: str | None,
    host: str,
    port: int,
    library: Path | None,
) -> None:
    """Open the editor and serve it until interrupted."""
    for module, package in (("viser", "viser"), ("ruamel.yaml", "ruamel.yaml")):
        if importlib.util.find_spec(module.split(".")[0]) is None:
            raise UsageError(f"sct edit needs {package}: pip install 'sctkit[edit]'")
    if not 0 <= port <= 65535:
        raise UsageError(f"--port {port}: not a port number (0-65535)")
    if library is not None and not library.is_dir():
        raise UsageError(f"--library {library}: no such folder")
    path = _template_path(template, library)
    context = library or _enclosing_library(path)
    world_name, world_file = _world(world, context)
    with _terminate_as_interrupt():
        _serve(path, context, obj, world_name, world_file, host, port)


@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM stops the editor as Ctrl-C does (its scratch folder removed, the server
    stopped); the previous handler is restored after."""

    def terminate(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, terminate)
    except ValueError:  # not in the main thread: left as it is
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _serve(
    path: Path,
    context: Path | None,
    obj: str | None,
    world_name: str | None,
    world_file: Path | None,
    host: str,
    port: int,
) -> None:
    from sctkit.edit.document import SaveError
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    try:
        model = EditorModel(
            path,
            library=context,
            obj=obj,
            world=world_name,
            extra=(world_file,) if world_file else (),
        )
    except SaveError as exc:
        raise UsageError(str(exc)) from None
    try:
        server = EditorServer(model, host=host, port=port)
    except BaseException:
        model.close()  # its scratch folder
        raise
    if server.guard.token is not None:
        click.echo(
            f"sct edit: serving on {host}: other machines can reach the editor; it serves only "
            "a browser that opens the URL below, with its token (keep it to yourself)",
            err=True,
        )
    n = len(model.validation.errors)
    click.echo(
        f"sct edit: {path} ({model.template}, object {model.object}, world {model.world}); "
        f"{'valid' if n == 0 else f'{n} error(s)'}; serving {server.url} — Ctrl-C to stop",
        err=True,
    )
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        if model.file.dirty:
            click.echo("sct edit: stopped with unsaved edits (not written)", err=True)
    finally:
        server.close()
        model.close()
