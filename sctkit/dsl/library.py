"""Finding, reading and indexing the files of a library.

A *library* is a folder with ``object_db/``, ``templates/``, ``domains/``, ``robot/``,
``worlds/`` (and ``schemas/``); the bundled one ships inside the package. Files given on the
command line that are not a library root are checked *in the context of* the bundled library:
a definition in them replaces the bundled one of the same kind and name, so that
``sct validate my_pick.yaml`` checks a template against the bundled object database.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from sctkit.dsl.diagnostics import Diagnostic, Mark, Report
from sctkit.dsl.schema import FILE_KINDS, SchemaMemo, validate_document
from sctkit.dsl.yaml_loader import MAX_BYTES, Document, load_file

LIBRARY_FOLDERS = ("object_db", "templates", "domains", "robot", "worlds")
"""Sub-folders that make a folder a library root."""
YAML_SUFFIXES = (".yaml", ".yml")


def bundled_root() -> Path:
    """The bundled library: inside the installed wheel, or the checkout for an editable install."""
    packaged = Path(str(resources.files("sctkit"))) / "_library"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2]


def is_library_root(path: Path) -> bool:
    """Whether ``path`` is a folder laid out as a library."""
    return path.is_dir() and any((path / sub).is_dir() for sub in LIBRARY_FOLDERS)


def display_name(path: Path) -> str:
    """How a file is named in diagnostics: relative to the working folder when inside it."""
    try:
        return os.path.relpath(path)
    except ValueError:  # another drive on Windows
        return str(path)


def _shown(path: Path) -> str:
    rel = display_name(path)
    return str(path) if rel.startswith(".." + os.sep + "..") else rel


def yaml_files(folder: Path) -> list[Path]:
    """All YAML files below ``folder``, in a stable order, skipping hidden folders."""
    found: list[Path] = []
    for dirpath, dirnames, filenames in os.walk(folder):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        found.extend(Path(dirpath) / f for f in sorted(filenames) if f.endswith(YAML_SUFFIXES))
    return found


@dataclass
class Library:
    """The documents of one library, indexed by kind and name."""

    root: Path
    """The library root the files belong to (paths such as mesh files must stay inside it)."""
    definitions: dict[str, dict[str, Document]] = field(
        default_factory=lambda: {k: {} for k in FILE_KINDS}
    )
    """kind -> name -> document, for documents that passed the schema."""
    files: list[Document] = field(default_factory=list)
    """Every document read, valid or not, in load order."""
    user_files: set[Path] = field(default_factory=set)
    """Files the user named (as opposed to bundled context)."""
    user_paths: list[Path] = field(default_factory=list)
    """Every file of the user's that was read, readable or not (for the summary)."""
    allowed_roots: list[Path] = field(default_factory=list)
    """Folders that paths in the files (meshes) may point into: the library, and the folders
    of the loose files the user opened."""
    invalid: set[Path] = field(default_factory=set)
    """Files that failed parsing or the schema: their names are known, their content unused."""

    def get(self, kind: str, name: str) -> Document | None:
        return self.definitions[kind].get(name)

    def valid(self, kind: str) -> dict[str, Document]:
        """The definitions of ``kind`` whose files passed the schema."""
        return {n: d for n, d in self.definitions[kind].items() if d.path not in self.invalid}

    def names(self, kind: str) -> list[str]:
        return sorted(self.definitions[kind])

    @property
    def robot(self) -> Document | None:
        """The robot file (the first by name; a library holds one)."""
        robots = self.definitions["robot"]
        return robots[min(robots)] if robots else None


_Loaded = tuple[Document | None, list[Diagnostic], list[Diagnostic]]
Loaded = _Loaded
"""What loading one file gives: the document (None if unreadable), its loading problems and its
schema problems (see :func:`load_checked`)."""
_CACHE: dict[tuple[Path, str, bytes], _Loaded] = {}
"""Parsed and schema-checked files by (path, shown name, content digest): documents are never
modified after loading, so a long-lived process (the editor, the test suite) parses each
unchanged file once. Keyed by content, not by modification time, which tools may keep."""


