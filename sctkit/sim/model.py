"""The simulated EDAN as a MuJoCo model: ``robot/edan.xml`` of the bundled library.

The same file is the only description of the robot: :mod:`sctkit.control.kinematics` builds
pinocchio's model from it too. It ships inside the wheel (``robot/`` is force-included as
``sctkit/_library/robot``), so :func:`robot_model_path` finds it without a checkout.
"""

from __future__ import annotations

from pathlib import Path
from typing import cast

import mujoco

from sctkit.dsl.library import bundled_root
from sctkit.errors import SctError

__all__ = ["ROBOT_FILE", "RobotModelError", "load_robot_model", "robot_model_path"]

ROBOT_FILE = Path("robot") / "edan.xml"
"""The robot's MJCF, relative to a library root."""


class RobotModelError(SctError):
    """The robot model cannot be loaded, or pinocchio and MuJoCo read it differently."""


def robot_model_path(root: Path | None = None) -> Path:
    """The robot's MJCF file.

    Args:
        root: A library root; the bundled library when ``None``.

    Returns:
        ``root / "robot" / "edan.xml"``, whether or not it exists.
    """
    return (bundled_root() if root is None else root) / ROBOT_FILE


def load_robot_model(path: Path | None = None) -> mujoco.MjModel:
    """Compile the robot's MJCF with MuJoCo.

    Args:
        path: The MJCF file; :func:`robot_model_path` when ``None``.

    Returns:
        The compiled model (wheelchair on a free joint, arm, hand; see the file's header).

    Raises:
        RobotModelError: The file is missing or MuJoCo refuses it (the message names the file
            and carries MuJoCo's, which gives the element and line).
    """
    path = robot_model_path() if path is None else path
    if not path.is_file():
        raise RobotModelError(f"{path}: robot model not found")
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:  # MuJoCo's parse and compile errors
        raise RobotModelError(f"{path}: {exc}") from exc
    return cast(mujoco.MjModel, model)
