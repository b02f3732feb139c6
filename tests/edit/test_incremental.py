"""The editor's incremental check gives exactly what checking everything again gives.

The editor reuses the library files it read (while their ``stat`` is unchanged) and the checks
of the templates it did not edit (issue 6); these tests cross-check it, edit after edit, against
the plain check that ``sct validate`` runs (``Checker(incremental=False)`` calls the same two
functions as :func:`sctkit.dsl.check.check`), and against ``sct validate`` of the saved file;
and the schema check that skips parts found valid before against the plain one.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.dsl.library import LIBRARY_FOLDERS, bundled_root, yaml_files
from sctkit.dsl.schema import SchemaMemo, validate_document
from sctkit.dsl.yaml_loader import load_file
from sctkit.edit.validation import RACY_S, Checker

OLD = time.time_ns() - int(3600e9)
"""A modification time an hour ago: past the racy window, so that stat alone is trusted."""


def _age(root: Path) -> None:
    """Make the files old enough for their stat to be trusted (their change time, set by
    ``os.utime`` itself, too)."""
    for path in root.rglob("*.yaml"):
        os.utime(path, ns=(OLD, OLD))
    time.sleep(RACY_S + 0.1)


def _rewrite_keeping_stat(path: Path, old: str, new: str) -> None:
    """Change a file's content, keeping its size and modification time (as some tools do)."""
    assert len(old) == len(new)
    st = path.stat()
    path.write_text(path.read_text(encoding="utf-8").replace(old, new), encoding="utf-8")
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert path.stat().st_size == st.st_size


def _same(fast: Checker, full: Checker, text: str) -> list[str]:
    lines = fast.check(text).lines()
    assert lines == full.check(text).lines()
    return lines


def _validate(library: Path, path: Path, text: str) -> list[str]:
    path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(cli, ["validate", "--library", str(library), str(path)])
    return [line for line in result.stdout.splitlines() if line]


def test_edits_of_the_template_give_what_a_full_check_gives(library: Path, tmp_path: Path) -> None:
    _age(library)
    path = tmp_path / "open_drawer.yaml"
    text = (library / "templates" / "open_drawer.yaml").read_text(encoding="utf-8")
    fast, full = Checker(path, library), Checker(path, library, incremental=False)
    try:
        edits = [
            text,
            text.replace("half_angle: 20deg", "half_angle: 21.5deg"),
            text.replace("half_angle: 20deg", "half_angle: 20metres"),  # a unit error
            text.replace("target: object.grasp_bar", "target: object.grasp_bra"),  # unknown frame
            text.replace("applies_to: _drawer", "applies_to: _drawr"),  # unknown class
            text.replace("template: open_drawer", "template: close_drawer"),  # replaces another
            text.replace("start: approach", "start: [approach"),  # not YAML
            text.replace("effect: [open object]", "effect: [opened object]"),
            text,
        ]
        seen = set()
        for edited in edits:
            lines = _same(fast, full, edited)
            seen.add(tuple(lines))
            assert lines == _validate(library, path, edited)
        assert len(seen) == 6  # clean (a new value, the rename, the original), 5 mistakes
    finally:
        fast.close()
        full.close()


def test_a_change_of_another_library_file_is_seen_even_with_the_same_stat_times(
    library: Path, tmp_path: Path
) -> None:
    _age(library)
    path = tmp_path / "open_drawer.yaml"
    text = (library / "templates" / "open_drawer.yaml").read_text(encoding="utf-8")
    fast, full = Checker(path, library), Checker(path, library, incremental=False)
    try:
        assert _same(fast, full, text) == []
        drawer = library / "object_db" / "classes" / "_drawer.yaml"
        assert drawer.resolve() in fast._loaded  # trusted: its stat alone shows a change
        _rewrite_keeping_stat(drawer, "tasks: [open_drawer,", "tasks: [open_drawxr,")
        broken = _same(fast, full, text)
        assert any("open_drawxr" in line for line in broken), broken
        assert broken == _validate(library, path, text)
        # a new file is seen too: a template no class lists
        extra = library / "templates" / "shut_drawer.yaml"
        close = (library / "templates" / "close_drawer.yaml").read_text(encoding="utf-8")
        extra.write_text(close.replace("template: close_drawer", "template: shut_drawer"))
        more = _same(fast, full, text)
        assert any("'shut_drawer'" in line for line in more), more
        extra.unlink()
        _rewrite_keeping_stat(drawer, "tasks: [open_drawxr,", "tasks: [open_drawer,")
        assert _same(fast, full, text) == []
        # the templates not edited are checked again when the objects change
        _rewrite_keeping_stat(drawer, "  slide: {", "  slidx: {")
        frames = _same(fast, full, text)
        assert any("close_drawer.yaml" in line for line in frames), frames
        _rewrite_keeping_stat(drawer, "  slidx: {", "  slide: {")
        assert _same(fast, full, text) == []
    finally:
        fast.close()
        full.close()


def test_files_changed_just_now_are_read_again_at_every_check(
    library: Path, tmp_path: Path
) -> None:
    # another write within the file system's time resolution might not change their stat
    path = tmp_path / "open_drawer.yaml"
    text = (library / "templates" / "open_drawer.yaml").read_text(encoding="utf-8")
    drawer = (library / "object_db" / "classes" / "_drawer.yaml").resolve()
    fast = Checker(path, library)
    try:
        assert time.time_ns() - drawer.stat().st_ctime_ns < RACY_S * 1e9  # just copied
        fast.check(text)
        assert drawer not in fast._loaded
        _age(library)
        fast.check(text)
        assert drawer in fast._loaded
    finally:
        fast.close()


def test_the_schema_memo_finds_every_problem_the_plain_schema_check_finds() -> None:
    # every corpus case and bundled file, twice: the second time the memo knows their valid parts
    repo = Path(__file__).resolve().parents[2]
    files = sorted((repo / "tests" / "corpus").rglob("*.yaml"))
    files += [f for sub in LIBRARY_FOLDERS for f in yaml_files(bundled_root() / sub)]
    memo = SchemaMemo()
    compared = 0
    for _ in range(2):
        for path in files:
            doc, _problems = load_file(path, path.name)
            if doc is None:
                continue
            plain = [d.format() for d in validate_document(doc)]
            assert [d.format() for d in validate_document(doc, memo)] == plain, path
            compared += 1
    assert compared > 100
