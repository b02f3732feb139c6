"""The file-driven corpus of the validator: ``tests/corpus/invalid`` and ``tests/corpus/valid``.

Invalid cases
    A single-file case is a ``.yaml`` file whose leading comment lines say what it must produce::

        # expect: E-frame 14:41      one line per expected diagnostic: CODE LINE[:COL] of this file
        # hint: did you mean 'x'?    (optional) text some diagnostic's line must contain
        # message: object 'red_mug'  (optional) regular expression some diagnostic's line matches
        # why: what the case shows

    A folder case is a folder of files validated together, with an ``expect.txt`` of
    ``CODE FILE LINE[:COL]`` lines (FILE relative to the folder) and the same ``# why:``,
    ``# hint:`` and ``# message:`` lines. Both are validated in the context of the bundled library,
    exactly as ``sct validate PATH`` does. The diagnostics' set of (code, file, line) must equal
    the expected set, and the column too where one is given.

Valid cases
    Files and folders under ``valid/`` must produce no diagnostic at all, not even a warning.

A few cases cannot be committed as files (a file over 1 MiB, an alias bomb, deep nesting, a
missing path); they are generated into ``tmp_path`` by the tests at the end of this module.

Cases that show a validator bug keep the RIGHT expectation and are listed in :data:`KNOWN_BUGS`;
their tests are strict xfails, so a fix makes them fail until the entry is removed.
"""

from __future__ import annotations

import concurrent.futures
import gc
import hashlib
import json
import multiprocessing
import os
import re
import subprocess
import sys
import threading
import traceback
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import pytest
import yaml

from sctkit.dsl.check import check
from sctkit.dsl.diagnostics import CODES
from sctkit.dsl.yaml_loader import MAX_BYTES, MAX_DEPTH

REPO = Path(__file__).resolve().parents[1]
CORPUS = Path(__file__).resolve().parent / "corpus"
INVALID = CORPUS / "invalid"
VALID = CORPUS / "valid"

# Cases whose expectation is right but the validator gets wrong: case name -> what is wrong.
# Each becomes a strict xfail; remove the entry once the bug is fixed.
KNOWN_BUGS: dict[str, str] = {}

_EXPECT = re.compile(
    r"^(?P<code>[EW]-[a-z-]+) +(?:(?P<file>\S+) +)?(?P<line>\d+)(?::(?P<col>\d+))?$"
)
_LINE = re.compile(
    r"^(?P<file>[^:\n]+):(?P<line>\d+):(?P<col>\d+): (?P<severity>error|warning)"
    r"\[(?P<code>[EW]-[a-z-]+)\]: (?P<message>.+)$"
)


# -- the cases -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Expected:
    code: str
    file: str
    line: int
    column: int | None


@dataclass(frozen=True)
class Case:
    name: str
    path: Path
    expected: frozenset[Expected]
    why: str
    hints: tuple[str, ...]
    messages: tuple[str, ...]

    @property
    def is_folder(self) -> bool:
        return self.path.is_dir()


_KEYS = ("expect", "why", "hint", "message")


def _header(text: str, *, single: bool) -> dict[str, list[str]]:
    """The expect, why, hint and message lines of a case: the leading comment block of a
    single-file case, or all of an expect.txt (where expectations are the uncommented lines).
    A comment line with no key continues the 'why' before it."""
    out: dict[str, list[str]] = {k: [] for k in _KEYS}
    last = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line.startswith("#"):
            if single:
                break
            if line:
                out["expect"].append(line)
            continue
        body = line.lstrip("#").strip()
        key, _, value = body.partition(":")
        if key in _KEYS and (single or key != "expect"):
            out[key].append(value.strip())
            last = key
        elif last == "why" and body:
            out["why"][-1] += " " + body
    return out


def _parse_expect(spec: str, default_file: str | None, where: Path) -> Expected:
    m = _EXPECT.match(spec)
    assert m, f"{where}: malformed expectation {spec!r}"
    file = m["file"] or default_file
    assert file is not None, f"{where}: expectation {spec!r} names no file"
    assert (m["file"] is None) == (default_file is not None), f"{where}: {spec!r}"
    return Expected(m["code"], file, int(m["line"]), int(m["col"]) if m["col"] else None)


