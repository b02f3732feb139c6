"""The impedance controller's algebra of one tick, compiled (numba).

:meth:`sctkit.control.impedance.ImpedanceController.compute` spends ~20 µs in pinocchio (joint
Jacobians, frame placements, CRBA, gravity) and, written with numpy, ~190 µs more in ~40 calls
on 6×6 and 7×7 matrices, each paying numpy's per-call overhead. :func:`impedance_tick` does
that algebra in one compiled call (a few µs); it computes *exactly* what the numpy path of
``compute`` does, term by term and in the same order, and ``tests/control`` checks the two
against each other. The numpy path stays: it is the readable statement of the control law, and
it runs where numba is not installed (``SCTKIT_NO_JIT=1`` forces it).

Compiled functions are cached on disk (numba's ``cache=True``, next to this file or in
``NUMBA_CACHE_DIR``): the first process compiles them once (~5 s), later ones load them.
"""

from __future__ import annotations

import importlib
import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["AVAILABLE", "impedance_tick"]


def _numba() -> Any:
    if os.environ.get("SCTKIT_NO_JIT"):
        return None
    try:
        return importlib.import_module("numba")
    except ImportError:  # pragma: no cover - numba is in the sim extra
        return None


_NUMBA = _numba()
AVAILABLE = _NUMBA is not None
"""Whether the compiled path exists (numba installed, ``SCTKIT_NO_JIT`` unset)."""


def njit(**options: Any) -> Callable[[Any], Any]:
    """numba's ``njit`` when available; else the plain functions (then never called)."""
    if _NUMBA is None:
        return lambda f: f
    out: Callable[[Any], Any] = _NUMBA.njit(**options)
    return out


@njit(cache=True, fastmath=False)
def _pose_error(pose: Any, target: Any, err: Any) -> None:
    """``x̃ = [p − p_d; 2 sgn(w) v]`` (as :func:`sctkit.control.impedance.pose_error`)."""
    r = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            r[i, j] = (
                pose[i, 0] * target[j, 0] + pose[i, 1] * target[j, 1] + pose[i, 2] * target[j, 2]
            )
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = (
            0.25 * s,
            (r[2, 1] - r[1, 2]) / s,
            (r[0, 2] - r[2, 0]) / s,
            (r[1, 0] - r[0, 1]) / s,
        )
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        w, x, y, z = (
            (r[2, 1] - r[1, 2]) / s,
            0.25 * s,
            (r[0, 1] + r[1, 0]) / s,
            (r[0, 2] + r[2, 0]) / s,
        )
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        w, x, y, z = (
            (r[0, 2] - r[2, 0]) / s,
            (r[0, 1] + r[1, 0]) / s,
            0.25 * s,
            (r[1, 2] + r[2, 1]) / s,
        )
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        w, x, y, z = (
            (r[1, 0] - r[0, 1]) / s,
            (r[0, 2] + r[2, 0]) / s,
            (r[1, 2] + r[2, 1]) / s,
            0.25 * s,
        )
    k = 2.0 / math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0:
        k = -k
    for i in range(3):
        err[i] = pose[i, 3] - target[i, 3]
    err[3], err[4], err[5] = k * x, k * y, k * z


@njit(cache=True, fastmath=False)
def _inverse_product(mat: Any, js: Any) -> Any:
    """``js M⁻¹ jsᵀ`` for the SPD ``M`` (upper triangle): Cholesky ``M = L Lᵀ``, ``X = L⁻¹ jsᵀ``,
    ``XᵀX``. A mass matrix that is not positive definite (never a physical one: the rotors'
    armature alone makes it so) gives NaN, and the controller's watchdog holds."""
    n = mat.shape[0]
    rows = js.shape[0]
    low = np.zeros((n, n))
    ok = True
    for j in range(n):
        s = mat[j, j]
        for k in range(j):
            s -= low[j, k] * low[j, k]
        if not s > 0.0:
            ok = False
            break
        d = math.sqrt(s)
        low[j, j] = d
        for i in range(j + 1, n):
            s = mat[j, i]  # M[i, j] from the upper triangle
            for k in range(j):
                s -= low[i, k] * low[j, k]
            low[i, j] = s / d
    if ok:
        x = np.empty((n, rows))
        for c in range(rows):
            for i in range(n):
                s = js[c, i]
                for k in range(i):
                    s -= low[i, k] * x[k, c]
                x[i, c] = s / low[i, i]
        out = np.empty((rows, rows))
        for i in range(rows):
            for j in range(i, rows):
                s = 0.0
                for k in range(n):
                    s += x[k, i] * x[k, j]
                out[i, j] = s
                out[j, i] = s
        return out
    return np.full((rows, rows), np.nan)  # the torque turns non-finite: the watchdog holds


