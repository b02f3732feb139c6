"""Reporters: how a report is shown. Checks never print; they fill a :class:`Report`."""

from __future__ import annotations

import json
from collections.abc import Callable

from sctkit.dsl.diagnostics import Report


def text_report(report: Report) -> str:
    """One line per problem, ``file:line:col: error[CODE]: message; hint``."""
    return "".join(d.format() + "\n" for d in report)


def json_report(report: Report) -> str:
    """The same as a JSON list of objects."""
    return json.dumps([d.as_json() for d in report], indent=2) + "\n"


REPORTER_BY_NAME: dict[str, Callable[[Report], str]] = {"text": text_report, "json": json_report}
"""Every reporter, by the name ``--format`` takes."""


def summary(report: Report, files: int) -> str:
    """``checked 42 files: 2 errors, 1 warning``."""
    e, w = len(report.errors), len(report.warnings)

    def plural(n: int, word: str) -> str:
        return f"{n} {word}{'' if n == 1 else 's'}"

    if not e and not w:
        return f"checked {plural(files, 'file')}: no problems"
    return f"checked {plural(files, 'file')}: {plural(e, 'error')}, {plural(w, 'warning')}"
