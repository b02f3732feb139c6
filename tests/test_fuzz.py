"""Property tests: checking a randomly damaged library never crashes and reports well-formed
diagnostics.

Each example takes one YAML file of the bundled library, damages it, and checks it in two ways:

- *loose*: the damaged file alone, in a folder that is not a library root, so that it is checked
  in the context of the bundled library (``check([file])``);
- *root*: a copy of the whole bundled library (every folder, schemas included) with the damaged
  file in place of the original, checked as a library root (``check([copy])``).

Damage comes at two levels: the text (delete, duplicate, swap or re-indent lines; insert YAML
punctuation, tabs, tags, anchors, random text or bytes that are not UTF-8; truncate), and the
structure (parse with ``yaml.safe_load``, replace a node by a random value, rename or delete a
key, transplant a subtree from another file, dump back).

Properties:

- :func:`sctkit.dsl.check.check` never raises (any exception, an ``SctError`` included, is a bug);
- every diagnostic has a code of ``CODES`` and formats to a single line that starts with
  ``file:line:col: `` naming an existing file and a line inside it (only ``E-io`` may lack a
  position);
- a damaged file that is not UTF-8, is empty or is not YAML at all gets an error of its own;
- ``python -m sctkit validate`` exits 0, 1 or 2 and never prints a traceback.

Crashes that are known bugs are listed in :data:`KNOWN_BUGS`; the properties skip them (so the
search goes on for new ones) and each has an explicit ``xfail(strict=True)`` regression test at
the end of this file: when a bug is fixed, its test passes, fails as XPASS, and should become a
plain regression test (as the ones of the bugs fixed already) with its entry removed.

``SCT_FUZZ_SCALE`` multiplies the number of examples (e.g. ``SCT_FUZZ_SCALE=20`` for a long
local search). With ``CI`` set, the examples are derandomized and no example database is used,
so CI runs are reproducible.
"""

from __future__ import annotations

import contextlib
import copy
import difflib
import json
import os
import re
import shutil
import subprocess
import sys
import time
import traceback
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st

from sctkit.dsl.check import check
from sctkit.dsl.diagnostics import CODES, Diagnostic
from sctkit.dsl.library import LIBRARY_FOLDERS, bundled_root, yaml_files
from sctkit.pddl_words import RESERVED

# When a property fails, Hypothesis's pytest plugin imports hypothesis.extra._patching (to print
# a patch adding the failing example), which imports libcst, which imports the deprecated
# mypy_extensions.TypedDict: under ``filterwarnings = error`` that DeprecationWarning turns the
# readable failure into an INTERNALERROR. Import it here once, with that warning ignored.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    with contextlib.suppress(ImportError):  # without libcst the plugin skips the patch
        import hypothesis.extra._patching  # noqa: F401

ROOT = bundled_root()
REPO = Path(__file__).resolve().parents[1]
LIBRARY_FILES: list[Path] = [f for sub in LIBRARY_FOLDERS for f in yaml_files(ROOT / sub)]
ORIGINAL: dict[Path, bytes] = {f: f.read_bytes() for f in LIBRARY_FILES}


