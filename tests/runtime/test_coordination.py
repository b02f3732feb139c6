"""The coordination state machine (§2.2): transitions, guards and the history."""

from __future__ import annotations

import dataclasses

import pytest

from sctkit.errors import SctError
from sctkit.runtime.coordination import (
    DEVICE_CYCLE,
    TRANSITIONS,
    Cancel,
    CoordinationEvent,
    CoordinationState,
    Coordinator,
    Device,
    HeadSwitch,
    IllegalEvent,
    Interpolator,
    PlatformMotion,
    Scheme,
    SelectScheme,
    SelectSpeed,
    SelectTask,
    SelectWheelchairMode,
    Speed,
    TaskFinished,
    TaskStartedByInference,
    transition,
)

PICK = "pick(red_mug, table, edan_hand)"
POUR = "pour(lab_bottle, red_mug, edan_hand)"


def on_tablet() -> Coordinator:
    c = Coordinator(CoordinationState(device=Device.ARM))
    c.head_switch()
    assert c.state.device is Device.TABLET
    return c


def test_the_initial_state_is_direct_control_of_nothing() -> None:
    s = Coordinator().state
    assert (s.device, s.scheme, s.interpolator, s.task) == (
        Device.NOTHING,
        Scheme.TRANSLATION,
        Interpolator.VELOCITY,
        None,
    )
    assert not s.whole_body and s.platform_motion is PlatformMotion.TRANSLATION


def test_the_head_switch_cycles_arm_tablet_wheelchair_nothing() -> None:
    c = Coordinator(CoordinationState(device=Device.ARM))
    seen = [c.state.device]
    for _ in range(4):
        seen.append(c.head_switch().device)
    assert seen == ["arm", "tablet", "wheelchair", "nothing", "arm"]  # Fig. 5 A's order
    assert set(DEVICE_CYCLE) == set(Device) and set(DEVICE_CYCLE.values()) == set(Device)


def test_selecting_a_task_on_the_tablet_starts_shared_control_with_the_frame_interpolator() -> None:
    c = on_tablet()
    s = c.select_task(POUR, offered=[PICK, POUR])  # not the likeliest: still allowed
    assert (s.scheme, s.interpolator, s.task, s.device) == (
        Scheme.SHARED,
        Interpolator.FRAME,
        POUR,
        Device.TABLET,
    )
    assert c.head_switch().device is Device.WHEELCHAIR  # the next device
    with pytest.raises(IllegalEvent, match="needs the tablet"):
        c.select_scheme("shared")  # choices are made on the tablet only


def test_task_inference_starts_a_task_and_finishing_returns_to_direct_control() -> None:
    c = Coordinator(CoordinationState(device=Device.ARM))  # the arm, in direct control
    s = c.task_started_by_inference(PICK)
    assert (s.scheme, s.interpolator, s.task, s.device) == (
        Scheme.SHARED,
        Interpolator.FRAME,
        PICK,
        Device.ARM,
    )
    s = c.task_finished(PICK)
    assert (s.scheme, s.interpolator, s.task) == (Scheme.TRANSLATION, Interpolator.VELOCITY, None)
    c.task_started_by_inference(PICK)
    assert c.task_finished().task is None  # whichever task is active
    c.task_started_by_inference(PICK)
    assert c.cancel().scheme is Scheme.TRANSLATION


def test_schemes_and_the_wheelchair_mode_are_chosen_on_the_tablet() -> None:
    c = on_tablet()
    assert c.select_scheme(Scheme.TRANSLATION).scheme is Scheme.TRANSLATION  # already
    for scheme in (Scheme.ROTATION, Scheme.GRASP, Scheme.TRANSLATION):
        s = c.select_scheme(scheme)
        assert (s.scheme, s.interpolator, s.task) == (scheme, Interpolator.VELOCITY, None)
    assert c.select_speed("slow").speed_scale == 0.5
    assert c.select_speed(Speed.NORMAL).speed_scale == 1.0
    c.select_task(PICK)
    assert c.select_scheme(Scheme.SHARED).task == PICK  # already shared with a task
    s = c.select_wheelchair_mode(whole_body=True)
    assert s.whole_body and s.platform_motion is PlatformMotion.TRANSLATION
    s = c.select_wheelchair_mode(platform_motion="rotation")
    assert s.whole_body and s.platform_motion is PlatformMotion.ROTATION
    assert c.select_wheelchair_mode(whole_body=False).task == PICK  # the task keeps running


def test_a_scripted_persons_choice_skips_only_the_tablets_guard() -> None:
    c = Coordinator(CoordinationState(device=Device.ARM))
    assert c.select_scheme("rotation", via_tablet=False).scheme is Scheme.ROTATION
    s = c.select_task(PICK, offered=[PICK], via_tablet=False)
    assert (s.task, s.device) == (PICK, Device.ARM)
    with pytest.raises(IllegalEvent, match="while task"):
        c.select_scheme("grasp", via_tablet=False)  # the other guards hold


