"""A kitchen plant and its perception, built once per test module (rendering contexts are
dear)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest


@pytest.fixture(scope="module")
def kitchen() -> Iterator[Any]:
    import sctkit.sim  # noqa: F401 - MUJOCO_GL before mujoco loads
    from sctkit.perception.pipeline import ScenePerception
    from sctkit.runtime.library import RuntimeLibrary
    from sctkit.runtime.world_state import WorldState
    from sctkit.sim.plant import Plant

    lib = RuntimeLibrary.bundled()
    plant = Plant(lib, WorldState.from_world(lib, "kitchen"))
    perception = ScenePerception(plant)
    yield perception
    perception.close()
