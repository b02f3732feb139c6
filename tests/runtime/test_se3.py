"""``sctkit.runtime.se3`` against scipy's ``Rotation`` on random inputs.

scipy keeps quaternions scalar-last ``(x, y, z, w)``; se3 keeps them ``(w, x, y, z)``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from sctkit.runtime import se3
from tests.strategies import poses, unit_quats, unit_vectors

SETTINGS = settings(deadline=None, max_examples=60)

angles = st.floats(-math.pi, math.pi)


def scipy_rot(q: np.ndarray) -> Rotation:
    w, x, y, z = q
    return Rotation.from_quat([x, y, z, w])


def as_wxyz(r: Rotation) -> np.ndarray:
    x, y, z, w = r.as_quat()
    return np.array([w, x, y, z])


@SETTINGS
@given(unit_quats())
def test_quat_to_matrix_matches_scipy(q: np.ndarray) -> None:
    np.testing.assert_allclose(se3.quat_to_matrix(q), scipy_rot(q).as_matrix(), atol=1e-12)


@SETTINGS
@given(unit_quats())
def test_matrix_to_quat_matches_scipy_and_is_canonical(q: np.ndarray) -> None:
    r = scipy_rot(q).as_matrix()
    mine = se3.matrix_to_quat(r)
    ref = as_wxyz(scipy_rot(q))
    ref = -ref if ref[0] < 0 else ref
    assert mine[0] >= 0
    assert abs(np.linalg.norm(mine) - 1) < 1e-12
    # q and -q are the same rotation; with w ≈ 0 the sign is a coin toss
    assert min(np.abs(mine - ref).max(), np.abs(mine + ref).max()) < 1e-9
    np.testing.assert_allclose(se3.quat_to_matrix(mine), r, atol=1e-12)


@pytest.mark.parametrize(
    "q",
    [
        (1, 0, 0, 0),
        (0, 1, 0, 0),
        (0, 0, 1, 0),
        (0, 0, 0, 1),
        (0.5, 0.5, 0.5, 0.5),
        (0, 0, 0.6, 0.8),
    ],
)
def test_matrix_to_quat_every_branch(q: tuple[float, ...]) -> None:
    """Shepperd's four branches (trace, then the largest diagonal element)."""
    qa = np.array(q, dtype=float)
    back = se3.matrix_to_quat(se3.quat_to_matrix(qa))
    assert min(np.abs(back - qa).max(), np.abs(back + qa).max()) < 1e-12


@SETTINGS
@given(angles, st.floats(-1.5, 1.5), angles)
def test_rpy_matrix_is_fixed_axis_xyz(roll: float, pitch: float, yaw: float) -> None:
    """docs/dsl.md: ``R = Rz(yaw) Ry(pitch) Rx(roll)`` = scipy's extrinsic ``"xyz"``."""
    ref = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    np.testing.assert_allclose(se3.rpy_matrix(roll, pitch, yaw), ref, atol=1e-12)


@SETTINGS
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_euler_to_matrix(v: list[float]) -> None:
    t = se3.euler_to_matrix(v)
    np.testing.assert_allclose(t[:3, 3], v[:3])
    ref = Rotation.from_euler("xyz", v[3:]).as_matrix()
    np.testing.assert_allclose(t[:3, :3], ref, atol=1e-12)
    np.testing.assert_array_equal(t[3], [0, 0, 0, 1])
    assert se3.is_rigid(t)


@SETTINGS
@given(unit_vectors(), angles)
def test_axis_angle_matches_rotvec(axis: np.ndarray, angle: float) -> None:
    ref = Rotation.from_rotvec(axis * angle).as_matrix()
    np.testing.assert_allclose(se3.axis_angle(axis, angle), ref, atol=1e-12)


@SETTINGS
@given(unit_vectors(), unit_vectors())
def test_rotation_between_is_the_smallest(a: np.ndarray, b: np.ndarray) -> None:
    r = se3.rotation_between(a, b)
    assert se3.is_rigid(np.block([[r, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]))
    np.testing.assert_allclose(r @ a, b, atol=1e-9)
    # the smallest rotation turns by the angle between the vectors, about an axis normal to both
    angle = math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))
    rot = Rotation.from_matrix(r)
    assert rot.magnitude() == pytest.approx(angle, abs=1e-9)
    if 1e-6 < angle < math.pi - 1e-6:
        rv = rot.as_rotvec()
        assert abs(rv @ a) < 1e-9 and abs(rv @ b) < 1e-9


