"""``sct sweep``: episodes that are pure functions of their settings (the same rows at --jobs 1,
--jobs 2 and on a Ray cluster), a table that resumes, the Wilson interval, failures grouped by
reason with the command that reproduces them, and one line for every bad input."""

from __future__ import annotations

import json
import math
import os
import secrets
import shutil
import socket
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from sctkit import __version__
from sctkit.cli.main import cli
from sctkit.errors import UsageError
from sctkit.run.sweep import (
    NOT_COMPARED,
    ResultsTable,
    SweepSpec,
    failure_groups,
    parse_seeds,
    parse_sets,
    reason_shape,
    run_episode,
    wilson,
)
from tests.processes import interruptible

# six short episodes: pick of the red mug, two users, three seeds, 8 simulated s each (long
# enough to reach the mug, too short for some to finish: both outcomes are compared)
SMALL = ["pick", "--object", "red_mug", "--seeds", "0-2", "--users", "default,tremor"]
SMALL += ["--timeout", "8"]
TRUTH_JSON = ("--perception", "truth", "--format", "json")


def _sweep(*args: str, env: dict[str, str] | None = None) -> Any:
    return CliRunner().invoke(cli, ["sweep", *args], catch_exceptions=False, env=env)


def _compared(folder: Path) -> list[dict[str, Any]]:
    rows = ResultsTable(folder).rows()
    return [{k: v for k, v in r.items() if k not in NOT_COMPARED} for r in rows]


