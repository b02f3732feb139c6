"""Controller parameters of §2.3, loaded from ``robot/controller.yaml`` and validated.

Validation (before any simulation step): stiffnesses are symmetric positive definite (a
matrix given as rows) or have positive entries (a list of diagonal entries); the elbow,
workspace and platform stiffnesses, dampings and admittance terms must be non-negative (the
admittance mass and damping positive); damping ratios positive; the watchdog delay positive.
A violation raises :class:`ControllerConfigError` with a one-line message naming the key.

Damping designs the ratios feed: the EE impedance uses the factorization design
(:mod:`sctkit.control.impedance`), the elbow ``D_e = 2 ζ_e sqrt(K_e Λ_e,diag)``
(:mod:`sctkit.control.null_space`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from sctkit.dsl.library import bundled_root
from sctkit.errors import SctError

__all__ = [
    "CONTROLLER_FILE",
    "ControllerConfig",
    "ControllerConfigError",
    "ImpedanceGains",
    "NullSpaceGains",
    "PlatformGains",
    "WorkspaceGains",
    "controller_config_path",
    "load_controller_config",
    "parse_controller_config",
]

Array = NDArray[np.float64]

CONTROLLER_FILE = Path("robot") / "controller.yaml"
"""The controller parameters, relative to a library root."""


class ControllerConfigError(SctError):
    """The controller file is missing, malformed or has an invalid parameter (message: the key)."""


@dataclass(frozen=True)
class ImpedanceGains:
    """EE impedance (§2.3.1): ``K_x`` (6×6 SPD), ``ζ``, the watchdog delay (s)."""

    stiffness: Array
    damping_ratio: float = 1.0
    stale_after: float = 0.1


@dataclass(frozen=True)
class NullSpaceGains:
    """Elbow task (§2.3.1): ``K_e`` (3×3 SPD or PSD), ``ζ_e``, the initial elbow target name."""

    stiffness: Array
    damping_ratio: float = 1.0
    elbow_target: str = "outward"


@dataclass(frozen=True)
class WorkspaceGains:
    """Default ``K_V`` (N/m) and ``D_V`` (N s/m) of the virtual boundaries (§2.3.3)."""

    stiffness: float = 40000.0
    damping: float = 200.0


@dataclass(frozen=True)
class PlatformGains:
    """Platform motion (§2.3.2): boundaries in W, ``K_WB``, admittance, wheel PI, limits."""

    x_min: float = 0.35
    r_x: float = 0.80
    y_min: float = -0.35
    y_max: float = 0.35
    stiffness: tuple[float, float] = (300.0, 150.0)
    admittance_mass: tuple[float, float] = (60.0, 10.0)
    admittance_damping: tuple[float, float] = (300.0, 60.0)
    wheel_kp: float = 20.0
    wheel_ki: float = 100.0
    max_linear: float = 0.5
    max_angular: float = 0.8
    elbow_margin: float = 0.0
    """The chair backs away while the elbow is within this of a joint limit (rad; 0: never)."""
    elbow_stiffness: float = 300.0
    """``K_e`` (N/rad) of that backing away (:func:`sctkit.control.platform.elbow_force`)."""
    external_force: bool = True
    """Whether ``τ_b^ext`` (the external force observer's) is added to ``τ_b`` in whole-body
    mode (unless the state's ``whole_body.yields`` is false)."""
    external_deadband: tuple[float, float] = (20.0, 8.0)
    """``τ_b^ext`` below this (N forward, N m yaw) moves no chair: what a task's own contacts
    put on the hand; beyond it, the excess is added to ``τ_b`` (a push makes the chair yield)."""


@dataclass(frozen=True)
class ControllerConfig:
    """Every controller parameter of ``robot/controller.yaml``."""

    impedance: ImpedanceGains
    null_space: NullSpaceGains
    workspace: WorkspaceGains
    platform: PlatformGains
    source: str = "<defaults>"


def controller_config_path(root: Path | None = None) -> Path:
    """``root / "robot" / "controller.yaml"`` (the bundled library when ``root`` is ``None``)."""
    return (bundled_root() if root is None else root) / CONTROLLER_FILE


def load_controller_config(path: Path | None = None) -> ControllerConfig:
    """Read and validate a controller file.

    Raises:
        ControllerConfigError: Missing file, YAML error, or an invalid parameter.
    """
    path = controller_config_path() if path is None else path
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ControllerConfigError(f"{path}: cannot read it: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        raise ControllerConfigError(f"{path}: not valid YAML: {exc}".splitlines()[0]) from exc
    return parse_controller_config(data, str(path))


def parse_controller_config(data: Any, source: str = "<data>") -> ControllerConfig:
    """Validate a parsed controller file (see the module docstring for the rules)."""
    if not isinstance(data, dict):
        raise ControllerConfigError(f"{source}: expected a mapping of sections")
    known = {"controller", "doc", "impedance", "null_space", "workspace", "platform"}
    for key in data:
        if key not in known:
            raise ControllerConfigError(f"{source}: unknown section {key!r}")
    imp = _section(data, "impedance", source)
    nul = _section(data, "null_space", source)
    ws = _section(data, "workspace", source)
    pf = _section(data, "platform", source)
    impedance = ImpedanceGains(
        stiffness=_stiffness(imp, "impedance.stiffness", 6, source, strict=True),
        damping_ratio=_positive(imp, "impedance.damping_ratio", 1.0, source),
        stale_after=_positive(imp, "impedance.stale_after", 0.1, source),
    )
    null_space = NullSpaceGains(
        stiffness=_stiffness(
            nul, "null_space.stiffness", 3, source, strict=False, default=(100.0, 100.0, 100.0)
        ),
        damping_ratio=_positive(nul, "null_space.damping_ratio", 1.0, source),
        elbow_target=str(nul.get("elbow_target", "outward")),
    )
    workspace = WorkspaceGains(
        stiffness=_non_negative(ws, "workspace.stiffness", 40000.0, source),
        damping=_non_negative(ws, "workspace.damping", 200.0, source),
    )
    d = PlatformGains()
    platform = PlatformGains(
        x_min=_number(pf, "platform.x_min", d.x_min, source),
        r_x=_positive(pf, "platform.r_x", d.r_x, source),
        y_min=_number(pf, "platform.y_min", d.y_min, source),
        y_max=_number(pf, "platform.y_max", d.y_max, source),
        stiffness=_pair(pf, "platform.stiffness", d.stiffness, source, positive=False),
        admittance_mass=_pair(pf, "platform.admittance_mass", d.admittance_mass, source),
        admittance_damping=_pair(pf, "platform.admittance_damping", d.admittance_damping, source),
        wheel_kp=_non_negative(pf, "platform.wheel_kp", d.wheel_kp, source),
        wheel_ki=_non_negative(pf, "platform.wheel_ki", d.wheel_ki, source),
        max_linear=_positive(pf, "platform.max_linear", d.max_linear, source),
        max_angular=_positive(pf, "platform.max_angular", d.max_angular, source),
        elbow_stiffness=_non_negative(pf, "platform.elbow_stiffness", d.elbow_stiffness, source),
        external_force=_flag(pf, "platform.external_force", d.external_force, source),
        external_deadband=_pair(
            pf, "platform.external_deadband", d.external_deadband, source, positive=False
        ),
    )
    if platform.y_min >= platform.y_max:
        raise ControllerConfigError(f"{source}: platform.y_min must be below platform.y_max")
    return ControllerConfig(impedance, null_space, workspace, platform, source)


def _flag(sec: dict[str, Any], key: str, default: bool, source: str) -> bool:
    value = sec.get(key.rpartition(".")[2], default)
    if not isinstance(value, bool):
        raise ControllerConfigError(f"{source}: {key} must be true or false, got {value!r}")
    return value


def _section(data: dict[str, Any], key: str, source: str) -> dict[str, Any]:
    sec = data.get(key, {})
    if sec is None:
        return {}
    if not isinstance(sec, dict):
        raise ControllerConfigError(f"{source}: {key}: expected a mapping")
    return sec


def _leaf(key: str) -> str:
    return key.rsplit(".", 1)[-1]


def _number(sec: dict[str, Any], key: str, default: float, source: str) -> float:
    value = sec.get(_leaf(key), default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise ControllerConfigError(f"{source}: {key}: expected a finite number, got {value!r}")
    return float(value)


def _positive(sec: dict[str, Any], key: str, default: float, source: str) -> float:
    value = _number(sec, key, default, source)
    if value <= 0:
        raise ControllerConfigError(f"{source}: {key} must be positive, got {value:g}")
    return value


def _non_negative(sec: dict[str, Any], key: str, default: float, source: str) -> float:
    value = _number(sec, key, default, source)
    if value < 0:
        raise ControllerConfigError(f"{source}: {key} must be non-negative, got {value:g}")
    return value


def _pair(
    sec: dict[str, Any],
    key: str,
    default: tuple[float, float],
    source: str,
    *,
    positive: bool = True,
) -> tuple[float, float]:
    value = sec.get(_leaf(key), list(default))
    arr = _array(value, key, source)
    if arr.shape != (2,):
        raise ControllerConfigError(f"{source}: {key}: expected 2 numbers")
    if (positive and (arr <= 0).any()) or (arr < 0).any():
        rule = "positive" if positive else "non-negative"
        raise ControllerConfigError(f"{source}: {key} must be {rule}, got {arr.tolist()}")
    return float(arr[0]), float(arr[1])


def _array(value: Any, key: str, source: str) -> Array:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ControllerConfigError(f"{source}: {key}: expected numbers") from exc
    if not np.isfinite(arr).all():
        raise ControllerConfigError(f"{source}: {key}: non-finite entry")
    return arr


def _stiffness(
    sec: dict[str, Any],
    key: str,
    n: int,
    source: str,
    *,
    strict: bool,
    default: Sequence[float] | None = None,
) -> Array:
    """A stiffness: ``n`` diagonal entries or an ``n×n`` matrix; SPD (``strict``) or PSD."""
    if _leaf(key) not in sec and default is None:
        raise ControllerConfigError(f"{source}: {key} is missing")
    arr = _array(sec.get(_leaf(key), default), key, source)
    if arr.shape == (n,):
        arr = np.diag(arr)
    if arr.shape != (n, n):
        raise ControllerConfigError(f"{source}: {key}: expected {n} numbers or a {n}×{n} matrix")
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-9 * max(1.0, float(np.abs(arr).max()))):
        raise ControllerConfigError(f"{source}: {key} must be symmetric")
    low = float(np.linalg.eigvalsh(arr).min())
    if (strict and low <= 0) or low < 0:
        rule = "positive definite" if strict else "positive semi-definite (non-negative)"
        raise ControllerConfigError(f"{source}: {key} must be {rule} (smallest eigenvalue {low:g})")
    return arr
