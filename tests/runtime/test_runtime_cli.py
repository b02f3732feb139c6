"""``sct tasks``, ``sct step`` and ``sct bench`` as users run them, and bad input files."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.runtime.input_file import InputFileError, read_input_file


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def test_tasks_offers_pick_near_the_mug_and_says_why_not_the_rest() -> None:
    code, out, _ = run("tasks", "--ee", "0.7,-0.05,0.8", "--format", "json")
    assert code == 0
    data = json.loads(out)
    assert data["autostart"] == "pick(red_mug, table, edan_hand)"
    by_task = {t["task"]: t for t in data["tasks"]}
    assert by_task["pick(red_mug, table, edan_hand)"]["offered"]
    place = by_task["place(red_mug, table, edan_hand)"]
    assert not place["offered"] and "not grasped red_mug edan_hand" in place["why_not"]
    code, text, _ = run("tasks")
    assert code == 0 and "not offered" in text and "most likely first" in text


@pytest.mark.parametrize("ee", ["1,2", "a,b,c", "nan,0,0"])
def test_tasks_rejects_a_bad_ee(ee: str) -> None:
    code, _, err = run("tasks", "--ee", ee)
    assert code == 2 and "--ee" in err and "Traceback" not in err


def test_step_runs_an_input_file(tmp_path: Path) -> None:
    path = tmp_path / "in.csv"
    rows = ["t,u0,u1,u2,trigger,hand,sensor.tof"]
    rows += [f"{(i + 1) / 30:.4f},1,0,0,0,," for i in range(30)]
    path.write_text("\n".join(rows) + "\n")
    out = tmp_path / "out.csv"
    code, _, err = run("step", "pick", "--object", "red_mug", "--input", str(path), "-o", str(out))
    assert code == 0 and "30 steps" in err
    lines = out.read_text().splitlines()
    assert lines[0].startswith("t,state,entered,x,y,z")
    xs = [float(line.split(",")[3]) for line in lines[1:]]
    assert xs[-1] > xs[0]  # u0 pushes along base x


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("t,u0,u1\n0.1,1,0\n", "missing u2"),
        ("t,u0,u1,u2,speed\n0.1,1,0,0,3\n", "unknown column 'speed'"),
        ("t,u0,u1,u2\n0.2,1,0,0\n0.1,1,0,0\n", "does not increase"),
        ("t,u0,u1,u2\n0.1,nan,0,0\n", "must be finite"),
        ("t,u0,u1,u2\n0.1,x,0,0\n", "not a number"),
        ("t,u0,u1,u2\n0.1,1,0\n", "3 values for 4 columns"),
        ("t,u0,u1,u2,hand\n0.1,1,0,0,shut\n", "hand 'shut'"),
        ("t,u0,u1,u2,trigger\n0.1,1,0,0,2\n", "trigger is '2'; it is 0 or 1"),
        ("t,u0,u1,u2\n0.1,0,5,0\n", "u1 is 5; a user command is within [-1, 1]"),
        ("t,u0,u1,u2,force_x\n0.1,0,0,0,1e308\n", "force_x is 1e308; values must be finite"),
        ("t,u0,u1,u2\n1e308,0,0,0\n", "t is 1e308; values must be finite"),
        ("", "empty"),
    ],
)
def test_bad_input_files_are_one_clear_line(tmp_path: Path, text: str, words: str) -> None:
    path = tmp_path / "in.csv"
    path.write_text(text)
    with pytest.raises(InputFileError, match=re.escape(words)):
        read_input_file(path, 3)
    code, _, err = run("step", "pick", "--object", "red_mug", "--input", str(path))
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("column", "words"),
    [
        ("sensor.lidar", "the robot has no sensor 'lidar'; sensor columns: sensor.ee_force"),
        ("joint.object", "no articulated object is bound as 'object'; joint columns: none"),
    ],
)
def test_step_refuses_a_sensor_or_joint_the_task_does_not_have(
    tmp_path: Path, column: str, words: str
) -> None:
    path = tmp_path / "in.csv"
    path.write_text(f"t,u0,u1,u2,{column}\n0.1,0,0,0,0.5\n")
    code, _, err = run("step", "pick", "--object", "red_mug", "--input", str(path))
    assert code == 2, err
    (line,) = err.strip().splitlines()
    assert line.startswith(f"sct: error: {path}:1:5: {words}"), line


def test_step_reads_a_file_with_a_byte_order_mark(tmp_path: Path) -> None:
    path = tmp_path / "in.csv"
    path.write_bytes("\ufefft,u0,u1,u2\n0.1,0,0,0\n".encode())
    code, _, err = run("step", "pick", "--object", "red_mug", "--input", str(path))
    assert code == 0 and "1 steps" in err, err


def test_step_unknown_pair_and_object(tmp_path: Path) -> None:
    path = tmp_path / "in.csv"
    path.write_text("t,u0,u1,u2\n0.1,0,0,0\n")
    code, _, err = run("step", "pick", "--object", "fridge", "--input", str(path))
    assert code == 2 and "open_fridge/fridge" in err
    code, _, err = run("step", "pick", "--object", "blue_cup", "--input", str(path))
    assert code == 2 and "blue_cup" in err


def test_bench_prints_the_budgets_as_json() -> None:
    code, out, _ = run("bench", "--only", "inference_cycle")
    data = json.loads(out)
    assert code == 0 and data["inference_cycle"]["objects"] == 50
    assert {"median_ms", "budget_ms", "ok"} <= set(data["inference_cycle"])


def test_bench_offers_every_benchmark_by_name() -> None:
    from sctkit.bench import BENCHMARKS
    from sctkit.cli.main import cli

    only = next(p for p in cli.commands["bench"].params if p.name == "only")
    assert tuple(only.type.choices) == BENCHMARKS  # type: ignore[attr-defined]


def test_the_seed_sweep_counts_each_task_and_says_why_one_failed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The sweep's tally and its failures (seed, task, reason), on run_tasks stood in for by
    one that fails place(lab_bottle) on seed 1: the plumbing, not the physics (a real sweep
    takes about 12 minutes; the kitchen's own tests run the physics)."""
    from types import SimpleNamespace

    from sctkit import bench
    from sctkit.run import scenario as sim_run
    from sctkit.run.simulation import TaskResult
    from sctkit.runtime.library import RuntimeLibrary

    def fake_run_tasks(
        lib: object, world: object, specs: list[Any], *, model: object, seed: int
    ) -> tuple[SimpleNamespace, list[TaskResult]]:
        results = []
        for s in specs:
            task = f"{s.template}({s.object})"
            ok = not (seed == 1 and task == "place(lab_bottle)")
            outcome = "ok" if ok else "failed"
            results.append(TaskResult(task, s.template, {}, outcome, "ok" if ok else "fell over"))
        return SimpleNamespace(time=10.0, wall=2.0), results

    monkeypatch.setattr(sim_run, "run_tasks", fake_run_tasks)
    out = bench.seed_sweep(
        RuntimeLibrary.bundled(), bench.Target("kitchen", "pick", "red_mug", "table"), seeds=3
    )
    assert out["failures"] == [{"seed": 1, "task": "place(lab_bottle)", "reason": "fell over"}]
    assert out["successes"]["place(lab_bottle)"] == 2
    assert all(n == 3 for task, n in out["successes"].items() if task != "place(lab_bottle)")
    assert out["real_time_factor"] == 5.0 and not out["ok"]  # 2 of 3 is below 90 %
