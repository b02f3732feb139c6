"""The coordination state machine (§2.2): who the user controls, and how.

EDAN's software is coordinated by an event-based state machine. Its state
(:class:`CoordinationState`, frozen) combines

* the device the user's commands go to: ``tablet``, ``arm``, ``wheelchair`` or ``nothing``
  (the head switch cycles them in that order, Fig. 5 A);
* the control scheme, ``direct`` or ``shared`` (Fig. 5 B), and with it the interpolator:
  ``velocity`` integration for direct control (§2.3.4), the ``frame`` interpolator for
  shared control (§2.3.5);
* the wheelchair's mode: whole-body control on or off, and whether driving it moves it by
  ``translation`` or by ``rotation`` only;
* the active task, if any.

Events come from the user (head switch, choices on the tablet) and from processes (task
inference starting a task, a template reaching its end). The transition table
:data:`TRANSITIONS` maps each event type to the one function that checks its guards and
returns the next state; an event whose guard fails raises :class:`IllegalEvent` with the
reason. Nothing is ignored silently: an event is either accepted (and recorded in
:attr:`Coordinator.history`) or raises.

=========================  =================================  ==============================
event                      legal when                         effect
=========================  =================================  ==============================
HeadSwitch                 always                             next device in the cycle
SelectScheme(direct)       device is the tablet, no task      direct control, velocity
SelectScheme(shared)       device is the tablet, a task runs  (shared already: no change)
SelectTask(t)              device is the tablet, no task,     shared control of ``t``, frame
                           ``t`` is on the task list
TaskStartedByInference(t)  no task                            shared control of ``t``, frame
TaskFinished(t)            ``t`` (if given) is the task       no task, direct control
Cancel                     a task runs                        no task, direct control
SelectWheelchairMode       device is the tablet               whole body and/or motion set
=========================  =================================  ==============================
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Collection
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, TypeAlias

from sctkit.errors import SctError

__all__ = [
    "DEVICE_CYCLE",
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
    "SelectTask",
    "SelectWheelchairMode",
    "TaskFinished",
    "TaskStartedByInference",
    "transition",
]


class IllegalEvent(SctError):
    """An event the current state does not allow; the message says why."""


class Device(StrEnum):
    """Where the user's commands go (Fig. 5 A)."""

    TABLET = "tablet"
    ARM = "arm"
    WHEELCHAIR = "wheelchair"
    NOTHING = "nothing"
    """User commands have no effect."""


DEVICE_CYCLE: dict[Device, Device] = {
    Device.TABLET: Device.ARM,
    Device.ARM: Device.WHEELCHAIR,
    Device.WHEELCHAIR: Device.NOTHING,
    Device.NOTHING: Device.TABLET,
}
"""The head switch's cycle: tablet, arm, wheelchair, nothing, tablet, ..."""


class Scheme(StrEnum):
    """The control scheme (Fig. 5 B)."""

    DIRECT = "direct"
    SHARED = "shared"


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
    Scheme.DIRECT: Interpolator.VELOCITY,
    Scheme.SHARED: Interpolator.FRAME,
}
"""The interpolator of each control scheme."""


@dataclass(frozen=True)
class CoordinationState:
    """One high-level state of the robot (§2.2)."""

    device: Device = Device.NOTHING
    """The device the user controls."""
    scheme: Scheme = Scheme.DIRECT
    """The control scheme."""
    whole_body: bool = False
    """Whole-body control (the platform helps the arm, §2.3.2); [WB] on the tablet."""
    platform_motion: PlatformMotion = PlatformMotion.TRANSLATION
    """How commands drive the wheelchair when it is the device."""
    task: str | None = None
    """The active task (a grounded task id), None when none runs."""

    def __post_init__(self) -> None:
        if (self.task is None) != (self.scheme is Scheme.DIRECT):
            raise ValueError(
                f"inconsistent state: scheme {self.scheme} with task {self.task!r} "
                "(shared control runs exactly when a task is active)"
            )

    @property
    def interpolator(self) -> Interpolator:
        """``frame`` in shared control, ``velocity`` in direct control."""
        return INTERPOLATOR[self.scheme]


# --- events -----------------------------------------------------------------------------


@dataclass(frozen=True)
class HeadSwitch:
    """The user operated the head switch: control the next device of the cycle."""


@dataclass(frozen=True)
class SelectScheme:
    """The user chose a control scheme on the tablet."""

    scheme: Scheme
    """The scheme chosen."""


@dataclass(frozen=True)
class SelectTask:
    """The user chose a task from the tablet's task list (not necessarily the likeliest)."""

    task: str
    """The task chosen."""
    offered: Collection[str] | None = None
    """The task list shown (None: not checked here, e.g. checked by task inference)."""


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


CoordinationEvent: TypeAlias = (
    HeadSwitch
    | SelectScheme
    | SelectTask
    | TaskStartedByInference
    | TaskFinished
    | Cancel
    | SelectWheelchairMode
)
"""Every event the coordination state machine takes."""


# --- transitions ------------------------------------------------------------------------


def _require_tablet(s: CoordinationState, what: str) -> None:
    if s.device is not Device.TABLET:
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
    _require_tablet(s, f"selecting {scheme} control")
    if scheme is Scheme.DIRECT:
        _require_no_task(s, "cannot select direct control")
        return s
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
    _require_tablet(s, f"selecting task '{e.task}'")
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
    return dataclasses.replace(s, scheme=Scheme.DIRECT, task=None)


def _cancel(s: CoordinationState, e: Cancel) -> CoordinationState:
    if s.task is None:
        raise IllegalEvent("nothing to cancel: no task is active")
    return dataclasses.replace(s, scheme=Scheme.DIRECT, task=None)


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

    def handle(self, event: CoordinationEvent) -> CoordinationState:
        """Take ``event``; returns the new state.

        Raises:
            IllegalEvent: If the current state does not allow it (the state is unchanged).
        """
        self.state = transition(self.state, event)
        self.history.append((event, self.state))
        return self.state

    # Shorthands, one per event.

    def head_switch(self) -> CoordinationState:
        """:class:`HeadSwitch`."""
        return self.handle(HeadSwitch())

    def select_scheme(self, scheme: Scheme | str) -> CoordinationState:
        """:class:`SelectScheme`."""
        return self.handle(SelectScheme(_enum(Scheme, scheme, "scheme")))

    def select_task(self, task: str, offered: Collection[str] | None = None) -> CoordinationState:
        """:class:`SelectTask`."""
        return self.handle(SelectTask(task, offered))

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
