"""The tablet view of §2.1.2 (Fig. 5), served beside a simulation (``sct run --gui``).

:class:`TabletModel` is the view's content, updated from the simulation's observer hook
(:attr:`sctkit.run.simulation.Simulation.observers`, one call per 30 Hz SCT step with a
:class:`~sctkit.run.simulation.Status`), and testable without a browser. What it shows of the
device, the scheme, the speed, the wheelchair's mode and the running task is the simulation's
:class:`~sctkit.runtime.coordination.Coordinator`'s, and every choice made on it is an event
to that coordinator: accepted, it takes effect in the simulation; refused, the page shows why
and nothing changes. Its panels:

- **A** the device the user controls, cycled by the head switch (:func:`head_switch`): robot
  control, the tablet, wheelchair control or nothing; with the whole-body state [WB];
- **B** the control scheme and what the input does under it (direct translation, rotation,
  grasp, or the running state's input mappings), the interpolator and its speed;
- **C** the decoded command ``u`` per DoF against the activity threshold, and the trigger;
- **D** tabs of selectable rows: *Control* (the schemes, the interpolation speed, the
  wheelchair's mode), *Tasks* (the task list of task inference, most likely first, each
  selectable even when not the most likely; while a task runs, a row that aborts it) and
  *Expert* (distances, residuals, and why each other task is not offered);
- **E** the world model: the objects coloured by state (held, target of the current task,
  true unary facts), the current task's target highlighted;
- **F** the active task and its current state, the last choice's outcome, and at the end the
  run's summary.

It is operated with the 2-DoF + trigger input as the spec describes (:meth:`TabletModel.
navigate`), while the head switch has made the tablet the controlled device (the arm then
rests and the simulation's ``u`` and trigger reach the tablet in each Status): y moves the
highlight through the tab's rows, x switches the tab, the trigger selects the highlighted row.
The rule, per axis of the larger deflection ``d = max(|x|, |y|)``, is that of a joystick
flicked by a person:

- a deflection ``d >= DEFLECTION`` from rest moves the highlight one row (``y < 0``: down) or
  the tab one step (``x > 0``: right), whichever of ``|x|``, ``|y|`` is larger;
- it counts again only after a release, ``d < RELEASE`` (hysteresis: a tremor around the
  threshold does not step twice), or, held, after :data:`REPEAT_DELAY` and then every
  :data:`REPEAT_PERIOD` seconds (auto-repeat);
- the trigger selects on its rising edge (held, it selects once); entering the tablet, a
  deflection or press held over the switch counts only after its release.

The page's buttons (:meth:`TabletModel.press`) are discrete presses, one step each, apart from
the joystick's hysteresis. While a person uses them the page has the tablet's input: the
simulated user's joystick does not navigate it (it would step the highlight under the person's
hand). The joystick has it back once the page has been idle for :data:`PAGE_IDLE` seconds (of
the simulation's clock, which the server paces to real time), as a person who turned away from
the page would expect; a deflection or trigger held over the hand-back counts only after its
release, as on entering the tablet. Panel A says which input the tablet follows.
:class:`~sctkit.gui.person.TabletUser` is a simulated person who navigates with the joystick.

:class:`TabletServer` serves the model with viser (bound to 127.0.0.1 by default) and paces
the simulation to real time, so that a person can follow it. Its 3D view shows the robot and
the world as MuJoCo has them, at 15 Hz: each body that can move is a frame nested as the
kinematic tree, and only a frame that moved in its parent's is sent (a driving chair is one,
a moving arm about eight: 0.3 and 1 ms a view, against 8 ms when every geom was sent).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sctkit.runtime.coordination import (
    DIRECT_SCHEMES,
    Cancel,
    CoordinationEvent,
    CoordinationState,
    Device,
    IllegalEvent,
    PlatformMotion,
    Scheme,
    SelectScheme,
    SelectSpeed,
    SelectTask,
    SelectWheelchairMode,
    Speed,
)

__all__ = [
    "ACTIVITY_THRESHOLD",
    "DEVICES",
    "PAGE_IDLE",
    "TABS",
    "Row",
    "TabletModel",
    "TabletServer",
    "TaskRow",
    "head_switch",
]

ACTIVITY_THRESHOLD = 0.1
"""|u| above which a DoF counts as active (panel C's indicator)."""
DEFLECTION = 0.5
"""A 2-DoF deflection beyond this moves the highlight once (until the input returns)."""
RELEASE = 0.3
"""...and returns to rest below this (hysteresis)."""
REPEAT_DELAY = 0.8
"""A deflection held this long (s) steps again (auto-repeat)..."""
REPEAT_PERIOD = 0.4
"""...and then once every this many seconds."""
PAGE_IDLE = 3.0
"""Seconds without a press of the page's buttons after which the joystick navigates again."""
DEVICES = (Device.ARM, Device.TABLET, Device.WHEELCHAIR, Device.NOTHING)
"""The devices in the head switch's order (Fig. 5 A)."""
DEVICE_NAMES = {
    Device.ARM: "robot control",
    Device.TABLET: "tablet",
    Device.WHEELCHAIR: "wheelchair control",
    Device.NOTHING: "nothing",
}
"""How panel A names them (Fig. 5 A; with ``nothing`` the user's commands have no effect)."""
TABS = ("Control", "Tasks", "Expert")
"""The tabs of panel D, in the order x moves through them."""
SCHEME_TEXT = {
    Scheme.TRANSLATION: "direct translation: u moves the hand along the chair's x, y, z",
    Scheme.ROTATION: "direct rotation: u turns the hand about the chair's x, y, z",
    Scheme.GRASP: "direct grasp: u[0] closes (+) or opens (−) the hand",
    Scheme.SHARED: "shared control: the task's input mappings",
}
"""What the input does under each scheme (panel B, tab D · Control)."""
SPEED_TEXT = {
    Speed.NORMAL: "normal (the limits)",
    Speed.SLOW: "slow (half)",
    Speed.VERY_SLOW: "very slow (a quarter)",
}
"""The interpolation speeds as the tablet names them."""
MOTION_TEXT = {
    PlatformMotion.TRANSLATION: "drive forward and back (u[0])",
    PlatformMotion.ROTATION: "turn on the spot (u[1])",
}
"""The wheelchair's motions as the tablet names them."""


def head_switch(sim: Any) -> Device:
    """One press of the head switch: the coordinator's next device; returns it."""
    return Device(sim.coordinator.head_switch().device)


@dataclass(frozen=True)
class TaskRow:
    """One task of the task list."""

    id: str
    distance: float
    residual: float | None
    autostart: bool


@dataclass(frozen=True)
class Row:
    """One selectable row of a tab: its text and the coordination event it sends (None: an
    information row)."""

    text: str
    event: CoordinationEvent | None = None


def _state_of(sim: Any) -> CoordinationState:
    coordinator = getattr(sim, "coordinator", None)
    return coordinator.state if coordinator is not None else CoordinationState(device=Device.ARM)


@dataclass
class TabletModel:
    """What the tablet shows, and its 2-DoF + trigger navigation."""

    time: float = 0.0
    phase: str = "idle"
    coordination: CoordinationState = field(default_factory=lambda: CoordinationState(Device.ARM))
    """The coordinator's state, as of the last update."""
    platform_on: bool = False
    """Whether the platform follows the hand now (a state's or the user's whole-body mode)."""
    template: str = ""
    bindings: dict[str, str] = field(default_factory=dict)
    state: str = ""
    u: tuple[float, ...] = ()
    trigger: bool = False
    tasks: list[TaskRow] = field(default_factory=list)
    """The offered tasks, most likely first."""
    not_offered: list[tuple[str, str]] = field(default_factory=list)
    """``(task, why not)`` of the tasks not on the list."""
    objects: list[tuple[str, str, tuple[float, float, float] | None]] = field(default_factory=list)
    """``(instance, state, world position)`` of each object of the world model."""
    target: str = ""
    """The instance the current task is bound to as ``object``."""
    mappings: list[str] = field(default_factory=list)
    """The current state's input mappings, as text."""
    tab: int = 1
    """The tab of panel D (0 control, 1 tasks, 2 expert)."""
    highlights: list[int] = field(default_factory=lambda: [0, 0, 0])
    """The highlighted row of each tab."""
    selected: str | None = None
    """The last task started from the task list."""
    message: str = ""
    """The outcome of the last choice: what it did, or why it was refused."""
    summary: str = ""
    """The run's summary, once it has ended."""
    page_pressed: float | None = None
    """When (:attr:`time`) a page button was last pressed; None: never."""
    coordinator: Any = None
    """Where the choices go (the simulation's :class:`~sctkit.runtime.coordination.Coordinator`)."""
    _page_had: bool = False
    _neutral: bool = True
    _trigger_down: bool = False
    _held_since: float | None = None
    _last_step: float = 0.0
    _inference: Any = None

    # --- from the simulation -----------------------------------------------------------

    def __call__(self, sim: Any, status: Any) -> None:
        """An observer of the simulation (:meth:`update`)."""
        self.update(sim, status)

    def update(self, sim: Any, status: Any) -> None:
        """Take one :class:`~sctkit.run.simulation.Status` of the simulation."""
        self.coordinator = getattr(sim, "coordinator", None)
        before = self.coordination.device
        self.coordination = _state_of(sim)
        self.time = float(status.time)
        self.phase, self.state = str(status.phase), str(status.state)
        self.template, self.bindings = str(status.template), dict(status.bindings)
        self.u = tuple(float(v) for v in np.asarray(status.u, dtype=float).ravel())
        self.trigger = bool(status.trigger)
        self.platform_on = bool(getattr(getattr(sim, "platform", None), "enabled", False))
        self.target = self.bindings.get("object", "")
        result = status.inference
        if result is not None and result is not self._inference:
            self._inference = result
            self._tasks(result)
        if self.phase == "task":
            self._mappings(sim)
        if self.coordination.device is Device.TABLET:
            if before is not Device.TABLET:
                self.enter()
            if self.page_holds:
                self._page_had = True
            else:
                if self._page_had:  # the joystick's again: what it holds counts after release
                    self._page_had = False
                    self._hold_over()
                self.navigate(self.u, self.trigger, self.time)

    def _tasks(self, result: Any) -> None:
        auto = result.autostart.id if result.autostart is not None else None
        rows = []
        for task in result.likely:
            st = result.status(task.id)
            res = st.residual
            rows.append(
                TaskRow(
                    task.id,
                    float(st.distance),
                    None if res is None or not np.isfinite(res) else float(res),
                    task.id == auto,
                )
            )
        self.tasks = rows
        self.not_offered = [
            (s.task.id, "; ".join(s.why_not)) for s in result.statuses if not s.applicable
        ]
        self._clamp()

    def _mappings(self, sim: Any) -> None:
        try:
            obj = sim.world.object(self.bindings["object"]).object
            spec = sim.lib.fsm(self.template, obj)["states"][self.state]
        except Exception:
            self.mappings = []
            return
        self.mappings = [_mapping_text(m) for m in spec.get("input_mappings") or ()]

    def world_model(self, sim: Any) -> None:
        """Panel E: every object of the world state with its state and position."""
        world = sim.world
        out = []
        for name, obj in sorted(world.objects.items()):
            facts = [f[0] for f in world.facts_about(name) if len(f) == 2]
            state = "held" if obj.held_by else (", ".join(sorted(facts)) or "—")
            p = obj.pose
            pos = None if p is None else (float(p[0, 3]), float(p[1, 3]), float(p[2, 3]))
            out.append((str(name), state, pos))
        self.objects = out

    # --- the rows of each tab ------------------------------------------------------------

    def rows(self, tab: int | None = None) -> list[Row]:
        """The rows of tab ``tab`` (default: the current one)."""
        tab = self.tab if tab is None else tab
        c = self.coordination
        if tab == 0:
            out = [
                Row(("▸ " if c.scheme is s else "") + SCHEME_TEXT[s], SelectScheme(s))
                for s in (*DIRECT_SCHEMES, Scheme.SHARED)
            ]
            out += [
                Row(("▸ " if c.speed is v else "") + f"interpolation speed: {SPEED_TEXT[v]}",
                    SelectSpeed(v))
                for v in Speed
            ]  # fmt: skip
            wb = "on" if c.whole_body else "off"
            out.append(
                Row(
                    f"wheelchair: whole-body control [WB] is {wb}, turn it "
                    + ("off" if c.whole_body else "on"),
                    SelectWheelchairMode(whole_body=not c.whole_body),
                )
            )
            out += [
                Row(("▸ " if c.platform_motion is m else "") + f"wheelchair: {MOTION_TEXT[m]}",
                    SelectWheelchairMode(platform_motion=m))
                for m in PlatformMotion
            ]  # fmt: skip
            return out
        if tab == 1:
            out = []
            if c.task is not None:
                out.append(Row(f"■ abort the running task {c.task}", Cancel()))
            offered = [r.id for r in self.tasks]
            for r in self.tasks:
                auto = " (autostart)" if r.autostart else ""
                run = " ● running" if r.id == c.task else ""
                out.append(
                    Row(f"{r.id} — {r.distance:.2f} m{auto}{run}", SelectTask(r.id, offered))
                )
            return out or [Row("(no task offered)")]
        out = [
            Row(
                f"{r.id}: distance {r.distance:.3f} m, constraint residual "
                + ("—" if r.residual is None else f"{r.residual:.3f}")
            )
            for r in self.tasks
        ]
        out += [Row(f"not offered {t}: {why or 'its precondition fails'}") for t, why in
                self.not_offered]  # fmt: skip
        return out or [Row("(no task inference yet)")]

    @property
    def highlight(self) -> int:
        """The highlighted row of the current tab."""
        return self.highlights[self.tab]

    def _clamp(self) -> None:
        for tab in range(len(TABS)):
            n = len(self.rows(tab))
            self.highlights[tab] = min(self.highlights[tab], max(n - 1, 0))

    # --- the 2-DoF + trigger input --------------------------------------------------------

    def enter(self) -> None:
        """The head switch made the tablet the device: the task list's highlight starts at
        its top, and what is held over the switch counts only after its release."""
        self.highlights[1] = 0
        self._hold_over()

    def _hold_over(self) -> None:
        """A deflection or press the joystick holds now counts only after its release."""
        self._neutral, self._trigger_down, self._held_since = False, True, None

    @property
    def page_holds(self) -> bool:
        """Whether the page's buttons have the tablet's input (pressed within
        :data:`PAGE_IDLE`); else the joystick has it."""
        return self.page_pressed is not None and self.time - self.page_pressed < PAGE_IDLE

    def page_press(self) -> None:
        """A page button was pressed: the page has the tablet's input for :data:`PAGE_IDLE`."""
        self.page_pressed = self.time

    def navigate(
        self, u: Sequence[float], trigger: bool, time: float | None = None
    ) -> CoordinationEvent | None:
        """One joystick sample (the rule of the module docstring): a deflection of y moves the
        highlight (down for negative y), of x the tab; the trigger's press selects the
        highlighted row. ``time`` (s) enables the auto-repeat of a held deflection. Returns
        the event this sample's selection sent and the coordinator accepted, if any."""
        x, y = (float(u[0]) if len(u) > 0 else 0.0), (float(u[1]) if len(u) > 1 else 0.0)
        d = max(abs(x), abs(y))
        if d < RELEASE:
            self._neutral, self._held_since = True, None
        elif d >= DEFLECTION:
            if self._neutral:
                self._neutral = False
                self._held_since = self._last_step = time if time is not None else 0.0
                self._step(x, y)
            elif (
                time is not None
                and self._held_since is not None
                and time - self._held_since >= REPEAT_DELAY - 1e-9
                and time - self._last_step >= REPEAT_PERIOD - 1e-9
            ):
                self._last_step = time
                self._step(x, y)
        chosen = None
        if trigger and not self._trigger_down:
            chosen = self.activate()
        self._trigger_down = trigger
        return chosen

    def press(self, key: str) -> CoordinationEvent | None:
        """One press of a page button (``up``, ``down``, ``left``, ``right``, ``trigger``):
        one step or one selection, whatever the joystick holds. Refused, with a message, while
        the tablet is not the device."""
        self.page_press()
        device = self.coordination.device
        if self.coordinator is not None:
            device = self.coordinator.state.device
        if device is not Device.TABLET:
            self.message = (
                f"✖ refused: the input goes to {DEVICE_NAMES[device]}, not to the tablet; "
                "press the head switch until the tablet is active"
            )
            return None
        steps = {"up": (0.0, 1.0), "down": (0.0, -1.0), "left": (-1.0, 0.0), "right": (1.0, 0.0)}
        if key in steps:
            self._step(*steps[key])
            return None
        if key == "trigger":
            return self.activate()
        raise ValueError(f"unknown key {key!r}; keys: {', '.join([*steps, 'trigger'])}")

    def activate(self) -> CoordinationEvent | None:
        """The trigger on the highlighted row: its event to the coordinator. Returns the
        event when accepted; refused, :attr:`message` says why and nothing changes."""
        rows = self.rows()
        row = rows[min(self.highlight, len(rows) - 1)]
        if row.event is None:
            self.message = f"✖ nothing to select here ({TABS[self.tab]} shows information)"
            return None
        if self.coordinator is None:  # a model without a simulation: the choice is recorded
            accepted = True
        else:
            try:
                self.coordination = self.coordinator.handle(row.event)
                accepted = True
            except IllegalEvent as exc:
                self.message = f"✖ refused: {exc}"
                return None
        if isinstance(row.event, SelectTask):
            self.selected = row.event.task
            self.message = f"✔ started {row.event.task}"
        elif isinstance(row.event, Cancel):
            self.message = "✔ the task is aborted"
        else:
            self.message = f"✔ {row.text.removeprefix('▸ ')}"
        self._clamp()
        return row.event if accepted else None

    def _step(self, x: float, y: float) -> None:
        if abs(y) >= abs(x):
            n = len(self.rows())
            if n:
                self.highlights[self.tab] = (self.highlight + (1 if y < 0 else -1)) % n
        else:
            self.tab = (self.tab + (1 if x > 0 else -1)) % len(TABS)
            self._clamp()

    # --- as text (the panels' contents) ------------------------------------------------------

    def panel_a(self) -> str:
        c = self.coordination
        devices = " | ".join(
            f"**[{DEVICE_NAMES[d]}]**" if d is c.device else DEVICE_NAMES[d] for d in DEVICES
        )
        if c.device is Device.ARM:
            what = (
                f"the arm under shared control of {c.task}"
                if c.task
                else f"the arm, {SCHEME_TEXT[c.scheme]}"
            )
        elif c.device is Device.TABLET:
            what = "this tablet: y moves the highlight, x the tab, the trigger selects"
            if self.page_holds:
                what += (
                    f" (following the page's buttons; the joystick again after {PAGE_IDLE:g} s"
                    " without a press)"
                )
        elif c.device is Device.WHEELCHAIR:
            what = f"the wheelchair: {MOTION_TEXT[c.platform_motion]}"
        else:
            what = "nothing: the user's commands have no effect"
        wb = "**[WB]** on: the wheelchair follows the hand" if c.whole_body else "off"
        if self.platform_on and not c.whole_body:
            wb += " (the task's state has the wheelchair follow the hand)"
        return (
            f"**A · Device:** {devices}  \n{what}  \nwhole-body control: {wb}  \n"
            f"t = {self.time:.1f} s"
        )

    def panel_b(self) -> str:
        c = self.coordination
        kind = (
            "frame interpolator (§2.3.5)" if c.scheme is Scheme.SHARED
            else "velocity integration (§2.3.4)"
        )  # fmt: skip
        lines = [
            f"**B · Control scheme:** {SCHEME_TEXT[c.scheme]}  ",
            f"interpolation: {kind}, speed {SPEED_TEXT[c.speed]}",
        ]
        if c.scheme is Scheme.SHARED and self.mappings:
            lines += ["", *[f"- {m}" for m in self.mappings]]
        return "\n".join(lines)

    def panel_c(self) -> str:
        rows = []
        for i, v in enumerate(self.u):
            active = "●" if abs(v) > ACTIVITY_THRESHOLD else "○"
            bar = "█" * round(abs(v) * 10)
            rows.append(f"`u[{i}] {v:+.2f}` {active} {bar}")
        trig = "pressed" if self.trigger else "released"
        return (
            f"**C · Command** (● above the activity threshold {ACTIVITY_THRESHOLD:g})  \n"
            + "  \n".join(rows)
            + f"  \ntrigger: {trig}"
        )

    def panel_d(self) -> str:
        tabs = " | ".join(f"**[{t}]**" if i == self.tab else t for i, t in enumerate(TABS))
        lines = [f"**D** {tabs}  ", "▶ highlighted, ▸ in effect", ""]  # then a Markdown list
        for i, row in enumerate(self.rows()):
            mark = "▶" if i == self.highlight and row.event is not None else "·"
            lines.append(f"- {mark} {row.text}")
        return "\n".join(lines)

    def panel_e(self) -> str:
        lines = ["**E · World model**"]
        for name, state, _ in self.objects:
            mark = " ◀ target" if name == self.target and self.phase != "idle" else ""
            lines.append(f"- {name}: {state}{mark}")
        return "\n".join(lines)

    def panel_f(self) -> str:
        if self.phase == "task":
            head = f"**F · Active task:** {self.template}({self.target}) — state **{self.state}**"
        elif self.phase == "reach":
            head = f"**F · Active task:** none — reaching towards {self.template}({self.target})"
        elif self.phase == "drive":
            head = f"**F · Active task:** none — driving to {self.template}({self.target})"
        else:
            head = "**F · Active task:** none"
        out = [head]
        if self.message:
            out.append(f"  \n{self.message}")
        if self.summary:
            out.append(f"  \n**The run has ended:** {self.summary}")
        return "".join(out)


def _color(state: str, target: bool) -> tuple[int, int, int]:
    """Fig. 5 E: green marks the current task's target; other colours the object's state."""
    if target:
        return (40, 200, 60)
    if state == "held":
        return (240, 140, 30)
    if state not in ("—", ""):
        return (70, 130, 230)
    return (150, 150, 150)


def _frame_text(ref: Any) -> str:
    """A compiled frame reference as the template wrote it (``base``, ``object.grasp_side``)."""
    if isinstance(ref, str):  # a mapping's frame: the chair's (base) or the EE's own (local)
        return {"base": "the chair's frame", "local": "the hand's frame"}.get(ref, ref)
    if not isinstance(ref, dict):
        return "the EE"
    if "robot" in ref:
        return str(ref["robot"])
    if ref.get("dynamic"):
        return f"{_frame_text(ref.get('frame'))} pointing at {_frame_text(ref.get('point_at'))}"
    binding, frame = ref.get("object", "?"), ref.get("frame")
    return f"{binding}.{frame}" if frame else str(binding)


def _mapping_text(m: Any) -> str:
    """One input mapping for panel B: its type, frame and gains, in units (no dicts)."""
    gain = m.get("gain") if isinstance(m.get("gain"), dict) else {}
    speeds = []
    if gain.get("translation") is not None:
        speeds.append(f"{100 * float(gain['translation']):.0f} cm/s")
    if gain.get("rotation") is not None:
        speeds.append(f"{math.degrees(float(gain['rotation'])):.0f}°/s")
    where = _frame_text(m.get("frame"))
    feature = m.get("feature")
    own = not isinstance(feature, dict) or feature == {"robot": "ee"}  # the hand itself
    moved = "" if own else f", moving {_frame_text(feature)}"
    return f"{m.get('type', '?')} in {where}{moved}" + (
        f" at {', '.join(speeds)}" if speeds else ""
    )


class TabletServer:
    """The tablet view on a viser page; an observer of a simulation (``sim.observers``).

    Args:
        sim: The simulation (its ``coordinator`` takes the page's choices).
        host: Address to bind (default loopback).
        port: Port (0: any free one).
        realtime: Pace the simulation to real time (a person watches it).
        refresh_hz: How often the page's panels are updated (wall clock).
        scene_hz: How often the 3D view follows the simulation (wall clock; at most the SCT
            step's 30 Hz): a robot's body whose pose changed is one message.
        model: The view's content (default: a new :class:`TabletModel`).
    """

    def __init__(
        self,
        sim: Any,
        *,
        host: str = "127.0.0.1",
        port: int = 0,
        realtime: bool = True,
        refresh_hz: float = 5.0,
        scene_hz: float = 15.0,
        log: Callable[[str], None] | None = None,
        model: TabletModel | None = None,
    ) -> None:
        import sys

        from sctkit.edit.server import check_port, start_viser
        from sctkit.web_guard import HostGuard, guard_server

        check_port(host, port)
        self.sim, self.model = sim, model or TabletModel()
        self.model.coordinator = getattr(sim, "coordinator", None)
        self.model.coordination = _state_of(sim)
        self.realtime, self.period = realtime, 1.0 / refresh_hz
        self.scene_period = 1.0 / scene_hz
        self.log = log or (lambda line: print(line, file=sys.stderr, flush=True))
        self.lock = threading.Lock()
        self.server = start_viser(host, port)
        self.host, self.port = host, self.server.get_port()
        self.guard = HostGuard(host, self.port)
        """Only the user's own page is served (:mod:`sctkit.web_guard`)."""
        guard_server(self.server, self.guard, self.log, "sct run --gui")
        self.stopped = False
        self._pace: tuple[float, float] | None = None
        self._last_refresh = self._last_scene = 0.0
        self._last_world = -1.0
        self._geoms: dict[int, Any] = {}
        """Geom -> its scene handle (a moving body's in its frame)."""
        self._frames: list[Any] = []
        """The scene frames of the moving bodies (:attr:`_bodies`), nested as MuJoCo's tree."""
        self._bodies = self._parents = np.zeros(0, int)
        self._sent = (np.zeros((0, 3)), np.zeros((0, 4)))
        """The poses last sent of each frame, in its parent's frame."""
        self._build()

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/{self.guard.query()}"

    def close(self) -> None:
        from sctkit.edit.server import stop_viser

        stop_viser(self.server)

    def wait_for_browser(self, poll: float = 0.1) -> None:
        """Block until a browser has the page open (``sct run --gui --wait``)."""
        while not self.server.get_clients():
            time.sleep(poll)

    def finish(self, summary: str) -> None:
        """The run has ended: the page shows ``summary`` (and stays up)."""
        with self.lock:
            self.model.summary = summary
            self.model.phase = "idle"
            self.model.world_model(self.sim)
        self._draw_world()
        self.refresh()

    def _build(self) -> None:
        gui, sc = self.server.gui, self.server.scene
        sc.set_up_direction("+z")
        sc.configure_environment_map(None)
        sc.configure_default_lights(True, cast_shadow=False)
        gui.configure_theme(control_width="large")
        gui.add_markdown("**sctkit tablet view** (§2.1.2, Fig. 5)")
        self.md = {k: gui.add_markdown("") for k in "FABCDE"}
        # panel E's camera image with the detections (a run with --perception sim)
        self.camera = gui.add_image(
            np.zeros((240, 320, 3), np.uint8), label="E · camera", format="jpeg", visible=False
        )
        with gui.add_folder("2-DoF + trigger input"):
            for label, key in (
                ("▲ up", "up"),
                ("▼ down", "down"),
                ("◀ left", "left"),
                ("▶ right", "right"),
            ):
                gui.add_button(label).on_click(self._pusher(key))
            gui.add_button("Trigger", color="green").on_click(self._pusher("trigger"))
            gui.add_button("Head switch").on_click(self._head_switch)
        self._draw_robot()
        self.refresh()

    # --- input ------------------------------------------------------------------------------

    def _pusher(self, key: str) -> Callable[[Any], None]:
        def push(_: Any) -> None:
            self.press(key)

        return push

    def _head_switch(self, _: Any) -> None:
        """The page's head switch: the coordinator's next device."""
        with self.lock:
            self.model.page_press()
            device = head_switch(self.sim)
            self.model.coordination = _state_of(self.sim)
            if device is Device.TABLET:
                self.model.enter()
            self.model.message = f"head switch: {DEVICE_NAMES[device]}"
        self.refresh()

    def press(self, key: str) -> CoordinationEvent | None:
        """One press of a page button (:meth:`TabletModel.press`)."""
        with self.lock:
            event = self.model.press(key)
        self.refresh()
        return event

    # --- the observer -----------------------------------------------------------------------

    def __call__(self, sim: Any, status: Any) -> None:
        """Called by the simulation at every SCT step."""
        with self.lock:
            self.model.update(sim, status)
        now = time.perf_counter()
        if self.realtime:
            if self._pace is None:
                self._pace = (now, float(status.time))
            ahead = (float(status.time) - self._pace[1]) - (now - self._pace[0])
            if ahead > 0:
                time.sleep(min(ahead, 0.5))
        if now - self._last_scene >= self.scene_period:
            self._last_scene = now
            self._move_robot(sim)
        if now - self._last_refresh >= self.period:
            self._last_refresh = now
            if now - self._last_world >= 1.0:
                self._last_world = now
                with self.lock:
                    self.model.world_model(sim)
                self._draw_world()
                self._draw_camera(sim)
            self.refresh()

    def refresh(self) -> None:
        """Show the model's panels."""
        m = self.model
        with self.lock:
            texts = {
                "A": m.panel_a(),
                "B": m.panel_b(),
                "C": m.panel_c(),
                "D": m.panel_d(),
                "E": m.panel_e(),
                "F": m.panel_f(),
            }
        for key, text in texts.items():
            if self.md[key].content != text:
                self.md[key].content = text

    def _draw_camera(self, sim: Any) -> None:
        """Panel E's camera view: the latest perception cycle's image and boxes, when the run's
        world state is perceived."""
        perceived = getattr(sim, "perceived", None)
        cycle = None if perceived is None else perceived.last
        if cycle is None:
            return
        from sctkit.perception.pipeline import annotated

        self.camera.image = annotated(cycle)
        self.camera.visible = True

    def _draw_robot(self) -> None:
        """The robot, the chair and the world as MuJoCo has them (as ``sct edit`` draws them):
        each body that can move a frame, nested as the kinematic tree, its geoms in it;
        :meth:`_move_robot` keeps the frames where the simulation has them."""
        model, data = getattr(self.sim, "model", None), getattr(self.sim, "data", None)
        if model is None or data is None:
            return
        from sctkit.edit.server import draw_geoms

        # the bodies not welded to the world, parents first (MuJoCo numbers them so)
        bodies = [b for b in range(1, model.nbody) if model.body_weldid[b]]
        paths: dict[int, str] = {}
        for b in bodies:
            parent = int(model.body_parentid[b])
            paths[b] = f"{paths.get(parent, '/sim/bodies')}/body{b}"
        self._bodies = np.array(bodies, int)
        self._parents = np.array(
            [int(model.body_parentid[b]) if model.body_parentid[b] in paths else 0 for b in bodies],
            int,
        )  # the world (0: the identity) for a tree's root
        pos, wxyz = self._local_poses(data)
        self._frames = [
            self.server.scene.add_frame(paths[b], show_axes=False, position=p, wxyz=q)
            for b, p, q in zip(bodies, pos, wxyz, strict=True)
        ]
        self._sent = (pos, wxyz)
        self._geoms = draw_geoms(
            self.server.scene,
            model,
            data,
            "/sim",
            lambda line: self.log(f"sct run --gui: {line}"),
            frames=paths,
        )

    def _local_poses(self, data: Any) -> tuple[Any, Any]:
        """Each moving body's pose in its parent's frame: positions (n×3), quaternions (n×4)."""
        b, p = self._bodies, self._parents
        r_parent = data.xmat[p].reshape(-1, 3, 3)
        pos = np.einsum("nji,nj->ni", r_parent, data.xpos[b] - data.xpos[p])
        qp, qc = data.xquat[p], data.xquat[b]
        w1, v1 = qp[:, :1], -qp[:, 1:]  # the parent's conjugate, times the child's
        w2, v2 = qc[:, :1], qc[:, 1:]
        w = w1 * w2 - np.sum(v1 * v2, axis=1, keepdims=True)
        v = w1 * v2 + w2 * v1 + np.cross(v1, v2)
        return pos, np.hstack([w, v])

    def _move_robot(self, sim: Any) -> int:
        """The moving bodies' frames to where the simulation has them; returns how many were
        sent: only those that moved in their parent's frame by a millimetre (or 5e-4 of a
        quaternion), so a driving chair is one frame and an arm at rest none."""
        data = getattr(sim, "data", None)
        if data is None or not self._frames:
            return 0
        pos, wxyz = self._local_poses(data)
        sent_pos, sent_wxyz = self._sent
        turned = np.minimum(  # q and -q are one rotation
            np.abs(wxyz - sent_wxyz).max(axis=1), np.abs(wxyz + sent_wxyz).max(axis=1)
        )
        moved = np.flatnonzero((np.abs(pos - sent_pos).max(axis=1) > 1e-3) | (turned > 5e-4))
        if moved.size:
            with self.server.atomic():  # a body's position and orientation together
                for i in moved.tolist():
                    frame = self._frames[i]
                    frame.position, frame.wxyz = pos[i], wxyz[i]
            sent_pos[moved], sent_wxyz[moved] = pos[moved], wxyz[moved]
        return int(moved.size)

    def _draw_world(self) -> None:
        """The world model's objects (what the robot believes, §2.4.5) as labels at their
        believed positions, coloured by state (Fig. 5 E); the bodies are drawn by
        :meth:`_draw_robot`."""
        sc = self.server.scene
        for name, state, pos in self.model.objects:
            if pos is None:
                continue
            target = name == self.model.target and self.model.phase != "idle"
            sc.add_icosphere(f"/world/{name}", 0.015, _color(state, target), position=pos)
            sc.add_label(f"/world/{name}/label", f"{name}: {state}", position=(0.0, 0.0, 0.06))
