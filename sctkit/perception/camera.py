"""A simulated RGB-D camera on the robot's ``camera`` site: colour, metric depth with a sensor's
noise, and the per-geom segmentation (what the rendered detector reads).

**The sensor.** The intrinsics are those of an Intel RealSense D435's depth stream, the kind
of camera mounted on wheelchair robots: a 58° vertical field of view, 4:3, rendered at
320×240 (the 640×480 stream binned 2×2: ``fx = fy = 216.5`` px). MuJoCo's ``camera`` camera
of ``robot/edan.xml`` has the same view as the robot file's frame ``camera`` (K: x the
optical axis); points are back-projected in the *optical* frame (x right, y down, z forward)
and put in the base frame through the robot file's calibration of K (the mast is rigid on
the chair), never through the simulator's ground truth.

**The depth noise** (:class:`DepthNoise`, seeded, switchable), as active stereo sensors show:

- axial noise growing with the square of the distance, ``σ(z) = σ₀ + k z²`` (σ₀ = 1 mm,
  k = 2.5 mm/m²: 3.5 mm at 1 m, 11 mm at 2 m);
- quantisation in disparity: ``d = f b / z`` rounded to 1/8 px (baseline b = 50 mm), so depth
  steps grow with ``z²`` (0.6 mm at 0.6 m, 7 mm at 2 m);
- missing pixels (NaN): outside the working range (0.2–4 m); at depth edges (a jump of more
  than 3 cm to a neighbour; each such pixel lost with probability 0.5: stereo matching fails
  where one view is occluded); on dark surfaces (colour luminance below 0.12, lost with
  probability 0.6) and on shiny ones (materials of specular 0.5 or more, lost with
  probability 0.3), the returns an IR projector does not get back.

**The robot filters itself out**, as real systems do by rendering their own model at the
measured joint angles: depth pixels on the robot's own geoms (``robot_geoms``) are removed
before anything is localized, and kept as :attr:`Frame.robot` (what the arm hides).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sctkit.errors import SctError
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = [
    "CameraUnavailable",
    "DepthNoise",
    "Frame",
    "Intrinsics",
    "RGBDCamera",
    "optical_from_k",
    "pixel_of",
    "project_base",
    "world_to_optical",
]

WIDTH, HEIGHT, FOVY_DEG = 320, 240, 58.0
"""The rendered image and the depth stream's vertical field of view (D435)."""


@dataclass(frozen=True)
class Intrinsics:
    """A pinhole camera: image size (px), focal lengths and principal point (px)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fovy(cls, width: int, height: int, fovy_deg: float) -> Intrinsics:
        """Square pixels, the principal point at the image centre (as MuJoCo renders)."""
        f = 0.5 * height / math.tan(math.radians(fovy_deg) / 2)
        return cls(width, height, f, f, (width - 1) / 2, (height - 1) / 2)

    def matrix(self) -> Array:
        """The 3×3 camera matrix K."""
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    def project(self, points: Array) -> Array:
        """Pixel coordinates ``(u, v)`` of points in the optical frame (z > 0), N×2."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        z = p[:, 2]
        return np.stack([self.fx * p[:, 0] / z + self.cx, self.fy * p[:, 1] / z + self.cy], 1)

    def back_project(self, depth: Any, rows: Any, cols: Any) -> Array:
        """The optical-frame points of pixels ``(rows, cols)`` with depths ``depth`` (N×3)."""
        z = np.asarray(depth, dtype=float)
        x = (np.asarray(cols, dtype=float) - self.cx) * z / self.fx
        y = (np.asarray(rows, dtype=float) - self.cy) * z / self.fy
        return np.stack([x, y, z], 1)


