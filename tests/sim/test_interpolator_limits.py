"""A state's interpolator limits (``robot.interpolator``, §2.3.5) take effect when the state is
entered, measured on the commanded EE speed (the interpolator's output), and the defaults
come back in the states that set none."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sctkit.run.person import USER_MODELS
from sctkit.run.scenario import TaskSpec, run_tasks
from sctkit.run.simulation import Simulation
from sctkit.runtime.world_state import WorldState
from tests.conftest import runtime_library

SETTLE = 0.5
"""The output is a filter's (§2.3.5): entering a slower state it comes down to the new limit
within this long (s), as the filter's ω_n lets it."""


def _speeds(lib: Any) -> tuple[dict[str, float], Any]:
    """The fastest commanded EE speed (m/s) in each state of pick(red_mug), default user,
    from :data:`SETTLE` after the state is entered."""
    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    fastest: dict[str, float] = {}
    entered: dict[str, float] = {}

    def watch(s: Any, status: Any) -> None:
        since = entered.setdefault(status.state, s.time)
        if s.time - since >= SETTLE:
            v = float(np.linalg.norm(s.interpolator.twist[:3]))
            fastest[status.state] = max(fastest.get(status.state, 0.0), v)

    sim.observers.append(watch)
    _, results = run_tasks(
        lib, ws, [TaskSpec("pick", "red_mug")], model=USER_MODELS["default"], sim=sim
    )
    return fastest, results[0]


def test_a_slow_approach_is_slow_and_the_rest_is_not(library_copy: Path) -> None:
    pick = library_copy / "templates" / "pick.yaml"
    text = pick.read_text()
    slow = text.replace(
        "    robot:\n      stiffness: {translation: 800N/m, rotation: 50Nm/rad}\n",
        "    robot:\n      stiffness: {translation: 800N/m, rotation: 50Nm/rad}\n"
        "      interpolator: {max_velocity: 2cm/s}\n",
        1,
    )
    assert slow != text
    pick.write_text(slow)
    fastest, result = _speeds(runtime_library(library_copy))
    assert result.success, result.reason
    assert 0.015 < fastest["approach"] <= 0.02 + 1e-9, fastest  # the limit binds, and holds
    assert max(v for s, v in fastest.items() if s != "approach") > 0.03, fastest
