"""Shared fixtures: the bundled library, checked once per session; the robot model and its
pinocchio kinematics (imported only by the tests that ask for them)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import sctkit

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def bundled() -> sctkit.CheckResult:
    """The bundled library, checked (it must be clean)."""
    result = sctkit.check()
    assert result.ok, "\n".join(d.format() for d in result.report)
    return result


@pytest.fixture(scope="session")
def m() -> Any:
    """The MuJoCo model of robot/edan.xml (``m``, as MuJoCo names it)."""
    from sctkit.sim.model import load_robot_model

    return load_robot_model()


@pytest.fixture(scope="session")
def kin(m: Any) -> Any:
    """pinocchio's kinematics built from the same file."""
    from sctkit.control.kinematics import RobotKinematics

    return RobotKinematics(m)