def load_case(path: Path) -> Case:
    """Read a case's expectations from its header (a file) or its expect.txt (a folder)."""
    if path.is_dir():
        meta = path / "expect.txt"
        text = meta.read_text(encoding="utf-8") if meta.exists() else ""
        head = _header(text, single=False)
        for f in sorted(path.glob("*.yaml")):  # a folder's files may explain themselves too
            if f.is_file():
                head["why"] += _header(f.read_text(encoding="utf-8"), single=True)["why"]
        default = None
    else:
        # the header is ASCII; the rest may deliberately not be UTF-8
        text = path.read_bytes().decode("utf-8", errors="replace")
        head = _header(text, single=True)
        default = path.name
    return Case(
        name=path.name.removesuffix(".yaml"),
        path=path,
        expected=frozenset(_parse_expect(e, default, path) for e in head["expect"]),
        why=" ".join(head["why"]),
        hints=tuple(head["hint"]),
        messages=tuple(head["message"]),
    )


def _cases(folder: Path) -> list[Case]:
    return [
        load_case(p)
        for p in sorted(folder.iterdir())
        if p.is_dir() or (p.suffix == ".yaml" and not p.name.startswith("."))
    ]


INVALID_CASES = _cases(INVALID)
VALID_CASES = _cases(VALID)


def _params(cases: list[Case]) -> list[Any]:
    out = []
    for case in cases:
        marks = []
        if case.name in KNOWN_BUGS:
            marks.append(
                pytest.mark.xfail(reason=f"validator bug: {KNOWN_BUGS[case.name]}", strict=True)
            )
        out.append(pytest.param(case, id=case.name, marks=marks))
    return out


# -- running the validator -------------------------------------------------------------------


@dataclass(frozen=True)
class Seen:
    """One diagnostic as produced, in plain (picklable) values."""

    code: str
    file: str | None
    line: int | None
    column: int | None
    severity: str
    message: str
    hint: str | None
    text: str


@dataclass(frozen=True)
class Outcome:
    diagnostics: tuple[Seen, ...]
    crash: str | None
    """The traceback if ``check`` raised (it must never do so on bad input)."""


QUIET = "W-success"
"""Most cases' templates declare no success checks, which is not what they are about: this
warning counts only in the cases that expect it (a success block in every case would move the
line of every expectation below it)."""


def _expects_quiet(path: str) -> bool:
    """Whether the case at ``path`` (a file or a folder) expects :data:`QUIET`."""
    p = Path(path)
    for f in p.rglob("*") if p.is_dir() else [p]:
        try:
            if QUIET in f.read_text(errors="replace"):
                return True
        except OSError:  # a dangling symlink, a folder
            continue
    return False


def run_check(path: str) -> Outcome:
    """``check([path])`` through the library API, as plain values."""
    try:
        result = check([Path(path)])
    except Exception:
        return Outcome((), traceback.format_exc())
    keep_quiet = _expects_quiet(path)
    seen = tuple(
        Seen(
            d.code,
            d.mark.file if d.mark else None,
            d.mark.line if d.mark else None,
            d.mark.column if d.mark else None,
            str(d.severity),
            d.message,
            d.hint,
            d.format(),
        )
        for d in result.report
        if d.code != QUIET or keep_quiet
    )
    return Outcome(seen, None)


def _workers() -> int:
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(4, cpus or 1))


