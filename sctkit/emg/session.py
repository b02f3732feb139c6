"""Recorded sEMG sessions: the samples, what the person intended, and a CSV file format.

A session is the raw 12-bit counts of each channel at 1 kHz, with, per sample, the intended
command ``u`` (3,), whether the trigger was intended, and which part of the recording it
belongs to (:data:`PARTS`: the 5 s ``rest`` baseline, the training cycles ``cycle1`` …
``cycle4``, the ``trigger`` data set, or ``free`` use).

**File format** (CSV, UTF-8; chosen because every tool reads it, spreadsheets to MATLAB, and a
person can look into it; the counts are integers so nothing is lost)::

    # sctkit emg session
    # format: 1
    # rate_hz: 1000
    # adc_bits: 12
    # range_v: 5
    # channels: 8
    part,s1_flexor_digiti_minimi,...,s8_thenar_left,ux,uy,uz,trigger
    rest,-31,12,...,0,0,0,0

Header lines are ``# key: value`` (unknown keys are kept as metadata); then one header row
naming the columns: ``part``, ``ux``, ``uy``, ``uz``, ``trigger`` and, in order, one column per
channel (every other name). Channel cells are integer ADC counts in [−2048, 2047]; ``u`` is in
[−1, 1]; ``trigger`` is 0 or 1. ``rate_hz`` must be 1000 and ``adc_bits`` 12 (the features are
defined for them); ``channels``, when given, must match the channel columns.

Errors name the file, line and column (``file:line:col: error[CODE]: message; hint``), all of
them up to :data:`MAX_ERRORS`; :func:`check_signals` adds what only the whole recording shows
(a constant channel is an error, clipping a warning).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from sctkit.dsl.diagnostics import Diagnostic, Mark
from sctkit.errors import DslError
from sctkit.files import write_atomic

__all__ = ["PARTS", "Session", "check_signals", "read_session", "write_session"]

PARTS = {
    "rest": 0,
    "cycle1": 1,
    "cycle2": 2,
    "cycle3": 3,
    "cycle4": 4,
    "trigger": 5,
    "free": 6,
}
"""Part name -> code."""
PART_NAMES = {v: k for k, v in PARTS.items()}
LABELS = ("ux", "uy", "uz", "trigger")
MAX_ERRORS = 20
"""A file's errors are reported up to this many."""
CLIP_FRACTION = 0.001
"""A channel with more than this fraction of samples at the ADC's limits gets a warning."""


@dataclass
class Session:
    """One recording (see the module docstring)."""

    counts: NDArray[np.int16]
    """Raw ADC counts ``(n, C)``."""
    intent: NDArray[np.float64]
    """The intended command ``(n, 3)``."""
    trigger: NDArray[np.bool_]
    """Whether the trigger was intended ``(n,)``."""
    part: NDArray[np.int8]
    """Part code per sample (:data:`PARTS`)."""
    channels: tuple[str, ...]
    """Channel names."""
    meta: dict[str, str] = field(default_factory=dict)
    """Header keys other than the format's."""
    source: str = "<session>"
    """The file it was read from, for messages."""
    first_line: int = 0
    """File line of the first sample (0 when not read from a file)."""
    channel_columns: tuple[int, ...] = ()
    """File column (1-based) of each channel's header cell."""

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    def __len__(self) -> int:
        return int(self.counts.shape[0])

    def mask(self, part: str) -> NDArray[np.bool_]:
        """Samples of a part."""
        out: NDArray[np.bool_] = self.part == PARTS[part]
        return out

    def where(self, channel: int) -> str:
        """``file:line:col`` of a channel's column header (or its name alone)."""
        if self.first_line and self.channel_columns:
            return f"{self.source}:{self.first_line - 1}:{self.channel_columns[channel]}"
        return self.source

    def describe_channel(self, c: int) -> str:
        return f"channel {c + 1} ({self.channels[c]})"


def session_text(s: Session) -> str:
    """The CSV text of a session."""
    buf = io.StringIO()
    buf.write("# sctkit emg session\n# format: 1\n# rate_hz: 1000\n# adc_bits: 12\n")
    buf.write(f"# range_v: 5\n# channels: {s.n_channels}\n")
    for k, v in sorted(s.meta.items()):
        buf.write(f"# {k}: {v}\n")
    buf.write(",".join(("part", *s.channels, *LABELS)) + "\n")
    parts = np.array([PART_NAMES[int(p)] for p in range(max(PART_NAMES) + 1)])[s.part]
    counts = s.counts.astype(str)
    intent = np.char.mod("%.4g", s.intent)
    trig = np.where(s.trigger, "1", "0")
    table = np.column_stack([parts, counts, intent, trig])
    buf.write("\n".join(",".join(row) for row in table.tolist()))
    buf.write("\n")
    return buf.getvalue()


def write_session(s: Session, path: Path) -> None:
    """Write a session atomically (temporary file, then rename)."""
    path = Path(path)
    text = session_text(s)
    write_atomic(path, text)


