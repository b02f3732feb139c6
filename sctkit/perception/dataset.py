"""Synthetic training data for a detector: randomised renderings of a world, as a COCO dataset.

The spec fine-tunes RetinaNet on synthetic images rendered from the object database's 3D
models (§2.4.2); :func:`write_dataset` gives that path. It renders the robot's ``camera`` (the
simulated RGB-D camera's intrinsics, :mod:`~sctkit.perception.camera`) on the world's MuJoCo
scene, varied per image by a seeded draw (:class:`Randomisation`):

- **objects**: each free instance standing on a box (a world fact ``on OBJ SUPPORT``) moves
  to a random spot of the support's top, kept inside it by its radius, at a random yaw,
  upright; spots closer than the two radii (plus a clearance) to another object are drawn again;
- **the chair** (so the camera) faces a random detectable thing from a random side, at a
  horizontal range and heading error within bounds; poses where the robot would stand in
  something, or from which that thing covers too few pixels, are drawn again;
- **lighting**: the model lights' diffuse and ambient intensity and their direction (within a
  cone about straight down), and the headlight's intensity;
- **colour**: every non-robot geom's RGB (objects, furniture, floor), jittered about its own.

The model is put back as it was after every image (colours, lights; the data's ``qpos``).

**The format** (https://cocodataset.org/#format-data): ``images/000001.png`` (RGB) and
``annotations.json`` with ``info`` (generator, world, seed, camera intrinsics, randomisation),
``images``, ``categories`` (the database objects the world shows, ``supercategory`` their class)
and ``annotations``: one per target covering at least ``min_pixels`` pixels, its mask as COCO
RLE (``counts`` a string), ``bbox`` the mask's tight ``[x, y, w, h]``, ``area`` its pixel
count, ``iscrowd`` 0. The targets are :func:`~sctkit.perception.detection.targets_of_scene`'s:
free objects whole, articulated objects by their handle. Ids start at 1.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

import sctkit.sim  # noqa: F401  (sets MUJOCO_GL before mujoco loads)
from sctkit import __version__
from sctkit.errors import UsageError
from sctkit.files import OutputError, write_atomic
from sctkit.perception.camera import HEIGHT, WIDTH, Intrinsics
from sctkit.perception.detection import Target, targets_of_scene
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = [
    "DatasetError",
    "DatasetSummary",
    "Randomisation",
    "SyntheticScenes",
    "annotate",
    "check_output_folder",
    "write_dataset",
]

MAX_IMAGES = 100_000
"""The most images one dataset holds (ids and file names stay six digits)."""
ANNOTATIONS = "annotations.json"
IMAGES = "images"


class DatasetError(UsageError):
    """A dataset that cannot be made as asked (one line, exit 2)."""


@dataclass(frozen=True)
class Randomisation:
    """What varies from image to image, and by how much (see the module docstring)."""

    distance: tuple[float, float] = (0.6, 1.6)
    """Horizontal range from the chair's origin to the thing it faces (m)."""
    heading: float = math.radians(25)
    """The chair's heading off that thing, at most (rad)."""
    diffuse: tuple[float, float] = (0.2, 0.7)
    """The model lights' diffuse intensity (grey)."""
    ambient: tuple[float, float] = (0.0, 0.15)
    """The model lights' ambient intensity (grey)."""
    light_cone: float = math.radians(45)
    """The lights' direction lies within this angle of straight down (rad)."""
    headlight: tuple[float, float] = (0.4, 1.0)
    """Factor on the headlight's ambient and diffuse intensity."""
    colour: float = 0.1
    """Each RGB channel of a non-robot geom moves by up to this much (clipped to [0, 1])."""
    clearance: float = 0.01
    """The least gap between two objects on a support (m)."""
    min_pixels: int = 30
    """A target is annotated when it covers at least this many pixels."""
    attempts: int = 60
    """Chair poses drawn for one image before giving up."""


class DatasetSummary(NamedTuple):
    """What :func:`write_dataset` wrote."""

    folder: Path
    images: int
    annotations: Mapping[str, int]
    """Category -> annotations of it."""
    seconds: float


