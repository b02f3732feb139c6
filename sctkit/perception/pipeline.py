"""One perception cycle on a simulated scene: render, detect, localize (§2.4, Fig. 8).

:class:`ScenePerception` puts the camera (:mod:`~sctkit.perception.camera`), the detector
(:mod:`~sctkit.perception.detection`) and the localizer
(:mod:`~sctkit.perception.localization`) on a :class:`~sctkit.sim.plant.Plant`'s scene. The
simulator's ground truth reaches only what simulates the sensors: the rendering, and the
rendered detector's error model (how much of each object is hidden, how far it is). Every
pose the cycle returns comes from the depth image.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from sctkit.perception.anchoring import Observation
from sctkit.perception.camera import (
    DepthNoise,
    Frame,
    RGBDCamera,
    project_base,
    world_to_optical,
)
from sctkit.perception.detection import (
    Detection,
    DetectorErrors,
    RenderedDetector,
    box_mask,
    targets_of_scene,
)
from sctkit.perception.localization import Localization, Localizer, model_cloud
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = ["ACCEPT", "Cycle", "ScenePerception", "annotated"]

ACCEPT = {"score": 0.5, "fitness": 0.6, "handle_fitness": 0.3, "rmse": 0.008, "arm_cover": 0.75}
"""What a localization needs to be anchored: the detector's score (as detectors are
thresholded), the ICP's fitness (an object's; a handle's is its face's share of the points
round the bar, about half) and RMSE (m), and at most this share of its box on the arm."""


@dataclass
class Cycle:
    """What one cycle saw, and how long each stage took (ms)."""

    frame: Frame
    detections: list[Detection]
    localizations: list[Localization]
    ms: dict[str, float] = field(default_factory=dict)

    @property
    def poses(self) -> list[Localization]:
        """The localizations that gave a pose."""
        return [loc for loc in self.localizations if loc.pose is not None]

    def observations(self) -> list[Observation]:
        """The accepted poses of whole objects, as anchoring takes them (handles are not
        anchored: they correct their fixture)."""
        return [
            Observation(
                loc.detection.category, loc.pose, loc.fitness, loc.rmse, loc.detection.score
            )
            for loc in self.accepted
            if loc.pose is not None and loc.detection.part == "object"
        ]

    @property
    def accepted(self) -> list[Localization]:
        """The poses good enough to anchor (:data:`ACCEPT`): a detector score, a fit, and a
        box the arm does not cover much (an object hidden by the arm keeps its anchor)."""
        out = []
        robot = self.frame.robot
        for loc in self.poses:
            d = loc.detection
            least = ACCEPT["handle_fitness" if d.part == "handle" else "fitness"]
            if d.score < ACCEPT["score"] or loc.fitness < least:
                continue
            if loc.rmse > ACCEPT["rmse"]:
                continue
            if robot is not None and not loc.in_hand:
                mask = box_mask(robot.shape, d.box)
                if mask.any() and np.asarray(robot, bool)[mask].mean() > ACCEPT["arm_cover"]:
                    continue
            out.append(loc)
        return out


class ScenePerception:
    """Camera, rendered detector and localizer on a plant's scene.

    Args:
        plant: A :class:`~sctkit.sim.plant.Plant` (its model, data, scene and library).
        noise: The depth noise (None: the default model).
        errors: The detector's error model (None: the default).
        seed: Seeds the depth noise and the detector's errors.
    """

    def __init__(
        self,
        plant: Any,
        *,
        noise: DepthNoise | None = None,
        errors: DetectorErrors | None = None,
        seed: int = 0,
    ) -> None:
        self.plant = plant
        lib, m = plant.lib, plant.model
        root = int(m.body_rootid[plant._base])
        robot = [g for g in range(m.ngeom) if int(m.body_rootid[m.geom_bodyid[g]]) == root]
        self.camera = RGBDCamera(
            m, lib.robot_frames["camera"], noise=noise, seed=seed, robot_geoms=robot
        )
        targets, similar = targets_of_scene(plant.scene, lib)
        self.targets = {t.instance: t for t in targets}
        self.detector = RenderedDetector(targets, errors=errors, similar=similar, seed=seed + 1)
        geometries = {o: dict(spec.get("geometry") or {}) for o, spec in lib.objects.items()}
        handles = {
            o: float((spec.get("attributes") or {}).get("handle_diameter", 0.012)) / 2
            for o, spec in lib.objects.items()
        }
        self.localizer = Localizer(geometries, handles)
        self._silhouettes: dict[str, Array | None] = {}

    def close(self) -> None:
        self.camera.close()

    @property
    def movable(self) -> set[str]:
        """The categories seen whole (free objects): what anchoring tracks."""
        return {t.category for t in self.targets.values() if t.part == "object"}

    def truth(self, instance: str) -> Array:
        """Ground truth in the base frame, for evaluation: a free object's origin, a handle's
        frame (what a localization of that part estimates)."""
        p = self.plant
        t_base_world = se3.inverse(p.base_pose())
        target = self.targets[instance]
        pose = (
            p.handle_pose(instance)
            if target.part == "handle"
            else p.scene.object_pose(p.data, instance)
        )
        out: Array = t_base_world @ pose
        return out

    def _expected(self, frame: Frame) -> dict[str, float]:
        """Instance -> pixels its silhouette would cover unoccluded, and its range (m): the
        rendered detector's inputs for its miss model."""
        p = self.plant
        out: dict[str, float] = {}
        t_world_base = p.base_pose()
        for inst, target in self.targets.items():
            if target.part != "object":
                continue
            cloud = self._silhouettes.get(target.category)
            if target.category not in self._silhouettes:
                spec = p.lib.objects[target.category].get("geometry") or {}
                cloud = model_cloud(spec, n=6000, seed=1)
                self._silhouettes[target.category] = cloud
            if cloud is None:
                continue
            pose = p.scene.object_pose(p.data, inst)
            world = cloud @ pose[:3, :3].T + pose[:3, 3]
            opt = world_to_optical(frame.T_base_optical, t_world_base, world)
            front = opt[:, 2] > 0.05
            if not front.any():
                continue
            uv = np.floor(frame.intrinsics.project(opt[front])).astype(int)
            h, w = frame.depth.shape
            ok = (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
            out[inst] = float(len(np.unique(uv[ok, 1] * w + uv[ok, 0])))
        return out

    def cycle(self, held: Mapping[str, Array] | None = None) -> Cycle:
        """Render, detect and localize once, on the plant's current state.

        Args:
            held: Database object -> where the hand holds one (base frame): its detections
                are registered from there (in the hand, in 6D) when their box holds it.
        """
        t0 = time.perf_counter()
        frame = self.camera.capture(self.plant.data)
        t1 = time.perf_counter()
        self.detector.expected_pixels = self._expected(frame)
        for i, target in enumerate(self.detector.targets):  # the range, for the miss model
            at = self.truth(target.instance)[:3, 3]
            distance = float(np.linalg.norm(at - frame.T_base_optical[:3, 3]))
            self.detector.targets[i] = replace(target, distance=distance)
        detections = self.detector.detect(frame)
        t2 = time.perf_counter()
        localizations = [
            self.localizer.localize(frame, d, _prior(frame, d, held)) for d in detections
        ]
        t3 = time.perf_counter()
        ms = {"render": (t1 - t0) * 1e3, "detect": (t2 - t1) * 1e3, "localize": (t3 - t2) * 1e3}
        return Cycle(frame, detections, localizations, ms)


def _prior(frame: Frame, d: Detection, held: Mapping[str, Array] | None) -> Array | None:
    """The held pose of ``d``'s category when it projects into ``d``'s box, else None."""
    pose = None if held is None else held.get(d.category)
    uv = None if pose is None else project_base(frame, pose[:3, 3])
    if uv is None:
        return None
    u, v = uv
    u0, v0, u1, v1 = d.box
    w, h = u1 - u0, v1 - v0
    inside = u0 - w / 2 <= u <= u1 + w / 2 and v0 - h / 2 <= v <= v1 + h / 2
    return pose if inside else None


def annotated(cycle: Cycle) -> Any:
    """The cycle's colour image with its detections' boxes drawn in (green: anchored, amber:
    detected but not good enough to anchor, :data:`ACCEPT`): the tablet's camera panel."""
    img = np.array(cycle.frame.rgb, dtype=np.uint8, copy=True)
    h, w = img.shape[:2]
    accepted = {id(loc.detection) for loc in cycle.accepted}
    for d in cycle.detections:
        colour = (40, 220, 40) if id(d) in accepted else (250, 170, 20)
        u0, v0, u1, v1 = (round(float(c)) for c in d.box)
        u0, u1 = max(0, min(u0, w - 1)), max(0, min(u1 - 1, w - 1))
        v0, v1 = max(0, min(v0, h - 1)), max(0, min(v1 - 1, h - 1))
        if u1 <= u0 or v1 <= v0:
            continue
        img[v0, u0 : u1 + 1] = img[v1, u0 : u1 + 1] = colour
        img[v0 : v1 + 1, u0] = img[v0 : v1 + 1, u1] = colour
    return img