@dataclass(frozen=True)
class DepthNoise:
    """The depth sensor's error model (see the module docstring); ``enabled=False``: ideal."""

    enabled: bool = True
    sigma0: float = 0.001
    """Axial noise at zero range (m)."""
    k: float = 0.0025
    """Growth of the axial noise with the squared range (1/m)."""
    baseline: float = 0.050
    """Stereo baseline (m), for the disparity quantisation."""
    subpixel: float = 1 / 8
    """Disparity resolution (px)."""
    min_range: float = 0.2
    max_range: float = 4.0
    edge_jump: float = 0.03
    """A depth step to a neighbour larger than this (m) is an edge."""
    p_edge: float = 0.5
    dark_luminance: float = 0.12
    p_dark: float = 0.6
    shiny_specular: float = 0.5
    p_shiny: float = 0.3

    def apply(
        self,
        depth: Array,
        rgb: Array | None,
        shiny: Array | None,
        f: float,
        rng: np.random.Generator,
    ) -> Array:
        """``depth`` (m, NaN where nothing) as the sensor would give it."""
        z = np.array(depth, dtype=np.float64)
        if not self.enabled:
            return z
        valid = np.isfinite(z) & (z >= self.min_range) & (z <= self.max_range)
        z[~valid] = np.nan
        zc = np.where(valid, z, 1.0)
        z = zc + rng.normal(0.0, 1.0, z.shape) * (self.sigma0 + self.k * zc * zc)
        bf = self.baseline * f
        disparity = np.round(bf / np.maximum(z, 1e-3) / self.subpixel) * self.subpixel
        z = bf / np.maximum(disparity, self.subpixel)
        lost = ~valid
        padded = np.pad(np.where(valid, zc, np.inf), 1, mode="edge")
        jump = np.zeros(z.shape, dtype=bool)
        for dr, dc in ((0, 1), (2, 1), (1, 0), (1, 2)):
            neighbour = padded[dr : dr + z.shape[0], dc : dc + z.shape[1]]
            with np.errstate(invalid="ignore"):
                jump |= ~(np.abs(neighbour - zc) <= self.edge_jump)
        draw = rng.random(z.shape)
        lost |= jump & (draw < self.p_edge)
        if rgb is not None:
            luminance = (rgb[..., :3].astype(float) @ np.array([0.299, 0.587, 0.114])) / 255.0
            lost |= (luminance < self.dark_luminance) & (rng.random(z.shape) < self.p_dark)
        if shiny is not None:
            lost |= np.asarray(shiny, dtype=bool) & (rng.random(z.shape) < self.p_shiny)
        z[lost] = np.nan
        return z


@dataclass
class Frame:
    """One capture: colour, depth and segmentation, and where the camera was."""

    rgb: Array
    """H×W×3 uint8."""
    depth: Array
    """H×W float (m), NaN where the sensor gave nothing."""
    geom: Array
    """H×W int: the MuJoCo geom seen at each pixel, -1 for none (ground truth: for the
    rendered detector and datasets only, never for localization)."""
    intrinsics: Intrinsics
    T_base_optical: Array
    """The optical frame in the base frame (the calibration of K)."""
    time: float = 0.0
    robot: Array | None = None
    """H×W bool: pixels on the robot itself (removed from :attr:`depth`)."""
    truth_depth: Array | None = field(default=None, repr=False)
    """The depth before the noise model (m), for tests and figures."""


def optical_from_k(T_base_k: Array) -> Array:
    """The optical frame (x right, y down, z forward) of a camera frame K whose x is the
    optical axis and z up: optical z = K x, optical x = −K y, optical y = −K z."""
    turn = np.array([[0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1.0]])
    out: Array = np.asarray(T_base_k, dtype=float) @ turn
    return out


class CameraUnavailable(SctError):
    """The camera cannot render on this machine (no OpenGL for MuJoCo's offscreen renderer):
    the CLI says so in one line, exit 2."""


def _no_gl(exc: BaseException) -> str:
    backend = os.environ.get("MUJOCO_GL", "egl")
    text = str(exc).strip()
    first = text.splitlines()[0].split(". ")[0] if text else type(exc).__name__
    return (
        f"the robot's camera cannot render here (MUJOCO_GL={backend}: {first}); "
        "install Mesa's EGL (bash .ci/system-packages: libegl1 libegl-mesa0 libgl1-mesa-dri), "
        "or run on the simulator's ground truth (sct run --perception truth)"
    )