@njit(cache=True, fastmath=False)
def _jacobi_eigh(mat: Any, basis: Any) -> Any:
    """Eigenvalues (ascending) of a small symmetric matrix; its eigenvectors (columns) are
    written to ``basis``, which also holds the start: cyclic Jacobi rotations (Golub & Van Loan
    §8.5) on ``basisᵀ mat basis``. Started from the last tick's eigenvectors, ``Λ⁻¹`` is
    nearly diagonal already and one or two sweeps reach machine precision (from the identity,
    six to eight): several times faster than LAPACK's ``dsyevd`` on a 6×6."""
    n = mat.shape[0]
    a = np.zeros((n, n))
    tmp = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            s = 0.0
            for k in range(n):
                s += mat[i, k] * basis[k, j]
            tmp[i, j] = s
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for k in range(n):
                s += basis[k, i] * tmp[k, j]
            a[i, j] = s
            a[j, i] = s
    v = basis.copy()
    for _sweep in range(50):
        off = 0.0
        scale = 0.0
        for i in range(n):
            scale += a[i, i] * a[i, i]
            for j in range(i + 1, n):
                off += a[i, j] * a[i, j]
        if off <= 1e-30 * scale:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):  # A ← A G (columns p, q)
                    akp, akq = a[k, p], a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(n):  # A ← Gᵀ A (rows p, q)
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    w = np.empty(n)
    for i in range(n):
        w[i] = a[i, i]
    order = np.arange(n)  # insertion sort of the eigenvalues (numba compiles argsort slowly)
    for i in range(1, n):
        j = i
        while j > 0 and w[order[j - 1]] > w[order[j]]:
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    out = np.empty(n)
    for j in range(n):
        out[j] = w[order[j]]
        for i in range(n):
            basis[i, j] = v[i, order[j]]
    return out


@njit(cache=True, fastmath=False)
def _arm_rows(
    jac: Any, rows: int, lin: Any, v: Any, arm: Any, js: Any, row0: int, vel: Any
) -> None:
    """The first ``rows`` rows of a pinocchio Jacobian in MuJoCo's convention (its free-linear
    columns ``lin`` set to ``[I; 0]``, in place), their velocity ``vel = J v``, and their arm
    columns into ``js[row0:row0 + rows]``."""
    for c in range(lin.shape[0]):
        for r in range(rows):
            jac[r, lin[c]] = 1.0 if r == c else 0.0
    for r in range(rows):
        s = 0.0
        for c in range(v.shape[0]):
            s += jac[r, c] * v[c]
        vel[r] = s
        for c in range(arm.shape[0]):
            js[row0 + r, c] = jac[r, arm[c]]


