"""Fixtures of the perception tests: the bundled runtime library and a fresh kitchen world."""

from __future__ import annotations

import pytest

from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState


@pytest.fixture(scope="session")
def lib() -> RuntimeLibrary:
    """The bundled library, compiled in memory once."""
    return RuntimeLibrary.bundled()


@pytest.fixture
def ws(lib: RuntimeLibrary) -> WorldState:
    """The kitchen world state, new for every test."""
    return WorldState.from_world(lib, "kitchen")
