"""Bad sessions: a clear error or warning naming the file position, channel or direction;
never a silent bad decoder. And the session file format round-trips."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sctkit.emg.session import Session, check_signals, read_session, session_text, write_session
from sctkit.emg.signals import Person, SourceOptions, training_session
from sctkit.emg.training import TrainingError, train
from sctkit.errors import DslError


def _tiny(n: int = 400, c: int = 3, seed: int = 0) -> Session:
    rng = np.random.default_rng(seed)
    intent = np.zeros((n, 3))
    intent[n // 2 :, 0] = 0.5
    return Session(
        counts=rng.integers(-40, 40, (n, c)).astype(np.int16),
        intent=intent,
        trigger=np.zeros(n, bool),
        part=np.zeros(n, np.int8),
        channels=tuple(f"s{i + 1}_m" for i in range(c)),
        meta={"note": "tiny"},
    )


def _errors(path: Path) -> list[str]:
    with pytest.raises(DslError) as info:
        read_session(path)
    return [d.format() for d in info.value.diagnostics]


def test_round_trip(tmp_path: Path) -> None:
    s = _tiny()
    path = tmp_path / "s.csv"
    write_session(s, path)
    back = read_session(path)
    np.testing.assert_array_equal(back.counts, s.counts)
    np.testing.assert_array_equal(back.intent, s.intent)
    np.testing.assert_array_equal(back.part, s.part)
    assert back.channels == s.channels and back.meta == {"note": "tiny"}
    assert back.first_line == 9  # 7 header lines and the column header before it
    text = path.read_text(encoding="utf-8")
    assert text.startswith("# sctkit emg session\n# format: 1\n") and text == session_text(s)


def _with_cell(tmp_path: Path, row: int, col: int, value: str) -> Path:
    path = tmp_path / "bad.csv"
    write_session(_tiny(), path)
    lines = path.read_text(encoding="utf-8").splitlines()
    cells = lines[row - 1].split(",")
    cells[col] = value
    lines[row - 1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_nan_sample_names_line_column_and_channel(tmp_path: Path) -> None:
    path = _with_cell(tmp_path, 20, 2, "nan")
    (msg,) = _errors(path)
    line = path.read_text(encoding="utf-8").splitlines()[19]
    col = line.index(",nan,") + 2  # the cell in its own line, not the header's column
    assert msg.startswith(f"{path}:20:{col}: ")
    assert "error[E-value]" in msg and "NaN sample in channel 2 (s2_m)" in msg


def test_label_errors_point_at_the_cell(tmp_path: Path) -> None:
    path = _with_cell(tmp_path, 15, 5, "up")
    (msg,) = _errors(path)
    line = path.read_text(encoding="utf-8").splitlines()[14]
    assert msg.startswith(f"{path}:15:{line.index(',up,') + 2}: error[E-value]: uy is 'up'")


def test_a_byte_order_mark_is_read(tmp_path: Path) -> None:
    """Spreadsheets save "CSV UTF-8" with a byte-order mark before the first line."""
    s = _tiny()
    path = tmp_path / "bom.csv"
    path.write_bytes(b"\xef\xbb\xbf" + session_text(s).encode("utf-8"))
    back = read_session(path)
    assert back.channels == s.channels
    np.testing.assert_array_equal(back.counts, s.counts)


def test_non_integer_and_out_of_range_counts(tmp_path: Path) -> None:
    (msg,) = _errors(_with_cell(tmp_path, 30, 1, "abc"))
    assert ":30:" in msg and "not an integer ADC count in channel 1" in msg
    (msg,) = _errors(_with_cell(tmp_path, 31, 3, "5000"))
    assert ":31:" in msg and "outside the 12-bit range" in msg


def test_bad_labels_and_parts(tmp_path: Path) -> None:
    (msg,) = _errors(_with_cell(tmp_path, 15, 4, "2.5"))
    assert "ux is '2.5'; expected a number in [-1, 1]" in msg
    (msg,) = _errors(_with_cell(tmp_path, 15, 7, "yes"))
    assert "trigger is 'yes'" in msg
    (msg,) = _errors(_with_cell(tmp_path, 15, 0, "cycle9"))
    assert "error[E-enum]: unknown part 'cycle9'" in msg and "parts: rest" in msg


def test_missing_channel_column(tmp_path: Path) -> None:
    path = tmp_path / "missing.csv"
    write_session(_tiny(), path)
    lines = path.read_text(encoding="utf-8").splitlines()
    lines = lines[:7] + [",".join(x.split(",")[:3] + x.split(",")[4:]) for x in lines[7:]]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    (msg,) = _errors(path)
    assert "error[E-required]" in msg and "channels: 3" in msg and "2 channel columns" in msg


def test_missing_label_column_and_ragged_rows(tmp_path: Path) -> None:
    path = tmp_path / "nolabel.csv"
    path.write_text("# channels: 1\npart,s1,ux,uy,uz\nrest,1,0,0,0\n", encoding="utf-8")
    (msg,) = _errors(path)
    assert ":2:1: error[E-required]: column 'trigger' is missing" in msg
    path.write_text("part,s1,ux,uy,uz,trigger\nrest,1,0,0,0,0\nrest,1,0\n", encoding="utf-8")
    (msg,) = _errors(path)
    assert ":3:1: error[E-schema]: 3 cells where the header has 6" in msg


def test_wrong_rate_unreadable_and_empty_files(tmp_path: Path) -> None:
    path = tmp_path / "rate.csv"
    path.write_text("# rate_hz: 2000\npart,s1,ux,uy,uz,trigger\nrest,1,0,0,0,0\n", "utf-8")
    (msg,) = _errors(path)
    assert ":1:1: error[E-value]: rate_hz is '2000'" in msg
    (msg,) = _errors(tmp_path / "nowhere.csv")
    assert "error[E-io]" in msg
    (tmp_path / "empty.csv").write_text("# just a comment\n", "utf-8")
    (msg,) = _errors(tmp_path / "empty.csv")
    assert "error[E-empty]" in msg
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00")
    (msg,) = _errors(tmp_path / "bin.csv")
    assert "error[E-encoding]" in msg


def test_constant_channel_is_an_error_naming_it(tmp_path: Path) -> None:
    s = _tiny()
    s.counts[:, 1] = 17
    path = tmp_path / "dead.csv"
    write_session(s, path)
    with pytest.raises(DslError) as info:
        check_signals(read_session(path))
    (msg,) = [d.format() for d in info.value.diagnostics]
    assert msg.startswith(f"{path}:8:")  # the channel's column header
    assert "channel 2 (s2_m) is constant (17 in all 400 samples)" in msg


def test_clipped_channel_is_a_warning_naming_it() -> None:
    s = _tiny()
    s.counts[::10, 2] = 2047
    (w,) = check_signals(s)
    assert "warning: channel 3 (s3_m) clips at the ADC's range" in w and "10 %" in w


def test_dead_sensor_stops_training() -> None:
    s = training_session(Person.synthetic(4, 0), 0, SourceOptions(dead_channels=(2,)))
    with pytest.raises(DslError, match=r"channel 3 \(s3_biceps_brachii\) is constant"):
        train(s)


def test_direction_without_activity_names_it() -> None:
    s = training_session(Person.synthetic(4, 0), 0, SourceOptions(silent=("-z",)))
    with pytest.raises(TrainingError, match=r"cycle 2, direction -z \(downward\): no sample above"):
        train(s)


def test_missing_trigger_impulses_and_short_baseline() -> None:
    s = training_session(Person.synthetic(4, 0), 0, SourceOptions(silent=("trigger",)))
    with pytest.raises(TrainingError, match="trigger set: no impulse above the activity"):
        train(s)
    s = training_session(Person.synthetic(4, 0), 0)
    s.part[900:5000] = 6  # most of the baseline becomes "free"
    with pytest.raises(TrainingError, match="the rest baseline has 900 samples"):
        train(s)
    s.part[:] = 0
    with pytest.raises(TrainingError, match="no samples of part 'cycle2'"):
        train(s)