def _safe_load(raw: bytes) -> Any:
    try:
        return yaml.safe_load(raw.decode("utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError):  # being edited right now: leave it out
        return None


PARSED: dict[Path, Any] = {
    f: d for f, raw in ORIGINAL.items() if (d := _safe_load(raw)) is not None
}


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


# -- settings ------------------------------------------------------------------------------------

CI = bool(os.environ.get("CI"))
SCALE = float(os.environ.get("SCT_FUZZ_SCALE", "1"))


def fuzz_settings(examples: int) -> settings:
    """``examples`` (times SCT_FUZZ_SCALE) examples, no deadline, reproducible on CI."""
    return settings(
        max_examples=max(1, int(examples * SCALE)),
        deadline=None,
        derandomize=CI,
        database=None if CI else settings.default.database,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        print_blob=True,
    )


# -- known bugs ----------------------------------------------------------------------------------

KNOWN_BUGS: dict[tuple[str, str, str], str] = {
    # (exception type, file, function of the innermost sctkit frame) -> its regression test, e.g.
    # ("OverflowError", "units.py", "parse_quantity"): "test_bug_huge_integer_quantity",
}
"""Crashes found and not fixed yet, by where they happen (none at the moment: every bug this
fuzzing found is fixed, see the regression tests at the end)."""

_COMPREHENSIONS = {"<listcomp>", "<dictcomp>", "<setcomp>", "<genexpr>", "<lambda>"}


def _innermost(frames: Sequence[tuple[str, str]]) -> tuple[str, str] | None:
    """(file name, function) of the innermost sctkit frame that is not a comprehension."""
    ours = [(Path(f).name, fn) for f, fn in frames if "sctkit" in Path(f).parts]
    named = [f for f in ours if f[1] not in _COMPREHENSIONS]
    return (named or ours or [None])[-1]


def _signature(exc: BaseException) -> tuple[str, str, str] | None:
    where = _innermost([(f.filename, f.name) for f in traceback.extract_tb(exc.__traceback__)])
    return (type(exc).__name__, *where) if where else None


_TB_FRAME = re.compile(r'^\s*File "(?P<file>[^"]*)", line \d+, in (?P<func>\S+)', re.M)
_TB_LAST = re.compile(r"^(?P<type>[A-Za-z_][\w.]*)(?::|$)", re.M)


def _signature_of_output(output: str) -> tuple[str, str, str] | None:
    """The signature of the traceback printed by ``sct``'s internal-error handler."""
    if "Traceback (most recent call last)" not in output:
        return None
    tb = output[output.rindex("Traceback (most recent call last)") :]
    where = _innermost([(m["file"], m["func"]) for m in _TB_FRAME.finditer(tb)])
    last_lines = [ln for ln in tb.splitlines() if ln and not ln.startswith(" ")]
    kind = _TB_LAST.match(last_lines[-1]) if last_lines else None
    if where is None or kind is None:
        return None
    return (kind["type"].rsplit(".", 1)[-1], *where)


# -- the mutated file and the property -----------------------------------------------------------


@dataclass(frozen=True)
class Mutant:
    """A library file after damage: which file, what was done, and the resulting bytes."""

    source: Path
    ops: tuple[str, ...]
    content: bytes

    def diff(self) -> str:
        old = ORIGINAL[self.source].decode("utf-8", "replace").splitlines()
        new = self.content.decode("utf-8", "backslashreplace").splitlines()
        lines = list(difflib.unified_diff(old, new, "original", "mutated", n=1, lineterm=""))
        return "\n".join(lines[:80]) + ("\n..." if len(lines) > 80 else "")


def _text_lines(raw: bytes) -> int:
    """Lines of a file by any line-break convention YAML or Python knows (an upper bound)."""
    text = raw.decode("utf-8", "surrogateescape")
    return max(raw.count(b"\n") + 1, len(text.splitlines()) + 1, text.count("\r") + 1)


_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""The parser sctkit uses: libyaml's (PyYAML's pure-Python scanner refuses some tabs that YAML
and libyaml allow, such as ``{mass\t: 1}``)."""


def _must_be_rejected(raw: bytes) -> str | None:
    """Why the file cannot be accepted at all (not UTF-8, empty, not YAML), or None."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return "not UTF-8"
    text = text.removeprefix("\ufeff")
    if not text.strip():
        return "empty"
    try:
        node = yaml.compose(text, Loader=_LOADER)
    except yaml.YAMLError:
        return "not YAML"
    except RecursionError:
        return "too deep"
    return "no document" if node is None else None


_FORMAT = re.compile(
    r"^(?P<where>.+):(?P<line>\d+):(?P<col>\d+): (error|warning)\[[A-Z]-[a-z-]+\]: "
)


def assert_well_formed(d: Diagnostic) -> None:
    """A diagnostic as the reference page promises it: a known code, one line, a real place."""
    assert d.code in CODES, d
    text = d.format()
    assert "\n" not in text and "\r" not in text, f"diagnostic spans several lines: {text!r}"
    assert d.message.strip(), d
    if d.mark is None:
        assert d.code == "E-io", f"only E-io may have no position: {text!r}"
        assert text.startswith("error[E-io]: "), text
        return
    assert text.startswith(f"{d.mark.file}:{d.mark.line}:{d.mark.column}: "), text
    assert _FORMAT.match(text), text
    assert d.mark.line >= 1 and d.mark.column >= 1, text
    where = Path(d.mark.file)
    assert where.is_file(), f"diagnostic names no existing file: {text!r}"
    raw = where.read_bytes()
    assert d.mark.line <= _text_lines(raw), f"line beyond the end of the file: {text!r}"
    longest = max((len(ln) for ln in raw.splitlines()), default=0)
    assert d.mark.column <= longest + 2, f"column beyond the longest line: {text!r}"


def _shown(path: Path) -> str:
    """How sctkit names ``path`` in diagnostics (sctkit.dsl.library._shown)."""
    rel = os.path.relpath(path)
    return str(path) if rel.startswith(".." + os.sep + "..") else rel


def check_never_raises(paths: Sequence[Path], mutated: Path, content: bytes) -> None:
    """The property for one damaged file (already written to ``mutated``)."""
    try:
        result = check(paths)
    except Exception as exc:
        sig = _signature(exc)
        if sig in KNOWN_BUGS:
            event(f"known bug {KNOWN_BUGS[sig]}")
            return
        raise AssertionError(f"check({[str(p) for p in paths]}) raised {exc!r}") from exc
    report = list(result.report)
    for d in report:
        assert_well_formed(d)
    assert result.ok == (not result.report.errors)
    reason = _must_be_rejected(content)
    if reason is not None:
        event(f"rejected: {reason}")
        own = [d for d in result.report.errors if d.mark and d.mark.file == _shown(mutated)]
        assert own, (
            f"a file that is {reason} got no error of its own: {[d.format() for d in report]}"
        )
    for code in sorted({d.code for d in report}):
        event(code)


_MTIME = [time.time_ns()]


def _write(path: Path, content: bytes) -> None:
    """Write ``content`` with an mtime never used before: sctkit caches parsed files by (path,
    mtime, size), and two writes of the same size within one clock tick would look unchanged."""
    path.write_bytes(content)
    _MTIME[0] = max(_MTIME[0] + 1_000_000, time.time_ns())
    os.utime(path, ns=(_MTIME[0], _MTIME[0]))


@dataclass
class Workspace:
    """A copy of the bundled library (a library root) and a folder for loose files."""

    library: Path
    loose: Path

    def as_loose_file(self, mutant: Mutant) -> Path:
        """The damaged file, alone in a folder that is not a library root."""
        path = self.loose / mutant.source.name
        _write(path, mutant.content)
        return path

    @contextlib.contextmanager
    def in_library(self, mutant: Mutant) -> Iterator[Path]:
        """The damaged file in place of its original in the library copy, restored afterwards."""
        target = self.library / mutant.source.relative_to(ROOT)
        _write(target, mutant.content)
        try:
            yield target
        finally:
            _write(target, ORIGINAL[mutant.source])

    def check_both(self, mutant: Mutant) -> None:
        note(mutant.diff())
        loose = self.as_loose_file(mutant)
        check_never_raises([loose], loose, mutant.content)
        with self.in_library(mutant) as target:
            check_never_raises([self.library], target, mutant.content)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Workspace:
    base = tmp_path_factory.mktemp("fuzz")
    library = base / "library"
    for sub in (*LIBRARY_FOLDERS, "schemas"):
        if (ROOT / sub).is_dir():
            shutil.copytree(ROOT / sub, library / sub)
    for f, raw in ORIGINAL.items():  # the copy holds exactly what the mutants start from
        (library / f.relative_to(ROOT)).write_bytes(raw)
    loose = base / "loose"
    loose.mkdir()
    return Workspace(library, loose)


# -- vocabulary for the damage -------------------------------------------------------------------


def _schema_words() -> set[str]:
    words: set[str] = set()

    def walk(x: Any) -> None:
        if isinstance(x, dict):
            for k, v in x.items():
                if k == "properties" and isinstance(v, dict):
                    words.update(v)
                if k == "enum" and isinstance(v, list):
                    words.update(str(e) for e in v)
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    for p in sorted((ROOT / "schemas").glob("*.schema.json")):
        walk(json.loads(p.read_text(encoding="utf-8")))
    return words


def _library_words() -> set[str]:
    words: set[str] = set()

    def walk(x: Any) -> None:
        if isinstance(x, dict):
            for k, v in x.items():
                words.add(str(k))
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)
        elif isinstance(x, str) and len(x) <= 40:
            words.add(x)
            words.update(x.split())

    for d in PARSED.values():
        walk(d)
    return words


