"""Fixtures of the perception tests: a kitchen plant with its perception, built once per module
(rendering contexts are dear); ``lib`` and ``ws`` are the shared ones of tests/conftest.py."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState


@pytest.fixture(scope="module")
def kitchen(lib: RuntimeLibrary) -> Iterator[Any]:
    """A kitchen plant's :class:`~sctkit.perception.pipeline.ScenePerception`."""
    import sctkit.sim  # noqa: F401 - MUJOCO_GL before mujoco loads
    from sctkit.perception.pipeline import ScenePerception
    from sctkit.sim.plant import Plant

    perception = ScenePerception(Plant(lib, WorldState.from_world(lib, "kitchen")))
    yield perception
    perception.close()