@pytest.fixture(scope="session")
def outcomes() -> dict[Path, Outcome]:
    """Every corpus case checked once. Each check reloads the bundled library (~0.15 s), so on
    Linux the cases are spread over a few forked workers to keep this module well under 30 s."""
    paths = [c.path for c in (*INVALID_CASES, *VALID_CASES)]
    workers = _workers()
    # fork() only where it is safe: Linux, and no other thread (another test's server, say)
    if sys.platform != "linux" or workers < 2 or threading.active_count() > 1:
        return {p: run_check(str(p)) for p in paths}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork() and threads, Python >= 3.12
        ctx = multiprocessing.get_context("fork")
        with concurrent.futures.ProcessPoolExecutor(workers, mp_context=ctx) as pool:
            results = pool.map(run_check, map(str, paths), chunksize=4)
            return dict(zip(paths, results, strict=True))


def _where(case: Case, file: str | None, base: Path | None = None) -> str | None:
    """A diagnostic's file as the case names it: the file name (a single-file case) or the path
    inside the folder (a folder case); any other file (e.g. a bundled one) stays as shown.

    ``file`` is as displayed, relative to ``base`` (the working folder of the run). Symbolic
    links are not followed: a case may be a dangling link.
    """
    if file is None:
        return None
    shown = Path(os.path.abspath(os.path.join(base or Path.cwd(), file)))
    if case.is_folder:
        try:
            return shown.relative_to(case.path).as_posix()
        except ValueError:
            return file
    return case.path.name if shown == case.path else file


def _assert_one_line_each(outcome: Outcome) -> None:
    """Every diagnostic formats as one line of the form compilers use."""
    for d in outcome.diagnostics:
        assert "\n" not in d.text and "\r" not in d.text, f"not one line: {d.text!r}"
        assert d.code in CODES and d.message.strip(), d.text
        if d.file is not None:
            m = _LINE.match(d.text)
            assert m, f"not 'file:line:col: severity[CODE]: message': {d.text!r}"
            assert (m["code"], m["severity"], int(m["line"])) == (d.code, d.severity, d.line)


def _describe(outcome: Outcome) -> str:
    if outcome.crash:
        return "check() raised:\n" + outcome.crash
    return "\n".join(d.text for d in outcome.diagnostics) or "(no diagnostics)"


# -- the corpus itself -------------------------------------------------------------------------


def test_corpus_is_large_enough() -> None:
    assert len(INVALID_CASES) >= 60
    assert len(VALID_CASES) >= 8


@pytest.mark.parametrize("case", INVALID_CASES + VALID_CASES, ids=lambda c: c.name)
def test_case_is_documented(case: Case) -> None:
    """Every case says why it is there; an invalid case expects something, a valid one nothing."""
    if case.is_folder:
        assert any(case.path.iterdir()), f"{case.path}: empty folder"
        if case.path.parent == INVALID:
            assert (case.path / "expect.txt").is_file(), f"{case.path}: no expect.txt"
    assert case.why, f"{case.path}: no '# why:' line"
    if case.path.parent == INVALID:
        assert case.expected, f"{case.path}: no expectation"
        for e in case.expected:
            assert e.code in CODES, f"{case.path}: unknown code {e.code}"
            if case.is_folder:
                assert (case.path / e.file).is_symlink() or (case.path / e.file).is_file(), e
    else:
        assert not case.expected, f"{case.path}: a valid case expects nothing"


def test_known_bugs_name_cases() -> None:
    """Every KNOWN_BUGS entry belongs to a case (a stale entry would silently mark nothing)."""
    names = {c.name for c in INVALID_CASES + VALID_CASES}
    assert set(KNOWN_BUGS) <= names, set(KNOWN_BUGS) - names


def test_case_names_are_unique() -> None:
    names = [c.name for c in INVALID_CASES + VALID_CASES]
    assert len(names) == len(set(names))


def test_every_code_has_a_case() -> None:
    """Each diagnostic code is produced by at least one case of the corpus (or generated case)."""
    covered = {e.code for c in INVALID_CASES for e in c.expected} | GENERATED_CODES
    covered |= set(ELSEWHERE)
    missing = sorted(set(CODES) - covered)
    assert not missing, f"no corpus case for: {', '.join(missing)}"
    unknown = sorted(covered - set(CODES))
    assert not unknown, f"cases expect codes that do not exist: {unknown}"


# -- invalid and valid cases through the library API -----------------------------------------