NAMES = sorted(w for w in _schema_words() | _library_words() if w and len(w) <= 40)

# fmt: off
QUANTITY_STRINGS = [
    "1.5cm", "25deg", "-3 mm", "0", "-0", "1e400m", "1e999", "-1e999", "nan", "NaN", ".nan",
    "inf", "-inf", ".inf", "-.inf", "nan m", "infdeg", "1e-400", "10N", "5 m/s", "5m/s/s",
    "3 %", "1.", ".5", "1e5", "1E+3cm", "+2mm", "--1", "1 2", "cm", "1cm ", " 1cm", "1 c m",
    "2kg", "7g", "1Nm/rad", "1N/m", "0.5ms", "1h", "$", "$x", "$align_distance", "$Align",
    "$$x", "object.radius", "object.height", "object.color", "object.", ".radius", "object.x.y",
    "hand.radius", "target.opening", "ee", "world", "mouth", "elbow", "base", "object",
]
TRICKY_STRINGS = [
    "", " ", "not", "not not", "not free", "free", "free hand", "free hand extra", "not free hand",
    "grasped object hand", "on object surface", "_", "_mug", "_object", "_nope", "-", "-x", "+x",
    "x", "tx", "-tx", "rz", "~", "null", "true", "yes", "on", "off", "2001-12-14", "0x1F", "0o17",
    "é", "💥", "\t", "a\nb", "a\rb", "a\x85b", "a\u2028b", "\x00", "\x1b[31m", "../" * 8 + "etc",
    "/etc/passwd", "../../../pyproject.toml", "mesh.stl", "x" * 300, "a: b", "[1, 2]", "{a: 1}",
    "!!python/object:os.system", "&anchor", "*alias", "%", "@", "`", "'", '"', "\\",
    "when", "at", "define", "either", "forall", "number", "start",  # reserved by PDDL
]
HUGE_NUMBERS: list[int | float] = [
    2**31, -(2**31), 2**63, 2**64, -(2**63) - 1, 10**20, 10**400, -(10**400),
    1e308, -1e308, 1.7976931348623157e308, 5e-324, -0.0, 1e-300,
]

CHAR_EDITS = ("insert", "delete", "substitute", "swap", "upper", "prefix_", "strip_", "plural",
              "dollar", "dotted", "object.")
# fmt: on


@st.composite
def near_names(draw: st.DrawFn) -> str:
    """A valid name of the library or its schemas, edited a little."""
    base = draw(st.sampled_from(NAMES))
    how = draw(st.sampled_from(CHAR_EDITS))
    i = draw(st.integers(0, max(0, len(base) - 1)))
    c = draw(st.sampled_from("abcdefghijklmnopqrstuvwxyz_0.-$ A"))
    if how == "insert":
        return base[:i] + c + base[i:]
    if how == "delete":
        return base[:i] + base[i + 1 :]
    if how == "substitute":
        return base[:i] + c + base[i + 1 :]
    if how == "swap" and len(base) > 1:
        j = min(i + 1, len(base) - 1)
        return base[:i] + base[j] + base[i] + base[j + 1 :] if j > i else base[::-1]
    if how == "upper":
        return base.upper()
    if how == "prefix_":
        return "_" + base
    if how == "strip_":
        return base.strip("_")
    if how == "plural":
        return base + "s"
    if how == "dollar":
        return "$" + base
    if how == "dotted":
        return base + "." + draw(st.sampled_from(NAMES))
    return "object." + base


names = st.one_of(st.sampled_from(NAMES), near_names())

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10, 10),
    st.sampled_from(HUGE_NUMBERS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(QUANTITY_STRINGS),
    st.sampled_from(TRICKY_STRINGS),
    names,
    st.text(max_size=12),
)


@st.composite
def deep_nesting(draw: st.DrawFn) -> Any:
    depth = draw(st.sampled_from([3, 20, 62, 63, 64, 65, 100]))
    value: Any = draw(scalars)
    as_list = draw(st.booleans())
    key = draw(names)
    for _ in range(depth):
        value = [value] if as_list else {key: value}
    return value


values = st.one_of(
    scalars,
    st.just([]),
    st.just({}),
    st.lists(scalars, max_size=4),
    st.dictionaries(names, scalars, max_size=3),
    deep_nesting(),
)


# -- text-level damage ---------------------------------------------------------------------------

# fmt: off
PAYLOADS = [
    "\t", "\t\t", ":", ": ", " :", "-", "- ", "[", "]", "{", "}", "&", "&a ", "*", "*a", "*a ",
    "&a [1, 2] ", "!!python/object:os.system", "!!python/object:os.system ",
    "!!python/object/apply:os.system ['true'] ", "!!python/name:os.system ", "!!binary ",
    "!!set ", "!!omap ", "!!str ", "!!int ", "!!float ", "!!map ", "!!seq ", "!custom ",
    "!<tag:x> ",
    "? ", "?", "|", "|-\n", ">", ">-\n", "#", "'", '"', ",", "%YAML 1.1\n", "%TAG ! tag:x,2000:\n",
    "---\n", "--- ", "...\n", "<<: *a\n", "<<: {}\n", "<<", "\n", "\r", "\r\n", " ", "    ", "@",
    "`", "\\", "\x00", "\x07", "\x1b", "\x7f", "\x85", "\u2028", "\ufeff", "\ufffe", "é", "💥",
    "~", "null", "on", "yes", ".nan", ".inf", "-.inf", "1e999", "0x1F", "0o17", "1_000",
    "2001-12-14", "10" * 60, "$", "object.", "{{", "[[[[", "]]]]", "{a: *a}", "&a &b ",
    "*undefined ",
]
BAD_BYTES = [b"\xff", b"\xfe\xff", b"\x80", b"\xc3\x28", b"\xed\xa0\x80", b"\xf0\x28\x8c\x28",
             b"\xc0\xaf", b"\xe2\x82", b"\xf4\x90\x80\x80"]
