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
:attr:`InputFile.metadata`); a UTF-8 byte-order mark is ignored. Empty cells mean "no
reading". Values are checked as they are read: ``u`` within [-1, 1], ``trigger`` 0 or 1, every
number finite and within :data:`LIMIT` (a 1e308 would overflow the arithmetic), a
``sensor.<name>`` the robot has and a ``joint.<binding>`` of an articulated bound object (when
the reader is told them). A problem is one line naming the file, line and column.

:func:`iter_rows` reads the file as a stream, a row at a time: ``sct step`` runs over a file of
a million rows in flat memory (:meth:`InputFile.rows` keeps them all, for ``--replay``).
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Collection, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import TextIO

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


LIMIT = 1e9
"""The largest magnitude of any number of an input file (s, N, m, rad, ...)."""
COLUMNS_HELP = "columns are t, u0.., trigger, hand, force_x/y/z, sensor.<name>, joint.<binding>"


@dataclass(frozen=True)
class InputRow:
    """One timed sample."""

    t: float
    u: Array
    readings: Readings


@dataclass(frozen=True)
class InputFile:
    """An input file: its ``# key: value`` metadata and, checked, its rows."""

    path: Path
    text: str
    """The leading comment lines (the metadata)."""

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

    def rows(
        self,
        n_inputs: int,
        *,
        sensors: Collection[str] | None = None,
        joints: Collection[str] | None = None,
    ) -> list[InputRow]:
        """Every row, checked (all-or-nothing)."""
        return list(iter_rows(self.path, n_inputs, sensors=sensors, joints=joints))


def _open(path: Path) -> TextIO:
    try:
        return path.open(encoding="utf-8-sig", newline="")
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read input file: {exc.strerror or exc}") from exc


def open_input_file(path: Path) -> InputFile:
    """Open an input file and read its metadata (its rows: :meth:`InputFile.rows`)."""
    head = []
    try:
        with _open(path) as fh:
            for line in fh:
                if not line.startswith("#"):
                    break
                head.append(line)
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: cannot read input file: not UTF-8 ({exc.reason})") from exc
    return InputFile(path, "".join(head))


def read_input_file(path: Path, n_inputs: int) -> list[InputRow]:
    """Read and check a whole input file (all-or-nothing)."""
    return open_input_file(path).rows(n_inputs)


class _Columns:
    """Where each kind of value is in a row, from the header."""

    def __init__(
        self,
        path: Path,
        lineno: int,
        header: list[str],
        n: int,
        sensors: Collection[str] | None,
        joints: Collection[str] | None,
    ) -> None:
        self.header = header = [h.strip() for h in header]
        where = f"{path}:{lineno}"
        for i, h in enumerate(header):
            if not _COLUMN.match(h):
                raise InputFileError(f"{where}:{i + 1}: unknown column '{h}'; {COLUMNS_HELP}")
            kind, _, name = h.partition(".")
            known = sensors if kind == "sensor" else joints if kind == "joint" else None
            if known is not None and name not in known:
                what = (
                    "the robot has no sensor"
                    if kind == "sensor"
                    else "no articulated object is bound as"
                )
                choices = ", ".join(f"{kind}.{k}" for k in sorted(known)) or "none"
                raise InputFileError(f"{where}:{i + 1}: {what} '{name}'; {kind} columns: {choices}")
        if len(set(header)) != len(header):
            raise InputFileError(f"{where}: a column appears twice")
        if header[0] != "t":
            raise InputFileError(f"{where}:1: the first column must be 't' (time in seconds)")
        want = [f"u{i}" for i in range(n)]
        missing = [c for c in want if c not in header]
        extra = [c for c in header if c.startswith("u") and c not in want]
        if missing or extra:
            raise InputFileError(
                f"{where}: the template takes {n} inputs ({', '.join(want)}); "
                + (f"missing {', '.join(missing)}" if missing else f"unexpected {', '.join(extra)}")
            )
        self.u = [header.index(c) for c in want]
        self.trigger = header.index("trigger") if "trigger" in header else None
        self.hand = header.index("hand") if "hand" in header else None
        self.force = [header.index(f"force_{a}") if f"force_{a}" in header else None for a in "xyz"]
        self.sensors = [(h.split(".", 1)[1], i) for i, h in enumerate(header) if h[:7] == "sensor."]
        self.joints = [(h.split(".", 1)[1], i) for i, h in enumerate(header) if h[:6] == "joint."]


def iter_rows(
    path: Path,
    n: int,
    *,
    sensors: Collection[str] | None = None,
    joints: Collection[str] | None = None,
) -> Iterator[InputRow]:
    """The rows of an input file, each checked as it is read (see the module docstring).

    Args:
        n: The template's number of inputs (columns ``u0`` .. ``u{n-1}``).
        sensors: The robot's sensors (None: any ``sensor.<name>`` column is taken).
        joints: The bindings of articulated objects (None: any ``joint.<binding>``).

    Raises:
        InputFileError: The first problem, as ``file:line[:column]: problem``.
    """
    with _open(path) as fh:
        try:
            yield from _rows(path, fh, n, sensors, joints)
        except UnicodeDecodeError as exc:
            raise InputFileError(f"{path}: not UTF-8 ({exc.reason})") from None