def test_the_history_records_every_accepted_event_and_no_illegal_one() -> None:
    c = on_tablet()
    c.select_task(PICK)
    with pytest.raises(IllegalEvent):
        c.select_task(POUR)
    c.cancel()
    assert [type(e) for e, _ in c.history] == [HeadSwitch, SelectTask, Cancel]
    assert c.history[1] == (
        SelectTask(PICK, None),
        dataclasses.replace(c.history[0][1], scheme=Scheme.SHARED, task=PICK),
    )
    assert c.history[-1][1] == c.state


@pytest.mark.parametrize(
    ("state", "event", "reason"),
    [
        (CoordinationState(device=Device.TABLET, scheme=Scheme.SHARED, task=PICK),
         SelectTask(POUR), f"cannot start '{POUR}' while task '{PICK}' runs; finish or cancel"),
        (CoordinationState(device=Device.ARM), SelectTask(PICK),
         "selecting task 'pick(red_mug, table, edan_hand)' needs the tablet, but the user "
         "controls the arm; operate the head switch"),
        (CoordinationState(device=Device.TABLET), SelectTask(POUR, offered=[PICK]),
         f"task '{POUR}' is not on the task list; the list: {PICK}"),
        (CoordinationState(device=Device.TABLET), SelectTask(POUR, offered=[]),
         "is not on the task list; the list: (empty)"),
        (CoordinationState(device=Device.TABLET), SelectScheme(Scheme.SHARED),
         "shared control needs a task: select one from the task list"),
        (CoordinationState(device=Device.TABLET, scheme=Scheme.SHARED, task=PICK),
         SelectScheme(Scheme.GRASP),
         f"cannot select direct grasp control while task '{PICK}' runs"),
        (CoordinationState(device=Device.WHEELCHAIR), SelectScheme(Scheme.ROTATION),
         "selecting rotation control needs the tablet, but the user controls the wheelchair"),
        (CoordinationState(device=Device.TABLET), SelectScheme("telepathic"),  # type: ignore[arg-type]
         "unknown scheme 'telepathic'; valid: translation, rotation, grasp, shared"),
        (CoordinationState(device=Device.ARM), SelectSpeed(Speed.SLOW),
         "setting the speed to slow needs the tablet"),
        (CoordinationState(device=Device.TABLET), SelectSpeed("warp"),  # type: ignore[arg-type]
         "unknown speed 'warp'; valid: normal, slow, very slow"),
        (CoordinationState(), TaskFinished(), "a task finished, but no task is active"),
        (CoordinationState(), TaskFinished(PICK), f"task '{PICK}' finished, but no task is active"),
        (CoordinationState(scheme=Scheme.SHARED, task=PICK), TaskFinished(POUR),
         f"task '{POUR}' finished, but the active task is '{PICK}'"),
        (CoordinationState(), Cancel(), "nothing to cancel: no task is active"),
        (CoordinationState(scheme=Scheme.SHARED, task=PICK), TaskStartedByInference(POUR),
         f"cannot start '{POUR}' while task '{PICK}' runs"),
        (CoordinationState(), TaskStartedByInference(""),
         "task inference started a task: no task given"),
        (CoordinationState(device=Device.ARM), SelectWheelchairMode(whole_body=True),
         "setting the wheelchair mode needs the tablet"),
        (CoordinationState(device=Device.TABLET), SelectWheelchairMode(),
         "a wheelchair mode event must set whole_body or platform_motion"),
        (CoordinationState(device=Device.TABLET),
         SelectWheelchairMode(platform_motion="sideways"),  # type: ignore[arg-type]
         "unknown platform motion 'sideways'; valid: translation, rotation"),
        (CoordinationState(), "head_switch",  # not an event object
         "not a coordination event: 'head_switch'"),
    ],
)  # fmt: skip
def test_illegal_events_raise_with_the_reason(
    state: CoordinationState, event: object, reason: str
) -> None:
    c = Coordinator(state)
    with pytest.raises(IllegalEvent) as err:
        c.handle(event)  # type: ignore[arg-type]
    assert isinstance(err.value, SctError)
    assert reason in str(err.value)
    assert c.state == state and c.history == []  # never half-applied


def test_the_transition_table_covers_every_event_and_states_stay_consistent() -> None:
    events: list[CoordinationEvent] = [
        HeadSwitch(),
        SelectScheme(Scheme.ROTATION),
        SelectScheme(Scheme.SHARED),
        SelectSpeed(Speed.SLOW),
        SelectTask(PICK),
        TaskStartedByInference(POUR),
        TaskFinished(),
        Cancel(),
        SelectWheelchairMode(whole_body=True),
    ]
    assert {type(e) for e in events} == set(TRANSITIONS)
    # every reachable state, breadth first: each is consistent (task <=> shared)
    seen = {CoordinationState()}
    frontier = list(seen)
    while frontier:
        state = frontier.pop()
        for event in events:
            try:
                nxt = transition(state, event)
            except IllegalEvent:
                continue
            assert (nxt.task is None) == nxt.scheme.direct
            assert nxt.interpolator is (
                Interpolator.FRAME if nxt.scheme is Scheme.SHARED else Interpolator.VELOCITY
            )
            if nxt not in seen:
                seen.add(nxt)
                frontier.append(nxt)
    assert {s.device for s in seen} == set(Device) and len(seen) >= 16
    with pytest.raises(ValueError, match="inconsistent state"):
        CoordinationState(scheme=Scheme.SHARED)
