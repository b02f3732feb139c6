"""Hypothesis strategies shared by the property tests: unit quaternions and vectors, rotations,
poses, inputs."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from sctkit.runtime import se3

unit = st.floats(-1.0, 1.0, allow_nan=False)
"""A number in [-1, 1]: a user input, a quaternion component."""


@st.composite
def unit_quats(draw: st.DrawFn) -> np.ndarray:
    """A unit quaternion (w, x, y, z), any sign."""
    q = np.array([draw(unit) for _ in range(4)])
    n = float(np.linalg.norm(q))
    assume(n > 1e-3)
    return q / n


@st.composite
def unit_vectors(draw: st.DrawFn) -> np.ndarray:
    """A unit 3-vector."""
    v = np.array([draw(unit) for _ in range(3)])
    n = float(np.linalg.norm(v))
    assume(n > 1e-3)
    return v / n


@st.composite
def rotations(draw: st.DrawFn) -> np.ndarray:
    """A rotation matrix from a random unit quaternion."""
    return se3.quat_to_matrix(draw(unit_quats()))


@st.composite
def poses(draw: st.DrawFn, scale: float = 1.0) -> np.ndarray:
    """A rigid transform with its translation in [-scale, scale]³."""
    t = np.eye(4)
    t[:3, :3] = draw(rotations())
    t[:3, 3] = [draw(st.floats(-scale, scale)) for _ in range(3)]
    return t
