"""``sct perceive dataset``: what it writes, a real COCO reader (pycocotools) reads back; the
draws are seeded and put the model back; bad input is one line and exit 2."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO

from sctkit.cli.main import cli
from sctkit.perception.dataset import ANNOTATIONS, SyntheticScenes, write_dataset
from sctkit.perception.detection import targets_of_scene
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim.scene import build_scene

IMAGES = 6

# pycocotools' RLE decoder (2.0.11) builds arrays through an __array__ without numpy 2's copy
# keyword; the warning is theirs, on reading only (our encoding raises none)
pytestmark = pytest.mark.filterwarnings(
    "ignore:__array__ implementation doesn't accept a copy keyword:DeprecationWarning"
)


@pytest.fixture(scope="module")
def kitchen() -> tuple[Any, Any]:
    lib = RuntimeLibrary.bundled()
    return lib, WorldState.from_world(lib, "kitchen")


@pytest.fixture(scope="module")
def written(kitchen: tuple[Any, Any], tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small dataset written by the library function, with seed 0."""
    lib, world = kitchen
    out = tmp_path_factory.mktemp("function") / "kitchen"
    done: list[int] = []
    summary = write_dataset(out, lib, world, images=IMAGES, seed=0, progress=done.append)
    assert done == list(range(1, IMAGES + 1))
    assert summary.images == IMAGES and sum(summary.annotations.values()) > IMAGES
    return out


def sct(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, ["perceive", "dataset", *args], catch_exceptions=False)
    return result.exit_code, result.stdout, result.stderr


def tight_box(mask: np.ndarray) -> list[int]:
    rows, cols = np.nonzero(mask)
    return [
        int(cols.min()),
        int(rows.min()),
        int(cols.max() - cols.min() + 1),
        int(rows.max() - rows.min() + 1),
    ]


def test_masks_boxes_and_areas_read_back(written: Path) -> None:
    coco = COCO(str(written / ANNOTATIONS))
    assert len(coco.getImgIds()) == IMAGES
    for image in coco.loadImgs(coco.getImgIds()):
        with Image.open(written / image["file_name"]) as png:
            assert png.size == (image["width"], image["height"]) and png.mode == "RGB"
    annotations = coco.loadAnns(coco.getAnnIds())
    assert annotations and len({a["id"] for a in annotations}) == len(annotations)
    for a in annotations:
        image = coco.loadImgs(a["image_id"])[0]
        mask = coco.annToMask(a)
        assert mask.shape == (image["height"], image["width"])
        assert isinstance(a["segmentation"]["counts"], str) and a["iscrowd"] == 0
        assert tight_box(mask) == a["bbox"]
        assert mask_utils.toBbox(a["segmentation"]).tolist() == a["bbox"]
        assert int(mask.sum()) == a["area"] >= 30


def test_categories_are_the_kitchens_detectable_objects(
    written: Path, kitchen: tuple[Any, Any]
) -> None:
    lib, world = kitchen
    targets, _ = targets_of_scene(build_scene(lib, world), lib)
    document = json.loads((written / ANNOTATIONS).read_text(encoding="utf-8"))
    categories = {c["name"]: c for c in document["categories"]}
    assert set(categories) == {t.category for t in targets}
    assert {"red_mug", "lab_bottle", "fridge", "kitchen_drawer", "room_door"} <= set(categories)
    assert all(categories[t.category]["supercategory"] == t.cls for t in targets)
    assert sorted(c["id"] for c in categories.values()) == list(range(1, len(categories) + 1))
    used = {a["category_id"] for a in document["annotations"]}
    assert len(used) >= 3  # six images of random views show more than one kind of thing
    info = document["info"]
    assert info["seed"] == 0 and info["world"] == "kitchen"
    assert info["camera"]["width"] == 320 and info["camera"]["fx"] == pytest.approx(216.5, 0.01)


def test_the_cli_writes_the_same_dataset_for_the_same_seed(written: Path, tmp_path: Path) -> None:
    out = tmp_path / "cli"
    code, stdout, stderr = sct(str(out), "--images", str(IMAGES), "--seed", "0")
    assert code == 0, stderr
    assert stdout.startswith(f"wrote {IMAGES} images, ") and stdout.count("\n") == 1
    assert "red_mug" in stdout and " s\n" in stdout
    ours = json.loads((out / ANNOTATIONS).read_text(encoding="utf-8"))
    theirs = json.loads((written / ANNOTATIONS).read_text(encoding="utf-8"))
    assert ours["annotations"] == theirs["annotations"] and ours["images"] == theirs["images"]
    for image in ours["images"]:
        name = image["file_name"]
        assert (out / name).read_bytes() == (written / name).read_bytes()
    assert [p.name for p in tmp_path.iterdir()] == ["cli"]  # no temporary folder left


