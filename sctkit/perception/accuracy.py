"""Localization accuracy over random views: how far the estimated poses are from the truth.

For each detectable instance of a world, the chair is put at random poses from which the
camera sees it: in front of it (a free object: on the side towards the world's origin, where
the chair comes from; a handle: along its face's normal) at 0.6–1.4 m, turned up to 20° off
it and 0.25 m aside. Views in which the detector finds nothing of it are drawn again. The
angle error of a shape symmetric about z (a cylinder) is its tilt (the angle between the z
axes): its yaw is the resting prior's (see :mod:`~sctkit.perception.localization`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sctkit.perception.pipeline import ScenePerception
from sctkit.runtime import se3

__all__ = ["Accuracy", "measure"]


@dataclass(frozen=True)
class Accuracy:
    """Errors of one instance's localizations over ``views`` random views."""

    instance: str
    category: str
    part: str
    views: int
    found: int
    """Views whose detection of it gave a pose."""
    position: tuple[float, ...]
    """Position errors (m), one per view found."""
    angle: tuple[float, ...]
    """Angle errors (rad)."""

    def stats(self) -> dict[str, float]:
        """Median and 95th percentile of both errors (cm, degrees)."""
        if not self.position:
            return {}
        p, a = np.asarray(self.position) * 100, np.degrees(self.angle)
        return {
            "median_cm": float(np.median(p)),
            "p95_cm": float(np.percentile(p, 95)),
            "median_deg": float(np.median(a)),
            "p95_deg": float(np.percentile(a, 95)),
        }


def _view(perception: ScenePerception, instance: str, rng: np.random.Generator) -> None:
    """Put the chair at a random pose in front of ``instance`` (then ``mj_forward``)."""
    import mujoco

    p = perception.plant
    truth_world = p.base_pose() @ perception.truth(instance)
    at = truth_world[:3, 3]
    # a handle frame's x points into its face; a free object is seen from the origin's side
    handle = perception.targets[instance].part == "handle"
    out = -truth_world[:3, 0] if handle else -at.copy()
    out[2] = 0.0
    out /= np.linalg.norm(out) or 1.0
    side = np.array([-out[1], out[0], 0.0])
    r, aside = rng.uniform(0.6, 1.4), rng.uniform(-0.25, 0.25)
    # the camera sits 0.2 m right of the chair's centre and 0.1 m ahead
    xy = at + out * r + side * aside
    yaw = math.atan2(-out[1], -out[0]) + math.radians(rng.uniform(-20, 20))
    q = p.data.qpos
    q[0:2] = xy[:2] - np.array([math.cos(yaw), math.sin(yaw)]) * 0.1
    q[3:7] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    p.data.qvel[:] = 0.0
    mujoco.mj_forward(p.model, p.data)


def measure(
    perception: ScenePerception,
    views: int,
    *,
    seed: int = 0,
    instances: list[str] | None = None,
    progress: Callable[[str, int], None] | None = None,
) -> list[Accuracy]:
    """Localize each instance (all the perception's targets by default) from ``views``
    random views; the chair is put back where it was."""
    p = perception.plant
    rng = np.random.default_rng(seed)
    q0 = p.data.qpos.copy()
    out = []
    try:
        for inst in instances or sorted(perception.targets):
            target = perception.targets[inst]
            spec = p.lib.objects[target.category].get("geometry") or {}
            symmetric = target.part == "object" and spec.get("type") == "cylinder"
            pos: list[float] = []
            ang: list[float] = []
            tries = 0
            while len(pos) < views and tries < 3 * views:
                tries += 1
                _view(perception, inst, rng)
                cycle = perception.cycle()
                mine = [loc for loc in cycle.poses if loc.detection.truth == inst]
                if not mine:
                    continue
                est, truth = mine[0].pose, perception.truth(inst)
                assert est is not None
                pos.append(float(np.linalg.norm(est[:3, 3] - truth[:3, 3])))
                if symmetric:
                    cos = float(np.clip(est[:3, 2] @ truth[:3, 2], -1.0, 1.0))
                    ang.append(math.acos(cos))
                else:
                    ang.append(se3.distance(est, truth)[1])
                if progress is not None:
                    progress(inst, len(pos))
            out.append(
                Accuracy(
                    inst, target.category, target.part, tries, len(pos), tuple(pos), tuple(ang)
                )
            )
    finally:
        import mujoco

        p.data.qpos[:] = q0
        mujoco.mj_forward(p.model, p.data)
    return out
