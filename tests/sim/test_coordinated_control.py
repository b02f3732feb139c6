"""The coordinator in charge of the simulation (§2.2): each device, control scheme, speed and
wheelchair mode changes what the user's input does, measured on the plant; a running task
ends when it is cancelled; an illegal event changes nothing."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from sctkit.run.simulation import Simulation
from sctkit.runtime.coordination import (
    CoordinationState,
    Coordinator,
    Device,
    IllegalEvent,
    PlatformMotion,
    Scheme,
    Speed,
)
from sctkit.runtime.inference import TaskInference
from sctkit.runtime.world_state import WorldState

SECONDS = 1.5
"""How long the user holds the command in each case."""
BINDINGS = {"object": "red_mug", "surface": "table", "hand": "edan_hand"}


class Hold:
    """A user who holds one command (and never selects anything)."""

    selects_on_tablet = True

    def __init__(self, u: tuple[float, float, float]) -> None:
        self.u = np.array(u, float)

    def command(self, intent: Any, time: float) -> tuple[Any, bool]:
        return self.u[: len(np.asarray(intent.u))], False


def _pose(sim: Simulation) -> tuple[Any, Any, float, Any]:
    """The hand in the chair's frame, the chair's (x, y), its yaw and the hand's closure."""
    t_base = sim.base_pose()
    ee = np.linalg.inv(t_base) @ sim.ee_pose()
    return ee, t_base[:2, 3].copy(), math.atan2(t_base[1, 0], t_base[0, 0]), sim.closure()


def _hold(lib: Any, state: CoordinationState, u: tuple[float, float, float]) -> dict[str, float]:
    """From the home posture, ``u`` held for :data:`SECONDS` in ``state``: how far the hand
    moved in the chair's frame (m), how far it turned (rad), how far the chair drove (m) and
    turned (rad), and the hand's change of closure."""
    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    sim.coordinator = Coordinator(state)
    inference = TaskInference(lib, ws)
    sim.advance(0.3)  # settled at home
    ee0, xy0, yaw0, c0 = _pose(sim)
    try:
        started, why = sim.await_selection(
            "pick", BINDINGS, user=Hold(u), inference=inference, timeout=SECONDS
        )
    finally:
        inference.close()
    assert not started and "no task selected" in why
    sim.advance(sim.time + 0.5)  # the interpolator and the chair catch up
    ee1, xy1, yaw1, c1 = _pose(sim)
    turn = np.clip((np.trace(ee0[:3, :3].T @ ee1[:3, :3]) - 1) / 2, -1.0, 1.0)
    return {
        "hand": float(np.linalg.norm(ee1[:3, 3] - ee0[:3, 3])),
        "turn": float(math.acos(turn)),
        "chair": float(np.linalg.norm(xy1 - xy0)),
        "yaw": abs(math.remainder(yaw1 - yaw0, 2 * math.pi)),
        "closure": c1 - c0,
    }


def test_the_arm_in_translation_moves_the_hand_and_nothing_else(lib: Any) -> None:
    moved = _hold(lib, CoordinationState(device=Device.ARM), (0.0, 1.0, 0.0))
    assert 0.08 < moved["hand"] < 0.14, moved  # k_trans 8 cm/s for 1.5 s
    assert moved["turn"] < 0.05 and moved["chair"] < 0.01 and abs(moved["closure"]) < 0.05


def test_a_slower_speed_moves_the_hand_half_as_far(lib: Any) -> None:
    normal = _hold(lib, CoordinationState(device=Device.ARM), (0.0, 1.0, 0.0))
    slow = _hold(lib, CoordinationState(device=Device.ARM, speed=Speed.SLOW), (0.0, 1.0, 0.0))
    assert slow["hand"] == pytest.approx(normal["hand"] / 2, rel=0.2), (normal, slow)


def test_the_arm_in_rotation_turns_the_hand_in_place(lib: Any) -> None:
    state = CoordinationState(device=Device.ARM, scheme=Scheme.ROTATION)
    moved = _hold(lib, state, (0.0, 0.0, 1.0))
    assert moved["turn"] > 0.4, moved  # k_rot 0.5 rad/s for 1.5 s
    assert moved["hand"] < 0.02 and moved["chair"] < 0.01, moved


