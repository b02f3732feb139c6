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