def _load_checked(path: Path, memo: SchemaMemo | None = None) -> _Loaded:
    """A file parsed and schema-checked: the document, its loading and its schema problems."""
    shown = _shown(path)
    try:
        if path.stat().st_size > MAX_BYTES:
            raise OSError  # too large: load_file reports it; not worth caching
        key = (path.resolve(), shown, hashlib.blake2b(path.read_bytes()).digest())
    except OSError:
        key = None
    if key is not None and key in _CACHE:
        return _CACHE[key]
    doc, problems = load_file(path, shown)
    loaded = (doc, problems, validate_document(doc, memo) if doc is not None else [])
    if key is not None:
        if len(_CACHE) > 4096:
            _CACHE.clear()
        _CACHE[key] = loaded
    return loaded


def load_checked(path: Path, memo: SchemaMemo | None = None) -> Loaded:
    """A file parsed and schema-checked as :func:`load_library` reads it (cached by content);
    what a caller may hand back to it as ``reuse``. ``memo``: see :func:`validate_document`."""
    return _load_checked(path, memo)


def _read(
    paths: Iterable[Path],
    lib: Library,
    report: Report,
    reuse: Mapping[Path, Loaded] | None = None,
) -> list[Document]:
    """Parse and schema-check files; documents that fail the schema are kept, marked invalid."""
    docs = []
    for path in paths:
        loaded = reuse.get(path) if reuse else None
        doc, problems, schema_problems = loaded if loaded is not None else _load_checked(path)
        report.extend(problems)
        if doc is None:
            continue
        report.extend(schema_problems)
        if problems or schema_problems:
            lib.invalid.add(doc.path)
        docs.append(doc)
    return docs


def _index(lib: Library, docs: Sequence[Document], report: Report, *, replace: bool) -> None:
    """Index documents by kind and name; with ``replace`` they override earlier definitions."""
    seen: set[tuple[str, str]] = set()
    for doc in docs:
        kind = doc.kind
        name = doc.data.get(kind) if kind in FILE_KINDS else None
        if kind is None or not isinstance(name, str):
            continue
        table = lib.definitions[kind]
        if name in table and (not replace or (kind, name) in seen):
            report.error(
                "E-duplicate",
                f"{kind} '{name}' is defined twice",
                doc.mark((kind,)),
                f"first defined at {table[name].mark((kind,))}",
            )
            continue
        seen.add((kind, name))
        table[name] = doc
        lib.files.append(doc)


def load_library(
    paths: Sequence[Path] = (),
    *,
    context: Path | None = None,
    reuse: Mapping[Path, Loaded] | None = None,
) -> tuple[Library, Report]:
    """Read and schema-check a library and index its definitions; never raises on bad content.

    Args:
        paths: Files or folders to check. Empty: the bundled library. A library root: that
            library alone. Other files and folders: checked in the context of ``context``.
        context: The library loose files are checked against (default: the bundled one).
        reuse: Files already loaded by :func:`load_checked` and known not to have changed since
            (a long-lived caller such as the editor): used instead of reading them again.

    Returns:
        The library and the report of every problem found in the user's files.
    """
    report = Report()
    roots = [p for p in paths if is_library_root(p)]
    loose = []
    for p in paths:
        if not p.exists():
            report.error("E-io", f"no such file or folder: {p}", Mark(str(p), 1, 1))
        elif not is_library_root(p):
            loose.append(p)
    lib = Library(root=(roots[0] if roots else context or bundled_root()).resolve())
    lib.allowed_roots = [lib.root]
    if roots or not paths:
        for root in roots or [lib.root]:
            files = [f for sub in LIBRARY_FOLDERS for f in yaml_files(root / sub)]
            lib.user_paths.extend(files)
            docs = _read(files, lib, report, reuse)
            lib.user_files.update(d.path for d in docs)
            _index(lib, docs, report, replace=False)
    else:
        # the context library is not the user's: its problems are not reported here
        files = [f for sub in LIBRARY_FOLDERS for f in yaml_files(lib.root / sub)]
        _index(lib, _read(files, lib, Report(), reuse), Report(), replace=False)
    if loose:
        files = [f for p in loose for f in (yaml_files(p) if p.is_dir() else [p])]
        # files the user opened may refer to files beside them (meshes)
        lib.allowed_roots += [(p if p.is_dir() else p.parent).resolve() for p in loose]
        lib.user_paths.extend(files)
        docs = _read(files, lib, report, reuse)
        lib.user_files.update(d.path for d in docs)
        _index(lib, docs, report, replace=True)
    return lib, report
