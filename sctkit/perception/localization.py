"""6D localization of a detection from the depth image (§2.4.3), with Open3D.

Open3D does the point-cloud geometry it does the same way every time: voxel downsampling and
DBSCAN clustering. ICP (:func:`icp`: point to point, SciPy's k-d tree, a Kabsch step) and the
RANSAC plane (:func:`plane_ransac`) are ours, a few lines of numpy each: Open3D's
``registration_icp`` and ``segment_plane`` gave different bits for the same points from one
process to the next (its RMSE in the last digits, a plane one time in three, seeded or not,
on one thread or two), and a seed's run must repeat itself to the bit.

**Objects** (``part == "object"``): the depth inside the box is back-projected to a point cloud
(base frame) and downsampled (4 mm voxels); a horizontal plane holding a fifth of the points
or more (the surface the object stands on) is removed with everything under it; the largest
Euclidean cluster (DBSCAN, 1.5 cm) is the object. Its model, points sampled on the surface of
the object database's geometry (origin at the bottom centre, z up), is registered to it by ICP
(the cluster onto the model: every observed point has a model point, not the other way round),
initialised from the cluster and the class's *resting prior*: upright, standing on the
support plane (found in the box stretched down: no support in view, no pose), its axis behind
the seen surface by ``2r/π`` (the centroid of a half cylinder's surface), its −x towards the
camera. The prior also holds the
result: the pose is kept upright, and a shape symmetric about z (a cylinder) keeps the prior's
yaw, which its points cannot tell.

**Handles** (``part == "handle"``): a thin bar on a vertical face gives ICP too few points, so
the face is found by RANSAC (a plane whose normal lies within 20° of horizontal), its normal,
turned towards the camera, gives the orientation (handle frame x into the face, z up), and
the bar is the points 1–6 cm proud of the face: its axis lies its radius behind their
centroid.

**Objects in the hand** (a prior pose given): ICP in 6D from where the hand holds it, on the
points within 15 cm of it; nothing rests on a surface there.

Quality: ``fitness`` (the share of observed points within the ICP's correspondence distance,
or the plane's inlier share for a handle) and ``rmse`` (m), which the anchoring arbitrates on.
Nothing here raises on what the camera gives: a box outside the image, an empty or all-NaN
crop, or too few points give a :class:`Localization` with ``pose=None`` and the reason.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sctkit.perception.camera import Frame
from sctkit.perception.detection import Detection, box_mask
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = ["Localization", "Localizer", "model_cloud"]

VOXEL = 0.004
CLUSTER_EPS = 0.015
MIN_POINTS = 25
ICP_DISTANCE = 0.012
RANSAC_BATCH = 25
RANSAC_CONFIDENCE = 0.999999
"""RANSAC stops once a better plane than its best has less than this chance of being missed
(the 3-point draws so far, at the best plane's inlier share)."""
IN_HAND_RADIUS = 0.15
"""Points this near a held object's believed origin (m) are registered to it."""


@dataclass(frozen=True)
class Localization:
    """A detection's pose in the base frame (None when it could not be estimated)."""

    detection: Detection
    pose: Array | None
    fitness: float = 0.0
    rmse: float = math.inf
    points: int = 0
    """Observed points used."""
    why_not: str = ""
    in_hand: bool = False
    """Registered from a held pose (:meth:`Localizer.localize`'s ``prior``)."""


def model_cloud(geometry: Mapping[str, Any], n: int = 1500, seed: int = 0) -> Array | None:
    """Points on the surface of an object database geometry (object frame: origin at the
    bottom centre, z up), about evenly spread; None for a geometry with nothing to register."""
    rng = np.random.default_rng(seed)
    kind = geometry.get("type")
    if kind == "cylinder":
        r, h = float(geometry["radius"]), float(geometry["height"])
        side, cap = 2 * math.pi * r * h, math.pi * r * r
        k_side = int(n * side / (side + 2 * cap))
        a = rng.uniform(0, 2 * math.pi, k_side)
        pts = [np.stack([r * np.cos(a), r * np.sin(a), rng.uniform(0, h, k_side)], 1)]
        for z in (0.0, h):
            k = (n - k_side) // 2
            rr, aa = r * np.sqrt(rng.uniform(0, 1, k)), rng.uniform(0, 2 * math.pi, k)
            pts.append(np.stack([rr * np.cos(aa), rr * np.sin(aa), np.full(k, z)], 1))
        return np.concatenate(pts)
    if kind == "box":
        sx, sy, sz = (float(v) for v in geometry["size"])
        faces = [(sy * sz, 0), (sy * sz, 0), (sx * sz, 1), (sx * sz, 1), (sx * sy, 2), (sx * sy, 2)]
        total = sum(a for a, _ in faces)
        out = []
        for k, (area, axis) in enumerate(faces):
            m = int(n * area / total)
            p = rng.uniform(-0.5, 0.5, (m, 3)) * [sx, sy, sz]
            p[:, axis] = (0.5 if k % 2 else -0.5) * [sx, sy, sz][axis]
            p[:, 2] += sz / 2
            out.append(p)
        return np.concatenate(out)
    if kind == "sphere":  # standing on the origin, as the scene builds it
        r = float(geometry["radius"])
        v = rng.normal(size=(n, 3))
        on: Array = r * v / np.linalg.norm(v, axis=1, keepdims=True) + [0.0, 0.0, r]
        return on
    return None


def plane_ransac(
    pts: Array, distance: float, iterations: int = 200, seed: int = 0
) -> tuple[Array, Any]:
    """The plane ``(a, b, c, d)`` (unit normal, ``a x + b y + c z + d = 0``) through the most of
    ``pts`` (N×3) within ``distance``, and the indices of those points: the best of up to
    ``iterations`` planes through 3 points drawn with ``seed`` (in batches; it stops once the
    best plane's inlier share makes a better one unlikely, :data:`RANSAC_CONFIDENCE`),
    refitted by least squares to its inliers. Deterministic."""
    n = len(pts)
    if n < 3:
        return np.zeros(4), np.zeros(0, dtype=int)
    draw = np.random.default_rng(seed).integers(0, n, size=(iterations, 3))
    best, most = None, 0
    for first in range(0, iterations, RANSAC_BATCH):
        d = draw[first : first + RANSAC_BATCH]
        a, b, c = pts[d[:, 0]], pts[d[:, 1]], pts[d[:, 2]]
        normal = np.cross(b - a, c - a)
        length = np.linalg.norm(normal, axis=1)
        fine = length > 1e-12
        normal[fine] /= length[fine, None]
        offset = -np.einsum("ij,ij->i", normal, a)
        near = np.abs(pts @ normal.T + offset) < distance
        counts = np.where(fine, near.sum(axis=0), -1)
        k = int(np.argmax(counts))
        if counts[k] > most:
            best, most = near[:, k], int(counts[k])
        share = (most / n) ** 3  # the chance of drawing 3 of the best plane's inliers
        if share >= 1.0 or (
            share > 0.0
            and first + RANSAC_BATCH >= math.log(1.0 - RANSAC_CONFIDENCE) / math.log(1.0 - share)
        ):
            break
    if best is None or most < 3:
        return np.zeros(4), np.zeros(0, dtype=int)
    q = pts[best]
    centre = q.mean(axis=0)
    unit = np.linalg.svd(q - centre, full_matrices=False)[2][2]
    plane = np.append(unit, -float(unit @ centre))
    return plane, np.nonzero(np.abs(pts @ unit + plane[3]) < distance)[0]


@dataclass(frozen=True)
class IcpResult:
    """:func:`icp`'s registration, as Open3D's ``RegistrationResult`` names it."""

    transformation: Array
    """Moves the source points onto the target."""
    fitness: float
    """The share of source points with a target point within the correspondence distance."""
    inlier_rmse: float
    """Their RMS distance (m)."""


def icp(
    source: Array,
    target: Any,
    max_distance: float,
    init: Array,
    iterations: int = 30,
    tolerance: float = 1e-6,
) -> IcpResult:
    """Point-to-point ICP of ``source`` (N×3) onto ``target`` (a :class:`scipy.spatial.cKDTree`
    of its points), from ``init``: each iteration pairs every source point with its nearest
    target point within ``max_distance`` and takes the rigid motion that best maps the pairs
    (Kabsch, by SVD); it stops once fitness and RMSE change by less than ``tolerance``.
    Deterministic: the same inputs give the same bits."""
    pts = np.asarray(target.data, dtype=float)
    t = np.array(init, dtype=float)
    last: tuple[float, float] | None = None
    for k in range(iterations + 1):
        moved = source @ t[:3, :3].T + t[:3, 3]
        dist, index = target.query(moved, distance_upper_bound=max_distance)
        inlier = np.isfinite(dist)
        n = int(inlier.sum())
        fitness = n / max(1, len(source))
        rmse = float(np.sqrt(np.mean(dist[inlier] ** 2))) if n else 0.0
        if n < 3 or k == iterations:
            break
        if (
            last is not None
            and abs(fitness - last[0]) < tolerance
            and abs(rmse - last[1]) < tolerance
        ):
            break
        last = (fitness, rmse)
        p, q = moved[inlier], pts[index[inlier]]
        pc, qc = p.mean(0), q.mean(0)
        u, _, vt = np.linalg.svd((p - pc).T @ (q - qc))
        flip = np.diag([1.0, 1.0, float(np.sign(np.linalg.det(vt.T @ u.T))) or 1.0])
        r = vt.T @ flip @ u.T
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = r, qc - r @ pc
        t = step @ t
    return IcpResult(t, fitness, rmse)


def _upright(yaw: float, xyz: Any) -> Array:
    return se3.make(xyz, [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


class Localizer:
    """Registers detections of the categories it knows (database object -> its geometry).

    Args:
        geometries: Database object -> its ``geometry`` (SI, as ``objects.json``).
        handles: Database object -> its handle bar's radius (m), for the handle method.
    """

    def __init__(
        self,
        geometries: Mapping[str, Mapping[str, Any]],
        handles: Mapping[str, float] | None = None,
    ) -> None:
        import open3d as o3d

        self._o3d = o3d
        self.geometries = dict(geometries)
        self.handles = dict(handles or {})
        self._models: dict[str, Any] = {}

    def _model(self, category: str) -> Any:
        """The category's model points in a k-d tree (None: nothing to register)."""
        found = self._models.get(category)
        if found is None:
            from scipy.spatial import cKDTree

            pts = model_cloud(self.geometries.get(category) or {})
            if pts is None:
                return None
            found = self._models[category] = cKDTree(pts)
        return found

    def localize(
        self, frame: Frame, detection: Detection, prior: Array | None = None
    ) -> Localization:
        """The pose of one detection (never raises on what the camera gave).

        Args:
            prior: Where the object is believed to be (base frame), for one that rests on
                nothing: an object in the hand, registered in 6D by ICP from the hand's pose
                (no support plane, no resting prior).
        """
        mask = box_mask(frame.depth.shape, detection.box)
        if not mask.any():
            return Localization(detection, None, why_not="the box lies outside the image")
        rows, cols = np.nonzero(mask & np.isfinite(frame.depth))
        if len(rows) < MIN_POINTS:
            return Localization(detection, None, why_not="no depth in the box")
        t = frame.T_base_optical
        pts = frame.intrinsics.back_project(frame.depth[rows, cols], rows, cols)
        pts = pts @ t[:3, :3].T + t[:3, 3]
        try:
            if detection.part == "handle":
                u0, v0, u1, v1 = detection.box
                w, h = u1 - u0, v1 - v0
                around = (u0 - w, v0 - h, u1 + w, v1 + h)  # the face round the bar
                rows, cols = np.nonzero(
                    box_mask(frame.depth.shape, around) & np.isfinite(frame.depth)
                )
                face = frame.intrinsics.back_project(frame.depth[rows, cols], rows, cols)
                face = face @ t[:3, :3].T + t[:3, 3]
                return self._handle(detection, pts, face, t[:3, 3])
            if prior is not None:
                return self._in_hand(detection, pts, prior)
            return self._object(detection, pts, t[:3, 3], frame, self._support(frame, detection))
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:  # degenerate clouds
            return Localization(detection, None, why_not=f"registration failed ({exc})")

    def _plane(self, cloud: Any, distance: float) -> tuple[Array, Any]:
        """RANSAC's plane ``(a, b, c, d)`` and its inliers, the same for the same cloud."""
        return plane_ransac(np.asarray(cloud.points), distance)

    def _cloud(self, pts: Array) -> Any:
        o3d = self._o3d
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        return cloud.voxel_down_sample(VOXEL)

    @staticmethod
    def _central_cluster(pts: Array, labels: Array, frame: Frame, detection: Detection) -> int:
        """The cluster that fills the middle of the box (what the detector boxed; a larger
        one behind it is the background), the nearer of two that fill it alike."""
        t = se3.inverse(frame.T_base_optical)
        opt = pts @ t[:3, :3].T + t[:3, 3]
        uv = frame.intrinsics.project(opt)
        u0, v0, u1, v1 = detection.box
        du, dv = (u1 - u0) / 4, (v1 - v0) / 4
        inner = (uv[:, 0] >= u0 + du) & (uv[:, 0] <= u1 - du) & (uv[:, 1] >= v0 + dv)
        inner &= uv[:, 1] <= v1 - dv
        best, key = -1, (-1, 0.0)
        for k in range(int(labels.max()) + 1):
            mine = labels == k
            score = (int((mine & inner).sum()), -float(np.median(opt[mine, 2])))
            if score > key:
                best, key = k, score
        return best

    def _support(self, frame: Frame, detection: Detection) -> float | None:
        """The height of the surface the object stands on: a horizontal plane in the box
        stretched down by its height (the arm may hide the object's foot, not the table)."""
        u0, v0, u1, v1 = detection.box
        w, h = u1 - u0, v1 - v0
        mask = box_mask(frame.depth.shape, (u0 - 0.3 * w, v0 + 0.5 * h, u1 + 0.3 * w, v1 + h))
        rows, cols = np.nonzero(mask & np.isfinite(frame.depth))
        if len(rows) < 3 * MIN_POINTS:
            return None
        t = frame.T_base_optical
        pts = frame.intrinsics.back_project(frame.depth[rows, cols], rows, cols)
        cloud = self._cloud(pts @ t[:3, :3].T + t[:3, 3])
        if len(cloud.points) < 3 * MIN_POINTS:
            return None
        plane, inliers = self._plane(cloud, 0.006)
        n = plane[:3] / (np.linalg.norm(plane[:3]) or 1.0)
        if abs(n[2]) < math.cos(math.radians(15)) or len(inliers) < 0.2 * len(cloud.points):
            return None
        return float(np.median(np.asarray(cloud.points)[inliers][:, 2]))

    def _object(
        self, detection: Detection, pts: Array, eye: Array, frame: Frame, support: float | None
    ) -> Localization:
        geometry = self.geometries.get(detection.category) or {}
        model = self._model(detection.category)
        if model is None:
            return Localization(detection, None, why_not="not localizable (no geometry)")
        if support is None:  # the resting prior stands it on a surface: none seen, no pose
            return Localization(detection, None, why_not="no surface under it in view")
        floor = support
        cloud = self._cloud(pts)
        keep = np.nonzero(np.asarray(cloud.points)[:, 2] > floor + 0.006)[0]
        cloud = cloud.select_by_index(keep)  # the surface and everything under it
        if len(cloud.points) < MIN_POINTS:
            return Localization(detection, None, why_not="too few points off the surface")
        labels = np.asarray(cloud.cluster_dbscan(CLUSTER_EPS, 8))
        if labels.size == 0 or labels.max() < 0:
            return Localization(detection, None, why_not="no cluster")
        best = self._central_cluster(np.asarray(cloud.points), labels, frame, detection)
        cluster = cloud.select_by_index(np.nonzero(labels == best)[0])
        c = np.asarray(cluster.points)
        if len(c) < MIN_POINTS:
            return Localization(detection, None, why_not="too few points in the object")
        # the resting prior: upright, -x towards the camera, axis behind the seen surface
        view = c.mean(0) - eye
        view[2] = 0.0
        view /= np.linalg.norm(view) or 1.0
        yaw = math.atan2(view[1], view[0])
        radius = float(geometry.get("radius", 0.0)) or 0.25 * min(
            float(v) for v in (geometry.get("size") or [0.1, 0.1])[:2]
        )
        centre = c.mean(0)[:2] + view[:2] * (2 * radius / math.pi)
        init = _upright(yaw, [centre[0], centre[1], floor])
        found, result = self._icp(cluster, model, init)
        # the prior holds: upright; a shape symmetric about z keeps the prior's yaw
        if geometry.get("type") != "cylinder":
            yaw = math.atan2(found[1, 0], found[0, 0])
        pose = _upright(yaw, [found[0, 3], found[1, 3], floor])
        return Localization(
            detection, pose, float(result.fitness), float(result.inlier_rmse), len(c)
        )

    def _icp(self, observed: Any, model: Any, init: Array) -> tuple[Array, IcpResult]:
        """The model's pose (base frame) from point-to-point ICP of the observed points (an
        Open3D cloud) onto it, started at ``init``; and the fit (fitness, inlier RMSE)."""
        result = icp(np.asarray(observed.points), model, ICP_DISTANCE, se3.inverse(init))
        return se3.inverse(result.transformation), result

    def _in_hand(self, detection: Detection, pts: Array, prior: Array) -> Localization:
        """ICP from ``prior`` onto the points near it (the robot's own pixels are already out
        of the depth): the pose of an object in the hand, as it sits there now."""
        model = self._model(detection.category)
        if model is None:
            return Localization(detection, None, why_not="not localizable (no geometry)")
        near = pts[np.linalg.norm(pts - prior[:3, 3], axis=1) < IN_HAND_RADIUS]
        cloud = self._cloud(near)
        if len(cloud.points) < MIN_POINTS:
            return Localization(detection, None, why_not="too few points near the hand")
        pose, result = self._icp(cloud, model, prior)
        return Localization(
            detection,
            pose,
            float(result.fitness),
            float(result.inlier_rmse),
            len(cloud.points),
            in_hand=True,
        )

    def _handle(self, detection: Detection, pts: Array, face: Array, eye: Array) -> Localization:
        cloud, around = self._cloud(pts), self._cloud(face)
        if len(cloud.points) < 5 or len(around.points) < MIN_POINTS:
            return Localization(detection, None, why_not="too few points")
        plane, inliers = self._plane(around, 0.005)
        n = np.asarray(plane[:3], dtype=float)
        d = float(plane[3])
        norm = float(np.linalg.norm(n))
        if norm == 0 or abs(n[2] / norm) > math.sin(math.radians(20)):
            return Localization(detection, None, why_not="no vertical face in the box")
        n, d = n / norm, d / norm
        if n @ eye + d < 0:  # towards the camera
            n, d = -n, -d
        all_pts = np.asarray(cloud.points)
        height = all_pts @ n + d
        band = (height > 0.01) & (height < 0.06)
        if band.sum() < 5:
            return Localization(detection, None, why_not="no bar in front of the face")
        # the bar's front, not its posts: the points within 8 mm of the proudest
        bar = all_pts[band & (height > height[band].max() - 0.008)]
        r = self.handles.get(detection.category, 0.006)
        centre = bar.mean(0) - r * n
        x = -n  # into the face, as the handle frame's x
        x[2] = 0.0
        x /= np.linalg.norm(x)
        z = np.array([0.0, 0.0, 1.0])
        y = np.cross(z, x)
        pose = np.eye(4)
        pose[:3, :3] = np.stack([x, y, z], 1)
        pose[:3, 3] = centre
        on_plane = np.asarray(around.points)[np.asarray(inliers, dtype=int)]
        rmse = float(np.sqrt(np.mean((on_plane @ n + d) ** 2))) if len(on_plane) else math.inf
        return Localization(detection, pose, len(inliers) / len(around.points), rmse, len(bar))
