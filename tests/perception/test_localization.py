"""Detection and localization on rendered kitchen views: boxes fit the masks, the error model
does what it says, poses come out within the bounds the noise allows, and nothing the camera
gives makes the pipeline raise."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from sctkit.perception.detection import Detection, DetectorErrors, RenderedDetector
from sctkit.perception.localization import model_cloud


def test_without_errors_every_box_is_its_mask_s(kitchen: Any) -> None:
    frame = kitchen.camera.capture(kitchen.plant.data)
    exact = RenderedDetector(kitchen.detector.targets, errors=DetectorErrors(enabled=False))
    found = exact.detect(frame)
    assert {d.truth for d in found} == {"red_mug", "lab_bottle"}  # what the chair faces
    for d in found:
        rows, cols = np.nonzero(np.isin(frame.geom, kitchen.targets[d.truth].geoms))
        assert d.box == (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1)
        assert d.category == d.truth  # each instance is of its own database object here


def test_misses_grow_with_occlusion_and_confusion_stays_among_similar(kitchen: Any) -> None:
    frame = kitchen.camera.capture(kitchen.plant.data)
    errors = DetectorErrors(p_confuse=0.3, fp_rate=0.0)
    det = RenderedDetector(
        kitchen.detector.targets, errors=errors, similar=kitchen.detector.similar, seed=3
    )
    full = np.isin(frame.geom, kitchen.targets["red_mug"].geoms).sum()

    def rate(visible: float) -> float:
        det.expected_pixels = {"red_mug": full / visible}
        hits = [d for _ in range(400) for d in det.detect(frame) if d.truth == "red_mug"]
        assert all(d.category in ("red_mug", "lab_bottle") for d in hits)
        return len(hits) / 400

    seen, half, little = rate(1.0), rate(0.5), rate(0.1)
    assert seen > half > 0.5 and little == 0.0  # under min_visible: never
    confused = [d for _ in range(200) for d in det.detect(frame) if d.truth == "lab_bottle"]
    share = np.mean([d.category == "red_mug" for d in confused])
    assert 0.15 < share < 0.45  # p_confuse 0.3, only with the similar category


def test_false_positives_are_marked_as_such(kitchen: Any) -> None:
    frame = kitchen.camera.capture(kitchen.plant.data)
    det = RenderedDetector(kitchen.detector.targets, errors=DetectorErrors(fp_rate=2.0), seed=4)
    ghosts = [d for _ in range(50) for d in det.detect(frame) if d.truth is None]
    assert 50 < len(ghosts) < 160 and all(d.score <= 0.6 for d in ghosts)
    # localizing a ghost never raises: it gives a pose or says why not
    for d in ghosts[:20]:
        loc = kitchen.localizer.localize(frame, d)
        assert loc.pose is not None or loc.why_not


def test_median_errors_over_random_views_stay_within_the_noise_bound(kitchen: Any) -> None:
    """At 0.6-1.4 m the depth noise is 2-6 mm a pixel and the 4 mm voxels and 1.2 cm ICP
    gate average it down: a median position error under 1.5 cm for objects (ICP over the
    whole seen surface) and under 3 cm for handles (a dozen points on a 12 mm bar), tilt
    and handle angles under 3 degrees. The note and docs/perception.md give 200 views."""
    from sctkit.perception.accuracy import measure

    for acc in measure(kitchen, 12, seed=5):
        s = acc.stats()
        assert acc.found == 12, acc
        bound = 1.5 if acc.part == "object" else 3.0
        assert s["median_cm"] < bound, (acc.instance, s)
        assert s["median_deg"] < 3.0, (acc.instance, s)


@pytest.mark.parametrize(
    "what",
    ["outside", "nan_depth", "empty_depth", "tiny_box", "no_geometry"],
)
def test_bad_camera_input_is_reported_not_raised(kitchen: Any, what: str) -> None:
    frame = kitchen.camera.capture(kitchen.plant.data)
    d = Detection("red_mug", (120.0, 100.0, 150.0, 130.0), 0.9)
    if what == "outside":
        d = replace(d, box=(400.0, 300.0, 480.0, 360.0))
    elif what == "nan_depth":
        frame.depth[:] = np.nan
    elif what == "empty_depth":
        frame.depth = np.full((0, 0), np.nan)
    elif what == "tiny_box":
        d = replace(d, box=(10.0, 10.0, 10.5, 10.5))
    else:
        d = replace(d, category="no_such_object")
    loc = kitchen.localizer.localize(frame, d)
    assert loc.pose is None and loc.why_not, loc


def test_the_tablet_s_camera_panel_draws_the_boxes(kitchen: Any) -> None:
    from sctkit.perception.pipeline import annotated

    cycle = kitchen.cycle()
    img = annotated(cycle)
    assert img.shape == cycle.frame.rgb.shape and img.dtype == np.uint8
    assert cycle.detections
    for d in cycle.detections:
        u0, v0 = (round(float(c)) for c in d.box[:2])
        assert tuple(img[v0, u0 + 1]) in {(40, 220, 40), (250, 170, 20)}
    assert not np.array_equal(img, cycle.frame.rgb)  # a copy, drawn on


def test_an_object_in_the_hand_is_registered_from_where_the_hand_holds_it(kitchen: Any) -> None:
    """With a prior (the hand's belief, 2 cm and 5 degrees off), ICP in 6D pulls the pose back
    onto the points: no support plane, no resting prior."""
    from sctkit.runtime import se3

    frame = kitchen.camera.capture(kitchen.plant.data)
    exact = RenderedDetector(kitchen.detector.targets, errors=DetectorErrors(enabled=False))
    (mug,) = [d for d in exact.detect(frame) if d.truth == "red_mug"]
    truth = kitchen.truth("red_mug")
    off = truth @ se3.make([0.02, -0.01, 0.005], [np.cos(0.044), 0.0, 0.0, np.sin(0.044)])
    loc = kitchen.localizer.localize(frame, mug, prior=off)
    assert loc.in_hand and loc.pose is not None
    before = np.linalg.norm(off[:3, 3] - truth[:3, 3])
    after = np.linalg.norm(loc.pose[:3, 3] - truth[:3, 3])
    assert after < 0.5 * before and after < 0.012, (before, after)


@pytest.mark.parametrize(
    "geometry",
    [
        {"type": "cylinder", "radius": 0.04, "height": 0.1},
        {"type": "box", "size": [0.3, 0.2, 0.1]},
        {"type": "sphere", "radius": 0.05},
    ],
)
def test_model_clouds_lie_on_the_surface_the_scene_builds(geometry: dict) -> None:
    """Every point is on the primitive standing on the origin (as sctkit.sim.scene builds it),
    and the points cover it: the extremes reach its bounds."""
    pts = model_cloud(geometry, n=2000)
    assert pts is not None and len(pts) > 1500
    kind = geometry["type"]
    if kind == "cylinder":
        r, h = geometry["radius"], geometry["height"]
        rho = np.hypot(pts[:, 0], pts[:, 1])
        on_side = np.isclose(rho, r, atol=1e-9)
        on_cap = np.isclose(pts[:, 2], 0.0) | np.isclose(pts[:, 2], h)
        assert np.all(on_side | (on_cap & (rho <= r + 1e-9)))
        assert on_side.any() and on_cap.any()
    elif kind == "box":
        half = np.array(geometry["size"]) / 2
        centred = pts - [0.0, 0.0, half[2]]
        on_face = np.isclose(np.abs(centred), half, atol=1e-9).any(axis=1)
        assert np.all(on_face) and np.all(np.abs(centred) <= half + 1e-9)
    else:
        r = geometry["radius"]
        assert np.allclose(np.linalg.norm(pts - [0.0, 0.0, r], axis=1), r)
    assert pts[:, 2].min() < 0.01 * pts[:, 2].max() + 1e-3  # down to the base


def test_a_mesh_has_no_model_to_register() -> None:
    assert model_cloud({"type": "mesh", "file": "vase.obj"}) is None


def _cylinder_scene(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A noisy table top and the seen half of a mug standing on it (base frame, m)."""
    rng = np.random.default_rng(seed)
    top = np.c_[
        rng.uniform(0.6, 1.2, 3000), rng.uniform(-0.3, 0.3, 3000), rng.normal(0.75, 0.002, 3000)
    ]
    a = rng.uniform(np.pi / 2, 3 * np.pi / 2, 600)  # the side facing the camera at -x
    mug = np.c_[0.9 + 0.04 * np.cos(a), -0.1 + 0.04 * np.sin(a), rng.uniform(0.75, 0.85, 600)]
    return top, mug + rng.normal(0.0, 0.001, mug.shape)


def test_icp_recovers_a_known_motion_as_open3d_does() -> None:
    """Our ICP moves a displaced copy of the seen points back onto the model, and lands where
    Open3D's point-to-point ICP lands from the same start."""
    import open3d as o3d
    from scipy.spatial import cKDTree

    from sctkit.perception.localization import icp
    from sctkit.runtime import se3

    model = model_cloud({"type": "box", "size": [0.3, 0.2, 0.1]}, n=3000)
    assert model is not None
    seen = model[model[:, 0] < 0.1][::3]  # the part towards the camera
    truth = se3.make([0.006, -0.004, 0.002], se3.matrix_to_quat(se3.rpy_matrix(0.0, 0.0, 0.05)))
    source = seen @ truth[:3, :3].T + truth[:3, 3]  # displaced; ICP must undo it
    ours = icp(source, cKDTree(model), 0.02, np.eye(4), iterations=60)
    back = se3.inverse(truth)
    assert np.abs(ours.transformation[:3, 3] - back[:3, 3]).max() < 1e-3
    assert ours.fitness > 0.99 and ours.inlier_rmse < 1e-3
    reg = o3d.pipelines.registration
    theirs = reg.registration_icp(
        o3d.geometry.PointCloud(o3d.utility.Vector3dVector(source)),
        o3d.geometry.PointCloud(o3d.utility.Vector3dVector(model)),
        0.02,
        np.eye(4),
        reg.TransformationEstimationPointToPoint(),
        reg.ICPConvergenceCriteria(max_iteration=60),
    )
    assert np.abs(np.asarray(theirs.transformation) - ours.transformation).max() < 1e-4
    assert abs(theirs.fitness - ours.fitness) < 1e-3


def test_the_ransac_plane_is_the_table_as_open3d_finds_it() -> None:
    import open3d as o3d

    from sctkit.perception.localization import plane_ransac

    top, mug = _cylinder_scene()
    pts = np.r_[top, mug]
    plane, inliers = plane_ransac(pts, 0.006)
    assert np.isclose(np.linalg.norm(plane[:3]), 1.0)
    assert abs(plane[2]) > np.cos(np.radians(1.0)) and abs(-plane[3] / plane[2] - 0.75) < 1e-3
    assert len(inliers) > 0.95 * len(top)
    assert np.all(pts[inliers, 2] < 0.75 + 0.007)  # the mug's foot at most, never its side
    o3d.utility.random.seed(0)  # Open3D samples from its own generator: unseeded, runs differ
    theirs, their_inliers = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts)).segment_plane(
        0.006, 3, 200
    )
    theirs = np.asarray(theirs) * np.sign(theirs[2]) * np.sign(plane[2])
    assert np.degrees(np.arccos(min(1.0, abs(theirs[:3] @ plane[:3])))) < 1.0
    # ours is at least as well supported: Open3D's 200 samples keep a plane up to 70 points
    # poorer on some generator seeds, never one more than a handful richer
    assert len(their_inliers) - len(inliers) < 0.02 * len(top)
    same = plane_ransac(pts, 0.006)  # the same points, the same bits
    assert np.array_equal(same[0], plane) and np.array_equal(same[1], inliers)
    assert plane_ransac(pts[:2], 0.006)[1].size == 0  # too few points: no plane, no raise


