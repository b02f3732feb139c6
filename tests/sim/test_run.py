"""``sct run``: a template end to end in MuJoCo with a simulated user, judged from physics.

``pick`` on three seeds, and the other bundled tasks once each in short chains (pour, place,
drink, the drawer); the fridge and the door have their own files, the whole kitchen on ten
seeds is ``test_kitchen.py`` (on any number, ``sct bench --only seed_sweep``). Also recording
and replay, failure reported with its reason, and bad input refused before the simulation.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli
from sctkit.dsl.library import bundled_root
from sctkit.run.person import USER_MODELS, Intent, SimulatedUser, parse_user_model
from sctkit.run.scenario import TaskSpec, run_tasks
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from tests.processes import interruptible


def _run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, ["run", *args], catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pick_succeeds_with_the_default_user(seed: int) -> None:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    z0 = world.object("red_mug").pose[2, 3]  # type: ignore[index]
    sim, results = run_tasks(
        lib, world, [TaskSpec("pick", "red_mug")], model=USER_MODELS["default"], seed=seed
    )
    (r,) = results
    assert r.success, r.reason
    assert [s for _, s in r.states] == ["approach", "align", "close_hand", "lift", "done"]
    # physics, not the state machine: the mug is in the hand, above where it stood
    assert sim.held == "red_mug"
    assert sim.scene.object_pose(sim.data, "red_mug")[2, 3] > z0 + 0.03
    assert r.path_length > 0.05 and r.effort > 0


def test_record_then_replay_reproduces_states_and_poses(tmp_path: Path) -> None:
    code, out, err = _run(
        "pick", "--object", "red_mug", "--seed", "3", "--record", str(tmp_path / "a")
    )
    assert code == 0, err
    assert "pick(red_mug)  yes" in out
    for name in ("timeseries.csv", "events.csv", "inputs.csv", "summary.json"):
        assert (tmp_path / "a" / name).is_file()
    code, _, err = _run(
        "pick",
        "--object",
        "red_mug",
        "--replay",
        str(tmp_path / "a" / "inputs.csv"),
        "--record",
        str(tmp_path / "b"),
    )
    assert code == 0, err
    events = [(tmp_path / d / "events.csv").read_text() for d in "ab"]
    assert events[0] == events[1]
    series = [
        np.genfromtxt(tmp_path / d / "timeseries.csv", delimiter=",", names=True, dtype=None)
        for d in "ab"
    ]
    assert len(series[0]) == len(series[1])
    for col in ("ee_x", "ee_y", "ee_z", "ee_qw", "xsct_z"):
        np.testing.assert_allclose(series[0][col][-1], series[1][col][-1], atol=1e-6)
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["results"][0]["success"] and not summary["interrupted"]


def test_a_user_who_gives_no_input_fails_with_the_reason() -> None:
    code, out, _ = _run("pick", "--object", "red_mug", "--user", "idle", "--timeout", "2")
    assert code == 1
    assert "pick(red_mug)  NO" in out
    assert "not started by task inference after 2 s of reaching" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["pik", "--object", "red_mug"], "pik"),
        (["pick", "--object", "blue_mug"], "blue_mug"),
        (["pour", "--object", "red_mug"], "pour"),
        (["pick"], "needs TASK --object NAME"),
        (["pick", "--object", "red_mug", "--user", "clumsy"], "unknown user model 'clumsy'"),
        (["pick", "--object", "red_mug", "--user", "default:noise=x"], "noise='x'"),
        (["pick", "--object", "red_mug", "--timeout", "-1"], "--timeout"),
        (["pick", "--object", "red_mug", "--seed", "-1"], "--seed must be a non-negative"),
        # the precondition, with the drawer shut and the mug empty: not a minute of reaching
        (
            ["close_drawer", "--object", "kitchen_drawer"],
            "close_drawer(kitchen_drawer) cannot start in this world: not open kitchen_drawer; "
            "run open_drawer before it",
        ),
        (["drink_from_mug", "--object", "red_mug"], "not filled red_mug; run pour before it"),
    ],
)
def test_bad_input_is_one_line_before_the_simulation(args: list[str], message: str) -> None:
    code, out, err = _run(*args)
    assert code == 2, out + err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_the_viewer_without_a_display_is_refused_before_the_simulation(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    code, out, err = _run("pick", "--object", "red_mug", "--viewer")
    assert code == 2, out + err
    assert "--viewer needs a display" in err and len(err.strip().splitlines()) == 1


def test_a_target_out_of_reach_from_anywhere_is_refused(tmp_path: Path) -> None:
    # the chair drives to a drawer across the room, but cannot lift the arm to a high shelf
    text = (bundled_root() / "worlds" / "kitchen.yaml").read_text()
    high = text.replace(
        "kitchen_drawer: {pose: {xyz: [0.60, 1.25, 0.62]",
        "kitchen_drawer: {pose: {xyz: [0.60, 1.25, 1.80]",
    )
    assert high != text
    world = tmp_path / "high.yaml"
    world.write_text(high)
    code, out, err = _run("open_drawer", "--object", "kitchen_drawer", "--world", str(world))
    assert code == 2, out + err
    assert "beyond the arm's reach" in err and len(err.strip().splitlines()) == 1


def test_a_replay_file_of_another_task_or_with_corrupt_rows_is_refused(tmp_path: Path) -> None:
    other = tmp_path / "other.csv"
    other.write_text("# template: pour\n# object: lab_bottle\nt,u0,u1,u2,trigger\n0,0,0,0,0\n")
    code, _, err = _run("pick", "--object", "red_mug", "--replay", str(other))
    assert code == 2 and "recorded for template 'pour'" in err
    corrupt = tmp_path / "corrupt.csv"
    corrupt.write_text("# template: pick\nt,u0,u1,u2,trigger\n0,0,0,0,0\n0.033,0,zero,0,0\n")
    code, _, err = _run("pick", "--object", "red_mug", "--replay", str(corrupt))
    assert code == 2
    assert f"{corrupt}:4:3: 'zero' in column u1 is not a number" in err


def test_the_simulated_user_is_reproducible_and_ideal_passes_intent_through() -> None:
    intents = [Intent(np.array([np.sin(k / 5), 0.5, -0.2])) for k in range(60)]
    runs = []
    for _ in range(2):
        user = SimulatedUser(USER_MODELS["default"], 3, 1 / 30, seed=11)
        runs.append([user.command(i, k / 30)[0] for k, i in enumerate(intents)])
    np.testing.assert_array_equal(np.array(runs[0]), np.array(runs[1]))
    other = SimulatedUser(USER_MODELS["default"], 3, 1 / 30, seed=12)
    assert not np.allclose(runs[0], [other.command(i, k / 30)[0] for k, i in enumerate(intents)])
    ideal = SimulatedUser(USER_MODELS["ideal"], 3, 1 / 30)
    for k, i in enumerate(intents):
        np.testing.assert_allclose(ideal.command(i, k / 30)[0], i.u)
    # the delay: nothing reaches the device before the reaction time has passed
    late = SimulatedUser(parse_user_model("ideal:reaction_delay=0.3"), 3, 1 / 30)
    out = [late.command(Intent(np.ones(3)), k / 30)[0] for k in range(12)]
    first = next(k for k, u in enumerate(out) if np.allclose(u, 1))
    assert first == 9 and all(np.allclose(u, 0) for u in out[:first])  # 9 steps = 0.3 s


@pytest.fixture(scope="module")
def idle_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short recording: an idle user reaching for half a second (the run fails)."""
    folder = tmp_path_factory.mktemp("idle")
    code, _, err = _run(
        "pick",
        "--object",
        "red_mug",
        "--user",
        "idle",
        "--timeout",
        "0.5",
        "--record",
        str(folder),
    )
    assert code == 1, err
    return folder


