"""Bad input to ``sct fitts``: one clear line, exit 2, before the simulation starts."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--interface", "emg"], "unknown interface 'emg'; interfaces: joystick, semg, hybrid"),
        (["--user", "clumsy"], "unknown user model 'clumsy'"),
        (["--user", "default:noise=lots"], "noise='lots' is not a number"),
        (["--width", "0"], "--width must be a positive number of metres, got 0"),
        (["--width", "-0.05"], "--width must be a positive number"),
        (["--width", "nan"], "--width must be a positive number"),
        (["--width", "0.2"], "as wide as the shortest distance (0.16 m)"),
        (["--goals", "0"], "--goals must be between 1 and 32, got 0"),
        (["--goals", "33"], "--goals must be between 1 and 32, got 33"),
        (["--timeout", "-1"], "--timeout must be a positive number of seconds"),
        (["--seed", "-1"], "--seed must be an integer >= 0, got -1"),
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(args: list[str], message: str) -> None:
    result = CliRunner().invoke(cli, ["fitts", *args])
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sct: error: "), result.stderr
    assert message in lines[0]
    assert result.stdout == ""


def test_an_unwritable_record_folder_is_refused_before_the_run(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder", encoding="utf-8")
    result = CliRunner().invoke(cli, ["fitts", "--record", str(blocker / "rec")])
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"sct: error: --record {blocker / 'rec'}: cannot write there")
