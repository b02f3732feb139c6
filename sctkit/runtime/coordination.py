"""The coordination state machine (§2.2): who the user controls, and how.

EDAN's software is coordinated by an event-based state machine. Its state
(:class:`CoordinationState`, frozen) combines

* the device the user's commands go to: ``arm``, ``tablet``, ``wheelchair`` or ``nothing``
  (the head switch cycles them in that order, as Fig. 5 A lists them);
* the control scheme (Fig. 5 B): direct control of the hand's ``translation`` or
  ``rotation``, or ``grasp`` (the user's command is the hand's joint velocity), each scaled by
  its ``k_trans``, ``k_rot``, ``k_grasp`` (§2.3.4); or ``shared`` control of the active task.
  With it the interpolator: ``velocity`` integration for direct control (§2.3.4), the
  ``frame`` interpolator for shared control (§2.3.5), at the speed the user chose
  (:class:`Speed`: the limits, or a fraction of them);
* the wheelchair's mode: whole-body control on or off, and whether driving it moves it by
  ``translation`` or by ``rotation`` only;
* the active task, if any.

Events come from the user (head switch, choices on the tablet) and from processes (task
inference starting a task, a template reaching its end). The transition table
:data:`TRANSITIONS` maps each event type to the one function that checks its guards and
returns the next state; an event whose guard fails raises :class:`IllegalEvent` with the
reason. Nothing is ignored silently: an event is either accepted (and recorded in
:attr:`Coordinator.history`) or raises.

A user's choice is made on the tablet (``via_tablet``, the default). A scripted person whose
tablet navigation is not simulated makes the same choice with ``via_tablet=False``: the same
guards but the device's.

=========================  =================================  ==============================
event                      legal when                         effect
=========================  =================================  ==============================
HeadSwitch                 always                             next device in the cycle
SelectScheme(direct one)   on the tablet, no task             that scheme, velocity
SelectScheme(shared)       on the tablet, a task runs         (shared already: no change)
SelectTask(t)              on the tablet, no task,            shared control of ``t``, frame
                           ``t`` is on the task list
TaskStartedByInference(t)  no task                            shared control of ``t``, frame
TaskFinished(t)            ``t`` (if given) is the task       no task, direct translation
Cancel                     a task runs                        no task, direct translation
SelectWheelchairMode       on the tablet                      whole body and/or motion set
SelectSpeed                on the tablet                      the interpolators' speed
=========================  =================================  ==============================
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Collection
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, TypeAlias

from sctkit.errors import SctError

__all__ = [
    "DEVICE_CYCLE",
    "DIRECT_SCHEMES",
    "SPEED_SCALE",
    "TRANSITIONS",
    "Cancel",
    "CoordinationEvent",
    "CoordinationState",
    "Coordinator",
    "Device",
    "HeadSwitch",
    "IllegalEvent",
    "Interpolator",
    "PlatformMotion",
    "Scheme",
    "SelectScheme",
    "SelectSpeed",
    "SelectTask",
    "SelectWheelchairMode",
    "Speed",
    "TaskFinished",
    "TaskStartedByInference",
    "transition",
]


class IllegalEvent(SctError):
    """An event the current state does not allow; the message says why."""


class Device(StrEnum):
    """Where the user's commands go (Fig. 5 A)."""

    ARM = "arm"
    TABLET = "tablet"
    WHEELCHAIR = "wheelchair"
    NOTHING = "nothing"
    """User commands have no effect."""


DEVICE_CYCLE: dict[Device, Device] = {
    Device.ARM: Device.TABLET,
    Device.TABLET: Device.WHEELCHAIR,
    Device.WHEELCHAIR: Device.NOTHING,
    Device.NOTHING: Device.ARM,
}
"""The head switch's cycle, in Fig. 5 A's order: arm, tablet, wheelchair, nothing, arm, ..."""