TEXT_OPS = ("delete", "duplicate", "swap", "insert", "insert", "word", "bad_bytes", "truncate",
            "indent", "dedent", "nest")
# fmt: on


def _dec(raw: bytes) -> str:
    return raw.decode("utf-8", "surrogateescape")


def _enc(text: str) -> bytes:
    return text.encode("utf-8", "surrogateescape")


_WORD = re.compile(r"[$A-Za-z_][\w.$/-]*|-?\d+(?:\.\d*)?(?:e-?\d+)?[a-zA-Z/]*")


@st.composite
def text_op(draw: st.DrawFn, raw: bytes) -> tuple[bytes, str]:
    """One text-level damage of ``raw``: the new bytes and what was done."""
    op = draw(st.sampled_from(TEXT_OPS))
    lines = _dec(raw).split("\n")
    n = len(lines)
    i = draw(st.integers(0, n - 1))
    if op == "delete":
        k = draw(st.integers(1, 3))
        return _enc("\n".join(lines[:i] + lines[i + k :])), f"delete lines {i + 1}-{i + k}"
    if op == "duplicate":
        k = draw(st.integers(1, 3))
        return _enc("\n".join(lines[: i + k] + lines[i : i + k] + lines[i + k :])), (
            f"duplicate lines {i + 1}-{i + k}"
        )
    if op == "swap":
        j = draw(st.integers(0, n - 1))
        lines[i], lines[j] = lines[j], lines[i]
        return _enc("\n".join(lines)), f"swap lines {i + 1} and {j + 1}"
    if op == "indent":
        pad = draw(st.sampled_from([" ", "  ", "    ", "\t", " \t"]))
        lines[i] = pad + lines[i]
        return _enc("\n".join(lines)), f"indent line {i + 1} by {pad!r}"
    if op == "dedent":
        lines[i] = lines[i].lstrip(" ")
        return _enc("\n".join(lines)), f"dedent line {i + 1}"
    if op in {"insert", "nest"}:
        col = draw(st.integers(0, len(lines[i])))
        if op == "nest":
            opener = draw(st.sampled_from(["[", "{", "{a: ", "- ", "[{a: "]))
            # far deeper only in a subprocess: see test_regression_deep_flow_nesting
            k = draw(st.sampled_from([10, 63, 64, 65, 200, 2000]))
            payload = opener * k
            what = f"{opener!r} * {k}"
        else:
            payload = draw(st.one_of(st.sampled_from(PAYLOADS), st.text(max_size=6), names))
            what = repr(payload)
        lines[i] = lines[i][:col] + payload + lines[i][col:]
        return _enc("\n".join(lines)), f"insert {what} at {i + 1}:{col + 1}"
    if op == "word":
        words = list(_WORD.finditer(lines[i]))
        if not words:
            return raw, "no word on the line"
        m = draw(st.sampled_from(words))
        new = draw(
            st.one_of(names, st.sampled_from(QUANTITY_STRINGS), st.sampled_from(TRICKY_STRINGS))
        )
        lines[i] = lines[i][: m.start()] + new + lines[i][m.end() :]
        return _enc("\n".join(lines)), f"replace {m.group()!r} by {new!r} on line {i + 1}"
    if op == "bad_bytes":
        pos = draw(st.integers(0, len(raw)))
        bad = draw(st.sampled_from(BAD_BYTES))
        return raw[:pos] + bad + raw[pos:], f"insert bytes {bad!r} at byte {pos}"
    pos = draw(st.integers(0, len(raw)))  # truncate (may cut a UTF-8 sequence in two)
    return raw[:pos], f"truncate at byte {pos}"


@st.composite
def text_mutants(draw: st.DrawFn) -> Mutant:
    source = draw(st.sampled_from(LIBRARY_FILES))
    raw = ORIGINAL[source]
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        raw, what = draw(text_op(raw))
        ops.append(what)
    return Mutant(source, tuple(ops), raw)


# -- structure-level damage ----------------------------------------------------------------------

NodePath = tuple[str | int, ...]


def _paths(data: Any, here: NodePath = ()) -> Iterator[NodePath]:
    yield here
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, (*here, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, (*here, i))


def _get(data: Any, path: NodePath) -> Any:
    for k in path:
        data = data[k]
    return data


def _set(data: Any, path: NodePath, value: Any) -> Any:
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _rename(mapping: dict[Any, Any], old: Any, new: Any) -> dict[Any, Any]:
    """``mapping`` with key ``old`` renamed, order kept (a clash replaces the other key)."""
    out: dict[Any, Any] = {}
    for k, v in mapping.items():
        if k == old:
            out[new] = v
        elif k != new:
            out[k] = v
    return out


# fmt: off
STRUCT_OPS = ("replace", "replace", "tweak", "tweak", "tweak", "tweak", "rename", "delete",
              "transplant", "duplicate_item", "snippet", "snippet")

