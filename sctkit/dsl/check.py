"""The one entry point that reads, schema-checks and semantically checks a library."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from sctkit.dsl.diagnostics import Diagnostic, Report
from sctkit.dsl.library import Library, display_name, load_library
from sctkit.dsl.semantics import ResolvedLibrary, check_library
from sctkit.dsl.yaml_loader import Document

if TYPE_CHECKING:
    from sctkit.dsl.templates import TemplateMemo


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
    return check_loaded(lib, report)


def check_loaded(lib: Library, report: Report, *, memo: TemplateMemo | None = None) -> CheckResult:
    """:func:`~sctkit.dsl.semantics.check_library` on a library :func:`load_library` read
    (``report``: its loading problems), as :func:`check` does it (the editor reads its own)."""
    if any(d.code == "E-extends" for d in report.errors):
        # the base is missing: everything the user's files take from it would be reported as
        # unknown; the one line at `extends` says what is wrong
        return CheckResult(check_library(lib, Report(), memo=memo), report)
    resolved = check_library(lib, report, memo=memo)
    scenarios = [d for d in lib.valid("scenario").values() if d.path in lib.user_files]
    affected = _affected_scenarios(lib)
    if (scenarios or affected) and not report.errors:
        # whether each task can start after those before it takes the runtime's world state
        # (numpy, no MuJoCo): the one check above this layer, imported only when needed
        from sctkit.runtime.sequence import scenario_diagnostics

        report.extend(scenario_diagnostics(resolved, scenarios))
        for doc in affected:
            for d in scenario_diagnostics(resolved, [doc]):
                if not _implicated(lib, doc, d):
                    continue  # the scenario's own problem: validating it says so
                report.warning(
                    "W-scenario",
                    d.message,
                    d.mark,
                    f"the scenario runs {_their_names(lib, doc)} of the files checked; "
                    "validate it with them to make this an error",
                )
    return CheckResult(resolved, without_base_problems(lib, report))


def _user_names(lib: Library, kind: str) -> set[str]:
    return {n for n, d in lib.valid(kind).items() if d.path in lib.user_files}


def _their_names(lib: Library, doc: Document) -> str:
    """The user's templates and worlds that a scenario uses, named for a hint."""
    tasks = {t.get("task") for t in doc.data["tasks"] if isinstance(t, dict)}
    used = (_user_names(lib, "template") & tasks) | (
        _user_names(lib, "world") & {doc.data.get("world")}
    )
    return ", ".join(sorted(str(n) for n in used))


def _implicated(lib: Library, doc: Document, d: Diagnostic) -> bool:
    """Whether the user's files can be why the scenario's task at ``d`` cannot start: its world,
    its template or one of a task before it is theirs."""
    tasks = doc.data["tasks"]
    at = next((i for i in range(len(tasks)) if doc.mark(("tasks", i)) == d.mark), len(tasks) - 1)
    if doc.data.get("world") in _user_names(lib, "world"):
        return True
    mine = _user_names(lib, "template")
    return any(isinstance(t, dict) and t.get("task") in mine for t in tasks[: at + 1])


def _affected_scenarios(lib: Library) -> list[Document]:
    """The library's scenarios, not among the user's files, that run a template or world
    of the user's files: an edit of a template can stop a scenario's next task starting."""
    templates, worlds = _user_names(lib, "template"), _user_names(lib, "world")
    if not templates and not worlds:
        return []
    return [
        d
        for d in lib.valid("scenario").values()
        if d.path not in lib.user_files
        and (
            d.data.get("world") in worlds
            or any(isinstance(t, dict) and t.get("task") in templates for t in d.data["tasks"])
        )
    ]


def without_base_problems(lib: Library, report: Report) -> Report:
    """``report`` without the problems a base library has of its own (:attr:`Library.bases`):
    a diagnostic in a base's file that checking the base alone finds too is not the user's.
    A base with errors of its own gets one error at the ``extends`` that names it."""
    own: set[tuple[str, object, str]] = set()
    out = Report()
    for base in lib.bases:
        if base.bundled:  # clean by construction (a test checks it)
            continue
        found = check([base.root]).report
        own |= {(d.code, d.mark, d.message) for d in found}
        if found.errors:
            n = len(found.errors)
            out.error(
                "E-extends",
                f"the library it extends, {base.root.name}, has {n} error{'s' * (n > 1)} of its "
                "own",
                base.mark,
                f"run: sct validate {display_name(base.root)}",
            )
    for d in report:
        if (d.code, d.mark, d.message) not in own:
            out.add(d)
    return out
