"""``sct perceive``: the robot's view of a world, perceived for a few seconds while the chair
turns on the spot, anchored into a world state that starts without the movable objects.

The chair turns kinematically (no physics: the arm holds its pose), its wheels rolling as the
differential drive requires, and the world state's chair pose comes from the wheel odometry
(:class:`~sctkit.perception.odometry.WheelOdometry`, which drifts). Each perception cycle
renders, detects, localizes and anchors (:class:`~sctkit.perception.anchoring.Anchoring`);
the fixtures of the world (furniture, doors) stay as the world file maps them, the free
objects are removed first and must be found. The result lists every anchored object with its
error against the simulator's truth, and the anchoring events.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sctkit.perception.anchoring import Anchoring, AnchoringEvent
from sctkit.perception.camera import pixel_of, world_to_optical
from sctkit.perception.localization import model_cloud
from sctkit.perception.pipeline import Cycle, ScenePerception
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = ["AnchorRow", "PerceiveResult", "annotate", "perceive", "shortfalls"]

RATE_HZ = 5.0
"""Perception cycles per simulated second."""


@dataclass(frozen=True)
class AnchorRow:
    """One anchored object at the end, against the truth of the instance nearest to it."""

    name: str
    category: str
    truth: str | None
    position_error: float
    """m (inf without a truth)."""
    angle_error: float
    """rad: the tilt for a shape symmetric about z."""
    detections: int


@dataclass
class PerceiveResult:
    rows: list[AnchorRow]
    events: list[AnchoringEvent]
    counts: dict[str, int]
    cycles: int
    last: Cycle | None
    odometry_error: float
    """How far the odometry's chair pose is from the truth at the end (m)."""
    ms_per_cycle: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)


