"""The tablet view (§2.1.2, Fig. 5): its panels, the 2-DoF navigation, and a run in a browser."""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sctkit.gui.tablet import TabletModel, TabletServer, TaskRow
from sctkit.run.person import Intent
from sctkit.runtime import se3
from sctkit.runtime.coordination import (
    CoordinationState,
    Coordinator,
    Device,
    Scheme,
    SelectTask,
    Speed,
)
from sctkit.runtime.inference import TaskInference
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from tests.processes import interruptible

TIMEOUT_MS = 30_000


class Status:
    """The fields of sctkit.run.simulation.Status the tablet reads."""

    def __init__(self, inference: Any, phase: str = "reach", state: str = "reach") -> None:
        self.time, self.phase, self.task, self.template = 1.0, phase, 0, "pick"
        self.bindings = {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
        self.state, self.mode, self.trigger = state, "translation", False
        self.u, self.inference = np.array([0.3, -0.05, 0.0]), inference


class Sim:
    def __init__(self, world: WorldState) -> None:
        self.world, self.lib = world, world.lib
        self.coordinator = Coordinator(CoordinationState(device=Device.ARM))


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
    assert "the arm, direct translation" in m.panel_a()
    assert "velocity integration" in m.panel_b() and "{" not in m.panel_b()
    assert "u[0] +0.30` ●" in m.panel_c() and "u[1] -0.05` ○" in m.panel_c()
    assert m.panel_d().count("- ▶") == 1 and "[Tasks]" in m.panel_d()
    assert "- red_mug: " in m.panel_e() and "◀ target" in m.panel_e()
    assert "reaching towards pick(red_mug)" in m.panel_f()


def test_two_dofs_and_the_trigger_select_any_offered_task(kitchen: tuple[WorldState, Any]) -> None:
    world, result = kitchen
    m, sim = TabletModel(), Sim(world)
    m.update(sim, Status(result))
    sim.coordinator.head_switch()  # the tablet: its selections are accepted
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
    assert isinstance(chosen, SelectTask) and chosen.task == m.tasks[1].id == m.selected
    assert m.navigate((0.0, 0.0), True) is None  # held down: selects once
    m.navigate((1.0, 0.0), False)
    assert m.tab == 2 and "Expert" in m.panel_d()
    first = m.tasks[0]
    assert f"{first.id}: distance {first.distance:.3f} m, constraint residual" in m.panel_d()
    assert "not offered " in m.panel_d()  # why the others are not, as the inference says
    why = next(w for t, w in m.not_offered if w)
    assert why in m.panel_d()


def test_selecting_on_the_page_starts_the_task(browser: Any, artefacts: Path) -> None:
    """A short run with a user who gives no input (nothing starts by itself): the task is
    chosen on the page with the 2-DoF buttons and the trigger, and the simulation starts it."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks
    from sctkit.run.simulation import Simulation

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
        page.get_by_role("button", name="▼ down").click()  # the arm is the device: refused
        page.get_by_text("✖ refused: the input goes to robot control").first.wait_for(
            timeout=TIMEOUT_MS
        )
        assert tablet.model.highlight == 0
        page.get_by_role("button", name="Head switch").click()
        page.get_by_text("[tablet]").first.wait_for(timeout=TIMEOUT_MS)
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
    assert [type(e).__name__ for e, _ in sim.coordinator.history][:2] == [
        "HeadSwitch",
        "SelectTask",
    ]
    entered = [state for _, index, state in sim.events if index == 0]
    assert entered[:2] == ["reach", "approach"]  # pick's start state, entered on the selection
    assert sim.time < 40.0  # started by the selection, long before the reach gave up


# --- the 2-DoF + trigger input through the simulation (the coordinator's device: the tablet) -----


class DeviceSim(Sim):
    """A stand-in for the simulation: its clock and its coordinator."""

    def __init__(self, world: WorldState) -> None:
        super().__init__(world)
        self.time = 0.0


def _status(result: Any, t: float, u: Any, trigger: bool) -> Status:
    status = Status(result)
    status.time, status.u, status.trigger = t, np.asarray(u, float), trigger
    return status


def test_the_navigation_rule_steps_once_per_flick_and_repeats_when_held() -> None:
    m = TabletModel(tasks=[TaskRow(f"t{i}", 0.1 * i, None, False) for i in range(6)])
    m.navigate((0.0, -1.0), False, 0.0)
    m.navigate((0.0, -0.4), False, 0.1)  # between release and deflection: still held
    m.navigate((0.0, -1.0), False, 0.2)
    assert m.highlight == 1
    m.navigate((0.0, -1.0), False, 0.7)  # held, not yet repeating
    assert m.highlight == 1
    m.navigate((0.0, -1.0), False, 0.8)  # REPEAT_DELAY
    m.navigate((0.0, -1.0), False, 1.0)
    m.navigate((0.0, -1.0), False, 1.2)  # REPEAT_PERIOD later
    assert m.highlight == 3
    m.navigate((0.0, 0.2), False, 1.3)  # released
    m.navigate((0.0, 0.9), False, 1.4)  # up
    assert m.highlight == 2
    m.navigate((0.1, 0.0), False, 1.5)
    m.navigate((0.8, 0.3), False, 1.6)  # x larger: the tab, not the row
    assert (m.tab, m.highlights[1]) == (2, 2)  # each tab keeps its own highlight
    assert m.navigate((0.0, 0.0), True, 1.7) is None  # not on the task list: no selection
    m.navigate((0.0, 0.0), False, 1.8)
    m.navigate((-1.0, 0.0), False, 1.9)
    chosen = m.navigate((0.0, 0.0), True, 2.0)
    assert isinstance(chosen, SelectTask) and chosen.task == "t2" == m.selected


def test_the_input_reaches_the_tablet_only_when_it_is_the_device(
    kitchen: tuple[WorldState, Any],
) -> None:
    world, result = kitchen
    m, sim = TabletModel(), DeviceSim(world)
    flicks = [((0.0, -1.0), False), ((0.0, 0.0), False), ((0.0, 0.0), True)]
    for k, (u, trig) in enumerate(flicks):  # on the robot: the arm's input, not the tablet's
        m.update(sim, _status(result, k / 30, u, trig))
    assert (m.highlight, m.selected, sim.coordinator.state.task) == (0, None, None)
    sim.coordinator.head_switch()
    m.update(sim, _status(result, 0.2, (0.0, -1.0), True))  # held over the switch: ignored
    assert (m.highlight, sim.coordinator.state.task) == (0, None)
    assert "**[tablet]**" in m.panel_a()
    for k, (u, trig) in enumerate([((0.0, 0.0), False), *flicks]):
        m.update(sim, _status(result, 0.3 + k / 30, u, trig))
    assert m.highlight == 1 and sim.coordinator.state.task == m.tasks[1].id == m.selected
    assert sim.coordinator.state.scheme is Scheme.SHARED and "✔ started" in m.panel_f()


def _person_selects(kitchen: tuple[WorldState, Any], model: str, seed: int) -> Any:
    """A simulated person on the tablet, in a loop that stands for the simulation's reach: the
    person's (u, trigger) go to the tablet only through the status, as in ``Simulation``."""
    from sctkit.gui.person import TabletUser
    from sctkit.run.person import USER_MODELS, SimulatedUser

    world, result = kitchen
    m, sim = TabletModel(), DeviceSim(world)
    hand = SimulatedUser(USER_MODELS[model], 3, 1.0 / 30, seed=seed)
    person = TabletUser(hand, sim, m, want=result.likely[1].id)
    for k in range(30 * 20):
        sim.time = k / 30
        u, trigger = person.command(Intent(np.zeros(3)), sim.time)
        m.update(sim, _status(result, sim.time, u, trigger))
        if person.stage == "done":
            break
    return person, m, sim


@pytest.mark.parametrize(("model", "seed"), [("ideal", 0), ("default", 1), ("sluggish", 2)])
def test_a_simulated_person_selects_the_second_task_with_the_2dof_input(
    kitchen: tuple[WorldState, Any], model: str, seed: int
) -> None:
    _, result = kitchen
    person, m, sim = _person_selects(kitchen, model, seed)
    second = result.likely[1].id
    assert person.stage == "done" and sim.coordinator.state.device is Device.ARM, person.log
    assert person.chosen_row == 1 and m.selected == second == sim.coordinator.state.task, person.log
    assert any("flicks y -1" in what for _, what in person.log)
    devices = [what for _, what in person.log if what.startswith("head switch")]
    assert devices == [f"head switch → {d}" for d in ("tablet", "wheelchair", "nothing", "arm")]


def test_the_person_cannot_select_without_the_tablets_navigation(
    kitchen: tuple[WorldState, Any],
) -> None:
    """The person only moves the input: with a tablet that never sees it, nothing is selected."""
    from sctkit.gui.person import TabletUser
    from sctkit.run.person import USER_MODELS, SimulatedUser

    world, result = kitchen
    m, sim = TabletModel(), DeviceSim(world)
    m.update(sim, _status(result, 0.0, (0.0, 0.0), False))
    person = TabletUser(
        SimulatedUser(USER_MODELS["ideal"], 3, 1.0 / 30), sim, m, want=result.likely[1].id
    )
    m.phase = "reach"
    for k in range(30 * 20):
        sim.time = k / 30
        person.command(Intent(np.zeros(3)), sim.time)  # the status never reaches the tablet
    assert sim.coordinator.state.task is None and m.selected is None
    assert any("gives up" in what for _, what in person.log)


def test_the_2dof_input_selects_a_task_during_a_run(browser: Any, artefacts: Path) -> None:
    """A short run: the simulated person, reaching for the second most likely task, switches to
    the tablet with the head switch, flicks y down to it and pulls the trigger; the page shows
    the highlight move and the task start, and the person switches back to the robot."""
    from sctkit.gui.person import TabletUser
    from sctkit.run.person import USER_MODELS, SimulatedUser
    from sctkit.run.simulation import Simulation

    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    inference = TaskInference(lib, world)
    bindings = {"object": "red_mug", "surface": "table", "hand": "edan_hand"}
    tablet = TabletServer(sim, port=0)
    hand = SimulatedUser(USER_MODELS["default"], 3, 1.0 / 30, seed=5)
    # 3 s of reaching before the switch (the run is paced to real time): with 1 s and the two
    # cores shared with two busy processes, the page had not shown the first row's highlight
    # before the person moved it (a 30 s timeout waiting for it: 1 of 2 runs; 0 of 4 at 3 s)
    person = TabletUser(hand, sim, tablet.model, after=3.0)
    stop = threading.Event()

    class Stopped(Exception):
        pass

    def stopper(_sim: Any, status: Any) -> None:
        if stop.is_set():
            raise Stopped

    sim.observers += [tablet, stopper]
    errors: list[BaseException] = []
    reached: list[tuple[bool, str]] = []

    def run() -> None:
        try:
            reached.append(sim.reach("pick", bindings, user=person, inference=inference))
            sim.run_task("pick", bindings, user=person, timeout=40.0)
        except Stopped:
            pass
        except BaseException as exc:  # reported by the test
            errors.append(exc)

    thread = threading.Thread(target=run, daemon=True)
    page = browser.new_page(viewport={"width": 1200, "height": 900})
    try:
        page.goto(tablet.url)
        page.get_by_text("sctkit tablet view").first.wait_for(timeout=TIMEOUT_MS)
        thread.start()
        page.get_by_text("reaching towards pick(red_mug)").first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_text("[robot control]").first.wait_for(timeout=TIMEOUT_MS)
        ids = [r.id for r in tablet.model.tasks]
        assert ids[1].startswith("pick(red_mug,"), ids  # reaching for the second of the list
        page.get_by_text(f"▶ {ids[0]}", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        page.screenshot(path=str(artefacts / "tablet_2dof_before.png"))
        page.get_by_text("[tablet]").first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_text(f"▶ {ids[1]}", exact=False).first.wait_for(timeout=TIMEOUT_MS)
        page.screenshot(path=str(artefacts / "tablet_2dof_highlight.png"))
        page.get_by_text("Active task: pick(red_mug) — state", exact=False).first.wait_for(
            timeout=TIMEOUT_MS
        )
        page.get_by_text(f"✔ started {ids[1]}").first.wait_for(timeout=TIMEOUT_MS)
        page.get_by_text("[robot control]").first.wait_for(timeout=TIMEOUT_MS)
        page.screenshot(path=str(artefacts / "tablet_2dof_task.png"))
    finally:
        stop.set()
        thread.join(timeout=30)
        page.close()
        tablet.close()
        inference.close()
    assert not thread.is_alive(), "the run did not stop"
    assert not errors, errors
    assert reached == [(True, "")]
    assert person.chosen_row == 1 and tablet.model.selected == ids[1] != ids[0], person.log
    assert person.stage == "done" and sim.coordinator.state.device is Device.ARM, person.log
    entered = [state for _, index, state in sim.events if index == 0]
    assert entered[:2] == ["reach", "approach"]
    # on the tablet the arm rested: the commanded hand, in the chair's frame, did not move
    switched = next(t for t, what in person.log if what == "head switch → tablet")
    held = [_in_chair(s) for s in sim.samples if s.state == "reach" and s.t > switched + 1e-6]
    moved = [_in_chair(s) for s in sim.samples if s.state == "reach" and s.t <= switched]
    assert held and max(float(np.linalg.norm(p - held[0])) for p in held) < 1e-4
    assert float(np.linalg.norm(moved[-1] - moved[0])) > 1e-3  # it had begun to reach


def _in_chair(sample: Any) -> Any:
    """The commanded hand position of a sample in the chair's frame (x, y, z)."""
    x, y, yaw = (float(v) for v in sample.base)
    d = sample.x_sct[:3, 3] - np.array([x, y, 0.0])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])