def test_grasp_control_closes_the_hand_and_moves_nothing_else(lib: Any) -> None:
    state = CoordinationState(device=Device.ARM, scheme=Scheme.GRASP)
    moved = _hold(lib, state, (1.0, 0.0, 0.0))
    assert moved["closure"] > 0.5, moved
    assert moved["hand"] < 0.01 and moved["turn"] < 0.02 and moved["chair"] < 0.01, moved


@pytest.mark.parametrize(
    ("motion", "u", "drives", "turns"),
    [
        (PlatformMotion.TRANSLATION, (1.0, 1.0, 0.0), True, False),
        (PlatformMotion.ROTATION, (1.0, 1.0, 0.0), False, True),
    ],
)
def test_the_wheelchair_as_the_device_drives_the_chair(
    lib: Any, motion: PlatformMotion, u: Any, drives: bool, turns: bool
) -> None:
    state = CoordinationState(device=Device.WHEELCHAIR, platform_motion=motion)
    moved = _hold(lib, state, u)
    assert (moved["yaw"] > 0.1) is turns, moved
    if drives:  # (turning about the rear axle moves the base's origin too)
        assert moved["chair"] > 0.1, moved
    assert moved["hand"] < 0.02, moved  # the arm rides with the chair


@pytest.mark.parametrize("device", [Device.TABLET, Device.NOTHING])
def test_on_the_tablet_or_nothing_the_input_moves_nothing(lib: Any, device: Device) -> None:
    moved = _hold(lib, CoordinationState(device=device), (1.0, 1.0, 1.0))
    assert moved["hand"] < 0.005 and moved["chair"] < 0.005 and abs(moved["closure"]) < 0.05


def test_whole_body_control_lets_the_chair_follow_the_hand(lib: Any) -> None:
    """Forward beyond the activation boundary (§2.3.2): with [WB] the chair drives after the
    hand, without it the chair stays."""
    push = (1.0, 0.0, 0.0)
    wb = _hold(lib, CoordinationState(device=Device.ARM, whole_body=True), push)
    still = _hold(lib, CoordinationState(device=Device.ARM), push)
    assert still["chair"] < 0.005 and wb["chair"] > 0.01, (wb, still)


def test_in_a_task_the_device_decides_and_a_cancel_ends_it(lib: Any) -> None:
    """pick(red_mug) with the default user: once the head switch makes the tablet the device,
    the template gets no input (its X_sct stays in the chair's frame, and a refused event
    changes nothing); a cancel then ends the task, failed, and leaves direct control."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    marks: dict[str, float] = {}
    refused: list[str] = []

    def operate(s: Simulation, status: Any) -> None:
        if status.phase != "task":
            return
        since = marks.setdefault("task", s.time)
        if "switch" not in marks and s.time - since > 1.0:
            marks["switch"] = s.time
            s.coordinator.head_switch()
            try:
                s.coordinator.select_scheme(Scheme.GRASP)  # a task runs: refused
            except IllegalEvent as exc:
                refused.append(str(exc))
        elif "switch" in marks and "cancel" not in marks and s.time - marks["switch"] > 2.0:
            marks["cancel"] = s.time
            s.coordinator.cancel()

    sim.observers.append(operate)
    _, results = run_tasks(
        lib, ws, [TaskSpec("pick", "red_mug")], model=USER_MODELS["default"], sim=sim
    )
    (result,) = results
    assert result.outcome == "failed" and result.reason.startswith("aborted on the tablet"), result
    assert refused and "while task" in refused[0]
    assert sim.coordinator.state.task is None and sim.coordinator.state.scheme is Scheme.TRANSLATION
    held = [s for s in sim.samples if marks["switch"] + 0.1 < s.t < marks["cancel"]]
    before = [s for s in sim.samples if marks["task"] < s.t < marks["switch"]]

    def in_chair(sample: Any) -> Any:
        x, y, yaw = (float(v) for v in sample.base)
        c, s_ = math.cos(yaw), math.sin(yaw)
        d = sample.x_sct[:3, 3] - np.array([x, y, 0.0])
        return np.array([c * d[0] + s_ * d[1], -s_ * d[0] + c * d[1], d[2]])

    spread = max(float(np.linalg.norm(in_chair(s) - in_chair(held[0]))) for s in held)
    moved = float(np.linalg.norm(in_chair(before[-1]) - in_chair(before[0])))
    assert spread < 1e-3 < moved, (spread, moved)  # the user's input moved it before the switch
    assert any(np.abs(s.u).max() > 0.1 for s in held)  # while the user kept giving input


def _tablet_for_two_seconds(sim: Simulation, phase: str) -> dict[str, float]:
    """An observer that, a second into ``phase``, head-switches round to the tablet and two
    seconds later back to the arm; the times it did so (``tablet``, ``arm``)."""
    times: dict[str, float] = {}

    def operate(s: Simulation, status: Any) -> None:
        if status.phase != phase:
            return
        since = times.setdefault(phase, s.time)
        if "tablet" not in times and s.time - since > 1.0:
            times["tablet"] = s.time
            for _ in range(len(Device)):  # round the cycle to the tablet
                if s.coordinator.head_switch().device is Device.TABLET:
                    break
        elif "tablet" in times and "arm" not in times and s.time - times["tablet"] > 2.0:
            times["arm"] = s.time
            for _ in range(len(Device)):  # round the cycle to the arm
                if s.coordinator.head_switch().device is Device.ARM:
                    break

    sim.observers.append(operate)
    return times


def test_a_reach_interrupted_by_the_tablet_goes_on_after_it(lib: Any) -> None:
    """The head switch to the tablet during a reach rests the arm; back on the arm, the
    simulated person's reach goes on and the task starts and succeeds (a new user found the
    run never recovered)."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    times = _tablet_for_two_seconds(sim, "reach")
    _, results = run_tasks(
        lib, ws, [TaskSpec("pick", "red_mug")], model=USER_MODELS["default"], sim=sim
    )
    assert "arm" in times and results[0].success, results[0]
    rested = [s.x_sct[:3, 3] for s in sim.samples if times["tablet"] + 0.1 < s.t < times["arm"]]
    assert max(float(np.linalg.norm(p - rested[0])) for p in rested) < 2e-3  # the arm rested


