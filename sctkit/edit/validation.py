"""Checking the text being edited exactly as ``sct validate`` checks the file.

The editor's text is not on disk yet, so it is written to a private scratch folder under the
file's own name and checked as a loose file against the library the editor was opened with
(the same call as ``sct validate [--library ROOT] FILE``); the diagnostics are then renamed
back to the edited file, so that the error panel shows the text ``sct validate`` would print
once the document is saved. Unchanged library files are parsed once per process (the loader
caches them by content), so a check after an edit takes tens of milliseconds.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

from sctkit.dsl.check import check
from sctkit.dsl.diagnostics import Diagnostic, Report
from sctkit.dsl.library import display_name
from sctkit.dsl.semantics import ResolvedLibrary

__all__ = ["Checker", "Validation"]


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
    """

    def __init__(self, path: Path, library: Path | None = None, extra: Sequence[Path] = ()) -> None:
        self.path = path
        self.library = library
        self.extra = tuple(extra)
        self._scratch_dir = Path(tempfile.mkdtemp(prefix="sct-edit-"))
        self._scratch = self._scratch_dir / path.name
        self._shown = _shown(path)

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

    def check(self, text: str) -> Validation:
        """Check ``text`` as the content of the edited file; never raises on bad content."""
        self._scratch.write_text(text, encoding="utf-8")
        result = check((self._scratch, *self.extra), context=self.library)
        report = Report()
        scratch = _shown(self._scratch)
        report.extend(self._renamed(d, scratch) for d in result.report)
        doc = next(
            (d for d in result.resolved.library.files if d.path == self._scratch),
            None,
        )
        return Validation(tuple(report), result.resolved, doc)