def test_panel_b_reads_as_text_not_dicts() -> None:
    from sctkit.gui.tablet import _mapping_text
    from sctkit.runtime.library import RuntimeLibrary

    lib = RuntimeLibrary.bundled()
    for (template, obj), fsm in lib.fsms.items():
        for state in fsm["states"].values():
            for m in state["input_mappings"]:
                text = _mapping_text(m)
                assert "{" not in text and "': " not in text, (template, obj, text)
    tilt, _ = lib.fsm("pour", "lab_bottle")["states"]["tilt"]["input_mappings"]
    assert _mapping_text(tilt).startswith(
        "tilt in the hand's frame, moving object.tip pointing at target.opening at"
    )
    assert "20°/s" in _mapping_text(tilt)


def test_sct_run_gui_port_is_checked_before_the_run() -> None:
    """``--port N`` serves the tablet view there; a port out of range, one without ``--gui`` and
    a busy one get one line and exit 2, before any simulation step."""
    import socket

    from click.testing import CliRunner

    from sctkit.cli.main import cli

    def run(*args: str) -> tuple[int, str]:
        out = CliRunner().invoke(
            cli, ["run", "pick", "--object", "red_mug", *args], catch_exceptions=False
        )
        return out.exit_code, out.stderr

    code, err = run("--gui", "--port", "70000")
    assert code == 2 and "--port 70000: not a port number (0-65535)" in err
    code, err = run("--port", "8093")
    assert code == 2 and "--port is the tablet view's: add --gui" in err
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        code, err = run("--gui", "--port", str(port), "--perception", "truth")
    assert code == 2 and f"--port {port}: cannot listen on 127.0.0.1:{port}" in err
    assert len(err.strip().splitlines()) == 1, err