def test_another_task_chosen_on_the_tablet_runs_before_the_planned_one(lib: Any) -> None:
    """Reaching for pick(red_mug), the user starts pick(lab_bottle) on the tablet: that task
    runs (it is reported first), then the plan goes on with pick(red_mug)."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    other = "pick(lab_bottle, table, edan_hand)"

    def choose(s: Simulation, status: Any) -> None:
        if status.phase == "reach" and not s.results and s.coordinator.state.task is None:
            if s.coordinator.state.device is Device.ARM:
                s.coordinator.head_switch()
            offered = [t.id for t in status.inference.likely] if status.inference else []
            if other in offered:
                s.coordinator.select_task(other, offered)

    sim.observers.append(choose)
    _, results = run_tasks(
        lib, ws, [TaskSpec("pick", "red_mug")], model=USER_MODELS["idle"], sim=sim, timeout=3.0
    )
    assert [r.task for r in results] == ["pick(lab_bottle)", "pick(red_mug)"], results
    assert results[0].states[0][1] == "approach"  # it started (and, with no input, timed out)
    assert results[1].template == "pick" and results[1].bindings["object"] == "red_mug"


def test_the_drive_to_a_task_rests_while_the_tablet_is_the_device(lib: Any) -> None:
    """open_drawer's target is beyond the arm's reach: the person drives the chair there; for
    the two seconds the head switch has the tablet active the chair comes to rest, then the
    drive goes on and the task succeeds."""
    from sctkit.run.person import USER_MODELS
    from sctkit.run.scenario import TaskSpec, run_tasks

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    times = _tablet_for_two_seconds(sim, "drive")
    _, results = run_tasks(
        lib, ws, [TaskSpec("open_drawer", "kitchen_drawer")], model=USER_MODELS["default"], sim=sim
    )
    assert "arm" in times and results[0].success, results[0]
    # the last second on the tablet: the chair at rest (its admittance lag is the first)
    still = [s.base for s in sim.samples if times["tablet"] + 1.0 < s.t < times["arm"]]
    assert still and max(float(np.abs(b - still[0])[:2].max()) for b in still) < 5e-3


def test_direct_grasp_control_picks_up_the_mug_and_lets_it_go(lib: Any) -> None:
    """The hand round the red mug, nothing welded: closing under direct grasp control welds it
    (and, locked round it, closing further moves no finger); direct translation upwards lifts
    it with the hand; opening lets it go and it drops."""
    from sctkit.testing import put_in_hand

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    sim.coordinator = Coordinator(CoordinationState(device=Device.ARM, scheme=Scheme.GRASP))
    put_in_hand(lib, ws, "red_mug", "edan_hand")
    t_ee_obj = ws.object("red_mug").T_ee_obj
    assert t_ee_obj is not None
    sim.put_in_hand("red_mug", t_ee_obj)
    sim.release()  # the fingers round the mug, nothing welded, the lock off
    lock = sim.model.equality("hand_lock").id
    mug = sim.scene.objects["red_mug"].body_id
    inference = TaskInference(lib, ws)

    def hold(u: tuple[float, float, float], seconds: float) -> None:
        started, _ = sim.await_selection(
            "pick", BINDINGS, user=Hold(u), inference=inference, timeout=seconds
        )
        assert not started

    try:
        hold((1.0, 0.0, 0.0), 0.3)  # closing
        assert sim.held == "red_mug" and sim.data.eq_active[lock]
        thumb = sim.model.joint("thumb").qposadr[0]
        closed = float(sim.data.qpos[thumb])
        hold((1.0, 0.0, 0.0), 0.5)  # closing on, locked round the mug: no finger moves
        assert abs(float(sim.data.qpos[thumb]) - closed) < math.radians(0.5)
        z0, hand0 = float(sim.data.xpos[mug][2]), float(sim.ee_pose()[2, 3])
        sim.coordinator.select_scheme(Scheme.TRANSLATION, via_tablet=False)
        hold((0.0, 0.0, 1.0), 1.0)  # up
        sim.advance(sim.time + 0.5)
        lifted, hand1 = float(sim.data.xpos[mug][2]) - z0, float(sim.ee_pose()[2, 3]) - hand0
        assert lifted > 0.05 and abs(lifted - hand1) < 0.01, (lifted, hand1)
        assert sim.held == "red_mug"
        sim.coordinator.select_scheme(Scheme.GRASP, via_tablet=False)
        hold((-1.0, 0.0, 0.0), 0.6)  # opening
        sim.advance(sim.time + 0.5)
    finally:
        inference.close()
    assert sim.held is None and not sim.data.eq_active[lock] and sim.closure() < 0.1
    assert float(sim.data.xpos[mug][2]) < z0 + lifted - 0.1  # it dropped out of the hand


def test_the_person_drives_the_chair_with_the_wheelchair_as_the_device(lib: Any) -> None:
    """A drive 0.4 m ahead: the person brings the hand in with the arm as the device, then
    switches (head switch presses, in the coordinator's history) to the wheelchair, whose
    panel A the tablet shows, and drives; at rest they switch back to the arm."""
    from sctkit.gui.tablet import TabletModel
    from sctkit.run.person import USER_MODELS, SimulatedUser
    from sctkit.runtime.coordination import HeadSwitch
    from sctkit.runtime.task import TaskRun

    ws = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, ws)
    view = TabletModel()
    seen: list[tuple[str, Device, str]] = []

    def watch(s: Simulation, status: Any) -> None:
        if status.phase == "drive":
            seen.append((status.mode, s.coordinator.state.device, view.panel_a()))

    sim.observers += [view, watch]
    t_base = sim.base_pose()
    yaw = math.atan2(t_base[1, 0], t_base[0, 0])
    dock = (t_base[0, 3] + 0.4 * math.cos(yaw), t_base[1, 3] + 0.4 * math.sin(yaw), yaw)
    user = SimulatedUser(USER_MODELS["ideal"], 3, 1.0 / 30)
    driven, why = sim.driving._drive(
        TaskRun(lib, ws, "pick", BINDINGS), dock, user=user, timeout=20.0
    )
    assert driven, why
    moved = float(np.linalg.norm(sim.base_pose()[:2, 3] - t_base[:2, 3]))
    assert moved > 0.1, moved
    hand = [device for mode, device, _ in seen if mode == "translation"]
    chair = [(device, panel) for mode, device, panel in seen if mode == "wheelchair"]
    assert hand and set(hand) == {Device.ARM}
    assert chair and {device for device, _ in chair} == {Device.WHEELCHAIR}
    assert all("**[wheelchair control]**" in panel for _, panel in chair[1:])
    assert sim.coordinator.state.device is Device.ARM  # back on the arm after the drive
    presses = [e for e, _ in sim.coordinator.history]
    assert presses and all(isinstance(e, HeadSwitch) for e in presses)
    assert [st.device for _, st in sim.coordinator.history] == [
        Device.TABLET,
        Device.WHEELCHAIR,
        Device.NOTHING,
        Device.ARM,
    ]