# Fragments the bundled library does not use (or uses once), put where they belong, so that the
# semantic checks meet every mapping, constraint, event and geometry kind.
MESH_FILES = [
    "mesh.stl", "_object.yaml", "../classes/_object.yaml", "../../schemas/class.schema.json",
    "../../../../../../etc/passwd", "/etc/passwd", "/dev/null", "", ".", "..", "classes/",
    "a\x00b.stl", "x" * 300 + ".stl", "/".join(["d"] * 200), "mesh\n.stl", "~/mesh.stl",
    "C:\\mesh.stl", "file:///etc/passwd", "💥.stl",
]
GEOMETRIES: list[Any] = [
    {"box": {"size": [0.1, 0.2, 0.3]}}, {"box": {"size": ["1cm", "2cm", "-3cm"]}},
    {"sphere": {"radius": 0.05}}, {"sphere": {"radius": 0}},
    {"cylinder": {"radius": "1cm", "height": "2deg"}}, {"mesh": {"file": "mesh.stl", "scale": 2}},
]
JOINTS: list[Any] = [
    {"type": "prismatic", "frame": "slide", "axis": "x", "range": [0, 0.4]},
    {"type": "revolute", "frame": "hinge", "axis": "z", "range": ["0deg", "110deg"]},
    {"type": "revolute", "frame": "origin", "axis": "-y", "range": [1, 0]},
    {"type": "prismatic", "frame": "slide", "axis": "x", "range": ["5deg", "1cm"]},
]
ROBOT_PARTS: list[Any] = [
    {"stiffness": {"translation": "800N/m", "rotation": "50Nm/rad"}, "damping": 0.7},
    {"stiffness": {"translation": "-1N/m"}, "damping": 0},
    {"hand": {"command": "close", "grasp": "object.side"}}, {"hand": {"command": "open"}},
    {"hand": "close"}, {"hand": {"command": "close", "grasp": "hand.side"}},
    {"whole_body": {"enabled": True, "x_min": 0.3, "r_x": 0.8, "y_min": 0.3, "y_max": -0.3}},
    {"whole_body": {"enabled": True, "yields": False}}, {"whole_body": {"yields": "no"}},
    {"interpolator": {"max_velocity": "5cm/s", "max_angular_velocity": "0deg/s"}},
    {"elbow": "outward"}, {"elbow": "inward"},
]
FEATURES: list[Any] = [
    "ee", "object", "object.tip",
    {"frame": "object.tip", "point_at": "target.opening", "axis": "z"},
    {"frame": "ee", "point_at": "object", "axis": "-x"},
]
_A = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0], [0, 0, 0], [0, 0, 0]]
MAPPINGS: list[Any] = [
    {"type": "linear", "frame": "base", "axes": {"x": "tx", "y": "-ty", "z": "+rz"}},
    {"type": "linear", "frame": "local", "axes": {"x": "tx", "y": "tx"}},
    {"type": "linear", "frame": "local", "axes": {"z": "rz"}, "matrix": [[1]]},
    {"type": "linear", "frame": "base", "matrix": _A},
    {"type": "linear", "frame": "base", "matrix": [[1, 1, 0], *_A[1:5], [1, 0, 0]]},
    {"type": "linear", "frame": "base", "matrix": [[10**400, 0, 0], *_A[1:]]},
    {"type": "linear", "frame": "base", "matrix": [[float("nan"), 0, 0], *_A[1:]]},
    {"type": "linear", "frame": "base", "matrix": [[1, 0], [0, 1]]},
    {"type": "linear", "frame": "base", "matrix": []},
    {"type": "tilt", "frame": "local", "inputs": ["x", "y"], "axis": "y", "toward": "target"},
    {"type": "tilt", "frame": "local", "inputs": ["y", "z"], "axis": "x", "direction": [0, 0]},
    {"type": "tilt", "frame": "local", "direction": [10**400, 0]},
    {"type": "tilt", "frame": "local", "direction": [1, 0], "toward": "object"},
    {"type": "tilt", "frame": "local"},
    {"type": "linear", "frame": "base", "axes": {"x": "tx"}, "dead_zone": 1.5,
     "gain": {"translation": "-1cm/s", "rotation": "10deg"}, "feature": FEATURES[3]},
]
CONSTRAINTS: list[Any] = [
    {"type": "plane", "frame": "object", "normal": "-z", "offset": "2cm"},
    {"type": "line", "frame": "object.grasp_side", "axis": "x", "range": ["1cm", "-1cm"]},
    {"type": "cone", "frame": "object", "axis": "z", "half_angle": "90deg", "orient": True},
    {"type": "cone", "frame": "object", "axis": "z"},
    {"type": "cylinder", "frame": "object", "axis": "z", "radius": "0cm", "range": [0, 1]},
    {"type": "arc", "frame": "object.hinge", "axis": "z", "radius": 0.5, "range": [0, "90deg"]},
    {"type": "arc", "frame": "object.hinge", "axis": "z", "range": ["90deg", "0deg"]},
    {"type": "box", "frame": "base", "min": [0, 0, 0], "max": [1, 1, 1]},
    {"type": "box", "frame": "base", "min": [1, 0, 0], "max": [0, 1, 1]},
    {"type": "box", "frame": "base", "min": [0, 0, 0]},
    {"type": "sphere", "frame": "mouth", "radius": "5cm", "inside": False},
    {"type": "sphere", "frame": "mouth", "radius": "object.handle_radius"},
    {"type": "sphere", "frame": "mouth"},
    {"type": "orientation", "frame": "base", "lock": ["rx"], "tolerance": "-1deg",
     "feature": "object"},
    {"type": "plane", "frame": "target.opening", "feature": FEATURES[4]},
]
EVENTS: list[Any] = [
    {"distance": {"from": "ee", "to": "object", "below": "1cm"}},
    {"distance": {"from": "ee", "to": "object", "measure": "angle", "above": "5deg"}},
    {"distance": {"from": "ee", "to": "object", "below": "1cm", "above": "2cm"}},
    {"distance": {"from": "ee", "to": "object"}},
    {"force": {"above": "15N", "axis": "z"}}, {"force": {"below": "1cm"}},
    {"sensor": {"name": "tof", "below": "3cm"}}, {"sensor": {"name": "sonar", "below": 1}},
    {"hand": "closed"}, {"trigger": True}, {"timer": "2s"}, {"timer": 0}, {"timer": "$nope"},
    {"joint": {"of": "object", "above": "15cm"}}, {"joint": {"of": "hand", "below": "5deg"}},
    {"joint": {"of": "nobody", "above": 1}},
    {"all": [{"hand": "closed"}, {"any": [{"trigger": True}, {"timer": "1s"}]}]},
    {"any": []}, {"hand": "closed", "trigger": True},
]
# fmt: on


def _template_state(draw: st.DrawFn, data: dict[str, Any]) -> tuple[str, dict[str, Any]] | None:
    states = data.get("states")
    if not isinstance(states, dict) or not states:
        return None
    name = draw(st.sampled_from(sorted(states, key=str)))
    if not isinstance(states[name], dict):
        states[name] = {}
    return name, states[name]


