"""``sct run --perception sim``: a task whose world state comes from odometry and anchoring
still succeeds, and the summary says how far the anchored poses were from the truth."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from sctkit.cli.main import cli


def test_pick_runs_on_the_perceived_world_and_reports_its_errors() -> None:
    """The default world state is the perceived one."""
    out = CliRunner().invoke(
        cli, ["run", "pick", "--object", "red_mug", "--format", "json"], catch_exceptions=False
    )
    assert out.exit_code == 0, out.output
    report = json.loads(out.stdout)
    assert report["results"][0]["outcome"] == "ok", report["results"]
    seen = report["perception"]
    assert seen["mode"] == "sim"
    assert seen["cycles"] >= 5 * 15  # 5 Hz over the reach and the task
    mug = seen["objects"]["red_mug"]
    # seen from the chair: within the localization's and the odometry's errors on average
    assert 0 < mug["position_mean_m"] < 0.05 and mug["samples"] == seen["cycles"]
    assert seen["anchoring_events"]["updated"] > 20


def test_the_tablet_shows_the_camera_with_the_detections() -> None:
    """Panel E's camera image appears once a perceived run has had a perception cycle."""
    from sctkit.gui.tablet import TabletServer
    from sctkit.run.perceived import PerceivedWorld
    from sctkit.run.simulation import Simulation
    from sctkit.runtime.library import RuntimeLibrary
    from sctkit.runtime.world_state import WorldState

    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    sim.perceived = PerceivedWorld(sim, seed=0)
    tablet = TabletServer(sim, port=0)
    try:
        tablet._draw_camera(sim)
        assert not tablet.camera.visible  # no cycle yet: nothing to show
        sim.perceived.step({}, sim.perceived.base())
        tablet._draw_camera(sim)
        assert tablet.camera.visible and tablet.camera.image.shape == (240, 320, 3)
    finally:
        tablet.close()
        sim.perceived.close()


def test_a_replay_runs_on_the_world_state_it_was_recorded_on(tmp_path: Path) -> None:
    """Asked for another world state than the recording's, a replay is refused before it runs
    (the same inputs on another world state make another run)."""
    rows = "t,u0,u1,u2,trigger\n0,0,0,0,0\n"
    truth = tmp_path / "truth.csv"
    truth.write_text("# template: pick\n# object: red_mug\n# perception: truth\n" + rows)
    out = CliRunner().invoke(
        cli,
        ["run", "pick", "--object", "red_mug", "--replay", str(truth), "--perception", "sim"],
        catch_exceptions=False,
    )
    assert out.exit_code == 2
    assert f"{truth}: recorded with --perception truth; replay it with" in out.stderr
    odd = tmp_path / "odd.csv"
    odd.write_text("# template: pick\n# object: red_mug\n# perception: lidar\n" + rows)
    out = CliRunner().invoke(
        cli, ["run", "pick", "--object", "red_mug", "--replay", str(odd)], catch_exceptions=False
    )
    assert out.exit_code == 2
    assert f"{odd}: recorded with an unknown perception 'lidar' (sim or truth)" in out.stderr


def test_a_machine_without_opengl_gets_one_line_not_a_traceback(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """No OpenGL for MuJoCo's offscreen renderer (Mesa's EGL not installed): sct run says what
    to install, or how to run without the camera, and exits 2 before anything runs."""
    import mujoco

    def no_gl(*args: object, **kwargs: object) -> None:
        raise RuntimeError("Attempt to call an undefined function eglGetDisplay. More text")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    out = CliRunner().invoke(cli, ["run", "pick", "--object", "red_mug"], catch_exceptions=False)
    assert out.exit_code == 2, out.output
    (line,) = out.stderr.strip().splitlines()
    assert line.startswith("sct: error: the robot's camera cannot render here")
    assert "eglGetDisplay)" in line and "--perception truth" in line
