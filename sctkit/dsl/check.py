"""The one entry point that reads, schema-checks and semantically checks a library."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

from sctkit.dsl.diagnostics import Report
from sctkit.dsl.library import load_library
from sctkit.dsl.semantics import ResolvedLibrary, check_library


class CheckResult(NamedTuple):
    """What checking produced: the resolved library and every problem found."""

    resolved: ResolvedLibrary
    report: Report

    @property
    def ok(self) -> bool:
        """True when there are no errors (warnings allowed)."""
        return not self.report.errors


def check(paths: Sequence[Path] = (), *, context: Path | None = None) -> CheckResult:
    """Read the files at ``paths`` (default: the bundled library) and check everything.

    Never raises on bad user input: every problem is a diagnostic in the report.
    """
    lib, report = load_library(paths, context=context)
    resolved = check_library(lib, report)
    return CheckResult(resolved, report)