class Scheme(StrEnum):
    """The control scheme (Fig. 5 B); all but ``shared`` are direct control (§2.3.4)."""

    TRANSLATION = "translation"
    """Direct control: ``u`` is the hand's linear velocity over ``k_trans``."""
    ROTATION = "rotation"
    """Direct control: ``u`` is the hand's angular velocity over ``k_rot``."""
    GRASP = "grasp"
    """Direct control: ``u[0]`` is the hand's joint velocity over ``k_grasp`` (+ closes)."""
    SHARED = "shared"
    """Shared control: the active task's template maps ``u``."""

    @property
    def direct(self) -> bool:
        """Whether this is a direct control scheme."""
        return self is not Scheme.SHARED


DIRECT_SCHEMES = tuple(s for s in Scheme if s.direct)
"""The direct control schemes, in the order the tablet lists them."""


class Speed(StrEnum):
    """How fast the interpolators may move the hand: their limits, or a fraction of them."""

    NORMAL = "normal"
    SLOW = "slow"
    VERY_SLOW = "very slow"


SPEED_SCALE: dict[Speed, float] = {Speed.NORMAL: 1.0, Speed.SLOW: 0.5, Speed.VERY_SLOW: 0.25}
"""The factor on ``k_trans``/``k_rot``/``k_grasp`` and on the frame interpolator's velocity
limits; never above 1: the limits a template's state sets are the fastest it is safe."""


class Interpolator(StrEnum):
    """What turns the commands into the controller's desired pose (§2.3.4–2.3.5)."""

    VELOCITY = "velocity"
    """Velocity integration, for direct control."""
    FRAME = "frame"
    """The frame interpolator following ``X_sct``, for shared control."""


class PlatformMotion(StrEnum):
    """How commands drive the wheelchair: by translation only or by rotation only."""

    TRANSLATION = "translation"
    ROTATION = "rotation"


INTERPOLATOR: dict[Scheme, Interpolator] = {
    **{s: Interpolator.VELOCITY for s in DIRECT_SCHEMES},
    Scheme.SHARED: Interpolator.FRAME,
}
"""The interpolator of each control scheme."""


@dataclass(frozen=True)
class CoordinationState:
    """One high-level state of the robot (§2.2)."""

    device: Device = Device.NOTHING
    """The device the user controls."""
    scheme: Scheme = Scheme.TRANSLATION
    """The control scheme."""
    whole_body: bool = False
    """Whole-body control (the platform helps the arm, §2.3.2); [WB] on the tablet."""
    platform_motion: PlatformMotion = PlatformMotion.TRANSLATION
    """How commands drive the wheelchair when it is the device."""
    task: str | None = None
    """The active task (a grounded task id), None when none runs."""
    speed: Speed = Speed.NORMAL
    """The interpolators' speed."""

    def __post_init__(self) -> None:
        if (self.task is None) != self.scheme.direct:
            raise ValueError(
                f"inconsistent state: scheme {self.scheme} with task {self.task!r} "
                "(shared control runs exactly when a task is active)"
            )

    @property
    def interpolator(self) -> Interpolator:
        """``frame`` in shared control, ``velocity`` in direct control."""
        return INTERPOLATOR[self.scheme]

    @property
    def speed_scale(self) -> float:
        """:data:`SPEED_SCALE` of :attr:`speed`."""
        return SPEED_SCALE[self.speed]


# --- events -----------------------------------------------------------------------------


@dataclass(frozen=True)
class HeadSwitch:
    """The user operated the head switch: control the next device of the cycle."""


@dataclass(frozen=True)
class SelectScheme:
    """The user chose a control scheme on the tablet."""

    scheme: Scheme
    """The scheme chosen."""
    via_tablet: bool = True
    """Chosen on the tablet (False: by a scripted person whose navigation is not simulated)."""


@dataclass(frozen=True)
class SelectTask:
    """The user chose a task from the tablet's task list (not necessarily the likeliest)."""

    task: str
    """The task chosen."""
    offered: Collection[str] | None = None
    """The task list shown (None: not checked here, e.g. checked by task inference)."""
    via_tablet: bool = True
    """Chosen on the tablet (False: by a scripted person whose navigation is not simulated)."""


@dataclass(frozen=True)
class TaskStartedByInference:
    """Task inference started a task automatically (§2.5)."""

    task: str
    """The task started."""


