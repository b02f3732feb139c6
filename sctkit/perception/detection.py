"""Object detection behind one interface: boxes with a category and a score (§2.4.2).

:class:`Detector` is what the pipeline calls. The default, :class:`RenderedDetector`, reads the
camera's segmentation (ground truth) and passes it through a seeded error model, so that
localization and anchoring meet the failures a learned detector makes
(:class:`DetectorErrors`):

- **missed detections**, more likely the more of the object is hidden and the further it is:
  ``p_miss = p0 + k_occ · occluded + k_dist · max(0, z − z0)``, and always when less than
  ``min_visible`` of it is in view;
- **false positives**: on average ``fp_rate`` a frame, a box of a random category on a random
  image region, with a low score;
- **class confusion** between similar categories (database objects whose classes share a
  parent other than the root, e.g. a mug and a bottle, both containers), with
  ``p_confuse``;
- **box jitter**: each edge moves by a normal error of ``jitter`` times the box's size.

The *category* is the database object (``red_mug``); the *instance* a detection came from is
ground truth and kept only for evaluating the pipeline (``truth``), never read by it. The
categories are what the scene shows: each free object's geoms, and each articulated object's
handle bar (the handles are what is detected of a drawer, a fridge or a door, §2.4.3).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from sctkit.perception.camera import Frame

__all__ = ["Detection", "Detector", "DetectorErrors", "RenderedDetector", "Target"]


@dataclass(frozen=True)
class Detection:
    """A box in the image: ``(u0, v0, u1, v1)`` in pixels (u right, v down), end exclusive."""

    category: str
    """The database object detected (``red_mug``)."""
    box: tuple[float, float, float, float]
    score: float
    part: str = "object"
    """``object`` (registered whole, by ICP) or ``handle`` (by its plane, §2.4.3)."""
    truth: str | None = None
    """The instance it came from (None for a false positive): evaluation only."""


class Detector(Protocol):
    """What the pipeline calls: the detections of one frame."""

    def detect(self, frame: Frame) -> list[Detection]: ...


@dataclass(frozen=True)
class Target:
    """Something the rendered detector can see: an instance's geoms and its category."""

    instance: str
    category: str
    cls: str
    """Its class, and its ancestors after it (for the confusion between similar ones)."""
    geoms: tuple[int, ...]
    part: str
    distance: float = 1.0
    """Range from the camera (m), for the miss model; the pipeline sets it per frame."""


@dataclass(frozen=True)
class DetectorErrors:
    """The rendered detector's error model (see the module docstring); ``enabled=False``:
    every object in view found, exactly."""

    enabled: bool = True
    p0: float = 0.02
    k_occ: float = 0.6
    k_dist: float = 0.05
    z0: float = 1.5
    min_visible: float = 0.15
    fp_rate: float = 0.05
    p_confuse: float = 0.02
    jitter: float = 0.03
    min_pixels: int = 30


