"""Fixtures of the perception tests: the bundled runtime library, a fresh kitchen world, and a
kitchen plant with its perception (built once per module: rendering contexts are dear)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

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


@pytest.fixture(scope="module")
def kitchen(lib: RuntimeLibrary) -> Iterator[Any]:
    """A kitchen plant's :class:`~sctkit.perception.pipeline.ScenePerception`."""
    import sctkit.sim  # noqa: F401 - MUJOCO_GL before mujoco loads
    from sctkit.perception.pipeline import ScenePerception
    from sctkit.sim.plant import Plant

    perception = ScenePerception(Plant(lib, WorldState.from_world(lib, "kitchen")))
    yield perception
    perception.close()
