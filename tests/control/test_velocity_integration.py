"""Direct control's velocity integration (§2.3.4): ``ẋ_d = k u`` and the boundary term."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from sctkit.control.velocity_integration import Mode, VelocityIntegrator, remove_into_wall
from sctkit.runtime import se3

SETTINGS = settings(deadline=None, max_examples=80)
DT = 1e-3

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(unit, unit, unit).map(np.array)


def start_pose() -> np.ndarray:
    return se3.make([0.4, -0.2, 0.9], se3.matrix_to_quat(se3.rpy_matrix(0.3, -0.5, 1.2)))


@pytest.mark.parametrize("mode", list(Mode))
def test_zero_input_holds_the_pose_and_synergy_exactly(mode: Mode) -> None:
    vi = VelocityIntegrator(start_pose(), synergy=0.4)
    before = vi.pose
    for _ in range(100):
        out = vi.step([0.0, 0.0, 0.0], mode, [0.0, 0.0, 3.0], DT)
    assert np.array_equal(out.pose, before)
    assert out.synergy == 0.4
    assert np.array_equal(out.twist, np.zeros(6))


def test_full_translational_input_moves_k_trans_times_t() -> None:
    vi = VelocityIntegrator(np.eye(4), k_trans=0.15)
    for _ in range(2000):
        out = vi.step([1.0, 0.0, -1.0], "translation", None, DT)
    np.testing.assert_allclose(out.pose[:3, 3], [0.15 * 2.0, 0.0, -0.15 * 2.0], atol=1e-12)
    np.testing.assert_array_equal(out.pose[:3, :3], np.eye(3))
    np.testing.assert_allclose(out.twist, [0.15, 0, -0.15, 0, 0, 0])


def test_full_rotational_input_turns_k_rot_times_t_about_base_axes_at_the_ee() -> None:
    x0 = start_pose()
    vi = VelocityIntegrator(x0, k_rot=0.6)
    for _ in range(1000):
        out = vi.step([0.0, 0.0, 1.0], Mode.ROTATION, None, DT)
    expected = se3.axis_angle(np.array([0.0, 0.0, 1.0]), 0.6) @ x0[:3, :3]
    np.testing.assert_allclose(out.pose[:3, :3], expected, atol=1e-12)
    np.testing.assert_array_equal(out.pose[:3, 3], x0[:3, 3])  # about the EE position
    assert se3.is_rigid(out.pose, tol=1e-12)


def test_grasp_integrates_k_grasp_times_t_and_clamps_to_0_1() -> None:
    vi = VelocityIntegrator(np.eye(4), k_grasp=0.5, synergy=0.2)
    for _ in range(1000):
        out = vi.step([1.0, 0.0, 0.0], "grasp", None, DT)
    assert out.synergy == pytest.approx(0.7, abs=1e-12)
    np.testing.assert_array_equal(out.pose, np.eye(4))
    for _ in range(2000):
        out = vi.step([1.0, 0.0, 0.0], "grasp", None, DT)
    assert out.synergy == 1.0
    for _ in range(3000):
        out = vi.step([-1.0, 0.0, 0.0], "grasp", None, DT)
    assert out.synergy == 0.0


def test_input_beyond_unit_range_is_clipped() -> None:
    vi = VelocityIntegrator(np.eye(4), k_trans=0.1)
    out = vi.step([5.0, 0.0, 0.0], "translation", None, 1.0)
    assert out.pose[0, 3] == pytest.approx(0.1)


def test_a_floor_removes_exactly_the_downward_component_and_keeps_the_tangential_one() -> None:
    vi = VelocityIntegrator(np.eye(4), k_trans=0.1)
    # the floor pushes the EE up (+z): moving down is into the wall
    out = vi.step([0.5, -0.3, -0.8], "translation", [0.0, 0.0, 12.0], 1.0)
    np.testing.assert_allclose(out.twist[:3], [0.05, -0.03, 0.0], atol=1e-15)
    np.testing.assert_allclose(out.pose[:3, 3], [0.05, -0.03, 0.0], atol=1e-15)


def test_moving_away_from_the_wall_is_unaffected() -> None:
    vi = VelocityIntegrator(np.eye(4), k_trans=0.1)
    out = vi.step([0.5, -0.3, 0.8], "translation", [0.0, 0.0, 12.0], 1.0)
    np.testing.assert_array_equal(out.twist[:3], 0.1 * np.array([0.5, -0.3, 0.8]))


def test_a_6d_wrench_uses_its_force_and_rotation_ignores_it() -> None:
    vi = VelocityIntegrator(np.eye(4), k_trans=0.1, k_rot=1.0)
    out = vi.step([0.0, 0.0, -1.0], "translation", [0, 0, 5.0, 1.0, 2.0, 3.0], 1.0)
    np.testing.assert_array_equal(out.pose, np.eye(4))
    out = vi.step([0.0, 0.0, -1.0], "rotation", [0, 0, 5.0], DT)
    np.testing.assert_allclose(out.twist, [0, 0, 0, 0, 0, -1.0])


@SETTINGS
@given(v=vec3, f=vec3, scale=st.floats(1e-3, 1e3))
def test_the_boundary_term_removes_only_the_into_wall_component(
    v: np.ndarray, f: np.ndarray, scale: float
) -> None:
    assume(float(np.linalg.norm(f)) > 1e-3)
    out = remove_into_wall(v, f * scale)
    n = -f / np.linalg.norm(f)
    into = float(v @ n)
    tangential = v - into * n
    if into > 0:
        assert abs(float(out @ n)) <= 1e-12
        np.testing.assert_allclose(out, tangential, atol=1e-12)
    else:
        np.testing.assert_array_equal(out, v)
    # never pushes further in, never changes the tangential part
    assert float(out @ n) <= max(into, 0.0) + 1e-12
    np.testing.assert_allclose(out - float(out @ n) * n, tangential, atol=1e-12)


def test_sliding_along_a_wall_for_a_long_time_never_enters_it() -> None:
    vi = VelocityIntegrator(np.eye(4), k_trans=0.2)
    n_out = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)  # the wall pushes along +x+y
    for _ in range(5000):
        out = vi.step([-1.0, 0.2, 0.5], "translation", 30.0 * n_out, DT)
    assert float(out.pose[:3, 3] @ n_out) >= -1e-12
    assert out.pose[2, 3] == pytest.approx(0.2 * 0.5 * 5.0)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (([math.nan, 0, 0], "translation", None, DT), "u must be 3 finite"),
        (([0, 0], "translation", None, DT), "u must be 3 finite"),
        (([0, 0, 0], "walk", None, DT), "valid modes: translation, rotation, grasp"),
        (([0, 0, 0], "translation", [0, math.inf, 0], DT), "f_v must be"),
        (([0, 0, 0], "translation", None, 0.0), "dt must be positive"),
        (([0, 0, 0], "translation", None, math.nan), "dt must be positive"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(args: tuple[object, ...], match: str) -> None:
    vi = VelocityIntegrator(np.eye(4))
    with pytest.raises(ValueError, match=match):
        vi.step(*args)  # type: ignore[arg-type]


def test_bad_construction_is_refused() -> None:
    with pytest.raises(ValueError, match="k_trans must be a positive"):
        VelocityIntegrator(np.eye(4), k_trans=0.0)
    with pytest.raises(ValueError, match="synergy must be in"):
        VelocityIntegrator(np.eye(4), synergy=1.5)
    bad = np.eye(4)
    bad[0, 3] = math.nan
    with pytest.raises(ValueError, match="finite 4x4 rigid"):
        VelocityIntegrator(bad)
