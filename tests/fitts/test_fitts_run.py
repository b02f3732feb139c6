"""``sct fitts`` through the plant: a few goals quickly, the full 32-goal test as ``slow``."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.fitts.layout import CENTRE, fitts_layout
from sctkit.fitts.trial import DWELL, K_TRANS, FittsTrial


def _fitts(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, ["fitts", *args], catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture(scope="module")
def two_goals(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, dict[str, Any], str, Path]:
    """Two goals (D 0.16 m out and back) through the CLI with the default (hybrid) interface,
    recorded, as JSON."""
    folder = tmp_path_factory.mktemp("fitts") / "rec"
    code, out, err = _fitts(
        "--goals", "2", "--seed", "1", "--format", "json", "--record", str(folder)
    )
    return code, json.loads(out), err, folder


def test_two_goals_are_reached_through_the_plant(two_goals: Any) -> None:
    code, doc, err, _ = two_goals
    assert code == 0, err
    assert doc["goals"] == 2 and doc["completed"] == 2
    for r in doc["results"]:
        assert r["completed"] and r["distance_m"] == 0.16
        # no faster than direct control allows (k_trans along the straight line, less the
        # target's radius), and well within the timeout
        assert (0.16 - 0.03) / K_TRANS < r["mt_s"] < 10.0
        assert r["path_m"] > 0.12
    assert "goal  1/2 out  D 0.16 m" in err and "goal  2/2 back" in err
    assert "2/2 goals reached" in err


def test_json_gives_the_table_and_the_ips(two_goals: Any) -> None:
    _, doc, _, _ = two_goals
    (row,) = doc["table"]
    assert row["distance_m"] == 0.16 and row["n"] == 2 and row["failed"] == 0
    assert row["id_bits"] == pytest.approx(math.log2(0.16 / 0.06 + 1), abs=1e-4)
    mts = [r["mt_s"] for r in doc["results"]]
    assert row["mt_mean_s"] == pytest.approx(np.mean(mts), abs=2e-3)
    ip = doc["ip_bits_per_s"]
    assert ip["overall"] == pytest.approx(np.mean([row["id_bits"] / m for m in mts]), rel=1e-3)
    # both goals need the same z-motion: ranked by position, one per bin
    assert ip["low_z"] is not None and ip["high_z"] is not None
    assert doc["interface"] == "hybrid" and doc["user"] == "default" and doc["seed"] == 1
    assert doc["dwell_s"] == DWELL and doc["width_m"] == 0.06


def test_the_recording_holds_the_figure_the_json_and_the_time_series(two_goals: Any) -> None:
    _, doc, _, folder = two_goals
    png = (folder / "fitts.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    assert json.loads((folder / "fitts.json").read_text(encoding="utf-8")) == doc
    with (folder / "timeseries.csv").open(encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {r["goal"] for r in rows} == {"0", "1"}
    # the goal ends after the dwell inside the target
    last = [r for r in rows if r["goal"] == "1"]
    inside_at_end = [r["inside"] for r in last[-int(DWELL * 30) :]]
    assert set(inside_at_end) == {"1"}
    end = np.array([float(last[-1][k]) for k in ("ee_x", "ee_y", "ee_z")])
    assert np.linalg.norm(end - np.array(CENTRE)) <= 0.03
    assert not list(folder.glob(".*"))  # no temporary files left


def test_text_output_with_the_joystick() -> None:
    code, out, err = _fitts("--interface", "joystick", "--goals", "1")
    assert code == 0, err
    head, row, ip = out.splitlines()  # one ID: no regression line
    assert head.split()[:6] == ["D", "[m]", "ID", "MT", "[s]", "sd"]
    cells = row.split()
    assert cells[:2] == ["0.16", "1.87"] and cells[4:6] == ["1", "0"]
    assert cells[-2:] == ["1.87", "2.52"]  # the spec's row beside it
    # one goal: it is the high-z bin's, the low-z bin has none
    assert ip.startswith("IP overall ") and "low z - bits/s (0 of 0)" in ip
    assert "interface joystick" in err and "1/1 goals reached" in err


def test_a_goal_not_reached_fails_and_the_next_starts_where_the_layout_says() -> None:
    from sctkit.fitts.interface import Joystick
    from sctkit.run.person import USER_MODELS, SimulatedUser
    from sctkit.run.simulation import Simulation
    from sctkit.runtime.library import RuntimeLibrary
    from sctkit.runtime.world_state import WorldState

    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState(lib, name="fitts"))
    user = SimulatedUser(USER_MODELS["idle"], 3, 1 / 30)
    trial = FittsTrial(sim, user, Joystick(), timeout=0.3)
    goals = fitts_layout()[:2]
    results = trial.run(goals)
    assert [r.completed for r in results] == [False, False]
    assert "not reached within 0.3 s" in results[0].reason
    assert results[0].motion_time is None
    # after the failure the robot was brought to the first goal's target: the second goal
    # starts there
    start = np.array(results[1].path[0][1:])
    assert np.linalg.norm(start - np.array(goals[1].start)) < 0.01


@pytest.mark.slow
def test_the_full_test_with_the_default_user_reaches_all_32_goals() -> None:
    code, out, err = _fitts()
    assert code == 0, err
    assert "32/32 goals reached" in err
    lines = out.splitlines()
    assert lines[0].split()[:4] == ["D", "[m]", "ID", "MT"]
    for line, (d, id_bits, _) in zip(
        lines[1:5], ((0.16, 1.87, 0), (0.24, 2.32, 0), (0.32, 2.66, 0), (0.4, 2.94, 0)), strict=True
    ):
        cells = line.split()
        assert float(cells[0]) == d and float(cells[1]) == id_bits and cells[4] == "8"
    ip_line = next(line for line in lines if line.startswith("IP overall"))
    assert "high z" in ip_line and "low z" in ip_line and " - " not in ip_line
