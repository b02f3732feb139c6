"""Null-space elbow task of §2.3.1: ``τ_null = −N J_eᵀ f_e``.

- ``f_e = K_e x̃_e + D_e ẋ_e`` on the elbow *position* only (translational part, 3-vector):
  ``x̃_e = x_e − x_e,d`` (site ``elbow``, world), ``ẋ_e = J_e q̇`` with ``J_e`` the 3×n linear
  rows of the elbow Jacobian over the arm joints.
- ``N = I − Jᵀ (J M⁻¹ Jᵀ)⁻¹ J M⁻¹ = I − Jᵀ Λ J M⁻¹``: the *dynamically consistent* null-space
  projector of the EE task (``J`` the 6×n EE Jacobian, ``M`` the arm's joint-space mass
  matrix): torques ``N τ₀`` produce no EE acceleration, ``J M⁻¹ N = 0``.
- Damping design: ``D_e = 2 ζ_e sqrt(K_e Λ_e,diag)`` with ``Λ_e = (J_e M⁻¹ J_eᵀ)⁻¹`` the
  elbow's Cartesian mass (diagonal entries only: the simpler per-axis design).

The desired elbow position is set per SCT state (``outward`` for manipulation, ``compact``
for passing a door: ``robot/edan.yaml``'s ``elbow_targets``, positions in the base frame C),
see :meth:`NullSpaceElbow.set_named_target`. With a 7-DoF arm and a 6-DoF EE task the null
space is one-dimensional, so the elbow moves *towards* its target as far as the EE task allows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sctkit.control.gains import ControllerConfigError, NullSpaceGains

__all__ = ["NullSpaceElbow", "null_space_projector"]

Array = NDArray[np.float64]


def null_space_projector(jac: Array, m_inv: Array, lam: Array) -> Array:
    """``N = I − Jᵀ Λ J M⁻¹`` (n×n), the dynamically consistent projector for torques."""
    n = m_inv.shape[0]
    return np.eye(n) - jac.T @ lam @ jac @ m_inv


class NullSpaceElbow:
    """The elbow task: its target and the torque ``τ_null`` over the arm joints."""

    def __init__(self, gains: NullSpaceGains, targets: Mapping[str, Array] | None = None) -> None:
        """Set up the task.

        Args:
            gains: ``K_e`` and ``ζ_e``; ``gains.elbow_target`` is selected if ``targets`` has it.
            targets: Named elbow positions in the base frame C (``outward``, ``compact``).
        """
        self.stiffness = np.asarray(gains.stiffness, dtype=float)
        self._k_diag = np.diag(self.stiffness).copy()
        self.damping_ratio = float(gains.damping_ratio)
        self.targets = {k: np.asarray(v, dtype=float) for k, v in (targets or {}).items()}
        self.target_in_base: Array | None = None
        """The elbow target in C; ``None`` until set (then the task is inactive)."""
        self.state = ""
        if gains.elbow_target in self.targets:
            self.set_named_target(gains.elbow_target)
        self.last_error = np.zeros(3)
        """``x̃_e`` (world) of the last :meth:`torque`."""

    def set_named_target(self, name: str) -> None:
        """Select an elbow target by its SCT-state name (``outward``, ``compact``)."""
        if name not in self.targets:
            raise ControllerConfigError(
                f"unknown elbow target {name!r}; known: {', '.join(sorted(self.targets))}"
            )
        self.target_in_base = self.targets[name].copy()
        self.state = name

    def set_target(self, xyz_in_base: Array) -> None:
        """Set the elbow target directly (base frame C)."""
        self.target_in_base = np.asarray(xyz_in_base, dtype=float).copy()
        self.state = "custom"

    def torque(
        self,
        base_pose: Array,
        elbow_pos: Array,
        elbow_vel: Array,
        jac_e: Array,
        jac: Array,
        lam: Array,
        m_inv: Array,
    ) -> Array:
        """``τ_null = −N J_eᵀ f_e`` over the arm joints.

        ``N`` is applied as ``N τ₀ = τ₀ − Jᵀ Λ J M⁻¹ τ₀`` (vector products; the same as
        :func:`null_space_projector` ``@ τ₀``).

        Args:
            base_pose: World pose (4×4) of the base frame C (the target lives in C).
            elbow_pos: Elbow position (world).
            elbow_vel: Elbow linear velocity (world).
            jac_e: 3×n linear elbow Jacobian over the arm joints.
            jac: 6×n EE Jacobian over the arm joints.
            lam: The EE's Cartesian mass ``Λ = (J M⁻¹ Jᵀ)⁻¹``.
            m_inv: The arm's ``M⁻¹``.
        """
        if self.target_in_base is None:
            self.last_error = np.zeros(3)
            return np.zeros(m_inv.shape[0])
        target = base_pose[:3, :3] @ self.target_in_base + base_pose[:3, 3]
        err = elbow_pos - target
        lam_inv_diag = ((jac_e @ m_inv) * jac_e).sum(axis=1)  # diag(J_e M⁻¹ J_eᵀ)
        lam_diag = 1.0 / np.maximum(lam_inv_diag, 1e-9)
        damping = 2.0 * self.damping_ratio * np.sqrt(self._k_diag * lam_diag)
        f_e = self.stiffness @ err + damping * elbow_vel
        self.last_error = err
        tau0 = jac_e.T @ f_e
        out: Array = -(tau0 - jac.T @ (lam @ (jac @ (m_inv @ tau0))))
        return out

    def elbow_force(
        self, base_pose: Any, elbow_pos: Array, elbow_vel: Array, lam_e_inv_diag: Array
    ) -> Array:
        """``f_e = K_e x̃_e + D_e ẋ_e`` (world), the force of :meth:`torque`, on Python floats.

        Args:
            base_pose: pinocchio's ``SE3`` world pose of the base frame C.
            elbow_pos: Elbow position (world).
            elbow_vel: Elbow linear velocity (world).
            lam_e_inv_diag: ``diag(J_e M⁻¹ J_eᵀ)``.
        """
        assert self.target_in_base is not None
        rot = base_pose.rotation.tolist()
        px, py, pz = base_pose.translation.tolist()
        tx, ty, tz = self.target_in_base.tolist()
        ex, ey, ez = elbow_pos.tolist()
        err = (
            ex - (rot[0][0] * tx + rot[0][1] * ty + rot[0][2] * tz + px),
            ey - (rot[1][0] * tx + rot[1][1] * ty + rot[1][2] * tz + py),
            ez - (rot[2][0] * tx + rot[2][1] * ty + rot[2][2] * tz + pz),
        )
        self.last_error = np.array(err)
        zeta2 = 2.0 * self.damping_ratio
        f = []
        for row, k, li, vi in zip(
            self.stiffness.tolist(),
            self._k_diag.tolist(),
            lam_e_inv_diag.tolist(),
            elbow_vel.tolist(),
            strict=True,
        ):
            d = zeta2 * math.sqrt(k * (1.0 / max(li, 1e-9)))
            f.append(row[0] * err[0] + row[1] * err[1] + row[2] * err[2] + d * vi)
        return np.array(f)