@dataclass(frozen=True)
class _Placement:
    """A free instance that stands on a support: where it may go."""

    instance: str
    qpos_adr: int
    radius: float
    support: str
    T_world_top: Array
    """The support's top centre, z up."""
    half: tuple[float, float]
    """Half the top's extent along the support's x and y (m)."""


def _radius(geometry: Mapping[str, Any]) -> float | None:
    """The footprint's radius of a database geometry (None: one without a footprint)."""
    kind = geometry.get("type")
    if kind in ("cylinder", "sphere"):
        return float(geometry["radius"])
    if kind == "box":
        return float(math.hypot(*geometry["size"][:2])) / 2
    return None


def _yaw_quat(yaw: float) -> Array:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


class SyntheticScenes:
    """One world's scene, randomised and rendered image by image.

    Use as a context manager: on leaving, the model's colours and lights and the data's
    ``qpos`` are as they were, and the renderer is closed.

    Args:
        scene: The world's :class:`~sctkit.sim.scene.Scene`.
        lib: The runtime library (the database objects' classes and geometry).
        world: The world state (its ``on`` facts say what stands where).
        data: The ``MjData`` to pose (default: the scene's keyframe ``home``).
    """

    def __init__(
        self,
        scene: Any,
        lib: Any,
        world: Any,
        *,
        randomisation: Randomisation | None = None,
        data: Any | None = None,
        width: int = WIDTH,
        height: int = HEIGHT,
    ) -> None:
        import mujoco

        from sctkit.sim.scene import ROBOT_BASE_BODY

        self._mj = mujoco
        self.scene, self.lib = scene, lib
        self.model = m = scene.model
        self.data = data if data is not None else scene.make_data("home")
        self.randomisation = randomisation if randomisation is not None else Randomisation()
        self.targets: list[Target] = targets_of_scene(scene, lib)[0]
        cam = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, "camera")
        if cam < 0:
            raise DatasetError("the robot model has no camera 'camera'")
        self._cam = cam
        self.fovy_deg = float(m.cam_fovy[cam])
        self.intrinsics = Intrinsics.from_fovy(width, height, self.fovy_deg)
        base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ROBOT_BASE_BODY)
        root = int(m.body_rootid[base])
        self._robot_geom = m.body_rootid[m.geom_bodyid] == root
        self._chair_qpos = int(m.jnt_qposadr[m.body_jntadr[base]])
        self._owner = np.full(m.ngeom, -1, dtype=np.int64)
        for i, t in enumerate(self.targets):
            self._owner[list(t.geoms)] = i
        self._placements = self._supports(world)
        self._saved = {
            "geom_rgba": m.geom_rgba.copy(),
            "light_diffuse": m.light_diffuse.copy(),
            "light_ambient": m.light_ambient.copy(),
            "light_dir": m.light_dir.copy(),
        }
        self._headlight = (m.vis.headlight.ambient.copy(), m.vis.headlight.diffuse.copy())
        self._qpos = self.data.qpos.copy()
        self._renderer = mujoco.Renderer(m, height, width)

    def __enter__(self) -> SyntheticScenes:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Put the model and data back and close the renderer."""
        self.restore()
        self._renderer.close()

    def restore(self) -> None:
        """The model's colours and lights and the data's ``qpos`` as they were."""
        m = self.model
        for name, value in self._saved.items():
            getattr(m, name)[:] = value
        m.vis.headlight.ambient[:] = self._headlight[0]
        m.vis.headlight.diffuse[:] = self._headlight[1]
        self.data.qpos[:] = self._qpos
        self._mj.mj_forward(m, self.data)

    def _supports(self, world: Any) -> list[_Placement]:
        """The free instances standing on a box, and that box's top."""
        out = []
        for fact in sorted(world.facts):
            if fact[0] != "on" or len(fact) != 3:
                continue
            inst, support = fact[1], fact[2]
            so = self.scene.objects.get(inst)
            if so is None or so.kind != "free" or so.qpos_adr is None:
                continue
            top = (self.lib.objects[world.object(support).object].get("geometry")) or {}
            radius = _radius(self.lib.objects[so.object].get("geometry") or {})
            pose = world.object(support).pose
            if top.get("type") != "box" or radius is None or pose is None:
                continue
            sx, sy, sz = (float(v) for v in top["size"])
            half = (sx / 2 - radius, sy / 2 - radius)
            if min(half) <= 0:
                continue
            t_top = np.asarray(pose, float) @ se3.make([0.0, 0.0, sz])
            out.append(_Placement(inst, so.qpos_adr, radius, support, t_top, half))
        return out

    # --- one draw -----------------------------------------------------------------------

    def _place_objects(self, rng: np.random.Generator) -> None:
        r = self.randomisation
        placed: list[tuple[Array, float]] = []
        qpos = self.data.qpos
        for p in self._placements:
            for _ in range(200):
                uv = rng.uniform(-1.0, 1.0, 2) * np.asarray(p.half)
                at = p.T_world_top @ np.array([uv[0], uv[1], 0.0, 1.0])
                if all(
                    np.linalg.norm(at[:2] - xy) >= p.radius + rad + r.clearance
                    for xy, rad in placed
                ):
                    break
            else:
                raise DatasetError(
                    f"no room for '{p.instance}' on '{p.support}' clear of the other objects"
                )
            placed.append((at[:2], p.radius))
            rot = p.T_world_top[:3, :3] @ se3.quat_to_matrix(
                _yaw_quat(float(rng.uniform(-math.pi, math.pi)))
            )
            qpos[p.qpos_adr : p.qpos_adr + 3] = at[:3]
            qpos[p.qpos_adr + 3 : p.qpos_adr + 7] = se3.matrix_to_quat(rot)

    def _light(self, rng: np.random.Generator) -> None:
        r, m = self.randomisation, self.model
        for k in range(m.nlight):
            m.light_diffuse[k] = rng.uniform(*r.diffuse)
            m.light_ambient[k] = rng.uniform(*r.ambient)
            tilt, turn = rng.uniform(0.0, r.light_cone), rng.uniform(-math.pi, math.pi)
            m.light_dir[k] = [
                math.sin(tilt) * math.cos(turn),
                math.sin(tilt) * math.sin(turn),
                -math.cos(tilt),
            ]
        scale = rng.uniform(*r.headlight)
        m.vis.headlight.ambient[:] = np.clip(self._headlight[0] * scale, 0.0, 1.0)
        m.vis.headlight.diffuse[:] = np.clip(self._headlight[1] * scale, 0.0, 1.0)

    def _colour(self, rng: np.random.Generator) -> None:
        m, jitter = self.model, self.randomisation.colour
        geoms = np.flatnonzero(~self._robot_geom)
        rgb = self._saved["geom_rgba"][geoms, :3]
        m.geom_rgba[geoms, :3] = np.clip(rgb + rng.uniform(-jitter, jitter, rgb.shape), 0, 1)

    def _colliding(self) -> bool:
        """Whether the robot stands in something other than the floor."""
        d = self.data
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            robot1, robot2 = self._robot_geom[g1], self._robot_geom[g2]
            other = g2 if robot1 else g1
            if robot1 != robot2 and self.model.geom_bodyid[other] != 0 and c.dist < 0:
                return True
        return False

    def _in_view(self, point: Array) -> bool:
        """Whether a world point projects into the image, in front of the camera."""
        d = self.data
        r = d.cam_xmat[self._cam].reshape(3, 3)
        p = r.T @ (point - d.cam_xpos[self._cam])  # MuJoCo's camera: -z forward, y up
        if p[2] >= -0.05:
            return False
        u, v = self.intrinsics.project(np.array([p[0], -p[1], -p[2]]))[0]
        return bool(0 <= u < self.intrinsics.width and 0 <= v < self.intrinsics.height)

    def _pose_chair(self, rng: np.random.Generator) -> int:
        """Face a random target; the index of the one faced (it covers enough pixels)."""
        r, m, d = self.randomisation, self.model, self.data
        a = self._chair_qpos
        z = float(self._qpos[a + 2])
        for _ in range(r.attempts):
            i = int(rng.integers(len(self.targets)))
            self._mj.mj_forward(m, d)
            centre = d.geom_xpos[list(self.targets[i].geoms)].mean(axis=0)
            side = rng.uniform(-math.pi, math.pi)
            reach = rng.uniform(*r.distance)
            heading = side + math.pi + rng.uniform(-r.heading, r.heading)
            d.qpos[a : a + 3] = [
                centre[0] + reach * math.cos(side),
                centre[1] + reach * math.sin(side),
                z,
            ]
            d.qpos[a + 3 : a + 7] = _yaw_quat(heading)
            self._mj.mj_forward(m, d)
            if self._colliding() or not self._in_view(centre):
                continue
            seen = np.count_nonzero(self._owner_image(self._segmentation()) == i)
            if seen >= r.min_pixels:
                return i
        raise DatasetError(
            f"no chair pose in {r.attempts} draws shows a target of at least "
            f"{r.min_pixels} px; is the world's furniture in the open?"
        )

    def _segmentation(self) -> Array:
        """The geom seen at each pixel, -1 for none."""
        rr = self._renderer
        rr.enable_segmentation_rendering()
        try:
            rr.update_scene(self.data, camera=self._cam)
            seg = rr.render()
        finally:
            rr.disable_segmentation_rendering()
        return np.where(seg[..., 1] == int(self._mj.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)

    def _owner_image(self, geom: Array) -> Array:
        """The target (index into :attr:`targets`) seen at each pixel, -1 for none."""
        return np.where(geom >= 0, self._owner[np.maximum(geom, 0)], -1)

    def sample(self, rng: np.random.Generator) -> tuple[Array, Array]:
        """Randomise the scene (from its original state) and render it: the RGB image
        (H×W×3 uint8) and the target seen at each pixel (H×W, index into :attr:`targets`,
        -1 for none). The scene stays randomised until :meth:`restore`."""
        self.restore()
        self._place_objects(rng)
        self._pose_chair(rng)
        self._light(rng)
        self._colour(rng)
        self._mj.mj_forward(self.model, self.data)
        rr = self._renderer
        rr.update_scene(self.data, camera=self._cam)
        rgb = rr.render().copy()
        return rgb, self._owner_image(self._segmentation())

    def object_poses(self) -> dict[str, Array]:
        """The free instances' ``qpos`` (position, quaternion) now: for tests and figures."""
        q = self.data.qpos
        return {p.instance: q[p.qpos_adr : p.qpos_adr + 7].copy() for p in self._placements}


def annotate(owner: Array, targets: Sequence[Target], min_pixels: int) -> list[dict[str, Any]]:
    """COCO annotations (without ids) of the targets covering at least ``min_pixels`` pixels
    of ``owner`` (the target index at each pixel): category, RLE mask, tight bbox, area."""
    from pycocotools import mask as mask_utils

    out = []
    for i, t in enumerate(targets):
        mask = owner == i
        area = int(np.count_nonzero(mask))
        if area < min_pixels:
            continue
        rows, cols = np.nonzero(mask)
        x, y = int(cols.min()), int(rows.min())
        rle = mask_utils.encode(np.asfortranarray(mask.astype(np.uint8)))
        out.append(
            {
                "category": t.category,
                "segmentation": {
                    "size": [int(v) for v in rle["size"]],
                    "counts": rle["counts"].decode("ascii"),
                },
                "area": area,
                "bbox": [x, y, int(cols.max()) + 1 - x, int(rows.max()) + 1 - y],
                "iscrowd": 0,
            }
        )
    return out


def _png(rgb: Array) -> bytes:
    """PNG bytes of an RGB image (Pillow: matplotlib's own dependency, so always there)."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


def _folder_mode() -> int:
    """``0777`` less the process's umask."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o777 & ~mask


def check_output_folder(out: Path, force: bool) -> None:
    """Refuse, before anything is rendered, an ``out`` that is a file or a non-empty folder
    (without ``force``)."""
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise OutputError(f"{out}: not a folder; the dataset is written into a new folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise OutputError(f"{out}: a folder that is not empty; use --force to replace it")


def _publish(tmp: Path, out: Path) -> None:
    """Put the finished folder ``tmp`` at ``out`` in one rename (the old one, if any, moved
    aside first and removed after)."""
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(dir=out.parent, prefix=".sct-old-"))
        os.replace(out, old / "dataset")
    try:
        os.replace(tmp, out)
    except BaseException:
        if old is not None:
            os.replace(old / "dataset", out)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def write_dataset(
    out: Path,
    lib: Any,
    world: Any,
    *,
    images: int,
    seed: int = 0,
    force: bool = False,
    randomisation: Randomisation | None = None,
    progress: Callable[[int], None] | None = None,
) -> DatasetSummary:
    """Render ``images`` randomised views of ``world`` and write them as a COCO dataset in the
    folder ``out`` (see the module docstring), all at once: into a temporary folder beside
    it, renamed to ``out`` when complete.

    Args:
        lib: The runtime library.
        world: The :class:`~sctkit.runtime.world_state.WorldState`.
        images: How many (1 to :data:`MAX_IMAGES`).
        seed: Image ``k`` is drawn from ``(seed, k)`` alone: the same seed, the same dataset.
        force: Replace ``out`` when it is a folder that is not empty.
        progress: Called with the number of images done after each.

    Raises:
        DatasetError: A bad count, or a world with nothing to detect or no view of it.
        OutputError: ``out`` is a file, or a non-empty folder without ``force``.
    """
    from sctkit.sim.scene import build_scene

    if not 1 <= images <= MAX_IMAGES:
        raise DatasetError(f"images {images}: expected 1 to {MAX_IMAGES}")
    out = Path(out).absolute()
    check_output_folder(out, force)
    r = randomisation if randomisation is not None else Randomisation()
    start = time.perf_counter()
    scene = build_scene(lib, world)
    with SyntheticScenes(scene, lib, world, randomisation=r) as scenes:
        if not scenes.targets:
            raise DatasetError(f"world '{world.name}' has nothing to detect")
        categories = sorted({(t.category, t.cls) for t in scenes.targets})
        category_id = {name: k + 1 for k, (name, _) in enumerate(categories)}
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".sct-{out.name}-"))
        try:
            os.chmod(tmp, _folder_mode())  # mkdtemp's 0700, as mkdir would have made it
            (tmp / IMAGES).mkdir()
            image_rows: list[dict[str, Any]] = []
            annotations: list[dict[str, Any]] = []
            counts = dict.fromkeys(category_id, 0)
            for k in range(images):
                rgb, owner = scenes.sample(np.random.default_rng([seed, k]))
                image_id = k + 1
                name = f"{IMAGES}/{image_id:06d}.png"
                write_atomic(tmp / name, _png(rgb), folder=tmp)
                image_rows.append(
                    {
                        "id": image_id,
                        "file_name": name,
                        "width": rgb.shape[1],
                        "height": rgb.shape[0],
                    }
                )
                for a in annotate(owner, scenes.targets, r.min_pixels):
                    category = a.pop("category")
                    counts[category] += 1
                    annotations.append(
                        {"id": len(annotations) + 1, "image_id": image_id,
                         "category_id": category_id[category], **a}
                    )  # fmt: skip
                if progress is not None:
                    progress(k + 1)
            document = {
                "info": {
                    "description": f"synthetic images of world '{world.name}'",
                    "generator": f"sctkit {__version__} (sct perceive dataset)",
                    "world": world.name,
                    "seed": seed,
                    "camera": asdict(scenes.intrinsics) | {"fovy_deg": scenes.fovy_deg},
                    "randomisation": asdict(r),
                },
                "images": image_rows,
                "annotations": annotations,
                "categories": [
                    {"id": category_id[name], "name": name, "supercategory": cls}
                    for name, cls in categories
                ],
            }
            write_atomic(tmp / ANNOTATIONS, json.dumps(document, indent=1) + "\n", folder=tmp)
            _publish(tmp, out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    return DatasetSummary(out, images, counts, time.perf_counter() - start)
