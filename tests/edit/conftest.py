"""Fixtures of the editor tests: a copy of the bundled library (chromium: tests/conftest.py)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from sctkit.dsl.library import bundled_root


@pytest.fixture
def library(tmp_path: Path) -> Path:
    """A copy of the bundled library in tmp_path (so that no file of the repository is ever
    written)."""
    root = tmp_path / "lib"
    src = bundled_root()
    for sub in ("object_db", "domains", "robot", "worlds", "templates"):
        shutil.copytree(src / sub, root / sub)
    return root