@st.composite
def snippet_op(draw: st.DrawFn, data: Any) -> tuple[Any, str]:
    """Put a fragment of another kind where it belongs in a file of this kind."""
    if not isinstance(data, dict) or not data:
        return data, "no snippet for this document"
    kind = next(iter(data))
    if kind in {"class", "object"}:
        what = draw(st.sampled_from(["mesh", "geometry", "joint", "grasp", "attribute"]))
        if what == "mesh":
            data["geometry"] = {"mesh": {"file": draw(st.sampled_from(MESH_FILES))}}
        elif what == "geometry":
            data["geometry"] = copy.deepcopy(draw(st.sampled_from(GEOMETRIES)))
        elif what == "joint":
            data["joint"] = copy.deepcopy(draw(st.sampled_from(JOINTS)))
        elif what == "grasp":
            frame = draw(
                st.one_of(st.sampled_from(sorted(data.get("frames") or {"origin": 0})), names)
            )
            closure = draw(st.one_of(numbers, st.sampled_from(QUANTITY_STRINGS)))
            data.setdefault("grasps", {})[draw(names)] = {"frame": frame, "closure": closure}
        else:
            attrs = data.get("attributes")
            if not isinstance(attrs, dict):
                attrs = data["attributes"] = {}
            attrs[draw(st.sampled_from(["radius", "height", "mass", "color", "handle_radius"]))] = (
                draw(
                    st.one_of(
                        numbers, st.sampled_from(QUANTITY_STRINGS), st.lists(numbers, max_size=3)
                    )
                )
            )
        return data, f"set {what} of the {kind}"
    if kind == "template":
        picked = _template_state(draw, data)
        if picked is None:
            return data, "no state"
        name, state = picked
        slot, pool = draw(
            st.sampled_from(
                [
                    ("input_mappings", MAPPINGS),
                    ("active_constraints", CONSTRAINTS),
                    ("transitions", EVENTS),
                    ("robot", ROBOT_PARTS),
                ]
            )
        )
        value = copy.deepcopy(draw(st.sampled_from(pool)))
        if slot == "robot":
            robot = state.get("robot")
            state["robot"] = {**(robot if isinstance(robot, dict) else {}), **value}
        elif slot == "transitions":
            to = draw(st.one_of(st.sampled_from(sorted(data["states"], key=str)), names))
            state.setdefault("transitions", []).append({"to": to, "when": value})
        else:
            items = state.get(slot)
            state[slot] = [*(items if isinstance(items, list) else []), value]
        if draw(st.booleans()):
            data["inputs"] = draw(st.sampled_from([1, 2, 3, 6]))
        return data, f"add to {slot} of state {name!r}: {value!r}"
    if kind == "world":
        inst = data.get("instances")
        if not isinstance(inst, dict):
            inst = data["instances"] = {}
        inst[draw(names)] = {
            "object": draw(names),
            "pose": {
                "xyz": draw(
                    st.lists(
                        st.one_of(numbers, st.sampled_from(QUANTITY_STRINGS)),
                        min_size=3,
                        max_size=3,
                    )
                )
            },
        }
        return data, "add an instance"
    return data, f"no snippet for {kind}"


numbers = st.one_of(
    st.sampled_from([0, 1, -1, 2, 3, 4, 5, 6, 7, 0.5, -0.5, 1e-12, 1e9, 10**400, -(2**63)]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-100, 100),
)