class _Errors:
    def __init__(self, file: str) -> None:
        self.file, self.items = file, []  # type: tuple[str, list[Diagnostic]]

    def add(self, code: str, line: int, col: int, msg: str, hint: str | None = None) -> None:
        if len(self.items) < MAX_ERRORS:
            self.items.append(Diagnostic(code, msg, Mark(self.file, line, col), hint))

    def raise_if_any(self) -> None:
        if self.items:
            raise DslError(self.items)


def read_session(path: Path) -> Session:
    """Read a session file (module docstring); every problem is reported with its position.

    Raises:
        DslError: The file cannot be read or is malformed: missing columns or channels, cells
            that are not numbers, NaN samples, counts outside 12 bits, labels out of range.
    """
    path = Path(path)
    name = str(path)
    err = _Errors(name)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's byte-order mark is fine
    except UnicodeDecodeError as exc:
        raise DslError(
            [Diagnostic("E-encoding", f"not valid UTF-8: {exc.reason}", Mark(name, 1, 1))]
        ) from exc
    except OSError as exc:
        raise DslError(
            [
                Diagnostic(
                    "E-io", f"cannot read the session: {exc.strerror or exc}", Mark(name, 1, 1)
                )
            ]
        ) from exc
    lines = text.splitlines()
    meta: dict[str, str] = {}
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        key, colon, value = lines[i].lstrip("#").partition(":")
        if colon:
            meta[key.strip()] = value.strip()
        i += 1
    if i >= len(lines):
        raise DslError([Diagnostic("E-empty", "no column header and no samples", Mark(name, 1, 1))])
    header_line = i + 1
    header = next(csv.reader([lines[i]]))
    columns = {h.strip(): k for k, h in enumerate(header)}
    for key, want in (("rate_hz", 1000.0), ("adc_bits", 12.0)):
        if key in meta:
            try:
                ok = float(meta[key]) == want
            except ValueError:
                ok = False
            if not ok:
                err.add(
                    "E-value",
                    _meta_line(lines, key),
                    1,
                    f"{key} is {meta[key]!r}; sctkit's features are defined for {want:g}",
                    "resample to 1 kHz and 12-bit counts before reading",
                )
    missing = [c for c in ("part", *LABELS) if c not in columns]
    for c in missing:
        err.add(
            "E-required",
            header_line,
            1,
            f"column '{c}' is missing",
            "the header row needs part, the channels, ux, uy, uz, trigger",
        )
    chan_idx = [k for k, h in enumerate(header) if h.strip() not in ("part", *LABELS)]
    chans = tuple(header[k].strip() for k in chan_idx)
    if not chans:
        err.add("E-required", header_line, 1, "no channel columns", "name one column per sensor")
    if "channels" in meta:
        try:
            want_n = int(meta["channels"])
        except ValueError:
            want_n = -1
        if want_n != len(chans):
            err.add(
                "E-required",
                header_line,
                1,
                f"the header says channels: {meta['channels']}, but there are {len(chans)} "
                f"channel columns ({', '.join(chans) or 'none'})",
                "a channel is missing from the columns, or the channels key is wrong",
            )
    err.raise_if_any()
    rows = list(csv.reader(lines[i + 1 :]))
    width = len(header)
    data = [(k, r) for k, r in enumerate(rows) if r]
    for k, r in data:
        if len(r) != width:
            err.add(
                "E-schema",
                header_line + 1 + k,
                1,
                f"{len(r)} cells where the header has {width}",
                "every row holds part, each channel, ux, uy, uz, trigger",
            )
    err.raise_if_any()
    if not data:
        raise DslError([Diagnostic("E-empty", "no samples", Mark(name, header_line, 1))])
    line_of = [header_line + 1 + k for k, _ in data]
    table = [r for _, r in data]
    col_of = [_col(lines[header_line - 1], k) for k in range(width)]

    def cell_col(n: int, k: int) -> int:
        """1-based column of cell ``k`` of sample ``n`` in its own line."""
        return _col(lines[line_of[n] - 1], k)

    grid = np.array(table)  # (n, width) strings: every row has the header's width
    counts = _int_block(grid[:, chan_idx], chan_idx, chans, line_of, cell_col, err)
    jl = [columns[label] for label in ("ux", "uy", "uz")]
    jt, jp = columns["trigger"], columns["part"]
    cells = grid[:, [*jl, jt, jp]]
    intent = _fast_floats(cells[:, :3])
    if intent is None:  # find and report the bad cells
        intent = np.zeros((len(table), 3))
        for a, label in enumerate(("ux", "uy", "uz")):
            for n, text in enumerate(cells[:, a].tolist()):
                v = _number(text)
                if v is None or not -1.0 <= v <= 1.0:
                    err.add(
                        "E-value",
                        line_of[n],
                        cell_col(n, jl[a]),
                        f"{label} is {text!r}; expected a number in [-1, 1]",
                    )
                else:
                    intent[n, a] = v
    trig_text = np.char.strip(cells[:, 3])
    trig = trig_text == "1"
    for n in np.flatnonzero(~trig & (trig_text != "0"))[:MAX_ERRORS]:
        err.add(
            "E-value",
            line_of[n],
            cell_col(n, jt),
            f"trigger is {str(cells[n, 3])!r}; expected 0 or 1",
        )
    names, inverse = np.unique(np.char.strip(cells[:, 4]), return_inverse=True)
    codes = np.array([PARTS.get(str(name), -1) for name in names], np.int8)
    part = codes[inverse.reshape(-1)]
    for n in np.flatnonzero(part < 0)[:MAX_ERRORS]:
        err.add(
            "E-enum",
            line_of[n],
            cell_col(n, jp),
            f"unknown part {str(cells[n, 4])!r}",
            "parts: " + ", ".join(PARTS),
        )
    err.raise_if_any()
    known = {"format", "rate_hz", "adc_bits", "range_v", "channels"}
    return Session(
        counts=counts,
        intent=intent,
        trigger=trig,
        part=part,
        channels=chans,
        meta={k: v for k, v in meta.items() if k not in known and k != "sctkit emg session"},
        source=name,
        first_line=header_line + 1,
        channel_columns=tuple(col_of[k] for k in chan_idx),
    )