@njit(cache=True, fastmath=False)
def impedance_tick(
    jee: Any,
    je: Any,
    v: Any,
    lin: Any,
    arm: Any,
    mass: Any,
    gravity: Any,
    pose: Any,
    target: Any,
    k_neg: Any,
    k_sqrt_zeta: Any,
    elbow: bool,
    base: Any,
    elbow_pos: Any,
    elbow_target: Any,
    k_elbow: Any,
    zeta_elbow: float,
    tau_extra: Any,
    basis: Any,
    err: Any,
    xd: Any,
    damping: Any,
    tau_imp: Any,
    tau_null: Any,
    g: Any,
    elbow_err: Any,
    tau: Any,
) -> None:
    """One tick's algebra; writes the output arrays (``err`` … ``tau``, unclamped).

    Args:
        jee: pinocchio's 6×nv EE Jacobian (LOCAL_WORLD_ALIGNED); its free-linear columns
            ``lin`` are overwritten by ``[I; 0]`` (MuJoCo's world-translation dofs).
        je: The elbow's 6×nv Jacobian, same convention (rows 0-2 used); ignored without elbow.
        v: Velocities in pinocchio's order.
        arm: pinocchio's velocity indices of the seven arm joints (ascending).
        mass: CRBA's mass matrix (upper triangle filled).
        gravity: pinocchio's generalized gravity (nv).
        pose, target: EE pose and its target (4×4 world).
        k_neg, k_sqrt_zeta: ``−K_x`` and ``ζ K₁``.
        elbow: Whether the null-space elbow task is on; ``base`` (4×4), ``elbow_pos``,
            ``elbow_target`` (in C), ``k_elbow`` (3×3), ``zeta_elbow`` its terms.
        tau_extra: Added to the torque (the workspace boundaries' ``τ_d,VE``, else zeros).
        basis: 6×6, in: the last tick's eigenvectors of ``Λ⁻¹`` (the identity at first); out:
            this tick's (see :func:`_jacobi_eigh`).
    """
    n = arm.shape[0]
    rows = 9 if elbow else 6
    js = np.empty((rows, n))
    _arm_rows(jee, 6, lin, v, arm, js, 0, xd)
    ve = np.zeros(3)
    if elbow:
        _arm_rows(je, 3, lin, v, arm, js, 6, ve)
    _pose_error(pose, target, err)
    marm = np.empty((n, n))
    for i in range(n):
        for j in range(i, n):
            marm[i, j] = mass[arm[i], arm[j]]
    jmj = _inverse_product(marm, js)
    vec = basis
    w = _jacobi_eigh(jmj[:6, :6], vec)
    floor = 1e-6 * max(w[-1], 1e-12)
    for i in range(6):
        if w[i] < floor:
            w[i] = floor
    vs = np.empty((6, 6))  # V S^-1/2
    for i in range(6):
        for j in range(6):
            vs[i, j] = vec[i, j] / math.sqrt(w[j])
    a = np.zeros((6, 6))  # A = V S^-1/2 Vᵀ = sqrt(Λ)
    lam = np.zeros((6, 6))  # Λ = V S^-1 Vᵀ
    for i in range(6):
        for j in range(6):
            sa = 0.0
            sl = 0.0
            for k in range(6):
                sa += vs[i, k] * vec[j, k]
                sl += vs[i, k] * vs[j, k]
            a[i, j] = sa
            lam[i, j] = sl
    ak = np.zeros((6, 6))  # ζ A K₁
    for i in range(6):
        for j in range(6):
            s = 0.0
            for k in range(6):
                s += a[i, k] * k_sqrt_zeta[k, j]
            ak[i, j] = s
    for i in range(6):
        for j in range(6):
            damping[i, j] = ak[i, j] + ak[j, i]
    wrench = np.empty(6)
    for i in range(6):
        s = 0.0
        t = 0.0
        for k in range(6):
            s += k_neg[i, k] * err[k]
            t += damping[i, k] * xd[k]
        wrench[i] = s - t
    for c in range(n):
        s = 0.0
        for r in range(6):
            s += js[r, c] * wrench[r]
        tau_imp[c] = s
        g[c] = gravity[arm[c]]
    if elbow:
        for i in range(3):
            t = base[i, 0] * elbow_target[0] + base[i, 1] * elbow_target[1]
            elbow_err[i] = elbow_pos[i] - (t + base[i, 2] * elbow_target[2] + base[i, 3])
        f_e = np.empty(3)
        for i in range(3):
            d = 2.0 * zeta_elbow * math.sqrt(k_elbow[i, i] * (1.0 / max(jmj[6 + i, 6 + i], 1e-9)))
            f_e[i] = (
                k_elbow[i, 0] * elbow_err[0]
                + k_elbow[i, 1] * elbow_err[1]
                + k_elbow[i, 2] * elbow_err[2]
                + d * ve[i]
            )
        fn = np.empty(9)
        cross = np.empty(6)  # (J M⁻¹ J_eᵀ) f_e
        for i in range(6):
            cross[i] = jmj[i, 6] * f_e[0] + jmj[i, 7] * f_e[1] + jmj[i, 8] * f_e[2]
        for i in range(6):
            s = 0.0
            for k in range(6):
                s += lam[i, k] * cross[k]
            fn[i] = s
        for i in range(3):
            fn[6 + i] = -f_e[i]
        for c in range(n):
            s = 0.0
            for r in range(9):
                s += js[r, c] * fn[r]
            tau_null[c] = s
    else:
        tau_null[:] = 0.0
    for c in range(n):
        tau[c] = tau_imp[c] + tau_null[c] + tau_extra[c] + g[c]