def test_the_recorded_time_series_is_csv_with_a_header(idle_recording: Path) -> None:
    with (idle_recording / "timeseries.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert rows and {"t", "state", "u0", "ee_x", "tau_a7", "base_yaw"} <= set(rows[0])
    assert {r["state"] for r in rows} == {"reach"}


def test_pick_then_place_puts_the_mug_back_standing(tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        "scenario: s\nworld: kitchen\ntasks:\n  - {task: pick, object: red_mug}\n"
        "  - {task: place, object: red_mug, surface: table}\n"
    )
    code, out, err = _run("--scenario", str(scenario), "--format", "json")
    assert code == 0, out + err
    results = json.loads(out)["results"]
    assert [r["task"] for r in results] == ["pick(red_mug)", "place(red_mug)"]
    assert all(r["success"] for r in results)
    assert results[1]["reason"].startswith("standing on the top of 'table'")


HEAD = "scenario: bad\nworld: kitchen\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (HEAD + "tasks: {pick: red_mug}\n", "bad.yaml:3:8: error[E-type]: expected list"),
        (
            HEAD + "tasks:\n  - {task: pick}\n",
            "bad.yaml:4:5: error[E-required]: missing key 'object'",
        ),
        (
            HEAD + "tasks:\n  - {task: pick, object: red_mug}\nplace: x\n",
            "bad.yaml:5:1: error[E-key]: unknown key 'place'",
        ),
        (
            HEAD + "tasks:\n  - {task: place, object: red_mug, shelf: table}\n",
            "bad.yaml:4:36: error[E-reference]: 'place' has no argument 'shelf'",
        ),
        (HEAD + "tasks: [\n", "error[E-yaml]"),
        ("tasks:\n  - {task: pick, object: red_mug}\n", "bad.yaml:1:1: error[E-kind]"),
        (
            HEAD + "tasks:\n  - {task: pick, object: red_mug}\n"
            "  - {task: pick, object: red_mug, task: place}\n",
            "bad.yaml:5:35: error[E-duplicate-key]: duplicate key 'task'",
        ),
        (
            HEAD + "tasks:\n  - {task: open_drawer, object: kitchen_drawer}\n"
            "  - {task: close_drawer, object: kitchen_drawer}\n"
            "  - {task: close_drawer, object: kitchen_drawer}\n",
            "bad.yaml:6:5: error[E-precondition]: close_drawer(kitchen_drawer) cannot start "
            "after the tasks before it: not open kitchen_drawer",
        ),
    ],
)
def test_a_bad_scenario_is_one_line(tmp_path: Path, text: str, message: str) -> None:
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    code, out, err = _run("--scenario", str(scenario))
    assert code == 2, out + err
    assert message in err and len(err.strip().splitlines()) == 1


