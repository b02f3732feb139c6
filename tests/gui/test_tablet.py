"""The tablet view (§2.1.2, Fig. 5): its panels, the 2-DoF navigation, and a run in a browser."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sctkit.gui.tablet import TabletModel, TabletServer
from sctkit.runtime import se3
from sctkit.runtime.inference import TaskInference
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState

TIMEOUT_MS = 30_000


class Status:
    """The fields of sctkit.sim.session.Status the tablet reads."""

    def __init__(self, inference: Any, phase: str = "reach", state: str = "reach") -> None:
        self.time, self.phase, self.task, self.template = 1.0, phase, 0, "pick"
        self.bindings = {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
        self.state, self.mode, self.trigger = state, "translation", False
        self.u, self.inference = np.array([0.3, -0.05, 0.0]), inference


class Sim:
    def __init__(self, world: WorldState) -> None:
        self.world, self.lib = world, world.lib
        self.selected_task: str | None = None


@pytest.fixture(scope="module")
def kitchen() -> tuple[WorldState, Any]:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    return world, TaskInference(lib, world).cycle(se3.make([0.7, -0.2, 0.85]))


def test_the_panels_show_the_status(kitchen: tuple[WorldState, Any]) -> None:
    world, result = kitchen
    m = TabletModel()
    sim = Sim(world)
    m.update(sim, Status(result))
    m.world_model(sim)
    assert [r.id for r in m.tasks] == [t.id for t in result.likely]
    assert "arm, translation" in m.panel_a()
    assert "u[0] +0.30` ●" in m.panel_c() and "u[1] -0.05` ○" in m.panel_c()
    assert m.panel_d().count("▶") == 1 and "[Tasks]" in m.panel_d()
    assert "`red_mug`" in m.panel_e() and "◀ target" in m.panel_e()
    assert "reaching towards pick(red_mug)" in m.panel_f()


def test_two_dofs_and_the_trigger_select_any_offered_task(kitchen: tuple[WorldState, Any]) -> None:
    world, result = kitchen
    m = TabletModel()
    m.update(Sim(world), Status(result))
    assert len(m.tasks) >= 2
    m.navigate((0.0, -1.0), False)
    m.navigate((0.0, -0.9), False)  # held: one step only
    assert m.highlight == 1
    m.navigate((0.0, 0.0), False)
    m.navigate((0.0, 1.0), False)
    assert m.highlight == 0
    m.navigate((0.0, 0.0), False)
    m.navigate((0.0, -1.0), False)
    m.navigate((0.0, 0.0), False)
    chosen = m.navigate((0.0, 0.0), True)  # the second most likely, not the first
    assert chosen == m.tasks[1].id == m.selected
    assert m.navigate((0.0, 0.0), True) is None  # held down: selects once
    m.navigate((1.0, 0.0), False)
    assert m.tab == 2 and "Expert" in m.panel_d()
    first = m.tasks[0]
    assert f"`{first.id}`: distance {first.distance:.3f} m, constraint residual" in m.panel_d()


def test_selecting_on_the_page_starts_the_task(browser: Any, artefacts: Path) -> None:
    """A short run with a user who gives no input (nothing starts by itself): the task is
    chosen on the page with the 2-DoF buttons and the trigger, and the simulation starts it."""
    from sctkit.sim.run import TaskSpec, run_tasks
    from sctkit.sim.session import Simulation
    from sctkit.sim.user import USER_MODELS

    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    tablet = TabletServer(sim, port=0)
    stop = threading.Event()

    class Stopped(Exception):
        pass

    def stopper(_sim: Any, status: Any) -> None:
        if stop.is_set():
            raise Stopped

    sim.observers += [tablet, stopper]
    errors: list[BaseException] = []

    def run() -> None:
        try:
            run_tasks(
                lib,
                world,
                [TaskSpec("pick", "red_mug")],
                model=USER_MODELS["idle"],
                timeout=40.0,
                sim=sim,
            )
        except Stopped:
            pass
        except BaseException as exc:  # reported by the test
            errors.append(exc)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    try:
        page.goto(tablet.url)
        page.get_by_text("reaching towards pick(red_mug)").first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_text("pick(red_mug", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        ids = [r.id for r in tablet.model.tasks]
        want = next(i for i, t in enumerate(ids) if t.startswith("pick(red_mug"))
        for _ in range(want - tablet.model.highlight):
            page.get_by_role("button", name="▼ down").click()
        page.get_by_text(f"▶ {ids[want]}", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        page.screenshot(path=str(artefacts / "tablet_highlight.png"))
        page.get_by_role("button", name="Trigger").click()
        page.get_by_text("Active task: pick(red_mug) — state", exact=False).first.wait_for(
            timeout=TIMEOUT_MS
        )
        page.screenshot(path=str(artefacts / "tablet_task.png"))
    finally:
        stop.set()
        thread.join(timeout=30)
        page.close()
        tablet.close()
    assert not thread.is_alive(), "the run did not stop"
    assert not errors, errors
    assert tablet.model.selected == ids[want]
    entered = [state for _, index, state in sim.events if index == 0]
    assert entered[:2] == ["reach", "approach"]  # pick's start state, entered on the selection
    assert sim.time < 40.0  # started by the selection, long before the reach gave up