@pytest.fixture(scope="module")
def jobs1(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "jobs1"
    result = _sweep(*SMALL, "--jobs", "1", "-o", str(out), "--format", "json")
    assert result.exit_code == 0, result.output
    return out


def test_the_rows_are_the_same_on_one_process_and_on_two(jobs1: Path, tmp_path: Path) -> None:
    result = _sweep(*SMALL, "--jobs", "2", "-o", str(tmp_path / "jobs2"))
    assert result.exit_code == 0, result.output
    one, two = _compared(jobs1), _compared(tmp_path / "jobs2")
    assert len(one) == 6 and one == two
    assert {r["user"] for r in one} == {"default", "tremor"}
    assert {r["seed"] for r in one} == {0, 1, 2}
    assert all(r["outcome"] in ("ok", "failed") and r["duration_s"] > 0 for r in one)


def test_a_resumed_sweep_adds_nothing(jobs1: Path) -> None:
    parts = sorted(jobs1.glob("part-*.parquet"))
    before = _compared(jobs1)
    result = _sweep(*SMALL, "--jobs", "1", "-o", str(jobs1), "--format", "json")
    assert result.exit_code == 0, result.output
    assert "6 episodes (6 in" in result.output and "0 to run" in result.output
    assert sorted(jobs1.glob("part-*.parquet")) == parts
    assert _compared(jobs1) == before
    report = json.loads(result.stdout)
    assert report["episodes"] == 6 and sum(r["n"] for r in report["rates"]) == 6


def test_more_seeds_run_only_the_new_ones(jobs1: Path, tmp_path: Path) -> None:
    folder = tmp_path / "grown"
    shutil.copytree(jobs1, folder)
    args = [*SMALL[:3], "--seeds", "0-3", *SMALL[5:]]
    result = _sweep(*args, "--jobs", "1", "-o", str(folder))
    assert result.exit_code == 0, result.output
    assert "8 episodes (6 in" in result.output and "2 to run" in result.output
    rows = ResultsTable(folder).rows()
    assert sorted((r["user"], r["seed"]) for r in rows) == sorted(
        (u, s) for u in ("default", "tremor") for s in range(4)
    )


@pytest.fixture(scope="module")
def ray_address() -> Iterator[str]:
    """A local Ray head on two CPUs (as CI starts one), with a token of its own; stopped after."""
    import sys

    beside = Path(sys.executable).with_name("ray")  # the venv's, activated or not
    ray_bin = str(beside) if beside.is_file() else shutil.which("ray")
    assert ray_bin is not None, "ray is a test dependency (pip install -e '.[test]')"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    temp = tempfile.mkdtemp(prefix="sctray")  # short: Ray's socket paths must be
    token = secrets.token_hex(32)
    # worker_niceness 0: Ray starts workers at nice 15, starved by the suite's other worker
    env = {**os.environ, "RAY_AUTH_TOKEN": token, "RAY_worker_niceness": "0"}
    subprocess.run(
        [
            *(ray_bin, "start", "--head", "--port", str(port), "--num-cpus", "2"),
            *("--node-ip-address", "127.0.0.1", "--include-dashboard", "false"),
            *("--disable-usage-stats", "--object-store-memory", "100000000", "--temp-dir", temp),
        ],
        env=env,
        check=True,
        capture_output=True,
        timeout=180,
    )
    old = os.environ.get("RAY_AUTH_TOKEN")
    os.environ["RAY_AUTH_TOKEN"] = token
    try:
        yield f"127.0.0.1:{port}"
    finally:
        import ray

        ray.shutdown()
        subprocess.run([ray_bin, "stop", "--force"], env=env, capture_output=True, timeout=120)
        if old is None:
            os.environ.pop("RAY_AUTH_TOKEN", None)
        else:
            os.environ["RAY_AUTH_TOKEN"] = old
        shutil.rmtree(temp, ignore_errors=True)


def test_the_rows_are_the_same_on_a_ray_cluster(
    jobs1: Path, ray_address: str, tmp_path: Path
) -> None:
    result = _sweep(*SMALL, "--ray", ray_address, "-o", str(tmp_path / "ray"))
    assert result.exit_code == 0, result.output
    assert f"on Ray at {ray_address}" in result.output
    assert _compared(tmp_path / "ray") == _compared(jobs1)


def test_an_unreachable_ray_cluster_is_one_line(tmp_path: Path) -> None:
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    result = _sweep(*SMALL, "--ray", f"127.0.0.1:{port}", "-o", str(tmp_path / "x"))
    assert result.exit_code == 2
    assert f"--ray 127.0.0.1:{port}: no Ray cluster answers there" in result.output
    assert not (tmp_path / "x").exists()  # nothing written


def test_an_impossible_parameter_value_is_a_group_of_failures_with_its_seed(tmp_path: Path) -> None:
    """lift_gain 0.01 cm/s: the mug is never lifted 3 cm before the timeout; 4 cm/s, the
    template's own, lifts it. The failures group under one reason, reproduced by sct run."""
    args = ["pick", "--object", "red_mug", "--seeds", "0-1", "--timeout", "20"]
    args += ["--set", "lift_gain=4cm/s,0.01cm/s", "--jobs", "2", "-o", str(tmp_path / "s")]
    result = _sweep(*args, "--format", "json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    by_value = {r["params"]["lift_gain"]: r for r in report["rates"]}
    assert by_value["4cm/s"]["successes"] == 2 and by_value["0.01cm/s"]["successes"] == 0
    (group,) = report["failures"]
    assert group["count"] == 2 and "in state 'lift'" in group["reason"]
    assert group["seed"] == 0
    repro = group["reproduce"]
    assert repro.startswith(
        "sct run pick --object red_mug --world kitchen --user default --seed 0 "
    )
    assert "--set lift_gain=0.01cm/s" in repro and "--record" in repro
    # the command gives the row's result
    words = repro.split()[2:]
    words = words[: words.index("--record")]
    run = CliRunner().invoke(cli, ["run", *words, "--format", "json"], catch_exceptions=False)
    (row,) = json.loads(run.stdout)["results"]
    failed = next(r for r in ResultsTable(tmp_path / "s").rows() if r["outcome"] == "failed")
    assert row["reason"] == failed["reason"] and row["duration_s"] == failed["duration_s"]


def test_a_crashing_episode_is_an_error_row_and_the_sweep_goes_on() -> None:
    spec = SweepSpec(
        world="kitchen",
        tasks=(("pick", "red_mug"),),
        target="pick(red_mug)",
        users=("default",),
        seeds=(0,),
    )
    (settings,) = spec.episodes()
    broken = {**settings, "tasks": [["pick", "no_such_object"]]}
    (row,) = run_episode(broken)
    assert row["outcome"] == "error"
    assert row["reason"].startswith("UnknownObjectError: unknown object 'no_such_object'")
    assert "\n" not in row["reason"] and math.isnan(row["duration_s"])


def test_the_wilson_interval_against_a_known_value() -> None:
    # 8 of 10: (0.490, 0.943) (Wilson 1927; e.g. Newcombe 1998, table I's method 3)
    lo, hi = wilson(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-4) and hi == pytest.approx(0.9433, abs=1e-4)
    for k, n in ((0, 5), (5, 5), (37, 80)):  # and the closed form
        p, z = k / n, 1.959963984540054
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        assert wilson(k, n) == pytest.approx((centre - half, centre + half), abs=1e-9)


def test_failures_group_by_the_shape_of_their_reason() -> None:
    def row(i: int, reason: str, outcome: str = "failed") -> dict[str, Any]:
        return {
            "episode": i,
            "task_index": 0,
            "task": "open_fridge(fridge)",
            "user": "default",
            "seed": 10 + i,
            "outcome": outcome,
            "reason": reason,
        }

    rows = [
        row(0, "'fridge' open 52°, needs >= 60°"),
        row(1, "ok", "ok"),
        row(2, "'fridge' open 48.5°, needs >= 60°"),
        row(3, "timed out after 60 s"),
    ]
    groups = failure_groups(rows)
    assert [g["count"] for g in groups] == [2, 1]
    assert groups[0]["reason"] == reason_shape("'fridge' open 1°, needs >= 2°")
    assert groups[0]["reproduce"]["seed"] == 10  # the first episode of the group


def test_seeds_and_sets_parse_and_refuse() -> None:
    assert parse_seeds("0-4,9,3") == [0, 1, 2, 3, 4, 9]
    assert parse_sets(["a=1cm,2cm", "pick.b=3"]) == {"a": ["1cm", "2cm"], "pick.b": ["3"]}
    for bad in ("5-2", "x", "1-", "-3"):
        with pytest.raises(UsageError):
            parse_seeds(bad)
    for bad in (["a"], ["=1"], ["a=1", "a=2"], ["a=1,,2"]):
        with pytest.raises(UsageError):
            parse_sets(bad)


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["nope", "--object", "red_mug"], "no state machine for template 'nope'"),
        (["pick", "--object", "red_mug", "--users", "nobody"], "unknown user model 'nobody'"),
        (["pick", "--object", "red_mug", "--set", "lift=3cm/s"], "--set lift: not a parameter"),
        (["pick", "--object", "red_mug", "--set", "lift_gain=3kg"], "unit 'kg' is a mass"),
        (["pick", "--object", "red_mug", "--seeds", "5-2"], "the range 5-2 runs backwards"),
        (["pick", "--object", "red_mug", "--jobs", "0"], "--jobs must be at least 1"),
        (["pick"], "sct sweep needs TASK --object NAME"),
    ],
)
def test_bad_input_is_one_line_and_exit_2_before_anything_runs(
    args: list[str], says: str, tmp_path: Path
) -> None:
    result = _sweep(*args, "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    (line,) = result.output.strip().splitlines()
    assert line.startswith("sct: error: ") and says in line, line
    assert not (tmp_path / "out").exists()


def test_a_table_of_another_version_is_refused_and_kept(jobs1: Path, tmp_path: Path) -> None:
    folder = tmp_path / "old"
    shutil.copytree(jobs1, folder)
    meta = json.loads((folder / "sweep.json").read_text())
    (folder / "sweep.json").write_text(json.dumps({**meta, "sctkit": "0.0.1", "format": 0}))
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    result = _sweep(*SMALL, "--jobs", "1", "-o", str(folder))
    assert result.exit_code == 2
    assert "written by sctkit 0.0.1 (table format 0)" in result.output
    assert f"this is sctkit {__version__}" in result.output
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_the_plot_of_a_sweep(jobs1: Path, tmp_path: Path) -> None:
    folder = tmp_path / "plot"
    shutil.copytree(jobs1, folder)
    result = CliRunner().invoke(cli, ["plot", str(folder)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    png = (folder / "rates.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


def test_ctrl_c_stops_the_workers_and_keeps_what_was_done(tmp_path: Path) -> None:
    import signal
    import sys
    import time

    out = tmp_path / "stopped"
    args = [sys.executable, "-m", "sctkit", "sweep", "pick", "--object", "red_mug"]
    args += ["--seeds", "0-199", "--timeout", "8", "--jobs", "2", "-o", str(out)]
    proc = interruptible(args)
    deadline = time.monotonic() + 300
    while not ((out / "sweep.json").exists() and ResultsTable(out).rows()):  # a part written
        assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "interrupted; " in stderr and "keeps what was done" in stderr
    kept = ResultsTable(out).rows()
    assert 0 < len(kept) < 200
    assert f"pick(red_mug) in kitchen: {len(kept)} episodes" in stdout
    assert not list(out.glob(".*.tmp"))  # every part whole


def test_variations_move_an_instance_within_its_ranges_by_the_seed() -> None:
    """kitchen.yaml lets the mug stand 3 cm either way in x and y, turned up to 15 deg: the
    seed alone decides where, the simulation puts it there, and the bottle's draw is its own."""
    import numpy as np

    from sctkit.run.simulation import Simulation
    from sctkit.runtime.library import RuntimeLibrary
    from sctkit.runtime.world_state import WorldState

    lib = RuntimeLibrary.bundled()
    written = WorldState.from_world(lib, "kitchen").object("red_mug").pose
    assert written is not None
    seen = []
    for seed in range(12):
        pose = WorldState.from_world(lib, "kitchen", vary=seed).object("red_mug").pose
        again = WorldState.from_world(lib, "kitchen", vary=seed).object("red_mug").pose
        assert pose is not None and np.array_equal(pose, again)
        d = pose[:3, 3] - written[:3, 3]
        yaw = math.degrees(math.atan2(pose[1, 0], pose[0, 0]))
        assert abs(d[0]) <= 0.03 and abs(d[1]) <= 0.03 and d[2] == 0.0 and abs(yaw) <= 15.0
        assert np.allclose(pose[:3, 2], [0, 0, 1])  # still upright
        seen.append((round(d[0], 4), round(d[1], 4)))
    assert len(set(seen)) == 12
    world = WorldState.from_world(lib, "kitchen", vary=3)
    sim = Simulation(lib, world)
    body = sim.scene.objects["red_mug"].body_id
    varied = world.object("red_mug").pose
    assert varied is not None
    assert np.allclose(sim.data.xpos[body][:2], varied[:2, 3], atol=1e-3)
    # another instance's draw does not move with the mug's
    bottle = [
        WorldState.from_world(lib, "kitchen", vary=s).object("lab_bottle").pose for s in (3, 4)
    ]
    assert not np.allclose(bottle[0], bottle[1])


def test_a_varied_sweep_is_keyed_apart_and_reproduced_with_vary(tmp_path: Path) -> None:
    args = ["pick", "--object", "red_mug", "--seeds", "0", "--timeout", "4", "--jobs", "1"]
    plain = _sweep(*args, "-o", str(tmp_path / "v"), "--format", "json")
    varied = _sweep(*args, "--vary", "-o", str(tmp_path / "v"), "--format", "json")
    assert plain.exit_code == 0 and varied.exit_code == 0, varied.output
    assert "1 episodes (0 in" in varied.output  # not the plain one's
    rows = ResultsTable(tmp_path / "v").rows()
    assert sorted(r["vary"] for r in rows) == [False, True]
    assert "--vary" in next(g["reproduce"] for g in json.loads(varied.stdout)["failures"])


def test_vary_on_a_world_without_ranges_is_refused(tmp_path: Path) -> None:
    from sctkit.dsl.library import bundled_root

    text = (bundled_root() / "worlds" / "kitchen.yaml").read_text()
    world = tmp_path / "still.yaml"
    lines = [ln for ln in text.splitlines() if "vary:" not in ln]
    world.write_text("\n".join(lines).replace("world: kitchen", "world: still") + "\n")
    result = _sweep("pick", "--object", "red_mug", "--world", str(world), "--vary")
    assert result.exit_code == 2
    assert "--vary: world 'still' gives no instance a vary range" in result.output


def test_a_user_behind_the_tablet_gives_the_row_sct_run_gives(tmp_path: Path) -> None:
    args = ["pick", "--object", "red_mug", "--seeds", "0", "--timeout", "30"]
    result = _sweep(*args, "--users", "tablet", "--jobs", "1", "-o", str(tmp_path / "t"))
    assert result.exit_code == 0, result.output
    (row,) = ResultsTable(tmp_path / "t").rows()
    assert row["user"] == "tablet"
    run = CliRunner().invoke(
        cli,
        ["run", *args[:3], "--seed", "0", "--timeout", "30", "--user", "tablet", *TRUTH_JSON],
        catch_exceptions=False,
    )
    (ran,) = json.loads(run.stdout)["results"]
    assert (ran["outcome"], ran["reason"], ran["duration_s"]) == (
        row["outcome"],
        row["reason"],
        row["duration_s"],
    )
