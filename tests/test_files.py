"""Writing the user's files (``sctkit/files.py``): modes kept or from the umask, regular files
only, inside the folder, all or nothing; and the commands that write with ``-o``."""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.files import OutputError, write_all, write_atomic


@pytest.fixture
def umask() -> Iterator[None]:
    old = os.umask(0o002)
    yield
    os.umask(old)


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_a_new_file_gets_the_umask_and_an_existing_one_keeps_its_mode(
    tmp_path: Path, umask: None
) -> None:
    new = write_atomic(tmp_path / "new.txt", "a")
    assert _mode(new) == 0o664  # 0666 less the umask 002, as open() gives it
    old = tmp_path / "old.txt"
    old.write_text("x")
    old.chmod(0o640)
    write_atomic(old, "y")
    assert old.read_text() == "y" and _mode(old) == 0o640
    written = write_all({"a/b.json": "{}", "c.txt": "c"}, tmp_path / "out")
    assert sorted(_mode(p) for p in written) == [0o664, 0o664]


def test_a_fifo_or_a_device_is_never_replaced(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="not a regular file"):
        write_atomic(fifo, "x")
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    with pytest.raises(OutputError, match="not a regular file"):
        write_atomic(Path("/dev/null"), "x", Path("/dev"))
    with pytest.raises(OutputError, match="a folder"):
        write_atomic(tmp_path, "x", tmp_path.parent)


def test_a_symlink_out_of_the_folder_is_refused(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    inside = tmp_path / "inside"
    inside.mkdir()
    (inside / "link").symlink_to(outside / "victim.txt")
    with pytest.raises(OutputError, match="leads outside"):
        write_atomic(inside / "link", "x")
    assert not (outside / "victim.txt").exists()


def test_a_set_is_written_all_or_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    files = {"keep.txt": "new", "x" * 300 + ".json": "{}"}
    with pytest.raises(OutputError, match="longer than 255 bytes"):
        write_all(files, out)
    assert (out / "keep.txt").read_text() == "old"
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]  # no temporary file left


def _sct(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def test_pddl_to_dev_stdout_or_a_fifo_is_one_line_and_exit_2(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    # /dev/stdout is a link into /proc: a terminal, a pipe, or a file elsewhere
    for target, why in (("/dev/stdout", "(not a regular file|leads outside)"), (fifo, "not a")):
        code, _, err = _sct("pddl", "-o", str(target))
        assert code == 2, err
        (line,) = err.strip().splitlines()
        assert re.search(f"^sct: error: {target}: {why}", line), line
    assert stat.S_ISFIFO(fifo.lstat().st_mode)


def test_compile_into_a_symlinked_subfolder_writes_nothing(tmp_path: Path) -> None:
    outside = tmp_path / "outside"
    outside.mkdir()
    build = tmp_path / "build"
    build.mkdir()
    (build / "fsm").symlink_to(outside, target_is_directory=True)
    code, _, err = _sct("compile", "-o", str(build))
    assert code == 2, err
    assert "leads outside" in err and "Traceback" not in err
    assert not (build / "domain.pddl").exists()
    assert list(outside.iterdir()) == []
