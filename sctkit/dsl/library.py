"""Finding, reading and indexing the files of a library.

A *library* is a folder with ``object_db/``, ``templates/``, ``domains/``, ``robot/``,
``worlds/`` (and ``schemas/``); the bundled one ships inside the package. Files given on the
command line that are not a library root are checked *in the context of* the bundled library:
a definition in them replaces the bundled one of the same kind and name, so that
``sct validate my_pick.yaml`` checks a template against the bundled object database.

A library root may hold a manifest, ``library.yaml``, whose ``extends`` names a base library
(``bundled``, or a path relative to the manifest's folder): the base's definitions are loaded
first (its own base's before them), then the root's, a definition of the same kind and name
replacing the base's, as loose files replace the bundled ones. The base's files are context,
not the user's: their problems are not reported as the user's (:mod:`sctkit.dsl.check`).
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

LIBRARY_FOLDERS = ("object_db", "templates", "domains", "robot", "worlds", "scenarios")
"""Sub-folders that make a folder a library root."""
MANIFEST = "library.yaml"
"""A library root's manifest (file kind ``library``): which library it extends."""
BUNDLED = "bundled"
"""The name ``extends`` gives the bundled library."""
YAML_SUFFIXES = (".yaml", ".yml")


def bundled_root() -> Path:
    """The bundled library: inside the installed wheel, or the checkout for an editable install."""
    packaged = Path(str(resources.files("sctkit"))) / "_library"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2]


def is_library_root(path: Path) -> bool:
    """Whether ``path`` is a folder laid out as a library (or holding a manifest)."""
    return path.is_dir() and (
        any((path / sub).is_dir() for sub in LIBRARY_FOLDERS) or (path / MANIFEST).is_file()
    )


def library_files(root: Path) -> list[Path]:
    """The files of a library root: its manifest (if any), then its folders' YAML files."""
    manifest = [root / MANIFEST] if (root / MANIFEST).is_file() else []
    return manifest + [f for sub in LIBRARY_FOLDERS for f in yaml_files(root / sub)]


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
    bases: list[Base] = field(default_factory=list)
    """The libraries the roots extend (``library.yaml``), each root's nearest base first."""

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


@dataclass(frozen=True)
class Base:
    """A library a root extends: where, and the ``extends`` of the root's manifest naming it
    (the nearest base), where its own problems are reported."""

    root: Path
    mark: Mark
    """The ``extends`` value in the user's manifest that brings this base in."""
    bundled: bool
    """The bundled library (clean by construction: never checked again)."""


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


def _manifest(root: Path) -> Document | None:
    """A root's manifest if it parsed and is one (its problems are reported as any file's, by
    whoever reads it): a manifest with a bad ``doc`` still says which library it extends."""
    path = root / MANIFEST
    if not path.is_file():
        return None
    doc = _load_checked(path)[0]
    return doc if doc is not None and doc.kind == "library" else None


def _base_chain(root: Path, report: Report) -> list[Base]:
    """The libraries ``root`` extends, nearest first; a problem anywhere in the chain (a
    missing path, a folder that is not a library, a cycle) is one error at the ``extends`` of
    ``root``'s manifest, and the chain stops there."""
    doc = _manifest(root)
    if doc is None or not isinstance(doc.data.get("extends"), str):
        return []
    mark = doc.mark(("extends",))
    chain: list[Base] = []
    seen = [root.resolve()]
    here, via = root, doc
    while True:
        extends = via.data["extends"]
        where = "" if via is doc else f" (in {_shown(here / MANIFEST)})"
        if extends == BUNDLED:
            chain.append(Base(bundled_root().resolve(), mark, True))
            return chain
        base = (here / extends).resolve()
        if not base.exists():
            report.error(
                "E-extends",
                f"extends '{extends}'{where}: no such folder: {_shown(base)}",
                mark,
                f"name a library folder relative to {_shown(here)}, or '{BUNDLED}'",
            )
            return chain
        if not is_library_root(base):
            report.error(
                "E-extends",
                f"extends '{extends}'{where}: {_shown(base)} is not a library",
                mark,
                f"a library holds {', '.join(s + '/' for s in LIBRARY_FOLDERS)} or {MANIFEST}",
            )
            return chain
        if base in seen:
            names = " → ".join(_shown(p) for p in [*seen, base])
            report.error(
                "E-extends",
                f"libraries extend each other in a cycle: {names}",
                mark,
                f"one of them must extend another library, or '{BUNDLED}'",
            )
            return chain
        seen.append(base)
        chain.append(Base(base, mark, False))
        nxt = _manifest(base)
        if nxt is None or not isinstance(nxt.data.get("extends"), str):
            return chain
        here, via = base, nxt


def _load_bases(lib: Library, bases: Sequence[Base], reuse: Mapping[Path, Loaded] | None) -> None:
    """Index the bases' definitions, the furthest first, each replacing the one before: their
    problems are not the user's (:func:`sctkit.dsl.check.check` reports a base's own errors
    once, at the ``extends`` naming it)."""
    for base in reversed(bases):
        lib.allowed_roots.append(base.root)
        docs = _read(library_files(base.root), lib, Report(), reuse)
        _index(lib, docs, Report(), replace=True)


def load_library(
    paths: Sequence[Path] = (),
    *,
    context: Path | None = None,
    reuse: Mapping[Path, Loaded] | None = None,
) -> tuple[Library, Report]:
    """Read and schema-check a library and index its definitions; never raises on bad content.

    Args:
        paths: Files or folders to check. Empty: the bundled library. A library root: that
            library alone (after the libraries its ``library.yaml`` extends). Other files and
            folders: checked in the context of ``context``.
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
        bases: list[Base] = []
        for root in roots or [lib.root]:
            bases += [b for b in _base_chain(root, report) if b.root not in {x.root for x in bases}]
        lib.bases = bases
        _load_bases(lib, bases, reuse)
        files = [f for root in roots or [lib.root] for f in library_files(root)]
        lib.user_paths.extend(files)
        docs = _read(files, lib, report, reuse)
        lib.user_files.update(d.path for d in docs)
        # one call: a name defined twice among the roots is an error, a base's is replaced
        _index(lib, docs, report, replace=bool(bases))
    else:
        # the context library is not the user's: its problems are not reported here
        quiet = Report()
        lib.bases = _base_chain(lib.root, quiet)
        _load_bases(lib, lib.bases, reuse)
        docs = _read(library_files(lib.root), lib, quiet, reuse)
        _index(lib, docs, quiet, replace=bool(lib.bases))
    if loose:
        # the same file named twice (a.yaml a.yaml, or through ./ or a folder) is read once
        seen: set[Path] = set()
        files = []
        for f in (f for p in loose for f in (yaml_files(p) if p.is_dir() else [p])):
            key = f.resolve()
            if key not in seen:
                seen.add(key)
                files.append(f)
        # files the user opened may refer to files beside them (meshes)
        lib.allowed_roots += [(p if p.is_dir() else p.parent).resolve() for p in loose]
        lib.user_paths.extend(files)
        docs = _read(files, lib, report, reuse)
        lib.user_files.update(d.path for d in docs)
        _index(lib, docs, report, replace=True)
    return lib, report
