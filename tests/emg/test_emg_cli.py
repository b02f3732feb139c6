"""``sct emg synth|train|eval`` as users run them: outputs, JSON, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.emg.session import write_session
from sctkit.emg.signals import Person, free_session
from sctkit.emg.source import trained


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, ["emg", *args], catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def test_synth_train_eval(tmp_path: Path) -> None:
    session, decoder = tmp_path / "train.csv", tmp_path / "decoder.npz"
    code, _, err = run("synth", str(session), "--person", "1", "--channels", "6")
    assert code == 0 and "training session of person 1, 6 channels, 101.0 s" in err
    code, out, _ = run("train", str(session), "-o", str(decoder), "--format", "json")
    assert code == 0, out
    report = json.loads(out)
    assert report["gp"]["approximation"] == "subset of data"
    assert report["samples"]["+z"] == 6000 and report["warnings"] == []
    held_out = report["held_out_cycle1"]
    assert min(held_out["r2"].values()) >= 0.8
    assert held_out["false_activation_rate"] <= 0.01
    assert report["trigger_set"]["recall"] == 1.0
    free = tmp_path / "free.csv"
    code, _, _ = run("synth", str(free), "--kind", "free", "--person", "1", "--seed", "4",
                     "--channels", "6", "--duration", "20")  # fmt: skip
    assert code == 0
    code, out, _ = run("eval", str(decoder), str(free))
    assert code == 0
    assert "R²" in out and "direction accuracy" in out and "false activations at rest" in out


def test_train_text_report_and_eval_json(tmp_path: Path) -> None:
    """The in-process decoder of person 0, saved; the text report of a short session."""
    dec = tmp_path / "d.npz"
    trained(8, 0).decoder.save(dec)
    s = free_session(Person.synthetic(8, 0), seed=21, duration=15.0)
    path = tmp_path / "free.csv"
    write_session(s, path)
    code, out, _ = run("eval", str(dec), str(path), "--format", "json")
    assert code == 0
    e = json.loads(out)
    assert set(e["r2"]) == {"x", "y", "z"} and e["samples"] == len(s) - 150
    assert 0.0 <= e["false_activation_rate"] <= 0.01


def test_errors_exit_2_with_one_line(tmp_path: Path) -> None:
    code, _, err = run("train", str(tmp_path / "missing.csv"))
    assert code == 2 and "error[E-io]: cannot read the session" in err
    bad = tmp_path / "bad.csv"
    bad.write_text("part,s1,ux,uy,uz,trigger\nrest,nan,0,0,0,0\n", encoding="utf-8")
    code, _, err = run("train", str(bad))
    assert code == 2
    assert err.strip() == (
        f"{bad}:2:6: error[E-value]: a NaN sample in channel 1 (s1): 'nan'; the sensor dropped "
        "out here; cut the recording or repair the sample"
    )
    code, _, err = run("eval", str(tmp_path / "none.npz"), str(bad))
    assert code == 2 and "no such decoder file" in err
    notdec = tmp_path / "x.npz"
    notdec.write_bytes(b"junk")
    code, _, err = run("eval", str(notdec), str(bad))
    assert code == 2 and "not a decoder file" in err
    code, _, err = run("synth", str(tmp_path / "s.csv"), "--channels", "9")
    assert code == 2 and "--channels 9: 1 to 8 sensors" in err
    code, _, err = run("synth", str(tmp_path / "s.csv"), "--person", "-1")
    assert code == 2 and err.strip() == "sct: error: --person -1: seeds are integers >= 0"
    code, _, err = run("synth", str(tmp_path / "s.csv"), "--seed", "-3")
    assert code == 2 and "--seed -3: seeds are integers >= 0" in err
    code, _, err = run("synth", str(tmp_path / "nodir" / "s.csv"))
    assert code == 2 and "cannot write" in err


def test_eval_refuses_other_channels(tmp_path: Path) -> None:
    dec = tmp_path / "d.npz"
    trained(8, 0).decoder.save(dec)
    path = tmp_path / "four.csv"
    write_session(free_session(Person.synthetic(4, 0), seed=1, duration=2.0), path)
    code, _, err = run("eval", str(dec), str(path))
    assert code == 2 and "do not match the decoder's" in err
    assert "(missing s4_extensor_indicis, s5_flexor_digitorum" in err


def test_eval_refuses_a_session_shorter_than_a_window(tmp_path: Path) -> None:
    dec = tmp_path / "d.npz"
    trained(8, 0).decoder.save(dec)
    s = free_session(Person.synthetic(8, 0), seed=1, duration=2.0)
    s.counts, s.intent, s.trigger, s.part = (
        s.counts[:90],
        s.intent[:90],
        s.trigger[:90],
        s.part[:90],
    )
    path = tmp_path / "short.csv"
    write_session(s, path)
    code, out, err = run("eval", str(dec), str(path))
    assert code == 2 and out == ""
    assert err.strip() == (
        f"sct: error: {path}: 90 samples; evaluating needs more than one feature window "
        "(150 samples at 1 kHz)"
    )


def test_short_baseline_is_a_usage_error(tmp_path: Path) -> None:
    path = tmp_path / "short.csv"
    path.write_text(
        "part,s1,s2,ux,uy,uz,trigger\n" + "rest,1,2,0,0,0,0\nrest,2,1,0,0,0,0\n" * 10, "utf-8"
    )
    code, _, err = run("train", str(path))
    assert code == 2 and "the rest baseline has 20 samples" in err


def test_the_cli_loads_scipy_and_scikit_learn_only_for_emg_commands() -> None:
    code = (
        "import sys; from sctkit.cli.main import cli; "
        "bad = [m for m in ('scipy', 'sklearn', 'sctkit.emg') if m in sys.modules]; "
        "sys.exit(1 if bad else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