# --- every action of the spec by up, down, left, right and the trigger -------------------------


def _go(m: TabletModel, tab: int, row: int) -> Any:
    """Presses that bring the highlight to ``row`` of ``tab``, then the trigger."""
    while m.tab != tab:
        m.press("right")
    while m.highlight != row:
        m.press("down")
    return m.press("trigger")


def _row(m: TabletModel, tab: int, text: str) -> int:
    return next(i for i, r in enumerate(m.rows(tab)) if text in r.text)


def test_every_choice_is_reachable_with_the_four_directions_and_the_trigger(
    kitchen: tuple[WorldState, Any],
) -> None:
    world, result = kitchen
    m, sim = TabletModel(), Sim(world)
    m.update(sim, Status(result))
    m.press("down")  # the arm is the device: refused, nothing moves
    assert m.highlight == 0 and m.message.startswith("✖ refused: the input goes to robot control")
    sim.coordinator.head_switch()
    c = sim.coordinator
    checks: list[tuple[str, Callable[[CoordinationState], bool]]] = [
        ("direct rotation", lambda s: s.scheme is Scheme.ROTATION),
        ("direct grasp", lambda s: s.scheme is Scheme.GRASP),
        ("direct translation", lambda s: s.scheme is Scheme.TRANSLATION),
        ("speed: slow", lambda s: s.speed is Speed.SLOW),
        ("speed: very slow", lambda s: s.speed is Speed.VERY_SLOW),
        ("speed: normal", lambda s: s.speed is Speed.NORMAL),
        ("whole-body control [WB] is off", lambda s: s.whole_body),
        ("whole-body control [WB] is on", lambda s: not s.whole_body),
        ("turn on the spot", lambda s: s.platform_motion.value == "rotation"),
        ("drive forward and back", lambda s: s.platform_motion.value == "translation"),
    ]
    for text, want in checks:
        assert _go(m, 0, _row(m, 0, text)) is not None, (text, m.message)
        assert want(c.state), (text, c.state)
        assert m.message.startswith("✔"), m.message
    # shared control needs a task: refused, with the coordinator's reason on the page
    before = c.state
    assert _go(m, 0, _row(m, 0, "shared control")) is None
    assert c.state == before and "✖ refused: shared control needs a task" in m.panel_f()
    # any offered task, not only the likeliest: the third one starts
    third = m.tasks[2].id
    assert isinstance(_go(m, 1, _row(m, 1, third)), SelectTask)
    assert c.state.task == third and c.state.scheme is Scheme.SHARED
    assert f"✔ started {third}" in m.panel_f() and "● running" in m.panel_d()
    # another task while it runs: refused, nothing changes
    before = c.state
    assert _go(m, 1, _row(m, 1, m.tasks[0].id)) is None
    assert c.state == before
    assert f"✖ refused: cannot start '{m.tasks[0].id}' while task '{third}' runs" in m.panel_f()
    # the abort row, on top of the task list while a task runs
    assert _go(m, 1, _row(m, 1, "■ abort")) is not None
    after: CoordinationState = c.state
    assert after.task is None and "■ abort" not in m.panel_d()
    # the expert tab: information only
    assert _go(m, 2, 0) is None and "nothing to select here" in m.message


