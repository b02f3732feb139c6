"""Units and pose conversion, checked against an independent library (scipy)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from sctkit.dsl.poses import canonical, rpy_to_quat
from sctkit.dsl.units import UNITS, parse_quantity


@pytest.mark.parametrize(
    ("text", "kind", "si"),
    [
        ("25deg", "angle", math.radians(25)),
        ("1.5cm", "length", 0.015),
        ("1.5 cm", "length", 0.015),
        ("500ms", "duration", 0.5),
        ("-3mm", "length", -0.003),
        ("1e-3", "length", 0.001),
        (0.4, "angle", 0.4),
        ("800N/m", "stiffness", 800.0),
        ("90deg/s", "angular_velocity", math.pi / 2),
    ],
)
def test_quantities(text: object, kind: str, si: float) -> None:
    q = parse_quantity(text, kind)
    assert q.error is None and q.value == pytest.approx(si)


@pytest.mark.parametrize(
    ("text", "kind", "words"),
    [
        ("3furlong", "length", "unknown unit"),
        ("2s", "length", "is a duration"),
        ("25deg", "length", "is an angle"),
        ("fast", "velocity", "not a quantity"),
        (True, "length", "boolean"),
        (float("nan"), "length", "not a finite"),
    ],
)
def test_bad_quantities(text: object, kind: str, words: str) -> None:
    q = parse_quantity(text, kind)
    assert q.value is None and q.error is not None and words in q.error


@given(st.floats(-1e6, 1e6, allow_nan=False), st.sampled_from(sorted(UNITS)))
def test_every_unit_scales_to_si(value: float, kind: str) -> None:
    for unit, factor in UNITS[kind].items():
        q = parse_quantity(f"{value!r}{unit}", kind)
        assert q.error is None and q.value == pytest.approx(value * factor, rel=1e-12, abs=1e-12)


angles = st.floats(-math.pi, math.pi, allow_nan=False)


@given(angles, angles, angles)
def test_rpy_matches_scipy(roll: float, pitch: float, yaw: float) -> None:
    w, x, y, z = rpy_to_quat(roll, pitch, yaw)
    ours = Rotation.from_quat([x, y, z, w]).as_matrix()
    # fixed axes X, then Y, then Z: scipy's extrinsic "xyz"
    theirs = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    np.testing.assert_allclose(ours, theirs, atol=1e-12)
    q = canonical((w, x, y, z))
    assert q[0] >= 0 and math.isclose(sum(c * c for c in q), 1.0, rel_tol=1e-9)