def perceive(
    lib: Any,
    world: str,
    *,
    seed: int = 0,
    seconds: float = 4.0,
    turn_deg: float = 40.0,
    progress: Callable[[int], None] | None = None,
) -> PerceiveResult:
    """Perceive ``world`` for ``seconds`` while the chair turns by ``turn_deg`` and back."""
    import time

    import mujoco

    from sctkit.control.platform import DiffDrive
    from sctkit.perception.odometry import WheelOdometry
    from sctkit.perception.parameters import anchoring_parameters, odometry_parameters
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.plant import Plant

    ws = WorldState.from_world(lib, world)
    plant = Plant(lib, ws.copy())  # the scene is built from the world file's truth
    perception = ScenePerception(plant, seed=seed)
    for inst, so in plant.scene.objects.items():
        if so.kind == "free" and inst in ws.objects:
            ws.remove(inst)
    anchoring = Anchoring(ws, anchoring_parameters(lib), categories=perception.movable)
    drive = DiffDrive.from_model(plant.model)
    start = plant.base_pose()
    odometry = WheelOdometry(drive, start, odometry_parameters(lib))
    q0 = plant.data.qpos.copy()
    x0, y0, yaw0 = float(q0[0]), float(q0[1]), math.atan2(start[1, 0], start[0, 0])
    n = max(1, round(seconds * RATE_HZ))
    last: Cycle | None = None
    wall = 0.0
    try:
        for k in range(n):
            t = k / RATE_HZ
            # turn out and back: the angle follows a sine, the wheels roll opposite ways
            turn = math.radians(turn_deg) * math.sin(math.pi * t / max(seconds, 1e-9))
            yaw = yaw0 + turn
            q = plant.data.qpos
            q[0:2] = (x0, y0)
            q[3:7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
            plant.data.time = t
            mujoco.mj_forward(plant.model, plant.data)
            wheel = turn * drive.track / 2 / drive.radius
            odometry.update(-wheel, wheel)
            t0 = time.perf_counter()
            cycle = perception.cycle()
            frame, t_world_base = cycle.frame, odometry.pose

            def in_view(xyz: Array, f: Any = frame, b: Array = t_world_base) -> bool:
                return pixel_of(f, b, xyz) is not None

            anchoring.update(t, t_world_base, cycle.observations(), in_view=in_view)
            wall += time.perf_counter() - t0
            last = cycle
            if progress is not None:
                progress(k + 1)
        truth_base = plant.base_pose()
        rows = _rows(perception, ws, anchoring)
        odo = float(np.linalg.norm(odometry.pose[:3, 3] - truth_base[:3, 3]))
    finally:
        perception.close()
    return PerceiveResult(
        rows,
        list(anchoring.events),
        {str(k): v for k, v in sorted(anchoring.counts.items())},
        n,
        last,
        odo,
        wall / n * 1e3,
        {"perception": perception, "ws": ws},
    )


def shortfalls(result: PerceiveResult) -> list[str]:
    """What the last cycle could not do, one line each: the targets of the scene it did not
    detect (out of view, hidden or missed), the detections it could not localize (and why),
    and those it localized too poorly to anchor."""
    cycle = result.last
    if cycle is None:
        return ["no cycle ran"]
    perception = result.extra["perception"]
    detected = {(d.category, d.part) for d in cycle.detections}
    out = [
        f"{inst} ({t.part}): not detected in the last view (out of view, hidden or missed)"
        for inst, t in sorted(perception.targets.items())
        if (t.category, t.part) not in detected
    ]
    accepted = {id(loc) for loc in cycle.accepted}
    for loc in cycle.localizations:
        d = loc.detection
        what = f"{d.category} ({d.part}, score {d.score:.2f})"
        if loc.pose is None:
            out.append(f"{what}: not localized: {loc.why_not or 'no pose'}")
        elif id(loc) not in accepted:
            out.append(
                f"{what}: not anchored: fit {loc.fitness:.2f}, rmse {loc.rmse * 1e3:.1f} mm "
                "(a poor fit, a low score or mostly behind the arm)"
            )
    return out


def _rows(perception: ScenePerception, ws: Any, anchoring: Anchoring) -> list[AnchorRow]:
    plant = perception.plant
    truths = {
        inst: plant.scene.object_pose(plant.data, inst)
        for inst, t in perception.targets.items()
        if t.part == "object"
    }
    rows = []
    for name, obj in sorted(ws.objects.items()):
        if obj.pose is None or obj.object not in {t.category for t in perception.targets.values()}:
            continue
        same = [
            i for i, t in perception.targets.items() if t.category == obj.object and i in truths
        ]
        if not same:
            continue
        best = min(same, key=lambda i: float(np.linalg.norm(truths[i][:3, 3] - obj.pose[:3, 3])))
        truth = truths[best]
        pos = float(np.linalg.norm(truth[:3, 3] - obj.pose[:3, 3]))
        spec = plant.lib.objects[obj.object].get("geometry") or {}
        if spec.get("type") == "cylinder":
            ang = math.acos(float(np.clip(truth[:3, 2] @ obj.pose[:3, 2], -1.0, 1.0)))
        else:
            ang = se3.distance(truth, obj.pose)[1]
        seen = sum(1 for e in anchoring.events if e.name == name and e.kind != "deleted")
        rows.append(AnchorRow(name, obj.object, best, pos, ang, seen))
    return rows


def annotate(result: PerceiveResult, path: Path) -> None:
    """The last frame with the detections' boxes, the anchored objects' model outlines and
    frames drawn on it, as a PNG (written atomically by the caller's folder rules)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    cycle = result.last
    if cycle is None:
        return
    perception: ScenePerception = result.extra["perception"]
    ws = result.extra["ws"]
    frame = cycle.frame
    h, w = frame.depth.shape
    fig = plt.figure(figsize=(w / 50, h / 50), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.imshow(frame.rgb)
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.axis("off")
    for d in cycle.detections:
        u0, v0, u1, v1 = d.box
        colour = "lime" if d.truth is not None else "red"
        ax.add_patch(Rectangle((u0, v0), u1 - u0, v1 - v0, fill=False, ec=colour, lw=1.2))
        ax.text(u0, v0 - 2, f"{d.category} {d.score:.2f}", color=colour, fontsize=6)
    t_world_base = ws.T_world_base
    for name, obj in sorted(ws.objects.items()):
        spec = perception.plant.lib.objects[obj.object].get("geometry") or {}
        if obj.pose is None or obj.held_by is not None:
            continue
        if obj.object not in {t.category for t in perception.targets.values()}:
            continue
        cloud = model_cloud(spec, n=400, seed=2)
        if cloud is None:
            continue
        world = cloud @ obj.pose[:3, :3].T + obj.pose[:3, 3]
        opt = world_to_optical(frame.T_base_optical, t_world_base, world)
        front = opt[:, 2] > 0.1
        if not front.any():
            continue
        uv = frame.intrinsics.project(opt[front])
        ax.scatter(uv[:, 0], uv[:, 1], s=0.3, c="yellow", alpha=0.6)
        axes = obj.pose @ np.array(
            [[0, 0.05, 0, 0], [0, 0, 0.05, 0], [0, 0, 0, 0.05], [1, 1, 1, 1.0]]
        )
        pts = world_to_optical(frame.T_base_optical, t_world_base, axes[:3].T)
        if (pts[:, 2] > 0.1).all():
            p = frame.intrinsics.project(pts)
            for k, c in zip((1, 2, 3), ("r", "g", "b"), strict=True):
                ax.plot([p[0, 0], p[k, 0]], [p[0, 1], p[k, 1]], c=c, lw=1)
            ax.text(p[0, 0] + 3, p[0, 1] + 8, name, color="yellow", fontsize=6)
    fig.savefig(path, dpi=100)
    plt.close(fig)