class RGBDCamera:
    """Renders MuJoCo's ``camera`` camera of a scene offscreen (``MUJOCO_GL=egl`` when unset).

    Args:
        model: The scene's ``MjModel``.
        T_base_k: The robot file's ``camera`` frame in the base frame (the calibration).
        noise: The depth error model.
        seed: Seeds the noise.
        camera: The MuJoCo camera's name.
    """

    def __init__(
        self,
        model: Any,
        T_base_k: Array,
        *,
        noise: DepthNoise | None = None,
        seed: int = 0,
        camera: str = "camera",
        width: int = WIDTH,
        height: int = HEIGHT,
        robot_geoms: Sequence[int] = (),
    ) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import mujoco

        self._mj = mujoco
        self.model = model
        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if cam < 0:
            raise ValueError(f"the robot model has no camera '{camera}'")
        self.camera = camera
        fovy = float(model.cam_fovy[cam])
        self.intrinsics = Intrinsics.from_fovy(width, height, fovy)
        self.T_base_optical = optical_from_k(T_base_k)
        self.noise = noise if noise is not None else DepthNoise()
        self.rng = np.random.default_rng(seed)
        try:
            self._renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:  # no OpenGL here: MuJoCo's and PyOpenGL's errors alike
            raise CameraUnavailable(_no_gl(exc)) from exc
        # per geom: shiny (its material's specular), for the noise model
        spec = np.zeros(model.ngeom)
        has = model.geom_matid >= 0
        spec[has] = model.mat_specular[model.geom_matid[has]]
        self._shiny_geom = spec >= self.noise.shiny_specular
        self._robot_geom = np.zeros(model.ngeom + 1, dtype=bool)
        self._robot_geom[list(robot_geoms)] = True

    def close(self) -> None:
        self._renderer.close()

    def capture(self, data: Any, *, rgb: bool = True) -> Frame:
        """Render the camera's view of ``data`` (rgb=False: a black image, ~10 ms less)."""
        r = self._renderer
        r.update_scene(data, camera=self.camera)
        colour = r.render().copy() if rgb else np.zeros((r.height, r.width, 3), np.uint8)
        r.enable_depth_rendering()
        r.update_scene(data, camera=self.camera)
        truth = r.render().astype(np.float64)
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(data, camera=self.camera)
        seg = r.render()
        r.disable_segmentation_rendering()
        geom = np.where(seg[..., 1] == int(self._mj.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
        truth[geom < 0] = np.nan  # the sky: nothing returned
        shiny = np.where(geom >= 0, self._shiny_geom[np.maximum(geom, 0)], False)
        depth = self.noise.apply(
            truth, colour if rgb else None, shiny, self.intrinsics.fy, self.rng
        )
        robot = self._robot_geom[np.where(geom >= 0, geom, -1)]
        depth[robot] = np.nan
        return Frame(
            colour,
            depth,
            geom.astype(np.int32),
            self.intrinsics,
            self.T_base_optical.copy(),
            float(data.time),
            robot,
            truth,
        )

    def points_base(self, frame: Frame, mask: Array) -> Array:
        """The base-frame points of ``frame``'s valid depth pixels within ``mask`` (N×3)."""
        rows, cols = np.nonzero(mask & np.isfinite(frame.depth))
        p = frame.intrinsics.back_project(frame.depth[rows, cols], rows, cols)
        out: Array = p @ frame.T_base_optical[:3, :3].T + frame.T_base_optical[:3, 3]
        return out


def world_to_optical(T_base_optical: Array, T_world_base: Array, points_world: Array) -> Array:
    """World points in the optical frame of a camera at ``T_base_optical`` on a chair at
    ``T_world_base``."""
    t = se3.inverse(T_world_base @ T_base_optical)
    p = np.asarray(points_world, dtype=float).reshape(-1, 3)
    out: Array = p @ t[:3, :3].T + t[:3, 3]
    return out


def project_base(frame: Frame, xyz_base: Array) -> tuple[float, float] | None:
    """Where a base-frame point falls in ``frame``'s image plane (``u, v`` in pixels, maybe
    outside the image); None behind the camera (nearer than 0.1 m along its axis)."""
    t = se3.inverse(frame.T_base_optical)
    opt = t[:3, :3] @ np.asarray(xyz_base, dtype=float) + t[:3, 3]
    if opt[2] <= 0.1:
        return None
    u, v = frame.intrinsics.project(opt[None])[0]
    return float(u), float(v)


def pixel_of(frame: Frame, T_world_base: Array, xyz: Array) -> tuple[int, int] | None:
    """The pixel ``(u, v)`` a world point falls on in ``frame`` seen from a chair at
    ``T_world_base``; None behind the camera (nearer than 0.1 m) or outside the image."""
    t = se3.inverse(T_world_base)
    uv = project_base(frame, t[:3, :3] @ np.asarray(xyz, dtype=float) + t[:3, 3])
    if uv is None:
        return None
    u, v = uv
    if not (0 <= u < frame.intrinsics.width and 0 <= v < frame.intrinsics.height):
        return None
    return int(u), int(v)