def test_seeds_draw_different_scenes_and_objects_stay_on_the_table(
    kitchen: tuple[Any, Any],
) -> None:
    lib, world = kitchen
    scene = build_scene(lib, world)
    top = 0.75  # the kitchen table's height (worlds/kitchen.yaml)
    table_x, table_y = (0.70, 1.50), (-0.60, 0.60)
    radius = {"red_mug": 0.04, "lab_bottle": 0.035}
    draws = []
    with SyntheticScenes(scene, lib, world) as scenes:
        for seed in (0, 1, 2):
            scenes.sample(np.random.default_rng([seed, 0]))
            poses = scenes.object_poses()
            draws.append((poses, scenes.data.qpos[:7].copy()))
            for name, q in poses.items():
                assert q[2] == pytest.approx(top)
                r = radius[name]
                assert table_x[0] + r <= q[0] <= table_x[1] - r
                assert table_y[0] + r <= q[1] <= table_y[1] - r
                z_axis = se3.quat_to_matrix(q[3:])[:, 2]
                assert z_axis == pytest.approx([0, 0, 1], abs=1e-9)  # upright
            gap = np.linalg.norm(poses["red_mug"][:2] - poses["lab_bottle"][:2])
            assert gap >= radius["red_mug"] + radius["lab_bottle"]
    for a, b in itertools.pairwise(draws):
        assert not np.allclose(a[0]["red_mug"], b[0]["red_mug"])
        assert not np.allclose(a[1], b[1])  # the chair too


def test_the_model_is_put_back(kitchen: tuple[Any, Any]) -> None:
    lib, world = kitchen
    scene = build_scene(lib, world)
    m = scene.model
    names = ("geom_rgba", "light_diffuse", "light_ambient", "light_dir")
    before = {n: getattr(m, n).copy() for n in names}
    headlight = (m.vis.headlight.ambient.copy(), m.vis.headlight.diffuse.copy())
    scenes = SyntheticScenes(scene, lib, world)
    qpos = scenes.data.qpos.copy()
    scenes.sample(np.random.default_rng(7))
    for n in names:  # the draw did change them, so the check below can fail
        assert not np.array_equal(getattr(m, n), before[n]), n
    assert not np.array_equal(scenes.data.qpos, qpos)
    scenes.close()
    for n in names:
        np.testing.assert_array_equal(getattr(m, n), before[n])
    np.testing.assert_array_equal(m.vis.headlight.ambient, headlight[0])
    np.testing.assert_array_equal(m.vis.headlight.diffuse, headlight[1])
    np.testing.assert_array_equal(scenes.data.qpos, qpos)


def test_force_replaces_a_folder_and_a_failed_write_leaves_none(
    kitchen: tuple[Any, Any], tmp_path: Path
) -> None:
    out = tmp_path / "data"
    out.mkdir()
    (out / "old.txt").write_text("keep me unless --force", encoding="utf-8")
    code, _, _ = sct(str(out), "--images", "2", "--force")
    assert code == 0 and not (out / "old.txt").exists() and (out / ANNOTATIONS).is_file()
    assert len(list((out / "images").iterdir())) == 2

    def interrupted(done: int) -> None:
        if done == 2:
            raise KeyboardInterrupt

    lib, world = kitchen
    fresh = tmp_path / "fresh"
    with pytest.raises(KeyboardInterrupt):
        write_dataset(fresh, lib, world, images=4, progress=interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_dataset(out, lib, world, images=4, force=True, progress=interrupted)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]
    assert len(list((out / "images").iterdir())) == 2  # the old dataset, whole


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--images", "0"], "--images 0: expected 1 to 100000"),
        (["--images", "100001"], "--images 100001: expected 1 to 100000"),
        (["--world", "attic"], "--world attic: unknown world 'attic'"),
        (["--seed", "-1"], "--seed must be a non-negative integer, got -1"),
        (["--world", "kitchen"], "a folder that is not empty; use --force"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    out = tmp_path / "out"
    if "kitchen" in args:
        out.mkdir()
        (out / "mine.txt").write_text("x", encoding="utf-8")
    code, stdout, stderr = sct(str(out), "--images", "2", *args)
    assert code == 2 and stdout == ""
    assert stderr.startswith("sct: error: ") and message in stderr and stderr.count("\n") == 1
    assert "Traceback" not in stderr
    assert sorted(p.name for p in tmp_path.rglob("*")) == (
        ["mine.txt", "out"] if "kitchen" in args else []
    )


def test_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "a.json"
    out.write_text("{}", encoding="utf-8")
    code, _, stderr = sct(str(out), "--images", "2")
    assert code == 2 and stderr.count("\n") == 1 and "not a folder" in stderr
    assert out.read_text(encoding="utf-8") == "{}"