def test_panels_read_as_text(kitchen: tuple[WorldState, Any]) -> None:
    """No Python reprs on the page: no dicts, no enum reprs, no quotes of lists."""
    world, result = kitchen
    m, sim = TabletModel(), Sim(world)
    m.update(sim, Status(result))
    m.world_model(sim)
    for tab in range(3):
        m.tab = tab
        for text in (m.panel_a(), m.panel_b(), m.panel_c(), m.panel_d(), m.panel_e(), m.panel_f()):
            assert "{" not in text and "<" not in text and "Scheme." not in text, text


def test_sct_run_gui_wait_user_tablet_in_a_browser(browser: Any, artefacts: Path) -> None:
    """``sct run pick --object red_mug --gui --wait --user tablet``: the run holds until the
    page is open; the simulated person selects the task on the page's tablet with the 2-DoF
    input (the page shows the tablet as the device and the task started); when the run ends
    the page stays up with the summary until Ctrl-C, which ends the command with the run's
    exit code."""
    import os
    import re
    import signal
    import sys
    import time

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    proc = interruptible(
        [sys.executable, "-m", "sctkit", "run", "pick", "--object", "red_mug", "--gui",
         "--wait", "--user", "tablet", "--perception", "truth"],
        env=env,
    )  # fmt: skip
    lines: list[str] = []

    def read_until(pattern: str, timeout: float = 60.0) -> re.Match[str]:
        assert proc.stderr is not None
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            line = proc.stderr.readline()
            if not line:
                break
            lines.append(line)
            found = re.search(pattern, line)
            if found:
                return found
        raise AssertionError(f"no {pattern!r} in:\n{''.join(lines)}")

    page = browser.new_page(viewport={"width": 1200, "height": 900})
    try:
        url = read_until(r"tablet view at (\S+)").group(1)
        read_until("waiting for a browser")
        time.sleep(2.0)
        assert proc.poll() is None and not any("pick(red_mug):" in x for x in lines)  # held
        page.goto(url)
        page.get_by_text("[tablet]").first.wait_for(timeout=60_000)
        page.get_by_text("✔ started pick(red_mug, table, edan_hand)").first.wait_for(timeout=60_000)
        page.screenshot(path=str(artefacts / "tablet_user_selected.png"))
        page.get_by_text("The run has ended: 1/1 tasks succeeded").first.wait_for(timeout=120_000)
        page.screenshot(path=str(artefacts / "tablet_user_summary.png"))
        read_until("stays at")
        time.sleep(1.0)
        assert proc.poll() is None  # the page is still served
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        page.close()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, "".join(lines) + err
    assert "Traceback" not in err and "pick(red_mug)" in out and "yes" in out