@st.composite
def tweaked(draw: st.DrawFn, value: Any) -> Any:
    """``value`` changed a little, mostly keeping its type (so the schema may still accept it and
    the semantic checks run on it)."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int | float):
        return draw(st.one_of(numbers, st.sampled_from(QUANTITY_STRINGS)))
    if isinstance(value, str):
        words = value.split()
        if len(words) > 1 and draw(st.booleans()):  # a literal such as "grasped object hand"
            i = draw(st.integers(0, len(words) - 1))
            how = draw(st.sampled_from(["replace", "drop", "duplicate", "negate"]))
            if how == "replace":
                words[i] = draw(names)
            elif how == "drop":
                del words[i]
            elif how == "duplicate":
                words.insert(i, words[i])
            else:
                words = words[1:] if words[0] == "not" else ["not", *words]
            return " ".join(words)
        return draw(
            st.one_of(names, st.sampled_from(QUANTITY_STRINGS), st.sampled_from(TRICKY_STRINGS))
        )
    if isinstance(value, list):
        how = draw(st.sampled_from(["drop", "duplicate", "reverse", "empty", "extend", "item"]))
        if not value or how == "empty":
            return []
        i = draw(st.integers(0, len(value) - 1))
        if how == "drop":
            return value[:i] + value[i + 1 :]
        if how == "duplicate":
            return [*value[: i + 1], copy.deepcopy(value[i]), *value[i + 1 :]]
        if how == "reverse":
            return value[::-1]
        if how == "extend":
            return [*value, draw(scalars)]
        return [*value[:i], draw(tweaked(value[i])), *value[i + 1 :]]
    if isinstance(value, dict) and len(value) > 1:  # swap the values of two keys
        keys = list(value)
        a, b = draw(st.sampled_from(keys)), draw(st.sampled_from(keys))
        out = dict(value)
        out[a], out[b] = value[b], value[a]
        return out
    return draw(values)


@st.composite
def struct_op(draw: st.DrawFn, data: Any) -> tuple[Any, str]:
    """One structure-level damage of ``data`` (modified in place where possible)."""
    op = draw(st.sampled_from(STRUCT_OPS))
    paths = list(_paths(data))
    in_map = [p for p in paths if p and isinstance(p[-1], str)]
    in_list = [p for p in paths if p and isinstance(p[-1], int)]
    if op == "rename" and in_map:
        p = draw(st.sampled_from(in_map))
        new = draw(st.one_of(names, st.sampled_from(TRICKY_STRINGS), st.text(max_size=8)))
        parent = _get(data, p[:-1])
        return _set(data, p[:-1], _rename(parent, p[-1], new)), f"rename key {p} to {new!r}"
    if op == "delete" and (in_map or in_list):
        p = draw(st.sampled_from(in_map + in_list))
        del _get(data, p[:-1])[p[-1]]
        return data, f"delete {p}"
    if op == "snippet":
        return draw(snippet_op(data))
    if op == "duplicate_item" and in_list:
        p = draw(st.sampled_from(in_list))
        parent = _get(data, p[:-1])
        parent.insert(p[-1], copy.deepcopy(parent[p[-1]]))
        return data, f"duplicate list item {p}"
    p = draw(st.sampled_from(paths))
    if op == "tweak":
        value = draw(tweaked(_get(data, p)))
        shown = repr(value) if len(repr(value)) < 80 else repr(value)[:77] + "..."
        return _set(data, p, value), f"tweak {p} to {shown}"
    if op == "transplant":
        other = draw(st.sampled_from(sorted(PARSED)))
        q = draw(st.sampled_from(list(_paths(PARSED[other]))))
        value = copy.deepcopy(_get(PARSED[other], q))
        return _set(data, p, value), f"replace {p} by {_rel(other)} {q}"
    value = draw(values)
    shown = repr(value) if len(repr(value)) < 80 else repr(value)[:77] + "..."
    return _set(data, p, value), f"replace {p} by {shown}"


@st.composite
def struct_mutants(draw: st.DrawFn) -> Mutant:
    source = draw(st.sampled_from(sorted(PARSED)))
    data = copy.deepcopy(PARSED[source])
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        data, what = draw(struct_op(data))
        ops.append(what)
    style = draw(st.sampled_from([False, None, True]))
    text = yaml.safe_dump(
        data,
        sort_keys=False,
        default_flow_style=style,
        allow_unicode=draw(st.booleans()),
        width=draw(st.sampled_from([80, 4096])),
    )
    ops.append(f"dump with default_flow_style={style}")
    return Mutant(source, tuple(ops), text.encode("utf-8"))


# -- the properties ------------------------------------------------------------------------------


def test_library_files_found() -> None:
    """The fuzzing has material: every kind of library file, most of them parseable."""
    assert {f.relative_to(ROOT).parts[0] for f in LIBRARY_FILES} == set(LIBRARY_FOLDERS)
    assert len(PARSED) >= len(LIBRARY_FILES) // 2


@fuzz_settings(200)
@given(mutant=text_mutants())
def test_check_survives_text_damage(workspace: Workspace, mutant: Mutant) -> None:
    workspace.check_both(mutant)


@fuzz_settings(200)
@given(mutant=struct_mutants())
def test_check_survives_structure_damage(workspace: Workspace, mutant: Mutant) -> None:
    workspace.check_both(mutant)


def test_known_bug_signatures() -> None:
    """KNOWN_BUGS matching: an exception, or the traceback `sct` prints, to its sctkit frame."""
    from sctkit.dsl.units import parse_quantity

    with pytest.raises(KeyError) as info:  # a kind of quantity that does not exist
        parse_quantity("1cm", "no_such_kind")
    assert _signature(info.value) == ("KeyError", "units.py", "parse_quantity")
    output = (
        "sct: internal error: OverflowError: int too large to convert to float\n"
        "Traceback (most recent call last):\n"
        '  File "/x/sctkit/cli/main.py", line 33, in wrapper\n'
        "    return fn(*args, **kwargs)\n"
        '  File "/x/sctkit/dsl/units.py", line 53, in parse_quantity\n'
        "    if not math.isfinite(value):\n"
        '  File "/x/sctkit/dsl/units.py", line 54, in <listcomp>\n'
        "OverflowError: int too large to convert to float\n"
    )
    assert _signature_of_output(output) == ("OverflowError", "units.py", "parse_quantity")
    assert _signature_of_output("checked 3 files: no problems") is None


def run_sct(*args: str | Path, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    """``python -m sctkit ARGS`` in a subprocess, output decoded leniently."""
    return subprocess.run(
        [sys.executable, "-m", "sctkit", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        encoding="utf-8",
        errors="replace",
        timeout=120,
    )


def assert_cli_ok(proc: subprocess.CompletedProcess[str]) -> None:
    output = proc.stdout + proc.stderr
    if proc.returncode == 3:
        sig = _signature_of_output(output)
        if sig in KNOWN_BUGS:
            event(f"known bug {KNOWN_BUGS[sig]}")
            return
    assert proc.returncode in {0, 1, 2}, f"exit {proc.returncode}:\n{output[-3000:]}"
    assert "Traceback" not in output, output[-3000:]
    assert "internal error" not in output, output[-3000:]


@fuzz_settings(15)
@given(mutant=st.one_of(text_mutants(), struct_mutants()), as_root=st.booleans())
def test_cli_validate_survives_damage(workspace: Workspace, mutant: Mutant, as_root: bool) -> None:
    note(mutant.diff())
    if as_root:
        with workspace.in_library(mutant):
            proc = run_sct("validate", workspace.library)
    else:
        proc = run_sct("validate", "--format", "json", workspace.as_loose_file(mutant))
        if proc.returncode in {0, 2}:
            json.loads(proc.stdout)  # the JSON reporter prints valid JSON whatever the input
    assert_cli_ok(proc)


# -- regression tests of bugs found by the fuzzing -----------------------------------------------
#
# Each was found by the properties above, kept here as an xfail(strict=True) test while it was
# open, and fixed since (commit 1799477); the tests now guard the fixes. A bug found from now on
# gets an xfail(strict=True) test here and an entry in KNOWN_BUGS until it is fixed.

HUGE = "1" + "0" * 400
"""An integer too large for a float, as a YAML author may write it (1e400 written out)."""


def mini_library(root: Path, files: dict[str, str]) -> Path:
    """A small library root at ``root`` with the given files (path -> text)."""
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text, encoding="utf-8")
    return root


def one_state_template(state: str, *, attributes: str = "{}") -> dict[str, str]:
    """A library of one class, one object and one template ``t`` with the one state given."""
    return {
        "object_db/classes/_object.yaml": f"class: _object\nattributes: {attributes}\ntasks: [t]\n",
        "object_db/objects/thing.yaml": "object: thing\nclass: _object\n",
        "templates/t.yaml": "template: t\napplies_to: _object\nstart: s\nend: s\nstates:\n"
        f"  s:\n{state}",
    }


def assert_checks_cleanly(paths: Sequence[Path]) -> Any:
    """check() returns, and every diagnostic is well formed."""
    result = check(paths)
    for d in result.report:
        assert_well_formed(d)
    return result


def test_mini_library_is_valid(tmp_path: Path) -> None:
    """The scaffold of the regression tests below is itself a valid library."""
    state = "    input_mappings:\n      - {type: linear, frame: base, axes: {x: tx}}\n"
    result = assert_checks_cleanly([mini_library(tmp_path, one_state_template(state))])
    assert not result.report.errors, [d.format() for d in result.report]


MUG_WITH = """\
class: _mug
extends: _container
attributes: {radius: 0.04, height: 0.10, mass: 0.30, color: white, capacity: 0.00030}
frames:
  grasp_side: {xyz: [-0.06, 0, 0.05]}
  opening: {xyz: [0, 0, 0.10]}