@pytest.mark.parametrize("a", [(1, 0, 0), (0, 1, 0), (0, 0, -1), (0.6, 0.8, 0)])
def test_rotation_between_same_and_opposite(a: tuple[float, ...]) -> None:
    v = np.array(a, dtype=float)
    np.testing.assert_allclose(se3.rotation_between(v, v), np.eye(3), atol=1e-12)
    r = se3.rotation_between(v, -v)
    np.testing.assert_allclose(r @ v, -v, atol=1e-12)
    assert Rotation.from_matrix(r).magnitude() == pytest.approx(math.pi)


@SETTINGS
@given(unit_quats(), unit_quats(), st.floats(0.0, 1.0))
def test_slerp_matches_scipy(q0: np.ndarray, q1: np.ndarray, t: float) -> None:
    ref = Slerp([0.0, 1.0], Rotation.concatenate([scipy_rot(q0), scipy_rot(q1)]))([t])[0]
    mine = se3.slerp(q0, q1, t)
    assert abs(np.linalg.norm(mine) - 1) < 1e-12
    assert (scipy_rot(mine).inv() * ref).magnitude() < 1e-9


@SETTINGS
@given(unit_quats(), unit_vectors(), st.floats(0.0, 0.1), st.floats(0.0, 1.0))
def test_slerp_of_close_quaternions_matches_scipy(
    q0: np.ndarray, axis: np.ndarray, angle: float, t: float
) -> None:
    """Close rotations (where a normalised lerp would be off by up to 1e-6 rad)."""
    r0 = scipy_rot(q0)
    r1 = Rotation.from_rotvec(axis * angle) * r0
    mine = se3.slerp(q0, as_wxyz(r1), t)
    ref = Slerp([0.0, 1.0], Rotation.concatenate([r0, r1]))([t])[0]
    assert (scipy_rot(mine).inv() * ref).magnitude() < 1e-9


def test_slerp_ends_and_shortest_path() -> None:
    q0 = np.array([1.0, 0, 0, 0])
    q1 = as_wxyz(Rotation.from_rotvec([0, 0, 2.0]))
    np.testing.assert_allclose(se3.slerp(q0, q1, 0.0), q0, atol=1e-12)
    np.testing.assert_allclose(se3.slerp(q0, q1, 1.0), q1, atol=1e-12)
    half = se3.slerp(q0, -q1, 0.5)  # -q1 is the same rotation: still the short way
    assert scipy_rot(half).magnitude() == pytest.approx(1.0)


@SETTINGS
@given(poses(2.0))
def test_inverse(t: np.ndarray) -> None:
    inv = se3.inverse(t)
    np.testing.assert_allclose(inv, np.linalg.inv(t), atol=1e-12)
    np.testing.assert_allclose(inv @ t, np.eye(4), atol=1e-12)
    assert se3.is_rigid(inv)


@SETTINGS
@given(poses(2.0), poses(2.0))
def test_distance_matches_scipy(a: np.ndarray, b: np.ndarray) -> None:
    dp, da = se3.distance(a, b)
    assert dp == pytest.approx(float(np.linalg.norm(a[:3, 3] - b[:3, 3])), abs=1e-12)
    ref = (Rotation.from_matrix(a[:3, :3]).inv() * Rotation.from_matrix(b[:3, :3])).magnitude()
    assert da == pytest.approx(ref, abs=1e-9)


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-9, 1e-7, 1e-3, 1.0, 3.0, math.pi])
def test_rotation_angle_small_and_large(angle: float) -> None:
    """Small angles too: ``acos`` of the trace alone returns 0 below ~1e-8 rad."""
    r = se3.axis_angle(np.array([0.6, 0.0, 0.8]), angle)
    assert se3.rotation_angle(r) == pytest.approx(angle, rel=1e-6, abs=1e-15)


