"""Fixtures of the editor tests: a copy of the bundled library (chromium: tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture
def library(library_copy: Path) -> Path:
    """A copy of the bundled library (so that no file of the repository is ever written)."""
    return library_copy