@dataclass(frozen=True)
class TaskFinished:
    """The active template reached its end state (e.g. the object was released)."""

    task: str | None = None
    """The task that finished (None: whichever is active)."""


@dataclass(frozen=True)
class Cancel:
    """The user (or a supervisor) stopped the active task."""


@dataclass(frozen=True)
class SelectWheelchairMode:
    """The user set the wheelchair's mode on the tablet; a None field stays as it is."""

    whole_body: bool | None = None
    """Whole-body control on or off."""
    platform_motion: PlatformMotion | None = None
    """Drive by translation or by rotation only."""


@dataclass(frozen=True)
class SelectSpeed:
    """The user chose the interpolators' speed on the tablet."""

    speed: Speed
    """The speed chosen."""


CoordinationEvent: TypeAlias = (
    HeadSwitch
    | SelectScheme
    | SelectTask
    | TaskStartedByInference
    | TaskFinished
    | Cancel
    | SelectWheelchairMode
    | SelectSpeed
)
"""Every event the coordination state machine takes."""


# --- transitions ------------------------------------------------------------------------


def _require_tablet(s: CoordinationState, what: str, via_tablet: bool = True) -> None:
    if via_tablet and s.device is not Device.TABLET:
        raise IllegalEvent(
            f"{what} needs the tablet, but the user controls the {s.device}; "
            "operate the head switch until the tablet is active"
        )


def _require_no_task(s: CoordinationState, what: str) -> None:
    if s.task is not None:
        raise IllegalEvent(f"{what} while task '{s.task}' runs; finish or cancel it first")


def _head_switch(s: CoordinationState, e: HeadSwitch) -> CoordinationState:
    return dataclasses.replace(s, device=DEVICE_CYCLE[s.device])


def _select_scheme(s: CoordinationState, e: SelectScheme) -> CoordinationState:
    scheme = _enum(Scheme, e.scheme, "scheme")
    _require_tablet(s, f"selecting {scheme} control", e.via_tablet)
    if scheme.direct:
        _require_no_task(s, f"cannot select direct {scheme} control")
        return dataclasses.replace(s, scheme=scheme)
    if s.task is None:
        raise IllegalEvent(
            "shared control needs a task: select one from the task list (SelectTask)"
        )
    return s


def _start(s: CoordinationState, task: str, what: str) -> CoordinationState:
    if not task:
        raise IllegalEvent(f"{what}: no task given")
    _require_no_task(s, f"cannot start '{task}'")
    return dataclasses.replace(s, scheme=Scheme.SHARED, task=task)


def _select_task(s: CoordinationState, e: SelectTask) -> CoordinationState:
    _require_tablet(s, f"selecting task '{e.task}'", e.via_tablet)
    if e.offered is not None and e.task not in e.offered:
        shown = ", ".join(sorted(e.offered)) or "(empty)"
        raise IllegalEvent(f"task '{e.task}' is not on the task list; the list: {shown}")
    return _start(s, e.task, "selecting a task")


def _started_by_inference(s: CoordinationState, e: TaskStartedByInference) -> CoordinationState:
    return _start(s, e.task, "task inference started a task")


def _finished(s: CoordinationState, e: TaskFinished) -> CoordinationState:
    if s.task is None:
        raise IllegalEvent(
            f"task '{e.task}' finished, but no task is active"
            if e.task
            else "a task finished, but no task is active"
        )
    if e.task is not None and e.task != s.task:
        raise IllegalEvent(f"task '{e.task}' finished, but the active task is '{s.task}'")
    return dataclasses.replace(s, scheme=Scheme.TRANSLATION, task=None)


def _cancel(s: CoordinationState, e: Cancel) -> CoordinationState:
    if s.task is None:
        raise IllegalEvent("nothing to cancel: no task is active")
    return dataclasses.replace(s, scheme=Scheme.TRANSLATION, task=None)


def _wheelchair_mode(s: CoordinationState, e: SelectWheelchairMode) -> CoordinationState:
    _require_tablet(s, "setting the wheelchair mode")
    if e.whole_body is None and e.platform_motion is None:
        raise IllegalEvent("a wheelchair mode event must set whole_body or platform_motion")
    return dataclasses.replace(
        s,
        whole_body=s.whole_body if e.whole_body is None else bool(e.whole_body),
        platform_motion=s.platform_motion
        if e.platform_motion is None
        else _enum(PlatformMotion, e.platform_motion, "platform motion"),
    )