@SETTINGS
@given(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3), unit_quats())
def test_make_and_from_json(xyz: list[float], q: np.ndarray) -> None:
    t = se3.make(xyz, q)
    np.testing.assert_array_equal(t[:3, 3], xyz)
    np.testing.assert_allclose(t[:3, :3], scipy_rot(q).as_matrix(), atol=1e-12)
    np.testing.assert_array_equal(se3.from_json({"xyz": xyz, "quat": list(q)}), t)
    assert se3.is_rigid(t)


def test_is_rigid_rejects() -> None:
    assert se3.is_rigid(se3.identity())
    assert not se3.is_rigid(np.diag([1.0, 1.0, -1.0, 1.0]))  # a reflection
    assert not se3.is_rigid(np.diag([2.0, 1.0, 1.0, 1.0]))
    bad = np.eye(4)
    bad[3, 0] = 1.0
    assert not se3.is_rigid(bad)
    nan = np.eye(4)
    nan[0, 3] = math.nan
    assert not se3.is_rigid(nan)


def test_axes() -> None:
    assert set(se3.AXES) == {"x", "y", "z", "-x", "-y", "-z"}
    np.testing.assert_array_equal(se3.AXES["-y"], [0, -1, 0])
    np.testing.assert_array_equal(se3.AXES["z"], [0, 0, 1])


@SETTINGS
@given(poses(2.0), st.floats(-1e-4, 1e-4), st.integers(0, 15), st.sampled_from([1e-9, 1e-6]))
def test_is_rigid_matches_the_numpy_statement(
    t: np.ndarray, nudge: float, k: int, tol: float
) -> None:
    """The float test of ``is_rigid`` says what the numpy one says, on rigid poses and on poses
    with one entry nudged (around the tolerances)."""
    assert se3.is_rigid(t, tol) == se3._is_rigid_numpy(t, tol)
    bent = t.copy()
    bent.flat[k] += nudge
    assert se3.is_rigid(bent, tol) == se3._is_rigid_numpy(bent, tol)
    for bad in (math.nan, math.inf, 1e308):
        broken = t.copy()
        broken.flat[k] = bad
        with np.errstate(over="ignore", invalid="ignore"):  # the numpy test's RᵀR overflows
            assert se3.is_rigid(broken, tol) == se3._is_rigid_numpy(broken, tol)


def test_is_rigid_other_inputs() -> None:
    assert not se3.is_rigid(np.eye(3))
    assert se3.is_rigid(np.eye(4, dtype=int))
    assert se3.is_rigid(np.eye(4).tolist())


def test_norm_is_numpys_to_the_bit() -> None:
    """``se3.norm`` replaces ``np.linalg.norm`` on the 30 Hz side: it must give the same float
    (whole runs stay bit-identical), on vectors, strided views and matrices."""
    rng = np.random.default_rng(7)
    for n in (1, 2, 3, 4, 6, 7, 16):
        for _ in range(300):
            v = rng.normal(size=n) * 10.0 ** rng.integers(-8, 4)
            assert se3.norm(v) == float(np.linalg.norm(v))
    for _ in range(300):
        t = rng.normal(size=(4, 4))
        assert se3.norm(t[:3, 3]) == float(np.linalg.norm(t[:3, 3]))  # a strided column
        assert se3.norm(t[:3, 3] - t[:3, 0]) == float(np.linalg.norm(t[:3, 3] - t[:3, 0]))
        assert se3.norm(t) == float(np.linalg.norm(t))
    assert se3.norm([3, 4]) == 5.0
    assert se3.norm([0.5, 0.5, 0.5, 0.5]) == 1.0


def test_all_finite_is_numpys_test() -> None:
    rng = np.random.default_rng(3)
    for shape in ((3,), (4, 4), (7,)):
        for _ in range(200):
            a = rng.normal(size=shape)
            assert se3.all_finite(a)
            for bad in (math.nan, math.inf, -math.inf, 1e308):
                b = a.copy()
                b.flat[rng.integers(b.size)] = bad
                c = b.copy()
                c.flat[rng.integers(c.size)] = 1e308  # two huge entries overflow the sum
                for arr in (b, c):
                    assert se3.all_finite(arr) == bool(np.all(np.isfinite(arr)))
    assert se3.all_finite([1.0, 2.0]) and not se3.all_finite([1.0, math.nan])
