"""Files of timed user commands and sensor readings, for ``sct step`` and ``--replay``.

An input file is CSV with a header. Columns:

==================  ==========================================================
column              meaning
==================  ==========================================================
``t``               time in seconds, strictly increasing (required, first)
``u0`` ... ``u5``   the user command, one column per input DoF (``u0``..``u{n-1}``)
``trigger``         0 or 1
``hand``            ``open``, ``closed``, ``grasped`` or ``empty`` (may be empty)
``force_x/y/z``     external force at the EE, EE frame (N)
``sensor.<name>``   a sensor reading (e.g. ``sensor.tof``, metres)
``joint.<binding>`` an articulated object's joint position (``joint.object``)
==================  ==========================================================

Leading lines starting with ``#`` are comments (``# key: value`` metadata, see
:attr:`InputFile.metadata`). Empty cells mean "no reading". Every problem is reported as
one line naming the file, line and column, before anything runs.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sctkit.errors import SctError
from sctkit.runtime.events import Readings
from sctkit.runtime.se3 import Array

HAND_STATES = ("open", "closed", "grasped", "empty")
_COLUMN = re.compile(
    r"^(t|u[0-5]|trigger|hand|force_[xyz]|sensor\.[a-z][a-z0-9_]*|"
    r"joint\.[a-z][a-z0-9_]*)$"
)


class InputFileError(SctError):
    """A bad input file; the message is ``file:line: problem``."""


@dataclass(frozen=True)
class InputRow:
    """One timed sample."""

    t: float
    u: Array
    readings: Readings


@dataclass(frozen=True)
class InputFile:
    """An input file read once: its ``# key: value`` metadata and, checked, its rows."""

    path: Path
    text: str

    @property
    def metadata(self) -> dict[str, str]:
        """The ``# key: value`` comment lines heading the file (``sct run --record`` writes
        the template, object, world and seed there)."""
        out: dict[str, str] = {}
        for line in self.text.splitlines():
            if not line.startswith("#"):
                break
            key, sep, value = line[1:].partition(":")
            if sep:
                out[key.strip()] = value.strip()
        return out

    def rows(self, n_inputs: int) -> list[InputRow]:
        """Every row, checked (all-or-nothing)."""
        return list(_rows(self.path, self.text, n_inputs))


def open_input_file(path: Path) -> InputFile:
    """Read an input file (its rows are checked by :meth:`InputFile.rows`)."""
    try:
        return InputFile(path, path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputFileError(f"{path}: cannot read input file: {exc}") from exc


def read_input_file(path: Path, n_inputs: int) -> list[InputRow]:
    """Read and check a whole input file (all-or-nothing)."""
    return open_input_file(path).rows(n_inputs)


def _rows(path: Path, text: str, n: int) -> Iterator[InputRow]:
    lines = text.splitlines()
    skip = 0
    while skip < len(lines) and lines[skip].startswith("#"):
        skip += 1  # leading comment lines: metadata
    reader = csv.reader(lines[skip:])
    header = next(reader, None)
    if not header:
        raise InputFileError(f"{path}:{skip + 1}: the input file is empty; it needs a header line")
    header = [h.strip() for h in header]
    for i, h in enumerate(header):
        if not _COLUMN.match(h):
            raise InputFileError(
                f"{path}:{skip + 1}:{i + 1}: unknown column '{h}'; columns are t, "
                "u0.., trigger, hand, force_x/y/z, sensor.<name>, joint.<binding>"
            )
    if len(set(header)) != len(header):
        raise InputFileError(f"{path}:{skip + 1}: a column appears twice")
    if header[0] != "t":
        raise InputFileError(f"{path}:{skip + 1}:1: the first column must be 't' (time in seconds)")
    want = [f"u{i}" for i in range(n)]
    missing = [c for c in want if c not in header]
    extra = [c for c in header if c.startswith("u") and c not in want]
    if missing or extra:
        raise InputFileError(
            f"{path}:{skip + 1}: the template takes {n} inputs ({', '.join(want)}); "
            + (f"missing {', '.join(missing)}" if missing else f"unexpected {', '.join(extra)}")
        )
    last = -math.inf
    for lineno, row in enumerate(reader, start=skip + 2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise InputFileError(f"{path}:{lineno}: {len(row)} values for {len(header)} columns")
        cells = dict(zip(header, (c.strip() for c in row), strict=True))

        def number(col: str, cells: dict[str, str] = cells, lineno: int = lineno) -> float:
            try:
                v = float(cells[col])
            except ValueError:
                raise InputFileError(
                    f"{path}:{lineno}:{header.index(col) + 1}: '{cells[col]}' "
                    f"in column {col} is not a number"
                ) from None
            if not math.isfinite(v):
                raise InputFileError(
                    f"{path}:{lineno}:{header.index(col) + 1}: {col} is "
                    f"{cells[col]}; values must be finite"
                )
            return v

        t = number("t")
        if t <= last:
            raise InputFileError(
                f"{path}:{lineno}:1: time {t:g} does not increase (previous {last:g})"
            )
        last = t
        u = np.array([number(c) for c in want])
        force = None
        if any(cells.get(f"force_{a}") for a in "xyz"):
            force = np.array(
                [number(f"force_{a}") if cells.get(f"force_{a}") else 0.0 for a in "xyz"]
            )
        hand = cells.get("hand") or None
        if hand is not None and hand not in HAND_STATES:
            raise InputFileError(
                f"{path}:{lineno}:{header.index('hand') + 1}: hand '{hand}' is "
                f"not one of {', '.join(HAND_STATES)}"
            )
        trigger = False
        if cells.get("trigger"):
            trigger = number("trigger") != 0
        sensors = {
            c.split(".", 1)[1]: number(c) for c in header if c.startswith("sensor.") and cells[c]
        }
        joints = {
            c.split(".", 1)[1]: number(c) for c in header if c.startswith("joint.") and cells[c]
        }
        yield InputRow(
            t, u, Readings(force=force, sensors=sensors, hand=hand, trigger=trigger, joints=joints)
        )