def _speed(s: CoordinationState, e: SelectSpeed) -> CoordinationState:
    speed = _enum(Speed, e.speed, "speed")
    _require_tablet(s, f"setting the speed to {speed}")
    return dataclasses.replace(s, speed=speed)


def _enum(kind: type[Any], value: Any, what: str) -> Any:
    try:
        return kind(value)
    except ValueError:
        valid = ", ".join(m.value for m in kind)
        raise IllegalEvent(f"unknown {what} {value!r}; valid: {valid}") from None


TRANSITIONS: dict[type[Any], Callable[[CoordinationState, Any], CoordinationState]] = {
    HeadSwitch: _head_switch,
    SelectScheme: _select_scheme,
    SelectTask: _select_task,
    TaskStartedByInference: _started_by_inference,
    TaskFinished: _finished,
    Cancel: _cancel,
    SelectWheelchairMode: _wheelchair_mode,
    SelectSpeed: _speed,
}
"""Event type -> the function that checks the guards and returns the next state."""


def transition(state: CoordinationState, event: CoordinationEvent) -> CoordinationState:
    """The state after ``event``.

    Raises:
        IllegalEvent: If ``state`` does not allow ``event``; the message says why.
    """
    handler = TRANSITIONS.get(type(event))
    if handler is None:
        valid = ", ".join(t.__name__ for t in TRANSITIONS)
        raise IllegalEvent(f"not a coordination event: {event!r}; events: {valid}")
    return handler(state, event)


class Coordinator:
    """Holds the current :class:`CoordinationState` and the history of accepted events."""

    def __init__(self, initial: CoordinationState | None = None) -> None:
        self.state = initial or CoordinationState()
        """The current state."""
        self.history: list[tuple[CoordinationEvent, CoordinationState]] = []
        """Every accepted event with the state it led to, oldest first."""
        self._lock = threading.Lock()  # the tablet's server thread and the simulation's

    def handle(self, event: CoordinationEvent) -> CoordinationState:
        """Take ``event``; returns the new state.

        Raises:
            IllegalEvent: If the current state does not allow it (the state is unchanged).
        """
        with self._lock:
            self.state = transition(self.state, event)
            self.history.append((event, self.state))
            return self.state

    # Shorthands, one per event.

    def head_switch(self) -> CoordinationState:
        """:class:`HeadSwitch`."""
        return self.handle(HeadSwitch())

    def select_scheme(self, scheme: Scheme | str, *, via_tablet: bool = True) -> CoordinationState:
        """:class:`SelectScheme`."""
        return self.handle(SelectScheme(_enum(Scheme, scheme, "scheme"), via_tablet))

    def select_task(
        self, task: str, offered: Collection[str] | None = None, *, via_tablet: bool = True
    ) -> CoordinationState:
        """:class:`SelectTask`."""
        return self.handle(SelectTask(task, offered, via_tablet))

    def select_speed(self, speed: Speed | str) -> CoordinationState:
        """:class:`SelectSpeed`."""
        return self.handle(SelectSpeed(_enum(Speed, speed, "speed")))

    def task_started_by_inference(self, task: str) -> CoordinationState:
        """:class:`TaskStartedByInference`."""
        return self.handle(TaskStartedByInference(task))

    def task_finished(self, task: str | None = None) -> CoordinationState:
        """:class:`TaskFinished`."""
        return self.handle(TaskFinished(task))

    def cancel(self) -> CoordinationState:
        """:class:`Cancel`."""
        return self.handle(Cancel())

    def select_wheelchair_mode(
        self,
        *,
        whole_body: bool | None = None,
        platform_motion: PlatformMotion | str | None = None,
    ) -> CoordinationState:
        """:class:`SelectWheelchairMode`."""
        motion = (
            None
            if platform_motion is None
            else _enum(PlatformMotion, platform_motion, "platform motion")
        )
        return self.handle(SelectWheelchairMode(whole_body, motion))