def _rows(
    path: Path,
    fh: TextIO,
    n: int,
    sensors: Collection[str] | None,
    joints: Collection[str] | None,
) -> Iterator[InputRow]:
    lineno = 0
    line = ""
    for line in fh:
        lineno += 1
        if not line.startswith("#"):
            break
    else:
        line = ""
    header = next(csv.reader([line]), None) if line.strip() else None
    if not header:
        raise InputFileError(
            f"{path}:{lineno or 1}: the input file is empty; it needs a header line"
        )
    cols = _Columns(path, lineno, header, n, sensors, joints)
    width = len(cols.header)
    reader = csv.reader(fh)
    header_line = lineno
    last = -math.inf
    u_cols = cols.u
    has_force = any(i is not None for i in cols.force)
    no_values: Mapping[str, float] = MappingProxyType({})
    plain = {b: Readings(sensors=no_values, trigger=b, joints=no_values) for b in (False, True)}
    for row in reader:
        if len(row) != width:
            if not row or all(not c.strip() for c in row):
                continue
            lineno = header_line + reader.line_num
            raise InputFileError(f"{path}:{lineno}: {len(row)} values for {width} columns")
        try:
            t = float(row[0])
            u = [float(row[i]) for i in u_cols]
        except ValueError:
            lineno = header_line + reader.line_num
            raise _not_a_number(path, lineno, cols.header, row, [0, *u_cols]) from None
        if not (last < t <= LIMIT and t >= -LIMIT and all(-1.0 <= v <= 1.0 for v in u)):
            _check_time_and_command(path, header_line + reader.line_num, cols, row, t, u, last)
        last = t
        trigger = False
        if cols.trigger is not None:
            cell = row[cols.trigger].strip()
            if cell:
                if cell not in ("0", "1", "0.0", "1.0"):
                    raise InputFileError(
                        f"{path}:{header_line + reader.line_num}:{cols.trigger + 1}: trigger is "
                        f"'{cell}'; it is 0 or 1"
                    )
                trigger = cell[0] == "1"
        hand = None
        if cols.hand is not None:
            hand = row[cols.hand].strip() or None
            if hand is not None and hand not in HAND_STATES:
                raise InputFileError(
                    f"{path}:{header_line + reader.line_num}:{cols.hand + 1}: hand '{hand}' is "
                    f"not one of {', '.join(HAND_STATES)}"
                )
        lineno = header_line + reader.line_num
        force = None
        if has_force and any(i is not None and row[i].strip() for i in cols.force):
            force = np.array(
                [
                    _value(path, lineno, cols.header, row, i) if i is not None else 0.0
                    for i in cols.force
                ]
            )

        sensors = _named(path, lineno, cols.header, row, cols.sensors) if cols.sensors else None
        joints = _named(path, lineno, cols.header, row, cols.joints) if cols.joints else None
        if force is None and not sensors and not joints and hand is None:
            readings = plain[trigger]  # most rows: the trigger alone, one shared value each
        else:
            readings = Readings(
                force=force,
                sensors=sensors or no_values,
                hand=hand,
                trigger=trigger,
                joints=joints or no_values,
            )
        yield InputRow(t, np.array(u), readings)


def _check_time_and_command(
    path: Path,
    lineno: int,
    cols: _Columns,
    row: list[str],
    t: float,
    u: list[float],
    last: float,
) -> None:
    """Raise the problem with a row's time or command (the fast test found one)."""
    if not -LIMIT <= t <= LIMIT:
        raise _out_of_range(path, lineno, cols.header, row, 0)
    if t <= last:
        raise InputFileError(f"{path}:{lineno}:1: time {t:g} does not increase (previous {last:g})")
    for k, v in zip(cols.u, u, strict=True):
        if not -1.0 <= v <= 1.0:
            if not math.isfinite(v):
                raise _out_of_range(path, lineno, cols.header, row, k)
            raise InputFileError(
                f"{path}:{lineno}:{k + 1}: {cols.header[k]} is {row[k].strip()}; a user "
                "command is within [-1, 1]"
            )


def _named(
    path: Path, lineno: int, header: list[str], row: list[str], columns: list[tuple[str, int]]
) -> dict[str, float]:
    """The values of a row's named columns (``sensor.tof`` -> ``tof``), empty cells left out."""
    return {n: _value(path, lineno, header, row, i) for n, i in columns if row[i].strip()}


def _value(path: Path, lineno: int, header: list[str], row: list[str], i: int) -> float:
    """An empty cell is 0 (a force component missing); a number within :data:`LIMIT`."""
    cell = row[i].strip()
    if not cell:
        return 0.0
    try:
        v = float(cell)
    except ValueError:
        raise _not_a_number(path, lineno, header, row, [i]) from None
    if not -LIMIT <= v <= LIMIT:
        raise _out_of_range(path, lineno, header, row, i)
    return v


def _not_a_number(
    path: Path, lineno: int, header: list[str], row: list[str], columns: Iterable[int]
) -> InputFileError:
    """The error of the first of ``columns`` whose cell is not a number."""
    for i in columns:
        try:
            float(row[i])
        except ValueError:
            return InputFileError(
                f"{path}:{lineno}:{i + 1}: '{row[i].strip()}' in column {header[i]} is not a number"
            )
    return InputFileError(f"{path}:{lineno}: a value is not a number")


def _out_of_range(
    path: Path, lineno: int, header: list[str], row: list[str], i: int
) -> InputFileError:
    return InputFileError(
        f"{path}:{lineno}:{i + 1}: {header[i]} is {row[i].strip()}; values must be finite and "
        f"within ±{LIMIT:g}"
    )