def test_sct_run_user_tablet_and_wait_are_checked(tmp_path: Path) -> None:
    """``--user tablet`` runs a task headless (the person reads a tablet nobody sees);
    ``--wait`` without ``--gui`` and ``--user tablet`` with ``--replay`` are one line, exit 2."""
    from click.testing import CliRunner

    from sctkit.cli.main import cli

    def run(*args: str) -> Any:
        return CliRunner().invoke(cli, ["run", "pick", "--object", "red_mug", *args])

    out = run("--user", "tablet", "--perception", "truth", "--format", "json")
    assert out.exit_code == 0, out.output
    import json

    assert json.loads(out.stdout)["results"][0]["outcome"] == "ok"
    out = run("--wait")
    assert (
        out.exit_code == 2
        and "--wait holds the run for the tablet view's browser: add --gui" in (out.stderr)
    )
    replay = tmp_path / "inputs.csv"
    replay.write_text("t,u0\n0,0\n")
    out = run("--user", "tablet", "--replay", str(replay))
    assert out.exit_code == 2 and "--user tablet selects tasks" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_page_presses_count_once_each_whatever_the_joystick_holds(
    kitchen: tuple[WorldState, Any],
) -> None:
    """A simulated user holding the joystick right (which would step the tab on auto-repeat)
    while a person presses the page's buttons: every press counts once, and the held
    joystick steps nothing once the page is in use."""
    world, result = kitchen
    m, sim = TabletModel(), Sim(world)
    sim.coordinator.head_switch()
    t = 0.0
    for k in range(90):  # 3 s of a held deflection, a press every 0.3 s
        t = k / 30
        m.update(sim, _status(result, t, (1.0, 0.0), False))
        if k % 9 == 4:
            m.press("down")
    assert (m.tab, m.highlight) == (1, 10 % len(m.rows(1))), (m.tab, m.highlight)