def test_sct_plot_draws_the_figures_of_a_recording(idle_recording: Path) -> None:
    tmp_path = idle_recording
    result = CliRunner().invoke(cli, ["plot", str(tmp_path)], catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    for name in ("trajectory.png", "timeseries.png"):
        png = (tmp_path / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    missing = CliRunner().invoke(cli, ["plot", str(tmp_path / "none")], catch_exceptions=False)
    assert missing.exit_code == 2 and "record a run with sct run" in missing.stderr


def test_pick_then_pour_fills_the_mug_from_the_bottle() -> None:
    """Judged by the stream model of sctkit.sim.criteria: past 90°, the stream from the tip
    lands inside the mug's rim for a second or more; the mug is not knocked over."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    mug0 = world.object("red_mug").pose
    specs = [TaskSpec("pick", "lab_bottle"), TaskSpec("pour", "lab_bottle", {"target": "red_mug"})]
    sim, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=0)
    assert [r.success for r in results] == [True, True], [r.reason for r in results]
    assert results[1].reason.startswith("poured into 'red_mug'")
    assert world.holds("filled", "red_mug")  # the template's effect reached the world state
    mug = sim.scene.object_pose(sim.data, "red_mug")
    assert mug0 is not None and np.allclose(mug[:3, 3], mug0[:3, 3], atol=0.01)
    assert mug[2, 2] > 0.99  # still upright


@pytest.mark.slow
def test_the_chair_drives_to_the_drawer_and_the_user_opens_it() -> None:
    """The drawer is 1.35 m from the arm's base at the start: the user drives the chair there
    (turning it to face the drawer) and pulls the drawer out at least 15 cm."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    specs = [TaskSpec("open_drawer", "kitchen_drawer")]
    sim, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=0)
    assert [r.success for r in results] == [True], [r.reason for r in results]
    assert results[0].reason.startswith("open ")
    yaw = float(np.arctan2(sim.base_pose()[1, 0], sim.base_pose()[0, 0]))
    assert abs(yaw - np.pi / 2) < np.radians(15)  # facing the drawer (+y), as docked
    assert [e[2] for e in sim.events][:2] == ["drive", "reach"]


@pytest.mark.slow
def test_drinking_brings_the_rim_to_the_mouth() -> None:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    world.add_fact(("filled", "red_mug"))  # as a pour would have left it
    specs = [TaskSpec("pick", "red_mug"), TaskSpec("drink_from_mug", "red_mug")]
    _, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=0)
    assert [r.success for r in results] == [True, True], [r.reason for r in results]
    near = "the opening of 'red_mug' within 8.0 cm of the robot's 'mouth' for"
    assert results[1].reason.startswith(near)
    assert world.holds("drunk", "red_mug")


