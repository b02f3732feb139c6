"""Rigid transforms as 4×4 homogeneous matrices and unit quaternions ``(w, x, y, z)``.

Only what Algorithms 1 and 2 need, on plain numpy arrays: the SCT step runs at 30 Hz inside a
1 kHz loop, and a 4×4 product on numpy costs ~1 µs where an object wrapper costs several. Every
function is checked against scipy's ``Rotation`` in ``tests/runtime/test_se3.py``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

AXES: dict[str, Array] = {
    name: sign * np.eye(3)[i]
    for i, axis in enumerate("xyz")
    for name, sign in ((axis, 1.0), (f"-{axis}", -1.0))
}
"""Unit vectors of the signed axis names the DSL uses (``x`` ... ``-z``)."""


def norm(v: Array | Sequence[float]) -> float:
    """``np.linalg.norm(v)`` (the 2-norm of a vector, Frobenius of a matrix) without its
    dispatch: the same sum (``x.dot(x)`` of the flattened array) and a correctly rounded square
    root, so the same float; ~0.7 µs instead of ~3 on the 30 Hz side's 3-vectors."""
    x = np.asarray(v)
    if x.dtype != np.float64:
        return float(np.linalg.norm(x))
    x = x.ravel(order="K")
    return math.sqrt(x.dot(x))


_EYE4 = np.eye(4)
_EYE4.setflags(write=False)


def all_finite(a: Array | Sequence[float]) -> bool:
    """``np.all(np.isfinite(a))`` of a small float array: a finite sum has finite terms, so
    only a non-finite sum (or an overflow) looks at each entry. One numpy call instead of two
    (each costs more than the sum of 16 floats on the 30 Hz side)."""
    values = np.asarray(a, dtype=float).ravel().tolist()
    return math.isfinite(sum(values)) or all(math.isfinite(v) for v in values)


def identity() -> Array:
    """The identity transform."""
    return np.eye(4)


def quat_to_matrix(q: Sequence[float] | Array) -> Array:
    """Rotation matrix of the unit quaternion ``q = (w, x, y, z)``."""
    # on Python floats: numpy scalars cost ~5x more per operation, for the same IEEE result
    w, x, y, z = q.tolist() if isinstance(q, np.ndarray) else q
    return np.array(_rotation_rows(w, x, y, z))