grasps:
  side: {frame: grasp_side, closure: CLOSURE, force: 10N}
geometry: {cylinder: {radius: RADIUS, height: 0.10}}
tasks: [drink_from_mug]
"""


def test_regression_huge_integer_quantity(tmp_path: Path) -> None:
    """Was: OverflowError in units.parse_quantity (math.isfinite of an int beyond float)."""
    path = tmp_path / "_mug.yaml"
    path.write_text(MUG_WITH.replace("CLOSURE", "0.8").replace("RADIUS", HUGE), encoding="utf-8")
    result = assert_checks_cleanly([path])
    assert [(d.mark.line if d.mark else 0) for d in result.report.errors] == [9]  # geometry
    proc = run_sct("validate", path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr[-2000:]


def test_regression_grasp_closure_not_a_number(tmp_path: Path) -> None:
    """Was: ValueError in templates._Instance.grasp (float('80%')) after the E-unit."""
    path = tmp_path / "_mug.yaml"
    path.write_text(MUG_WITH.replace("CLOSURE", "80%").replace("RADIUS", "0.04"), encoding="utf-8")
    result = assert_checks_cleanly([path])
    assert [(d.mark.line if d.mark else 0) for d in result.report.errors] == [8]  # grasps.side


def test_regression_deep_flow_nesting(tmp_path: Path) -> None:
    """Was: SIGSEGV in libyaml's recursive C composer (yaml.CSafeLoader) for 100000 '['
    (a 100 kB file, far below MAX_BYTES), before MAX_DEPTH was checked."""
    path = tmp_path / "deep.yaml"
    path.write_text("[" * 100_000, encoding="utf-8")
    proc = run_sct("validate", path)  # in a subprocess: a segfault must not kill pytest
    assert proc.returncode == 2, f"exit {proc.returncode}: {proc.stderr[-2000:]}"
    assert "E-size" in proc.stdout


def test_regression_newline_in_key(tmp_path: Path) -> None:
    """Was: a key holding a line break ("a\\nb": 1) was quoted as is, and the diagnostic
    spanned two lines, breaking the file:line:col format that editors and scripts parse."""
    path = tmp_path / "odd.yaml"
    path.write_text('"a\\nb": 1\n', encoding="utf-8")  # the key is a, newline, b
    result = assert_checks_cleanly([path])
    assert [d.code for d in result.report] == ["E-kind"]


def test_regression_huge_integer_in_matrix(tmp_path: Path) -> None:
    """Was: OverflowError in templates._Instance._matrix (float() of a matrix element)."""
    rows = ", ".join([f"[{HUGE}, 0, 0]", "[0, 1, 0]", "[0, 0, 1]", *["[0, 0, 0]"] * 3])
    state = f"    input_mappings:\n      - {{type: linear, frame: base, matrix: [{rows}]}}\n"
    result = assert_checks_cleanly([mini_library(tmp_path, one_state_template(state))])
    assert [d.code for d in result.report.errors] == ["E-value"]


def test_regression_huge_integer_in_tilt_direction(tmp_path: Path) -> None:
    """Was: OverflowError in templates._Instance.input_mapping (float() of a tilt direction)."""
    state = f"    input_mappings:\n      - {{type: tilt, frame: local, direction: [{HUGE}, 0]}}\n"
    result = assert_checks_cleanly([mini_library(tmp_path, one_state_template(state))])
    assert [d.code for d in result.report.errors] == ["E-value"]


def test_regression_huge_integer_attribute_reference(tmp_path: Path) -> None:
    """Was: OverflowError in templates._Instance._attribute (float() of an attribute used as
    ``object.r``)."""
    state = "    active_constraints:\n      - {type: sphere, frame: object, radius: object.r}\n"
    lib = mini_library(tmp_path, one_state_template(state, attributes=f"{{r: {HUGE}}}"))
    result = assert_checks_cleanly([lib])
    assert result.report.errors


def _mesh_library(root: Path, file: str) -> Path:
    geometry = json.dumps({"mesh": {"file": file}})  # JSON is YAML: the name quoted and escaped
    return mini_library(
        root, {"object_db/classes/_object.yaml": f"class: _object\ngeometry: {geometry}\n"}
    )


def test_regression_mesh_file_with_nul_byte(tmp_path: Path) -> None:
    """Was: ValueError in semantics._check_mesh (Path.resolve: embedded null byte)."""
    result = assert_checks_cleanly([_mesh_library(tmp_path, "a\x00b.stl")])
    assert [d.code for d in result.report.errors] == ["E-path"]


def test_regression_mesh_file_name_too_long(tmp_path: Path) -> None:
    """Was: OSError in semantics._check_mesh (Path.is_file: ENAMETOOLONG for 300 characters)."""
    result = assert_checks_cleanly([_mesh_library(tmp_path, "x" * 300 + ".stl")])
    assert [d.code for d in result.report.errors] == ["E-path"]


def test_regression_invalid_class_does_not_make_world_objects_unknown(tmp_path: Path) -> None:
    """Was (a wrong diagnostic): when a class file failed its schema (``doc: 5`` in _mug.yaml),
    the world reported "instance 'red_mug': unknown object 'red_mug'" and 4 more E-object errors,
    although red_mug.yaml defines it."""
    mug = (ROOT / "object_db" / "classes" / "_mug.yaml").read_text(encoding="utf-8")
    mug = re.sub(r"(?m)^doc:.*$", "doc: 5", mug, count=1)
    path = tmp_path / "_mug.yaml"
    path.write_text(mug, encoding="utf-8")
    result = assert_checks_cleanly([path])
    assert [d.code for d in result.report.errors] == ["E-type"], [d.format() for d in result.report]


@pytest.mark.parametrize("word", sorted(RESERVED))
def test_every_reserved_word_is_refused_as_a_world_instance(tmp_path: Path, word: str) -> None:
    """A name PDDL or unified-planning reserves never passes validation (it crashed compile,
    pddl and plan); here as a world instance, the other kinds of name in the corpus."""
    world = tmp_path / "w.yaml"
    world.write_text(f"world: w\ninstances:\n  {word}: {{object: red_mug}}\n")
    codes = {d.code for d in check([world]).report.errors}
    assert "E-reserved" in codes, codes