def _meta_line(lines: list[str], key: str) -> int:
    for n, line in enumerate(lines, 1):
        if line.startswith("#") and line.lstrip("#").strip().startswith(key):
            return n
    return 1


def _col(header: str, k: int) -> int:
    """1-based column of the ``k``-th cell of a simple CSV line."""
    pos = 1
    for _ in range(k):
        nxt = header.find(",", pos - 1)
        if nxt < 0:
            return pos
        pos = nxt + 2
    return pos


def _fast_floats(cells: NDArray[np.str_]) -> NDArray[np.float64] | None:
    """The cells as finite numbers in [-1, 1], or ``None`` if any is not."""
    try:
        v = cells.astype(np.float64)
    except ValueError:
        return None
    if not (np.isfinite(v).all() and (np.abs(v) <= 1.0).all()):
        return None
    out: NDArray[np.float64] = v
    return out


def _number(text: str) -> float | None:
    try:
        v = float(text)
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def _int_block(
    cells: NDArray[np.str_],
    idx: list[int],
    names: tuple[str, ...],
    line_of: list[int],
    col_of: Callable[[int, int], int],
    err: _Errors,
) -> NDArray[np.int16]:
    """The channel cells as int16 counts; a bad cell is reported with where and why."""
    try:
        block = cells.astype(np.int64)
    except ValueError:
        block = np.zeros(cells.shape, np.int64)
        for n, row in enumerate(cells.tolist()):
            for c, cell in enumerate(row):
                try:
                    block[n, c] = int(cell)
                except ValueError:
                    v = _number(cell) if cell.strip().lower() not in ("nan", "") else None
                    what = (
                        "a NaN sample"
                        if cell.strip().lower() in ("nan", "", "-nan", "+nan")
                        else "not an integer ADC count"
                    )
                    if v is not None and float(v).is_integer():
                        block[n, c] = int(v)
                        continue
                    err.add(
                        "E-value",
                        line_of[n],
                        col_of(n, idx[c]),
                        f"{what} in channel {c + 1} ({names[c]}): {cell!r}",
                        "the sensor dropped out here; cut the recording or repair the sample",
                    )
    bad = (block < -2048) | (block > 2047)
    for n, c in np.argwhere(bad)[:MAX_ERRORS]:
        err.add(
            "E-value",
            line_of[n],
            col_of(int(n), idx[c]),
            f"channel {c + 1} ({names[c]}): {block[n, c]} is outside the 12-bit range "
            "[-2048, 2047]",
        )
    out: NDArray[np.int16] = block.clip(-2048, 2047).astype(np.int16)
    return out


def check_signals(s: Session) -> list[str]:
    """What the whole recording says about each channel: a constant channel (a sensor not
    connected, or stuck) is an error; one that clips at the ADC's range is a warning.

    Returns:
        The warnings, one line each (``where: warning: ...``).

    Raises:
        DslError: A channel is constant, or the session has no samples.
    """
    if len(s) == 0:
        raise DslError([Diagnostic("E-empty", "the session has no samples", _mark(s, None))])
    errors = []
    warnings = []
    lo, hi = s.counts.min(axis=0), s.counts.max(axis=0)
    for c in range(s.n_channels):
        if lo[c] == hi[c]:
            errors.append(
                Diagnostic(
                    "E-value",
                    f"{s.describe_channel(c)} is constant ({int(lo[c])} in all {len(s)} samples)",
                    _mark(s, c),
                    "is the sensor connected? remove the channel or record again",
                )
            )
            continue
        clipped = float(np.mean((s.counts[:, c] <= -2048) | (s.counts[:, c] >= 2047)))
        if clipped > CLIP_FRACTION:
            warnings.append(
                f"{s.where(c)}: warning: {s.describe_channel(c)} clips at the ADC's range "
                f"(±5 V) in {100 * clipped:.2g} % of the samples; its amplitude features "
                "saturate: lower the sensor's gain"
            )
    if errors:
        raise DslError(errors)
    return warnings


def _mark(s: Session, channel: int | None) -> Mark | None:
    if not s.first_line:
        return None
    col = s.channel_columns[channel] if channel is not None and s.channel_columns else 1
    return Mark(s.source, s.first_line - 1, col)