def test_ctrl_c_leaves_a_valid_truncated_recording(tmp_path: Path) -> None:
    import signal
    import sys
    import time

    # an idle user with a long timeout: the run is still going when Ctrl-C comes
    cmd = [
        sys.executable,
        "-m",
        "sctkit.cli.main",
        "run",
        "pick",
        "--object",
        "red_mug",
        "--user",
        "idle",
        "--timeout",
        "600",
        "--record",
        str(tmp_path),
    ]
    proc = interruptible(cmd)
    # past the imports, the scene build and the loop's compile-cache load, with room for a
    # loaded machine (8 s was too short with two simulations beside it: no rows yet)
    time.sleep(15)
    assert proc.poll() is None, "the run ended before Ctrl-C"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] is True
    with (tmp_path / "timeseries.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert rows and all(r["ee_x"] for r in rows)


def test_a_recording_folder_that_cannot_be_written_is_refused_before_the_run(
    tmp_path: Path,
) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    code, out, err = _run("pick", "--object", "red_mug", "--record", str(blocker / "run"))
    assert code == 2, out + err
    assert "cannot write there" in err and len(err.strip().splitlines()) == 1
    assert not out  # nothing ran


def test_park_brings_the_arm_back_to_its_start_posture_and_control_resumes_there() -> None:
    from sctkit.run.simulation import Simulation

    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    index = sim.loop.arm_qpos_index
    home_q, home_ee = sim.data.qpos[index].copy(), sim.ee_pose()
    moved = home_ee.copy()
    moved[:3, 3] += [-0.2, 0.15, 0.15]  # a posture a task left behind
    sim.interpolator.set_target(moved, sim.time)
    for _ in range(3000):
        sim.tick()
    assert np.abs(sim.data.qpos[index] - home_q).max() > np.radians(20)
    sim.park()
    np.testing.assert_allclose(sim.data.qpos[index], home_q, atol=np.radians(0.5))
    assert sim.events[-1][2] == "park" and sim.samples[-1].state == "park"
    for _ in range(1000):  # Cartesian control takes over where the hand is: no jump
        sim.tick()
    assert np.linalg.norm(sim.ee_pose()[:3, 3] - home_ee[:3, 3]) < 0.005


def test_a_wrong_direction_episode_ends_when_a_new_phase_restarts_the_callers_clock() -> None:
    """The simulation restarts the time it passes with every phase (drive, reach, each task);
    the person's own episodes must not outlive their 0.4 s because of it (one begun late in a
    reach once reversed the whole next task)."""
    model = dataclasses.replace(USER_MODELS["ideal"], wrong_rate=0.5, wrong_duration=0.4)
    user = SimulatedUser(model, 3, 1 / 30, seed=3)
    ideal = Intent(np.ones(3))
    longest = run = 0
    for _phase in range(4):
        for k in range(600):  # 20 s, the caller's clock from 0
            u, _ = user.command(ideal, k / 30)
            run = run + 1 if u[0] < 0 else 0
            longest = max(longest, run)
    assert longest <= 2 * round(0.4 * 30)  # at most two back to back
    assert user.wrong_episodes >= 20  # and episodes did happen


def test_the_chair_rests_while_the_user_parks_and_reaches_after_a_whole_body_task() -> None:
    """A task that ended in a whole-body state leaves the platform following the hand; the
    park and the reach for the next task put it back at rest (it turned the chair 45 degrees
    off the door's dock while the hand reached for the handle)."""
    from sctkit.run.simulation import Simulation
    from sctkit.runtime.inference import TaskInference

    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    user = SimulatedUser(USER_MODELS["ideal"], 3, 1.0 / 30, seed=0)
    for step in ("park", "reach"):
        sim.platform.enabled = True
        sim.platform.set_boundaries(x_min=0.2, r_x=0.3, y_min=-0.1, y_max=0.1)
        if step == "park":
            sim.park()
        else:  # place is started from the task list: the reach returns at once
            bindings = {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
            sim.reach("place", bindings, user=user, inference=TaskInference(lib, world))
        assert not sim.platform.enabled, step
        assert sim.platform.gains == sim._platform_defaults, step


def test_sct_plot_lays_many_tasks_out_in_rows(tmp_path: Path) -> None:
    """Seven tasks: one 3D panel each, five to a row (two rows), not one row seven panels
    wide; the states of one panel have colours of their own."""
    import matplotlib.image

    from sctkit.run.plot import PANELS_PER_ROW, _state_colours

    rows = ["t,task,state,u0,ee_x,ee_y,ee_z,residual"]
    for task in range(7):
        for k in range(40):
            state = ("approach", "grasp", "lift")[k // 14]
            t = task * 4 + k * 0.1
            rows.append(f"{t},{task},{state},0.1,{0.5 + k / 100},{task / 10},{0.8 + k / 200},0")
    (tmp_path / "timeseries.csv").write_text("\n".join(rows) + "\n")
    result = CliRunner().invoke(cli, ["plot", str(tmp_path)], catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    height, width = matplotlib.image.imread(tmp_path / "trajectory.png").shape[:2]
    assert PANELS_PER_ROW == 5
    assert width / height == pytest.approx((5 * 5.0) / (2 * 4.6), rel=0.05)
    names = [f"s{i}" for i in range(12)]
    assert len(set(_state_colours(names).values())) == 12
