"""Diagnostics: where a problem is, what it is, and how to fix it.

Every problem found in a user's files becomes one :class:`Diagnostic`. Checks collect them in a
:class:`Report`; how they are shown (text in the form compilers use, or JSON) is decided by the
reporter in :mod:`sctkit.dsl.reporting`, never by the check that found them.
"""

from __future__ import annotations

import difflib
import enum
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True, order=True)
class Mark:
    """A position in a source file, 1-based like editors show it."""

    file: str
    """The file as shown to the user (relative to the library root where possible)."""
    line: int
    """Line number, starting at 1."""
    column: int
    """Column number, starting at 1."""

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class Severity(enum.StrEnum):
    """How bad a problem is: errors stop compilation, warnings do so only with ``--strict``."""

    ERROR = "error"
    WARNING = "warning"


# Every code a diagnostic may carry, with what it means. The reference page lists these, and a
# test checks that each one is produced by at least one case of the invalid corpus.
CODES: dict[str, str] = {
    "E-io": "a file or folder cannot be read",
    "E-encoding": "a file is not valid UTF-8",
    "E-empty": "a file holds no document",
    "E-yaml": "a file is not valid YAML",
    "E-tab": "a tab character where YAML allows only spaces",
    "E-duplicate-key": "a key appears twice in one mapping",
    "E-tag": "a YAML tag other than the plain data types (no Python objects)",
    "E-size": "a document too large, too deeply nested or with too many aliases",
    "E-kind": "a file whose first key names no known file kind",
    "E-type": "a value of the wrong type",
    "E-key": "an unknown key",
    "E-required": "a required key is missing",
    "E-enum": "a value outside a closed vocabulary",
    "E-schema": "a value the schema rejects for another reason (range, pattern, size)",
    "E-duplicate": "two definitions with the same name",
    "E-parent": "a class extends a class that does not exist",
    "E-cycle": "classes that inherit from each other in a cycle",
    "E-extends": "a library extends a missing folder, a folder that is not a library, itself "
    "through a cycle, or a library with errors of its own",
    "E-class": "a reference to a class that does not exist",
    "E-object": "a reference to an object that does not exist",
    "E-override": "a subclass changes what it must not (an attribute's type, a joint's type)",
    "E-template": "a class lists a template that does not exist",
    "E-applies": "a template and the classes that list it disagree on where it applies",
    "E-state": "a reference to a state that does not exist",
    "E-end": "the end state has transitions",
    "E-dead-end": "a state from which the end state cannot be reached",
    "W-unreachable": "a state that cannot be reached from the start state",
    "W-grasp-force": "a grasp force beyond what the robot's hand presses with",
    "E-reference": "a malformed reference or one to an unknown name",
    "E-reserved": "a name that PDDL or unified-planning reserves (a keyword or a built-in type)",
    "E-frame": "a frame that some object the template applies to lacks",
    "E-attribute": "an attribute that some object the template applies to lacks",
    "E-grasp": "a grasp that some object the template applies to lacks",
    "E-param": "a reference to a template parameter that is not declared",
    "E-predicate": "a predicate that is not in the vocabulary",
    "E-arity": "a predicate used with the wrong number of arguments",
    "E-ptype": "a predicate argument whose class does not fit the parameter's class",
    "E-effect": "a state effect that the template's PDDL effect does not declare",
    "E-matrix": "a malformed input-mapping matrix or axis map",
    "E-unit": "an unknown unit, or a unit of the wrong kind for the field",
    "E-value": "a number out of its meaningful range",
    "E-sensor": "an event that refers to a sensor the robot does not have",
    "E-path": "a file path outside the library or to a missing file",
    "W-effect": "a PDDL effect of the template that no state applies",
    "W-success": "a template that declares no success checks (its runs end 'done', never 'ok')",
    "W-geometry": "a graspable object with no geometry perception can register (none, or a mesh)",
    "E-goal": "a simulated person's goal in a state the trigger does not leave",
    "E-precondition": "a scenario's task whose PDDL precondition cannot hold when its turn comes",
    "W-scenario": "a scenario of the library, not among the files checked, whose next task can no "
    "longer start with the templates or worlds checked",
}


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem in the user's files."""

    code: str
    """A key of :data:`CODES`, e.g. ``E-frame``."""
    message: str
    """What is wrong, naming the bad value."""
    mark: Mark | None = None
    """Where it is; ``None`` only for problems with no position (e.g. an unreadable folder)."""
    hint: str | None = None
    """How to fix it, e.g. ``did you mean 'grasp_side'?``."""
    severity: Severity = Severity.ERROR
    """Error or warning."""

    def __post_init__(self) -> None:
        if self.code not in CODES:  # a programming error, not a user error
            raise ValueError(f"unknown diagnostic code {self.code!r}")

    def format(self) -> str:
        """The one-line form ``file:line:col: error[CODE]: message; hint``."""
        where = f"{self.mark}: " if self.mark else ""
        hint = f"; {self.hint}" if self.hint else ""
        text = f"{where}{self.severity}[{self.code}]: {self.message}{hint}"
        # one line, always: names quoted from the user's file may hold line breaks
        return text.replace("\r", "\\r").replace("\n", "\\n")

    def as_json(self) -> dict[str, object]:
        """The same content as a JSON-ready mapping."""
        return {
            "file": self.mark.file if self.mark else None,
            "line": self.mark.line if self.mark else None,
            "column": self.mark.column if self.mark else None,
            "severity": str(self.severity),
            "code": self.code,
            "message": self.message,
            "hint": self.hint,
        }

    def sort_key(self) -> tuple[str, int, int, str, str]:
        m = self.mark
        return (
            (m.file, m.line, m.column, self.code, self.message)
            if m
            else ("", 0, 0, self.code, self.message)
        )


@dataclass
class Report:
    """All diagnostics of one run, deduplicated, in a stable order."""

    _items: dict[tuple[str, Mark | None, str], Diagnostic] = field(default_factory=dict)

    def add(self, diagnostic: Diagnostic) -> None:
        """Add one diagnostic (an identical one at the same place is kept once)."""
        self._items.setdefault((diagnostic.code, diagnostic.mark, diagnostic.message), diagnostic)

    def error(self, code: str, message: str, mark: Mark | None, hint: str | None = None) -> None:
        """Add an error."""
        self.add(Diagnostic(code, message, mark, hint))

    def warning(self, code: str, message: str, mark: Mark | None, hint: str | None = None) -> None:
        """Add a warning."""
        self.add(Diagnostic(code, message, mark, hint, Severity.WARNING))

    def extend(self, diagnostics: Iterable[Diagnostic]) -> None:
        for d in diagnostics:
            self.add(d)

    def __iter__(self) -> Iterator[Diagnostic]:
        return iter(sorted(self._items.values(), key=Diagnostic.sort_key))

    def __len__(self) -> int:
        return len(self._items)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self if d.severity is Severity.ERROR]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self if d.severity is Severity.WARNING]


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A hint naming the closest candidate, or listing the valid ones when none is close."""
    options = sorted(set(candidates))
    close = difflib.get_close_matches(name, options, n=1, cutoff=0.6)
    if close:
        return f"did you mean '{close[0]}'?"
    if not options:
        return None
    shown = ", ".join(options[:12]) + (", ..." if len(options) > 12 else "")
    return f"valid: {shown}"
