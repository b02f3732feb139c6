"""``sct perceive``'s session: the kitchen's movable objects, removed from the world state,
are found, anchored under their names and placed within the localization's errors, while the
chair turns and its pose comes from odometry."""

from __future__ import annotations

from pathlib import Path

from sctkit.runtime.library import RuntimeLibrary


def test_the_kitchen_s_mug_and_bottle_are_found_and_anchored(
    lib: RuntimeLibrary, tmp_path: Path
) -> None:
    from sctkit.perception.session import annotate, perceive

    result = perceive(lib, "kitchen", seed=0, seconds=3.0, turn_deg=30.0)
    rows = {r.name: r for r in result.rows}
    assert set(rows) == {"red_mug", "lab_bottle"}, rows
    for row in rows.values():
        assert row.truth == row.name and row.position_error < 0.02, row
    assert result.counts.get("created") == 2 and result.counts.get("updated", 0) >= 5
    assert 0 < result.odometry_error < 0.01  # it drifts, a little, on the spot
    png = tmp_path / "view.png"
    annotate(result, png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_in_view_is_the_camera_s_frustum(kitchen: object) -> None:
    """Anchors age only in view: a point ahead of the camera is, one behind it or off to the
    side is not."""
    import numpy as np

    from sctkit.perception.camera import pixel_of

    frame = kitchen.camera.capture(kitchen.plant.data)  # type: ignore[attr-defined]
    base = kitchen.plant.base_pose()  # type: ignore[attr-defined]
    mug = base @ kitchen.truth("red_mug")  # type: ignore[attr-defined]
    assert pixel_of(frame, base, mug[:3, 3]) is not None
    assert pixel_of(frame, base, base[:3, 3] - 2.0 * base[:3, 0]) is None  # behind the chair
    assert pixel_of(frame, base, mug[:3, 3] + np.array([0.0, 3.0, 0.0])) is None  # far left


def test_sct_perceive_prints_the_table_and_writes_the_view(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from sctkit.cli.main import cli

    out = CliRunner().invoke(cli, ["perceive", "--record", str(tmp_path)], catch_exceptions=False)
    assert out.exit_code == 0, out.output
    lines = out.stdout.splitlines()
    assert lines[0].split() == ["object", "category", "error", "cm", "angle", "deg", "events"]
    assert {ln.split()[0] for ln in lines[1:3]} == {"red_mug", "lab_bottle"}
    assert "anchoring events: created 2" in out.stdout
    assert (tmp_path / "view.png").read_bytes()[:4] == b"\x89PNG"
    bad = CliRunner().invoke(cli, ["perceive", "--world", "nowhere"], catch_exceptions=False)
    assert bad.exit_code == 2 and bad.stderr.strip().startswith("sct: error: --world nowhere")
    for args, said in (
        (["--seed", "-1"], "--seed must be a non-negative integer, got -1"),
        (["--seconds", "nan"], "--seconds must be a finite number, got nan"),
        (["--turn", "nan"], "--turn must be a finite number, got nan"),
    ):
        bad = CliRunner().invoke(cli, ["perceive", *args], catch_exceptions=False)
        assert bad.exit_code == 2 and bad.stderr.strip() == f"sct: error: {said}", bad.stderr


def test_what_the_last_view_could_not_do_is_said(lib: RuntimeLibrary) -> None:
    """Facing the table, the fixtures' handles behind and beside the chair are not detected,
    and a detection with no pose is named with the localizer's reason."""
    from dataclasses import replace

    from sctkit.perception.localization import Localization
    from sctkit.perception.session import perceive, shortfalls

    result = perceive(lib, "kitchen", seed=0, seconds=0.2, turn_deg=0.0)
    lines = shortfalls(result)
    missed = {ln.split()[0] for ln in lines if "not detected" in ln}
    assert missed == {"fridge", "kitchen_drawer", "room_door"}, lines
    assert result.last is not None and result.last.detections
    lost = Localization(result.last.detections[0], None, why_not="too few points (12)")
    result.last = replace(result.last, localizations=[*result.last.localizations, lost])
    assert any(ln.endswith("not localized: too few points (12)") for ln in shortfalls(result))
    assert shortfalls(replace(result, last=None)) == ["no cycle ran"]
