"""The body of ``sct edit`` (kept out of ``main.py`` so that ``sct validate`` never imports viser
or ruamel.yaml)."""

from __future__ import annotations

import importlib.util
import threading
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
    root = library or bundled_root()
    for f in yaml_files(root / "templates"):
        if f.stem == template:
            return f
    names = sorted(f.stem for f in yaml_files(root / "templates"))
    raise UsageError(f"{template}: no such file or template; templates: {', '.join(names)}")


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
    from sctkit.edit.document import SaveError
    from sctkit.edit.model import EditorModel
    from sctkit.edit.server import EditorServer

    try:
        model = EditorModel(path, library=context, obj=obj, world=world)
    except SaveError as exc:
        raise UsageError(str(exc)) from None
    server = EditorServer(model, host=host, port=port)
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
