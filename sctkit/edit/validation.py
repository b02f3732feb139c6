"""Checking the text being edited exactly as ``sct validate`` checks the file.

The editor's text is not on disk yet, so it is written to a private scratch folder under the
file's own name and checked as a loose file against the library the editor was opened with
(the same call as ``sct validate [--library ROOT] FILE``); the diagnostics are then renamed
back to the edited file, so that the error panel shows the text ``sct validate`` would print
once the document is saved.

Only the edited text is new at each check, so the rest is reused (``sct bench editor_update``,
issue 6): the other files are not read again while their ``stat`` (modification and change
times, size, inode) stays what it was when they were read, and their loaded documents are
handed back to the loader; the parts of the edited text found valid before are not schema-checked
again (:class:`~sctkit.dsl.schema.SchemaMemo`); the templates that did not change are not
re-checked when the rest of the library is the same documents
(:class:`~sctkit.dsl.templates.TemplateMemo`). A file
changed less than :data:`RACY_S` before it was read is read again at every check, since
another write within the file system's time resolution would not change its ``stat``.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

from sctkit.dsl.check import check_loaded
from sctkit.dsl.diagnostics import Diagnostic, Report
from sctkit.dsl.library import (
    LIBRARY_FOLDERS,
    Loaded,
    bundled_root,
    display_name,
    is_library_root,
    load_checked,
    load_library,
    yaml_files,
)
from sctkit.dsl.schema import SchemaMemo
from sctkit.dsl.semantics import ResolvedLibrary
from sctkit.dsl.templates import TemplateMemo

__all__ = ["Checker", "Validation"]

RACY_S = 2.0
"""Seconds a file must be unchanged before its ``stat`` alone is trusted to show a change."""

_Stat = tuple[int, int, int, int, int]


def _shown(path: Path) -> str:
    """A file's name in diagnostics, as the library loader spells it."""
    rel = display_name(path)
    return str(path) if rel.startswith(".." + os.sep + "..") else rel


class Validation(NamedTuple):
    """The result of checking the edited text."""

    diagnostics: tuple[Diagnostic, ...]
    """Every problem, errors and warnings, as ``sct validate`` orders them."""
    resolved: ResolvedLibrary
    """The library with the edited document in it (what could be resolved)."""
    document: Any
    """The loader's :class:`~sctkit.dsl.yaml_loader.Document` of the edited text, or None."""

    @property
    def errors(self) -> tuple[Diagnostic, ...]:
        return tuple(d for d in self.diagnostics if str(d.severity) == "error")

    @property
    def ok(self) -> bool:
        return not self.errors

    def lines(self) -> list[str]:
        """The diagnostics as ``sct validate`` prints them, one a line."""
        return [d.format() for d in self.diagnostics]


class Checker:
    """Checks texts of one file against one library context.

    Args:
        path: The file being edited.
        library: The library root it is checked against (None: the bundled one), as
            ``sct validate --library``.
        extra: More loose files checked with it (``sct validate FILE EXTRA...``).
        incremental: Reuse what did not change since the last check (see the module); False
            checks everything again, as ``sct validate`` does (the same diagnostics, slower).
    """

    def __init__(
        self,
        path: Path,
        library: Path | None = None,
        extra: Sequence[Path] = (),
        *,
        incremental: bool = True,
    ) -> None:
        self.path = path
        self.library = library
        self.extra = tuple(extra)
        self.incremental = incremental
        self._scratch_dir = Path(tempfile.mkdtemp(prefix="sct-edit-"))
        self._scratch = self._scratch_dir / path.name
        self._shown = _shown(path)
        self._loaded: dict[Path, tuple[_Stat, Loaded]] = {}
        """Other files read before, by path: their stat then, and what loading gave."""
        self._cwd = ""
        """The working folder they were read from (it names files in diagnostics)."""
        self._memo = TemplateMemo()
        self._schema_memo = SchemaMemo()

    def close(self) -> None:
        """Remove the scratch folder."""
        shutil.rmtree(self._scratch_dir, ignore_errors=True)

    def command(self) -> str:
        """The ``sct validate`` command whose output the diagnostics equal."""
        lib = f" --library {_shown(self.library)}" if self.library else ""
        more = "".join(f" {_shown(p)}" for p in self.extra)
        return f"sct validate{lib} {self._shown}{more}"

    def _renamed(self, d: Diagnostic, scratch: str) -> Diagnostic:
        mark = d.mark
        if mark is not None and mark.file == scratch:
            mark = dataclasses.replace(mark, file=self._shown)
        return dataclasses.replace(
            d,
            mark=mark,
            message=d.message.replace(scratch, self._shown),
            hint=None if d.hint is None else d.hint.replace(scratch, self._shown),
        )

    def _other_files(self) -> list[Path]:
        """The files read besides the edited one, named as the loader names them."""
        paths = (self._scratch, *self.extra)
        roots = [p for p in paths if is_library_root(p)]
        root = (roots[0] if roots else self.library or bundled_root()).resolve()
        files = [f for r in roots or [root] for sub in LIBRARY_FOLDERS for f in yaml_files(r / sub)]
        return files + [p for p in self.extra if p.is_file()]

    def _reusable(self) -> dict[Path, Loaded]:
        """The other files whose ``stat`` did not change since they were read, loaded."""
        cwd = os.getcwd()
        if cwd != self._cwd:
            self._loaded, self._cwd = {}, cwd
        reuse: dict[Path, Loaded] = {}
        kept: dict[Path, tuple[_Stat, Loaded]] = {}
        for path in self._other_files():
            try:
                st = path.stat()
            except OSError:
                continue  # the loader reports it
            stat = (st.st_mtime_ns, st.st_ctime_ns, st.st_size, st.st_ino, st.st_dev)
            seen = self._loaded.get(path)
            if seen is not None and seen[0] == stat:
                reuse[path] = seen[1]
                kept[path] = seen
                continue
            loaded = load_checked(path)  # read after the stat: a later write changes the stat
            if time.time_ns() - max(st.st_mtime_ns, st.st_ctime_ns) > RACY_S * 1e9:
                kept[path] = (stat, loaded)
            reuse[path] = loaded
        self._loaded = kept
        return reuse

    def check(self, text: str) -> Validation:
        """Check ``text`` as the content of the edited file; never raises on bad content."""
        self._scratch.write_text(text, encoding="utf-8")
        paths = (self._scratch, *self.extra)
        if self.incremental:
            reuse = self._reusable()
            reuse[self._scratch] = load_checked(self._scratch, self._schema_memo)
            lib, loaded = load_library(paths, context=self.library, reuse=reuse)
            resolved, result = check_loaded(lib, loaded, memo=self._memo)
        else:  # exactly sctkit.dsl.check.check, as sct validate
            lib, loaded = load_library(paths, context=self.library)
            resolved, result = check_loaded(lib, loaded)
        report = Report()
        scratch = _shown(self._scratch)
        report.extend(self._renamed(d, scratch) for d in result)
        doc = next((d for d in lib.files if d.path == self._scratch), None)
        return Validation(tuple(report), resolved, doc)
