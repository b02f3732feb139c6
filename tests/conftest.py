"""Shared fixtures: the bundled library, checked once per session, its runtime library and a
fresh kitchen world state; the robot model and its
pinocchio kinematics (imported only by the tests that ask for them); Debian's chromium for the
browser tests of the editor and the tablet view, and where their screenshots go."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import sctkit

REPO = Path(__file__).resolve().parents[1]


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The slow tests first: on two workers (pytest-xdist, the README's command) the longest
    file (the kitchen over ten seeds) runs beside the rest, not after it."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(scope="session")
def lib() -> Any:
    """The bundled runtime library, compiled in memory once."""
    from sctkit.runtime.library import RuntimeLibrary

    return RuntimeLibrary.bundled()


@pytest.fixture
def ws(lib: Any) -> Any:
    """The kitchen world state, new for every test."""
    from sctkit.runtime.world_state import WorldState

    return WorldState.from_world(lib, "kitchen")


@pytest.fixture(scope="session")
def bundled() -> sctkit.CheckResult:
    """The bundled library, checked (it must be clean)."""
    result = sctkit.check()
    assert result.ok, "\n".join(d.format() for d in result.report)
    return result


@pytest.fixture
def library_copy(tmp_path: Path) -> Path:
    """A copy of the bundled library in tmp_path (no file of the repository is ever written)."""
    from sctkit.dsl.library import bundled_root

    root = tmp_path / "lib"
    src = bundled_root()
    for sub in ("object_db", "domains", "robot", "worlds", "templates"):
        shutil.copytree(src / sub, root / sub)
    return root


def runtime_library(root: Path) -> Any:
    """The :class:`~sctkit.runtime.library.RuntimeLibrary` of a library folder (checked clean)."""
    from sctkit.runtime.library import RuntimeLibrary

    result = sctkit.check([root])
    assert not result.report.errors, "\n".join(d.format() for d in result.report)
    return RuntimeLibrary.from_resolved(result.resolved)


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


CHROMIUM = Path("/usr/bin/chromium")


@pytest.fixture
def artefacts(tmp_path: Path) -> Path:
    """Where screenshots go: $SCT_TEST_ARTEFACTS if set, else the test's tmp_path."""
    folder = Path(os.environ.get("SCT_TEST_ARTEFACTS") or tmp_path)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.fixture(scope="module")  # one Playwright at a time
def browser() -> Iterator[Any]:
    """Debian's chromium driven by Playwright (never a downloaded browser). Outside CI a
    machine without it skips the browser tests; in CI (``CI`` set) that is a failure, since
    .ci/run installs it."""
    if not CHROMIUM.exists():
        why = "Debian's chromium is not installed (.ci/run installs it: apt-get install chromium)"
        if os.environ.get("CI"):
            pytest.fail(why)
        pytest.skip(why)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=["--no-sandbox"])
        yield b
        b.close()
