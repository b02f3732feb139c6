"""Shared fixtures: the bundled library, checked once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

import sctkit

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def bundled() -> sctkit.CheckResult:
    """The bundled library, checked (it must be clean)."""
    result = sctkit.check()
    assert result.ok, "\n".join(d.format() for d in result.report)
    return result
