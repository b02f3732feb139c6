"""External forces from the joint torques (§2.3.2): ``τ_ext``, the EE wrench and ``τ_b^ext``.

The arm's joint torque sensors measure what the motors and the world put on the joints. What
the model does not explain is external:

    τ_ext = M(q) q̈ + b(q, q̇) − τ_passive − τ_m

(``b`` Coriolis, centrifugal and gravity; ``τ_m`` the motors' torques), over the arm's joints.
Contacts count as external (a door pushing back on the hand, the weight of a held mug): they
are what a sensor sees. In MuJoCo the terms are the last step's (``qacc``, ``qM``,
``qfrc_bias``, ``qfrc_passive``, ``qfrc_actuator`` all belong to the state the step started
from), so the estimate is exact up to the solver's tolerance; a real arm would low-pass it.

The EE wrench that explains ``τ_ext`` is ``w = (Jᵀ)⁺ τ_ext`` (``J`` the EE site's 6×7
Jacobian over the arm's joints, world axes). Its generalised forces on the platform are
``τ_b^ext = J_bᵀ w``, ``J_b`` mapping the platform's twist ``(v, ω)`` (forward speed of the
chair frame C's origin, yaw rate) to the EE's twist: ``(f·x_C, ((p_ee − p_C) × f + m)·z)``.
That is the term the admittance ``M_adm η̇_d + D_adm η_d = τ_b + τ_b^ext`` adds, so that a hand
pushed forward in whole-body mode makes the chair yield.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["ee_wrench", "external_joint_torques", "platform_forces_of"]

Array = NDArray[np.float64]


def external_joint_torques(model: Any, data: Any, dofs: Sequence[int] | NDArray[Any]) -> Array:
    """``τ_ext`` over ``dofs`` (the arm's), from MuJoCo's last step (see the module)."""
    import mujoco

    m_qacc = np.zeros(model.nv)
    mujoco.mj_mulM(model, data, m_qacc, data.qacc)
    full = m_qacc + data.qfrc_bias - data.qfrc_passive - data.qfrc_actuator
    out: Array = full[np.asarray(dofs, dtype=int)]
    return out


def ee_wrench(
    model: Any, data: Any, site: int, dofs: Sequence[int] | NDArray[Any], tau_ext: Array
) -> Array:
    """The EE wrench ``(f, m)`` (world axes, at the site) whose ``Jᵀ w`` is nearest to
    ``tau_ext`` (least squares: seven joints, six wrench components)."""
    import mujoco

    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, site)
    idx = np.asarray(dofs, dtype=int)
    jac = np.vstack([jacp[:, idx], jacr[:, idx]])
    out: Array = np.linalg.lstsq(jac.T, tau_ext, rcond=None)[0]
    return out


def platform_forces_of(wrench: Array, p_ee: Array, t_world_c: Array) -> Array:
    """``τ_b^ext = (forward force, yaw torque)`` on the platform of a wrench at the EE, the
    chair frame C at ``t_world_c`` (its origin the platform's reference point)."""
    f, m = np.asarray(wrench[:3], float), np.asarray(wrench[3:], float)
    x_c, z_c = t_world_c[:3, 0], t_world_c[:3, 2]
    lever = np.asarray(p_ee, float) - t_world_c[:3, 3]
    return np.array([float(f @ x_c), float((np.cross(lever, f) + m) @ z_c)])