def test_the_joystick_has_the_tablet_back_once_the_page_is_idle(
    kitchen: tuple[WorldState, Any],
) -> None:
    """A page press takes the tablet's input from the simulated joystick, which flicks down in
    vain meanwhile; PAGE_IDLE seconds after the last press it navigates again, a deflection
    held over the hand-back counting only after its release."""
    from sctkit.gui.tablet import PAGE_IDLE

    world, result = kitchen
    m, sim = TabletModel(), Sim(world)
    sim.coordinator.head_switch()
    t = 0.0

    def sample(u: tuple[float, float], trigger: bool = False, dt: float = 1 / 30) -> None:
        nonlocal t
        t += dt
        m.update(sim, _status(result, t, u, trigger))

    sample((0.0, 0.0))
    m.press("down")
    assert m.highlight == 1 and m.page_holds and "following the page's buttons" in m.panel_a()
    for _ in range(3):  # flicks while the page has it: nothing
        sample((0.0, -1.0))
        sample((0.0, 0.0))
    assert m.highlight == 1
    m.press("down")  # another press: the page keeps it
    pressed = t
    while t - pressed < PAGE_IDLE - 0.2:
        sample((0.0, 0.0))
    sample((0.0, -1.0))  # held over the hand-back, beyond the auto-repeat delay
    while t - pressed < PAGE_IDLE + 1.5:
        sample((0.0, -1.0))
    assert not m.page_holds and m.highlight == 2, m.highlight
    assert "following the page's buttons" not in m.panel_a()
    sample((0.0, 0.0))
    sample((0.0, -1.0))  # released and flicked again: the joystick steps
    assert m.highlight == 3 % len(m.rows(1))
    want = m.rows(1)[m.highlight].event
    sample((0.0, 0.0))
    sample((0.0, 0.0), True)  # and selects
    assert isinstance(want, SelectTask) and sim.coordinator.state.task == want.task