class RenderedDetector:
    """Boxes from the segmentation, through :class:`DetectorErrors`.

    Args:
        targets: What can be detected (:func:`targets_of_scene`).
        similar: Category -> the categories it may be confused with.
        expected: Called with a frame: instance -> how many pixels it would cover unoccluded
            (for the occlusion of the miss model); None: occlusion is not modelled.
    """

    def __init__(
        self,
        targets: Sequence[Target],
        *,
        errors: DetectorErrors | None = None,
        similar: Mapping[str, Sequence[str]] | None = None,
        seed: int = 0,
    ) -> None:
        self.targets = list(targets)
        self.errors = errors if errors is not None else DetectorErrors()
        self.similar = {k: list(v) for k, v in (similar or {}).items()}
        self.rng = np.random.default_rng(seed)
        size = max([g for t in self.targets for g in t.geoms], default=0) + 2
        self._owner = np.full(size, -1, dtype=np.int64)
        for i, t in enumerate(self.targets):
            self._owner[list(t.geoms)] = i
        self.expected_pixels: Mapping[str, float] = {}
        """Instance -> pixels it would cover unoccluded in the frame being detected (set by the
        pipeline from the object's model; absent: occlusion not modelled)."""

    def detect(self, frame: Frame) -> list[Detection]:
        e, rng = self.errors, self.rng
        h, w = frame.geom.shape
        seen = frame.geom >= 0
        owner = np.full(frame.geom.shape, -1, dtype=np.int64)
        inside = seen & (frame.geom < len(self._owner))
        owner[inside] = self._owner[np.asarray(frame.geom, dtype=np.int64)[inside]]
        out: list[Detection] = []
        for i, t in enumerate(self.targets):
            rows, cols = np.nonzero(owner == i)
            if len(rows) < e.min_pixels:
                continue
            box = (
                float(cols.min()),
                float(rows.min()),
                float(cols.max() + 1),
                float(rows.max() + 1),
            )
            score = 0.95
            if e.enabled:
                full = self.expected_pixels.get(t.instance)
                occluded = 0.0 if not full else float(np.clip(1 - len(rows) / full, 0, 1))
                if full and 1 - occluded < e.min_visible:
                    continue
                p_miss = e.p0 + e.k_occ * occluded + e.k_dist * max(0.0, t.distance - e.z0)
                if rng.random() < p_miss:
                    continue
                category = t.category
                others = self.similar.get(t.category, [])
                if others and rng.random() < e.p_confuse:
                    category = others[int(rng.integers(len(others)))]
                box = _jittered(box, e.jitter, rng, w, h)
                score = float(np.clip(0.95 - 0.5 * occluded + rng.normal(0, 0.03), 0.05, 0.99))
                out.append(Detection(category, box, score, t.part, t.instance))
            else:
                out.append(Detection(t.category, box, score, t.part, t.instance))
        if e.enabled and self.targets:
            for _ in range(int(rng.poisson(e.fp_rate))):
                t = self.targets[int(rng.integers(len(self.targets)))]
                bw, bh = rng.uniform(10, 60, 2)
                u0, v0 = rng.uniform(0, w - bw), rng.uniform(0, h - bh)
                box = (float(u0), float(v0), float(u0 + bw), float(v0 + bh))
                out.append(Detection(t.category, box, float(rng.uniform(0.3, 0.6)), t.part))
        return out


def _jittered(
    box: tuple[float, float, float, float],
    jitter: float,
    rng: np.random.Generator,
    w: int,
    h: int,
) -> tuple[float, float, float, float]:
    u0, v0, u1, v1 = box
    du, dv = (u1 - u0) * jitter, (v1 - v0) * jitter
    n = rng.normal(0.0, 1.0, 4)
    u0, u1 = sorted((u0 + n[0] * du, u1 + n[1] * du))
    v0, v1 = sorted((v0 + n[2] * dv, v1 + n[3] * dv))
    return (
        max(0.0, u0),
        max(0.0, v0),
        min(float(w), max(u1, u0 + 1)),
        min(float(h), max(v1, v0 + 1)),
    )


def targets_of_scene(scene: Any, lib: Any) -> tuple[list[Target], dict[str, list[str]]]:
    """The detectable things of a :class:`~sctkit.sim.scene.Scene`: each free object (its
    geoms) and each articulated object's handle (bar and posts); and for each category the
    similar ones (same parent class, not the root)."""
    import mujoco

    m = scene.model
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or "" for i in range(m.ngeom)]
    targets = []
    for inst, so in sorted(scene.objects.items()):
        cls = str(lib.objects[so.object].get("class", ""))
        if so.kind == "free":
            geoms = tuple(i for i, n in enumerate(names) if n.startswith(f"{inst}/"))
            part = "object"
        elif so.kind == "articulated":
            geoms = tuple(i for i, n in enumerate(names) if n.startswith(f"{inst}/handle"))
            part = "handle"
        else:
            continue
        if geoms:
            targets.append(Target(inst, so.object, cls, geoms, part))
    similar: dict[str, list[str]] = {}
    for t in targets:
        parent = lib.parents.get(t.cls)
        similar[t.category] = sorted(
            {
                o.category
                for o in targets
                if o.category != t.category
                and o.part == t.part
                and parent is not None
                and lib.parents.get(parent) is not None
                and lib.parents.get(o.cls) == parent
            }
        )
    return targets, similar


def box_mask(shape: tuple[int, int], box: tuple[float, float, float, float]) -> Any:
    """The pixels of a box clipped to the image (empty when it lies outside)."""
    h, w = shape
    u0, v0, u1, v1 = (
        int(np.floor(box[0])),
        int(np.floor(box[1])),
        int(np.ceil(box[2])),
        int(np.ceil(box[3])),
    )
    mask = np.zeros(shape, dtype=bool)
    u0, v0, u1, v1 = max(u0, 0), max(v0, 0), min(u1, w), min(v1, h)
    if u1 > u0 and v1 > v0:
        mask[v0:v1, u0:u1] = True
    return mask
