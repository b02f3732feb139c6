"""``sct scene``: the MJCF of a world compiles again; bad worlds are refused before any step."""

from __future__ import annotations

from pathlib import Path

import mujoco
from click.testing import CliRunner

from sctkit.cli.main import cli


def test_scene_writes_mjcf_that_compiles(tmp_path: Path) -> None:
    out = tmp_path / "kitchen.xml"
    result = CliRunner().invoke(cli, ["scene", "-o", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.stderr
    model = mujoco.MjModel.from_xml_path(str(out))
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "kitchen_drawer/slide") >= 0


def test_objects_inside_each_other_are_one_clear_line(tmp_path: Path) -> None:
    world = tmp_path / "clash.yaml"
    world.write_text(
        "world: clash\ninstances:\n  table: {pose: {xyz: [0.8, 0, 0]}}\n"
        "  red_mug: {pose: {xyz: [0.8, 0, 0.3]}}\n  edan_hand: {}\n"
    )
    result = CliRunner().invoke(cli, ["scene", "--world", str(world)], catch_exceptions=False)
    assert result.exit_code == 2
    assert "red_mug and table" in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