def test_the_3d_view_follows_the_simulation_sending_only_what_moved(lib: Any) -> None:
    """The moving bodies are frames nested as MuJoCo's tree: the chair driven is one frame
    sent (the arm rides in it), a bent elbow the links below it, a robot at rest none; and
    every geom is drawn where MuJoCo has it."""
    import mujoco

    from sctkit.run.simulation import Simulation

    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    tablet = TabletServer(sim, port=0, realtime=False)
    m, d = sim.model, sim.data
    try:
        assert tablet._move_robot(sim) == 0  # drawn where it is
        base = int(m.jnt_qposadr[m.body_jntadr[sim._base]])
        d.qpos[base : base + 2] += (0.5, -0.2)  # the chair, elsewhere and turned
        d.qpos[base + 3 : base + 7] = (np.cos(0.3), 0.0, 0.0, np.sin(0.3))
        mujoco.mj_kinematics(m, d)
        assert tablet._move_robot(sim) == 1
        from sctkit.sim.runner import ELBOW_INDEX

        d.qpos[sim.loop.arm_qpos_index[ELBOW_INDEX]] += 0.3  # the elbow bent
        mujoco.mj_kinematics(m, d)
        link = int(m.jnt_bodyid[m.dof_jntid[sim.loop.arm_dof_index[ELBOW_INDEX]]])
        assert sum(_under(m, b, link) for b in range(m.nbody)) > 3  # forearm, hand, fingers
        assert tablet._move_robot(sim) == 1  # the link that turned; those below ride in it
        assert tablet._move_robot(sim) == 0
        frames = dict(zip(tablet._bodies.tolist(), tablet._frames, strict=True))

        def world(b: int) -> Any:
            if b not in frames:
                return np.eye(4)
            h = frames[b]
            return world(int(m.body_parentid[b])) @ se3.make(h.position, h.wxyz)

        for g, handle in tablet._geoms.items():
            t = world(int(m.geom_bodyid[g])) @ se3.make(handle.position, handle.wxyz)
            assert np.allclose(t[:3, 3], d.geom_xpos[g], atol=2e-3), m.geom(g).name
            assert np.allclose(t[:3, :3], d.geom_xmat[g].reshape(3, 3), atol=2e-3)
    finally:
        tablet.close()


def _under(m: Any, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(m.body_parentid[body])
    return False


def test_the_task_list_stays_live_during_a_task(lib: Any) -> None:
    """Task inference is cycled for the tablet while a template runs: the list's distances
    follow the hand."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks
    from sctkit.run.simulation import Simulation

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    m = TabletModel()
    seen: list[tuple[float, ...]] = []

    def watch(_sim: Any, status: Any) -> None:
        if status.phase == "task":
            seen.append(tuple(r.distance for r in m.tasks))

    sim.observers += [m, watch]
    run_tasks(lib, ws, [TaskSpec("pick", "red_mug")], model=USER_MODELS["ideal"], sim=sim)
    assert len(seen) > 30 and len(set(seen)) > 5, seen[:3]
    assert m.not_offered  # and the why-not list with it


@pytest.mark.slow
def test_the_kitchen_through_the_tablet(lib: Any) -> None:
    """``--user tablet``'s person does the whole kitchen scenario (seed 0, on the truth),
    selecting every task on the tablet with the 2-DoF input: none is started by task
    inference or by the simulation's abbreviated selection."""
    from sctkit.dsl.library import bundled_root
    from sctkit.gui.person import NEAR, TabletUser
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import load_scenario, run_tasks
    from sctkit.run.simulation import Simulation

    _, world_name, specs = load_scenario(bundled_root() / "scenarios" / "kitchen.yaml")
    ws = WorldState.from_world(lib, world_name)
    sim = Simulation(lib, ws)
    view = TabletModel()
    sim.observers.append(view)
    people: list[TabletUser] = []

    def wrap(user: Any) -> TabletUser:
        people.append(TabletUser(user, sim, view, near=NEAR))
        return people[-1]

    _, results = run_tasks(lib, ws, specs, model=USER_MODELS["default"], sim=sim, wrap=wrap)
    assert [r.outcome for r in results] == ["ok"] * len(specs), [
        (r.task, r.reason) for r in results
    ]
    from sctkit.runtime.coordination import TaskStartedByInference

    starts = [
        e for e, _ in sim.coordinator.history if isinstance(e, SelectTask | TaskStartedByInference)
    ]
    assert len(starts) == len(specs), starts
    assert all(isinstance(e, SelectTask) and e.via_tablet for e in starts), starts
    assert all(any("pulls the trigger" in w for _, w in p.log) for p in people)
