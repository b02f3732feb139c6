"""YAML loading: positions, and every way a file can be bad at the YAML level."""

from __future__ import annotations

from pathlib import Path

import pytest

from sctkit.dsl.yaml_loader import MAX_DEPTH, load_file, parse_text


def parse(text: str):  # type: ignore[no-untyped-def]
    return parse_text(text, Path("f.yaml"), "f.yaml")


def test_values_keep_their_positions() -> None:
    doc, problems = parse("template: pick\nstates:\n  a: {x: [1, 2.5]}\n")
    assert not problems and doc is not None
    assert doc.data == {"template": "pick", "states": {"a": {"x": [1, 2.5]}}}
    assert (doc.mark(("states", "a", "x", 1)).line, doc.mark(("states", "a", "x", 1)).column) == (
        3,
        14,
    )
    assert doc.mark(("states", "a"), key=True).column == 3
    # a missing path falls back to its nearest parent
    assert doc.mark(("states", "a", "nope")).line == 3


def test_keys_stay_strings_as_written() -> None:
    # YAML 1.1 would read the key `on` as True and `no` as False
    doc, problems = parse("on: {no: yes}\n")
    assert not problems and doc is not None
    assert doc.data == {"on": {"no": True}}


def test_duplicate_key_is_an_error_at_the_second() -> None:
    _doc, problems = parse("a: 1\nb: 2\na: 3\n")
    assert [(p.code, p.mark.line) for p in problems if p.mark] == [("E-duplicate-key", 3)]
    assert "line 1" in (problems[0].hint or "")


@pytest.mark.parametrize("tag", ["!!python/object:os.system", "!custom", "!!binary"])
def test_non_data_tags_are_refused(tag: str) -> None:
    _doc, problems = parse(f"a: {tag} x\n")
    assert [p.code for p in problems] == ["E-tag"]


def test_tab_indentation() -> None:
    doc, problems = parse("a:\n\tb: 1\n")
    assert doc is None
    assert [(p.code, p.mark.line, p.mark.column) for p in problems if p.mark] == [("E-tab", 2, 1)]


def test_deep_nesting_and_alias_bombs_are_bounded() -> None:
    deep = "a: " + "[" * (MAX_DEPTH + 5) + "]" * (MAX_DEPTH + 5) + "\n"
    _, problems = parse(deep)
    assert [p.code for p in problems] == ["E-size"]
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
    for i in range(1, 9):
        prev = chr(ord("a") + i - 1)
        name = chr(ord("a") + i)
        bomb += f"{name}: &{name} [" + ", ".join(f"*{prev}" for _ in range(10)) + "]\n"
    _, problems = parse(bomb)
    assert [p.code for p in problems] == ["E-size"]


def test_syntax_error_has_position() -> None:
    _, problems = parse("a: [1, 2\nb: 3\n")
    assert problems[0].code == "E-yaml" and problems[0].mark is not None


def test_several_documents_are_refused() -> None:
    _, problems = parse("a: 1\n---\nb: 2\n")
    assert [p.code for p in problems] == ["E-yaml"]


def test_files(tmp_path: Path) -> None:
    empty = tmp_path / "empty.yaml"
    empty.write_text("# only a comment\n")
    assert [p.code for p in load_file(empty, "empty.yaml")[1]] == ["E-empty"]
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"a: 1\nb: caf\xe9\n")
    (problem,) = load_file(bad, "bad.yaml")[1]
    assert (problem.code, problem.mark.line, problem.mark.column) == ("E-encoding", 2, 7)
    big = tmp_path / "big.yaml"
    big.write_text("a: " + "x" * (1 << 20) + "\n")
    assert [p.code for p in load_file(big, "big.yaml")[1]] == ["E-size"]
    assert [p.code for p in load_file(tmp_path / "missing.yaml", "m.yaml")[1]] == ["E-io"]
    bom = tmp_path / "bom.yaml"
    bom.write_bytes("\ufeffa: 1\n".encode())
    doc, problems = load_file(bom, "bom.yaml")
    assert doc is not None and doc.data == {"a": 1} and not problems
