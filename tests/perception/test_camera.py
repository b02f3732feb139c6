"""The simulated RGB-D camera: its geometry agrees with MuJoCo's, and the depth noise model
does what its docstring says."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from sctkit.perception.camera import DepthNoise, Intrinsics
from sctkit.runtime import se3


def test_projection_and_back_projection_invert_each_other() -> None:
    k = Intrinsics.from_fovy(320, 240, 58.0)
    assert k.fy == pytest.approx(120 / np.tan(np.radians(29)))
    rng = np.random.default_rng(0)
    p = np.column_stack([rng.uniform(-0.5, 0.5, (50, 2)), rng.uniform(0.3, 3, 50)])
    uv = k.project(p)
    back = k.back_project(p[:, 2], uv[:, 1], uv[:, 0])
    assert np.allclose(back, p, atol=1e-12)


def test_the_mug_s_pixels_back_project_onto_its_surface(kitchen: Any) -> None:
    """Noise off: every depth pixel the segmentation gives to the mug lies on its cylinder
    (radius 4 cm, 9.5 cm tall) in the base frame, through the robot file's calibration of K
    and not MuJoCo's camera pose: the two agree."""
    from dataclasses import replace

    cam = kitchen.camera
    noise = cam.noise
    cam.noise = replace(noise, enabled=False)
    try:
        frame = cam.capture(kitchen.plant.data)
    finally:
        cam.noise = noise
    mask = np.isin(frame.geom, kitchen.targets["red_mug"].geoms)
    assert mask.sum() > 200
    pts = cam.points_base(frame, mask)
    pose = kitchen.truth("red_mug")
    local = (pts - pose[:3, 3]) @ pose[:3, :3]
    radial = np.hypot(local[:, 0], local[:, 1])
    on_side = local[:, 2] < 0.094  # the top rim's pixels are on the cap
    assert np.all(np.abs(radial[on_side] - 0.04) < 1.5e-3), np.abs(radial[on_side] - 0.04).max()
    assert np.all((local[:, 2] > -1e-3) & (local[:, 2] < 0.096))
    # and the robot's own pixels are filtered out of the depth
    assert frame.robot is not None and frame.robot.any()
    assert np.all(np.isnan(frame.depth[frame.robot]))


def test_depth_noise_grows_with_range_and_is_quantised() -> None:
    noise = DepthNoise(edge_jump=10.0)  # a flat wall: no edges
    k = Intrinsics.from_fovy(320, 240, 58.0)
    spread = []
    for z in (0.6, 1.2, 2.4):
        wall = np.full((120, 160), z)
        out = noise.apply(wall, None, None, k.fy, np.random.default_rng(1))
        assert np.isfinite(out).all()
        spread.append(float(np.std(out)))
        expected = noise.sigma0 + noise.k * z * z
        assert spread[-1] == pytest.approx(expected, rel=0.35)
        # depths come from whole steps of 1/8 px of disparity
        disparity = noise.baseline * k.fy / out
        steps = disparity / noise.subpixel
        assert np.allclose(steps, np.round(steps), atol=1e-6)
    assert spread[0] < spread[1] < spread[2]


def test_pixels_are_lost_at_edges_dark_and_shiny_surfaces_and_out_of_range() -> None:
    noise = DepthNoise()
    k = Intrinsics.from_fovy(320, 240, 58.0)
    depth = np.full((100, 100), 1.0)
    depth[:, 50:] = 2.0  # an edge down the middle
    depth[0, 0] = 0.1  # too near
    depth[0, 1] = 9.0  # too far
    rgb = np.full((100, 100, 3), 200, np.uint8)
    rgb[80:, :] = 5  # a dark band
    shiny = np.zeros((100, 100), bool)
    shiny[:10, 10:40] = True
    out = noise.apply(depth, rgb, shiny, k.fy, np.random.default_rng(2))
    assert np.isnan(out[0, 0]) and np.isnan(out[0, 1])
    lost = np.isnan(out)
    assert 0.3 < lost[20:70, 49:51].mean() < 0.7  # p_edge 0.5 on the edge's two columns
    assert lost[20:70, 10:40].mean() == 0  # flat, bright, matte: nothing lost
    assert 0.45 < lost[80:, 10:40].mean() < 0.75  # dark: p 0.6
    assert 0.15 < lost[1:10, 10:40].mean() < 0.45  # shiny: p 0.3
    # seeded, and switchable
    again = noise.apply(depth, rgb, shiny, k.fy, np.random.default_rng(2))
    assert np.array_equal(np.isnan(again), lost) and np.allclose(again[~lost], out[~lost])
    ideal = DepthNoise(enabled=False).apply(depth, rgb, shiny, k.fy, np.random.default_rng(2))
    assert np.array_equal(ideal, depth)


def test_optical_frame_looks_along_k_x() -> None:
    from sctkit.perception.camera import optical_from_k

    k = se3.make([0.1, -0.2, 1.35], [np.cos(np.radians(17.5)), 0, np.sin(np.radians(17.5)), 0])
    opt = optical_from_k(k)
    assert np.allclose(opt[:3, 2], k[:3, 0])  # forward
    assert np.allclose(opt[:3, 0], -k[:3, 1])  # right
    assert np.allclose(opt[:3, 1], -k[:3, 2])  # down