@pytest.mark.parametrize("case", _params(INVALID_CASES))
def test_invalid_case(case: Case, outcomes: dict[Path, Outcome]) -> None:
    outcome = outcomes[case.path]
    assert outcome.crash is None, _describe(outcome)
    _assert_one_line_each(outcome)
    got = {(d.code, _where(case, d.file), d.line) for d in outcome.diagnostics}
    want = {(e.code, e.file, e.line) for e in case.expected}
    assert got == want, f"{case.path.name}: {case.why}\nproduced:\n{_describe(outcome)}"
    got_cols = {(d.code, _where(case, d.file), d.line, d.column) for d in outcome.diagnostics}
    for e in case.expected:
        if e.column is not None:
            assert (e.code, e.file, e.line, e.column) in got_cols, (
                f"{e} not at column {e.column}:\n{_describe(outcome)}"
            )
    for hint in case.hints:
        assert any(hint in d.text for d in outcome.diagnostics), (
            f"no diagnostic carries {hint!r}:\n{_describe(outcome)}"
        )
    for pattern in case.messages:
        assert any(re.search(pattern, d.text) for d in outcome.diagnostics), (
            f"no diagnostic matches {pattern!r}:\n{_describe(outcome)}"
        )


@pytest.mark.parametrize("case", _params(VALID_CASES))
def test_valid_case(case: Case, outcomes: dict[Path, Outcome]) -> None:
    outcome = outcomes[case.path]
    assert outcome.crash is None, _describe(outcome)
    assert not outcome.diagnostics, f"{case.path.name}: {case.why}\n{_describe(outcome)}"


def test_unknown_key_says_did_you_mean(outcomes: dict[Path, Outcome]) -> None:
    """The unknown-key case must carry a 'did you mean' hint naming the right key."""
    case = next(c for c in INVALID_CASES if c.name == "schema_unknown_key")
    hints = [d.hint for d in outcomes[case.path].diagnostics if d.code == "E-key"]
    assert hints == ["did you mean 'attributes'?"]


def _walk(value: Any) -> Iterator[Any]:
    yield value
    if isinstance(value, dict):
        for v in value.values():
            yield from _walk(v)
    elif isinstance(value, list):
        for v in value:
            yield from _walk(v)


def _events(event: Any) -> Iterator[str]:
    for key, value in (event or {}).items():
        yield key
        if key in {"all", "any"}:
            for sub in value:
                yield from _events(sub)


def test_valid_corpus_exercises_every_type() -> None:
    """The valid corpus uses every input mapping form, constraint type and event of the schema,
    dynamic feature frames, $parameters and object.attribute references, units, a world."""
    from sctkit.dsl.schema import schemas_dir

    schema = json.loads((schemas_dir() / "template.schema.json").read_text(encoding="utf-8"))
    defs = schema["$defs"]
    want_constraints = set(defs["active_constraint"]["properties"]["type"]["enum"])
    want_events = set(defs["event"]["properties"])
    want_mappings = {"linear/axes", "linear/matrix", "tilt/toward", "tilt/direction"}
    mappings: set[str] = set()
    constraints: set[str] = set()
    events: set[str] = set()
    kinds: set[str] = set()
    dynamic = params = attrs = units = False
    files = [
        p
        for c in VALID_CASES
        for p in ([c.path] if c.path.is_file() else sorted(c.path.rglob("*.yaml")))
    ]
    for path in files:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        kinds.add(next(iter(data)))
        for v in _walk(data):
            if isinstance(v, str):
                params |= v.startswith("$")
                units |= bool(re.fullmatch(r"-?[\d.]+ ?[A-Za-z/]+", v))
        if "template" not in data:
            continue
        attrs |= any(
            isinstance(v, str) and v in {"object.radius", "object.travel"} for v in _walk(data)
        )
        for state in data["states"].values():
            for m in state.get("input_mappings") or []:
                form = next(k for k in ("axes", "matrix", "toward", "direction") if k in m)
                mappings.add(f"{m['type']}/{form}")
                dynamic |= isinstance(m.get("feature"), dict)
            for ac in state.get("active_constraints") or []:
                constraints.add(ac["type"])
                dynamic |= isinstance(ac.get("feature"), dict)
            for t in state.get("transitions") or []:
                events.update(_events(t["when"]))
    assert mappings >= want_mappings, want_mappings - mappings
    assert constraints >= want_constraints, want_constraints - constraints
    assert events >= want_events, want_events - events
    assert dynamic and params and attrs and units
    assert {"object", "class", "template", "world", "vocabulary"} <= kinds
    assert (VALID / "blue_cup.yaml").is_file()


