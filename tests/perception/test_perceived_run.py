"""``sct run --perception sim``: a task whose world state comes from odometry and anchoring
still succeeds, and the summary says how far the anchored poses were from the truth."""

from __future__ import annotations

import json

from click.testing import CliRunner

from sctkit.cli.main import cli


def test_pick_runs_on_the_perceived_world_and_reports_its_errors() -> None:
    out = CliRunner().invoke(
        cli,
        ["run", "pick", "--object", "red_mug", "--perception", "sim", "--format", "json"],
        catch_exceptions=False,
    )
    assert out.exit_code == 0, out.output
    report = json.loads(out.stdout)
    assert report["results"][0]["outcome"] == "ok", report["results"]
    seen = report["perception"]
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