def _rotation_rows(w: float, x: float, y: float, z: float) -> list[list[float]]:
    """The rows of :func:`quat_to_matrix`, as floats."""
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def _shepperd(m: list[list[float]]) -> tuple[float, float, float, float]:
    """The unnormalised quaternion ``(w, x, y, z)`` of a rotation's rows (Shepperd's method)."""
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return 0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s
    if m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        return (m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s
    if m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        return (m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s
    s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
    return (m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s


def matrix_to_quat(r: Array) -> Array:
    """Unit quaternion ``(w, x, y, z)``, ``w >= 0``, of a rotation matrix (Shepperd's method)."""
    m = np.asarray(r)[:3, :3].tolist()  # indexed as m[i][j]: floats, not numpy scalars
    q = np.array(_shepperd(m))
    q /= math.sqrt(q.dot(q))  # np.linalg.norm's own sum, without its dispatch
    return -q if q[0] < 0 else q


def quat_floats(rows: list[list[float]]) -> tuple[float, float, float, float]:
    """:func:`matrix_to_quat` of a rotation given as rows of floats, as floats (no numpy: for
    code that formats a pose per row of a stream)."""
    w, x, y, z = _shepperd(rows)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0:
        n = -n
    return w / n, x / n, y / n, z / n


def make(xyz: Sequence[float] | Array, quat: Sequence[float] | Array = (1, 0, 0, 0)) -> Array:
    """The transform with translation ``xyz`` and rotation ``quat`` (w, x, y, z)."""
    w, x, y, z = quat.tolist() if isinstance(quat, np.ndarray) else quat
    (r0, r1, r2) = _rotation_rows(w, x, y, z)
    px, py, pz = xyz.tolist() if isinstance(xyz, np.ndarray) else xyz
    return np.array([[*r0, px], [*r1, py], [*r2, pz], [0.0, 0.0, 0.0, 1.0]], dtype=float)


def from_json(pose: dict[str, Sequence[float]]) -> Array:
    """A compiled pose ``{"xyz": [...], "quat": [w, x, y, z]}``."""
    return make(pose["xyz"], pose["quat"])


def inverse(t: Array) -> Array:
    """``t⁻¹`` of a rigid transform (no general matrix inverse)."""
    out = _EYE4.copy()  # np.eye is a Python function: a copy is several times cheaper
    r = t[:3, :3]
    out[:3, :3] = r.T
    out[:3, 3] = -r.T @ t[:3, 3]
    return out


def rpy_matrix(roll: float, pitch: float, yaw: float) -> Array:
    """``Rz(yaw) Ry(pitch) Rx(roll)``: fixed axes x, then y, then z (the DSL's ``rpy``)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def euler_to_matrix(v: Sequence[float] | Array) -> Array:
    """The displacement of §2.6.1: ``v = (tx, ty, tz, rx, ry, rz)`` as a homogeneous matrix.

    Translation ``(tx, ty, tz)``; rotation ``Rz(rz) Ry(ry) Rx(rx)``, adequate for the small
    rotations of one step (for small angles the order does not matter to first order).
    """
    t = _EYE4.copy()
    t[:3, :3] = rpy_matrix(v[3], v[4], v[5])
    t[:3, 3] = v[0], v[1], v[2]
    return t


def axis_angle(axis: Array, angle: float) -> Array:
    """Rotation matrix of ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    k = 1 - c
    return np.array(
        [
            [c + x * x * k, x * y * k - z * s, x * z * k + y * s],
            [y * x * k + z * s, c + y * y * k, y * z * k - x * s],
            [z * x * k - y * s, z * y * k + x * s, c + z * z * k],
        ]
    )


def rotation_between(a: Array, b: Array) -> Array:
    """The smallest rotation turning unit vector ``a`` onto unit vector ``b``."""
    c = float(np.dot(a, b))
    axis = np.cross(a, b)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        # opposite: any axis orthogonal to a
        ortho = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
        return axis_angle(ortho / np.linalg.norm(ortho), math.pi)
    return axis_angle(axis / s, math.atan2(s, c))


def rotation_angle(r: Array) -> float:
    """The angle of a rotation matrix, in [0, π].

    ``atan2(sin θ, cos θ)`` from the skew part and the trace: ``acos`` of the trace alone
    loses small angles (it returns 0 below ~1e-8 rad, where ``cos θ`` rounds to 1).
    """
    c = r[0, 0] + r[1, 1] + r[2, 2] - 1.0
    s = math.hypot(r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1])
    return math.atan2(s, c)


def distance(a: Array, b: Array) -> tuple[float, float]:
    """Translational (m) and rotational (rad) distance between two poses."""
    return (
        norm(a[:3, 3] - b[:3, 3]),
        rotation_angle(a[:3, :3].T @ b[:3, :3]),
    )


def slerp(q0: Array, q1: Array, t: float) -> Array:
    """Spherical linear interpolation of unit quaternions (Shoemake), shortest path."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    if float(np.dot(q0, q1)) < 0:
        q1 = -q1
    # the angle between the two 4-vectors, accurate when small (acos of the dot product is not)
    theta = 2.0 * math.atan2(float(np.linalg.norm(q1 - q0)), float(np.linalg.norm(q1 + q0)))
    s = math.sin(theta)
    if s < 1e-12:  # equal to rounding: normalised lerp
        q = q0 + t * (q1 - q0)
        return q / np.linalg.norm(q)
    return (math.sin((1 - t) * theta) * q0 + math.sin(t * theta) * q1) / s


_EYE3 = np.eye(3)
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def is_rigid(t: Array, tol: float = 1e-9) -> bool:
    """Whether ``t`` is a proper rigid transform (orthonormal rotation, last row 0 0 0 1).

    The tests of ``np.allclose(a, b, atol=tol)`` (``|a − b| ≤ tol + 1e-5 |b|``) on ``RᵀR`` and
    the last row, and ``|det R − 1| < tol``, written out on floats: this runs at 30 Hz on every
    target and world pose, and ``np.allclose`` costs ~20 µs a call, numpy's small products ~5.
    :func:`_is_rigid_numpy` is the same test on numpy (the tests hold the two equal)."""
    if not isinstance(t, np.ndarray) or t.shape != (4, 4) or t.dtype != np.float64:
        return _is_rigid_numpy(t, tol)
    (a, b, c, x), (d, e, f, y), (g, h, i, z), (l0, l1, l2, l3) = t.tolist()
    # a finite sum has finite terms; only a non-finite one (or an overflow) looks at each
    values = (a, b, c, x, d, e, f, y, g, h, i, z, l0, l1, l2, l3)
    if not math.isfinite(sum(values)) and not all(math.isfinite(v) for v in values):
        return False
    diagonal = tol + 1e-5
    # RᵀR: the products of the columns (a, d, g), (b, e, h), (c, f, i)
    if not (
        abs(a * a + d * d + g * g - 1.0) <= diagonal
        and abs(b * b + e * e + h * h - 1.0) <= diagonal
        and abs(c * c + f * f + i * i - 1.0) <= diagonal
        and abs(a * b + d * e + g * h) <= tol
        and abs(a * c + d * f + g * i) <= tol
        and abs(b * c + e * f + h * i) <= tol
    ):
        return False
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if not abs(det - 1.0) < tol:
        return False
    return bool(abs(l0) <= tol and abs(l1) <= tol and abs(l2) <= tol and abs(l3 - 1.0) <= diagonal)


def _is_rigid_numpy(t: Array, tol: float = 1e-9) -> bool:
    """:func:`is_rigid` on numpy arrays (any shape: a wrong one is not rigid)."""
    t = np.asarray(t, dtype=float)
    if t.shape != (4, 4) or not np.isfinite(t).all():
        return False
    r = t[:3, :3]
    if (np.abs(r.T @ r - _EYE3) > tol + 1e-5 * _EYE3).any():
        return False
    (a, b, c), (d, e, f), (g, h, i) = r.tolist()
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if not abs(det - 1.0) < tol:
        return False
    return not bool((np.abs(t[3] - _LAST_ROW) > tol + 1e-5 * _LAST_ROW).any())