# -- through the real command line -----------------------------------------------------------

CLI_SAMPLE = [
    "yaml_tab_indent",  # a loader error
    "odb_inheritance_cycle",  # a folder, a semantic error
    "tmpl_unreachable_state",  # a warning only: exit 0, or 1 with --strict
    "odb_closure_not_a_number",  # a crash of the checker (a known bug)
]


def _sct(*args: str | Path, stack: int = 0) -> subprocess.CompletedProcess[str]:
    """``python -m sctkit validate ARGS`` in the repository; ``stack`` limits the C stack."""

    def limit() -> None:  # pragma: no cover - runs in the child
        import resource

        resource.setrlimit(resource.RLIMIT_STACK, (stack, stack))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # a crash writes no core file

    return subprocess.run(
        [sys.executable, "-m", "sctkit", "validate", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
        preexec_fn=limit if stack and sys.platform != "win32" else None,
    )


@cache
def _case(name: str) -> Case:
    return next(c for c in INVALID_CASES + VALID_CASES if c.name == name)


CLI_JSON_SAMPLE = CLI_SAMPLE[1:3]
"""Cases also run with ``--format json`` (each CLI run costs ~0.5 s)."""


def _errors(case: Case) -> bool:
    return any(e.code.startswith("E-") for e in case.expected)


def _cli_commands() -> list[tuple[str, ...]]:
    out: list[tuple[str, ...]] = []
    for name in CLI_SAMPLE:
        path = str(_case(name).path)
        out.append((path,))
        if name in CLI_JSON_SAMPLE:
            out.append((path, "--format", "json"))
        if any(e.code.startswith("W-") for e in _case(name).expected) and not _errors(_case(name)):
            out.append((path, "--strict"))
    return out


@pytest.fixture(scope="session")
def cli_runs() -> dict[tuple[str, ...], subprocess.CompletedProcess[str]]:
    """The CLI sample (each run is a fresh interpreter, ~0.5 s), run a few at a time."""
    commands = _cli_commands()
    with concurrent.futures.ThreadPoolExecutor(_workers()) as pool:
        return dict(zip(commands, pool.map(lambda c: _sct(*c), commands), strict=True))


def _cli_params() -> list[Any]:
    return _params([_case(n) for n in CLI_SAMPLE])


def _assert_no_traceback(run: subprocess.CompletedProcess[str]) -> None:
    for stream in (run.stdout, run.stderr):
        assert "Traceback" not in stream, stream
    assert run.returncode in {0, 1, 2}, f"exit {run.returncode}\n{run.stderr}"


@pytest.mark.parametrize("case", _cli_params())
def test_cli_text(case: Case, cli_runs: dict[tuple[str, ...], Any]) -> None:
    """Exit codes, the one-line form of every stdout line, no traceback; same as the API."""
    run = cli_runs[(str(case.path),)]
    _assert_no_traceback(run)
    assert run.returncode == (2 if _errors(case) else 0), run.stdout + run.stderr
    if (str(case.path), "--strict") in cli_runs:  # warnings only: --strict turns them into exit 1
        strict = cli_runs[(str(case.path), "--strict")]
        _assert_no_traceback(strict)
        assert strict.returncode == 1, strict.stdout + strict.stderr
    lines = run.stdout.splitlines()
    for line in lines:
        assert _LINE.match(line), f"not 'file:line:col: severity[CODE]: message': {line!r}"
    quiet = _expects_quiet(str(case.path))
    got = {
        (m["code"], _where(case, m["file"], REPO), int(m["line"]))
        for m in map(_LINE.match, lines)
        if m and (m["code"] != QUIET or quiet)
    }
    assert got == {(e.code, e.file, e.line) for e in case.expected}, run.stdout
    assert re.search(r"^checked \d+ files?: ", run.stderr, re.M), run.stderr


def test_cli_summary_counts_every_file(cli_runs: dict[tuple[str, ...], Any]) -> None:
    run = cli_runs[(str(_case("yaml_tab_indent").path),)]
    assert re.search(r"^checked 1 file: 1 error, 0 warnings$", run.stderr, re.M), run.stderr


@pytest.mark.parametrize("case", _params([_case(n) for n in CLI_JSON_SAMPLE]))
def test_cli_json_matches_text(case: Case, cli_runs: dict[tuple[str, ...], Any]) -> None:
    """``--format json`` parses and holds the same entries, in the same order, as the text."""
    text, js = cli_runs[(str(case.path),)], cli_runs[(str(case.path), "--format", "json")]
    _assert_no_traceback(js)
    assert js.returncode == text.returncode
    entries = json.loads(js.stdout)
    assert isinstance(entries, list)
    keys = {"file", "line", "column", "severity", "code", "message", "hint"}
    rebuilt = []
    for e in entries:
        assert set(e) == keys, e
        where = f"{e['file']}:{e['line']}:{e['column']}: " if e["file"] is not None else ""
        hint = f"; {e['hint']}" if e["hint"] else ""
        rebuilt.append(f"{where}{e['severity']}[{e['code']}]: {e['message']}{hint}")
    assert rebuilt == text.stdout.splitlines()


# -- generated cases: too big or too odd to commit -------------------------------------------

GENERATED_CODES = {"E-size", "E-io"}
"""Codes the generated cases below cover (counted by test_every_code_has_a_case)."""
ELSEWHERE = {"W-scenario": "tests/test_scenario_reach.py"}
"""Codes a corpus case cannot show, and the test that does: a W-scenario is in a scenario of
the library a file is checked against, which a case's expectations cannot name."""


def _huge(path: Path) -> None:
    body = "".join(f"  line {i:07d} " + "x" * 64 + "\n" for i in range(MAX_BYTES // 70))
    path.write_text("object: green_mug\nclass: _mug\ndoc: >-\n" + body, encoding="utf-8")
    assert path.stat().st_size > MAX_BYTES


def _alias_bomb(path: Path) -> None:
    """'Billion laughs': 9 levels of 10 aliases each, 10^9 values once expanded."""
    lines = ["  l0: &l0 [ha, ha, ha, ha, ha, ha, ha, ha, ha, ha]"]
    lines += [f"  l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]" for i in range(1, 9)]
    path.write_text("object: green_mug\nclass: _mug\nattributes:\n" + "\n".join(lines) + "\n")


def _deep_flow(path: Path) -> None:
    d = MAX_DEPTH + 6
    path.write_text("object: green_mug\nclass: _mug\ndoc: " + "[" * d + "]" * d + "\n")


def _deep_block(path: Path) -> None:
    lines = ["object: green_mug", "class: _mug", "attributes:"]
    lines += ["  " * (i + 1) + f"k{i}:" for i in range(MAX_DEPTH + 6)]
    lines += ["  " * (MAX_DEPTH + 7) + "v"]
    path.write_text("\n".join(lines) + "\n")


GENERATED: dict[str, tuple[Callable[[Path], None], set[tuple[str, int | None]]]] = {
    # name: (recipe, expected (code, line) with None for "any line")
    "huge_document": (_huge, {("E-size", 1)}),
    "alias_bomb": (_alias_bomb, {("E-size", None)}),
    "deeply_nested_flow": (_deep_flow, {("E-size", 3)}),
    "deeply_nested_block": (_deep_block, {("E-size", None)}),
}


@pytest.mark.parametrize("name", sorted(GENERATED))
def test_generated_case(name: str, tmp_path: Path) -> None:
    recipe, want = GENERATED[name]
    path = tmp_path / f"{name}.yaml"
    recipe(path)
    outcome = run_check(str(path))
    assert outcome.crash is None, _describe(outcome)
    _assert_one_line_each(outcome)
    got = {(d.code, d.line) for d in outcome.diagnostics}
    assert {c for c, _ in got} == {c for c, _ in want}, _describe(outcome)
    for code, line in want:
        if line is not None:
            assert (code, line) in got, _describe(outcome)
    assert all(Path(d.file or "").name == path.name for d in outcome.diagnostics)


def test_very_deeply_nested_document_is_refused(tmp_path: Path) -> None:
    """Run in a subprocess with a fixed stack size: the failure mode is a crash."""
    depth = 16_000
    path = tmp_path / "very_deep.yaml"
    path.write_text("object: green_mug\nclass: _mug\ndoc: " + "[" * depth + "]" * depth + "\n")
    assert path.stat().st_size < MAX_BYTES
    run = _sct(path, stack=2 << 20)
    assert run.returncode == 2, f"exit {run.returncode}\n{run.stderr[-2000:]}"
    assert "error[E-size]" in run.stdout
    _assert_no_traceback(run)


def test_missing_path_is_e_io(tmp_path: Path) -> None:
    outcome = run_check(str(tmp_path / "missing.yaml"))
    assert outcome.crash is None, _describe(outcome)
    assert [(d.code, d.severity) for d in outcome.diagnostics] == [("E-io", "error")]
    assert str(outcome.diagnostics[0].file).endswith("missing.yaml")
    assert "missing.yaml" in outcome.diagnostics[0].message


def test_missing_path_checks_nothing_else(tmp_path: Path) -> None:
    result = check([tmp_path / "missing.yaml"])
    assert [d.code for d in result.report] == ["E-io"]
    assert result.resolved.library.user_files == set()


def test_mesh_next_to_a_loose_file(tmp_path: Path) -> None:
    (tmp_path / "green_mug.stl").write_text("solid m\nendsolid m\n")
    path = tmp_path / "green_mug.yaml"
    path.write_text("object: green_mug\nclass: _mug\ngeometry: {mesh: {file: green_mug.stl}}\n")
    outcome = run_check(str(path))
    # the path is fine; the one note is that perception has no model of a mesh to register
    assert outcome.crash is None, _describe(outcome)
    assert [d.code for d in outcome.diagnostics] == ["W-geometry"], _describe(outcome)


def test_check_keeps_no_yaml_nodes(tmp_path: Path) -> None:
    (tmp_path / "object_db").mkdir()  # an empty library as the context: a fast check
    path = VALID / "all_events.yaml"  # ~400 scalars

    def nodes() -> int:
        gc.collect()
        return sum(isinstance(o, yaml.Node) for o in gc.get_objects())

    check([path], context=tmp_path)
    before = nodes()
    check([path], context=tmp_path)
    assert nodes() <= before


# -- validation never writes -----------------------------------------------------------------


def _corpus_digest() -> dict[str, str]:
    out = {}
    for dirpath, dirnames, filenames in os.walk(CORPUS):
        dirnames.sort()
        for name in sorted(filenames):
            p = Path(dirpath) / name
            rel = p.relative_to(CORPUS).as_posix()
            if p.is_symlink():
                out[rel] = "link:" + os.readlink(p)
            else:
                out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


_DIGEST_AT_IMPORT = _corpus_digest()


def test_validate_modifies_no_file(outcomes: dict[Path, Outcome], cli_runs: Any) -> None:
    """Once every case went through ``check`` and the CLI sample through ``sct validate`` (the
    fixtures), the corpus is byte for byte what it was when the tests were collected."""
    assert len(outcomes) == len(INVALID_CASES) + len(VALID_CASES) and cli_runs
    assert _corpus_digest() == _DIGEST_AT_IMPORT
