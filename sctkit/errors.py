"""The exceptions sctkit raises. One root, :class:`SctError`; the CLI maps each to an exit code."""

from __future__ import annotations

from collections.abc import Sequence

from sctkit.dsl.diagnostics import Diagnostic


class SctError(Exception):
    """Root of every error sctkit raises on purpose."""


class DslError(SctError):
    """The user's files have errors; :attr:`diagnostics` says which and where."""

    def __init__(self, diagnostics: Sequence[Diagnostic]) -> None:
        self.diagnostics = tuple(diagnostics)
        first = self.diagnostics[0].format() if self.diagnostics else "invalid input"
        more = f" (and {len(self.diagnostics) - 1} more)" if len(self.diagnostics) > 1 else ""
        super().__init__(first + more)


class UsageError(SctError):
    """A command-line argument or option that cannot be used (an unknown name, a bad path)."""