def test_a_cycle_gives_the_same_bits_in_another_process() -> None:
    """A seed's run repeats itself: three perception cycles of the kitchen, in three
    processes, give identical poses and fits (Open3D's own ICP and RANSAC did not)."""
    import subprocess
    import sys

    script = (
        "import hashlib, numpy as np\n"
        "from sctkit.runtime.library import RuntimeLibrary\n"
        "from sctkit.runtime.world_state import WorldState\n"
        "from sctkit.sim.plant import Plant\n"
        "from sctkit.perception.pipeline import ScenePerception\n"
        "lib = RuntimeLibrary.bundled()\n"
        "p = ScenePerception(Plant(lib, WorldState.from_world(lib, 'kitchen')), seed=0)\n"
        "h = hashlib.md5()\n"
        "for _ in range(3):\n"
        "    for loc in p.cycle().localizations:\n"
        "        h.update(repr((loc.fitness, loc.rmse)).encode())\n"
        "        h.update(b'' if loc.pose is None else loc.pose.tobytes())\n"
        "print(h.hexdigest())\n"
    )
    env = {**__import__("os").environ, "OPENBLAS_NUM_THREADS": "1"}
    runs = {
        subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True
        ).stdout
        for _ in range(3)
    }
    assert len(runs) == 1, runs
