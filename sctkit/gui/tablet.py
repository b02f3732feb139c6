"""The tablet view of §2.1.2 (Fig. 5), served beside a simulation (``sct run --gui``).

:class:`TabletModel` is the view's content, updated from the simulation's observer hook
(:attr:`sctkit.run.simulation.Simulation.observers`, one call per 30 Hz SCT step with a
:class:`~sctkit.run.simulation.Status`), and testable without a browser. Its panels:

- **A** the device the user controls, cycled by the head switch (:func:`head_switch`): robot
  control (the arm in translation or rotation, or the SCT while a task runs), the tablet,
  wheelchair control or nothing; with the whole-body (wheelchair) state;
- **B** the control scheme: which input DoF moves what;
- **C** the decoded command ``u`` per DoF against the activity threshold, and the trigger;
- **D** tabs: the control schemes, the task list of task inference (every offered task, most
  likely first, each selectable even when not the most likely) and expert information (why
  the other tasks are not offered, distances, residuals);
- **E** the world model: the objects coloured by state (held, target of the current task,
  true unary facts), the current task's target highlighted;
- **F** the active task and its current state.

It is operated with the 2-DoF + trigger input as the spec describes (:meth:`TabletModel.
navigate`), while the head switch has made the tablet the controlled device
(``Simulation.device == "tablet"``; the arm then rests and the simulation's ``u`` and trigger
reach the tablet in each :class:`~sctkit.run.simulation.Status`): y moves the highlight through the
task list, x switches the tab of D, and the trigger selects the highlighted task. The rule, per
axis of the larger deflection ``d = max(|x|, |y|)``, is that of a joystick flicked by a person:

- a deflection ``d >= DEFLECTION`` from rest moves the highlight one row (``y < 0``: down) or
  the tab one step (``x > 0``: right), whichever of ``|x|``, ``|y|`` is larger;
- it counts again only after a release, ``d < RELEASE`` (hysteresis: a tremor around the
  threshold does not step twice), or, held, after :data:`REPEAT_DELAY` and then every
  :data:`REPEAT_PERIOD` seconds (auto-repeat);
- the trigger selects on its rising edge (held, it selects once); entering the tablet, a
  deflection or press held over the switch counts only after its release.

A selection sets ``Simulation.selected_task``, which the simulation honours while reaching (the
task starts by hand, as from the task list of §2.5). :class:`~sctkit.gui.person.TabletUser` is
a simulated person who does this.

:class:`TabletServer` serves the model with viser (bound to 127.0.0.1 by default) and paces
the simulation to real time, so that a person can follow it; the page has buttons that give the
same 2-DoF deflections and trigger presses, and a head switch.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "ACTIVITY_THRESHOLD",
    "DEVICES",
    "TABS",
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
DEVICES = ("robot", "tablet", "wheelchair", "nothing")
"""The devices the head switch cycles through, in order (``Simulation.device``)."""
DEVICE_NAMES = {
    "robot": "robot control",
    "tablet": "tablet",
    "wheelchair": "wheelchair control",
    "nothing": "nothing",
}
"""How panel A names them (Fig. 5 A; with ``nothing`` the user's commands have no effect)."""
TABS = ("Control schemes", "Tasks", "Expert")
"""The tabs of panel D, in the order x moves through them."""
SCHEMES = {
    "translation": "u[0] → x, u[1] → y, u[2] → z (base frame), velocity integration",
    "rotation": "u[0] → roll, u[1] → pitch, u[2] → yaw about the EE, velocity integration",
    "sct": "the state's input mappings (shared control)",
}
"""The control schemes the head switch cycles through (panel B and tab D1)."""


def head_switch(sim: Any) -> str:
    """One press of the head switch: the next device of :data:`DEVICES`; returns it."""
    current = str(getattr(sim, "device", DEVICES[0]))
    i = DEVICES.index(current) if current in DEVICES else -1
    sim.device = DEVICES[(i + 1) % len(DEVICES)]
    return str(sim.device)


@dataclass(frozen=True)
class TaskRow:
    """One line of the task list."""

    id: str
    distance: float
    residual: float | None
    autostart: bool


@dataclass
class TabletModel:
    """What the tablet shows, and the 2-DoF navigation of its task list."""

    time: float = 0.0
    phase: str = "idle"
    mode: str = "translation"
    device: str = "robot"
    """The device the user controls (:data:`DEVICES`)."""
    whole_body: bool = False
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
    """The tab of panel D (0 control schemes, 1 tasks, 2 expert)."""
    highlight: int = 0
    """The highlighted row of the task list."""
    selected: str | None = None
    """The task chosen with the trigger."""
    _neutral: bool = True
    _trigger_down: bool = False
    _held_since: float | None = None
    _last_step: float = 0.0

    # --- from the simulation -----------------------------------------------------------

    def update(self, sim: Any, status: Any) -> None:
        """Take one :class:`~sctkit.run.simulation.Status` of the simulation."""
        self.time = float(status.time)
        self.phase, self.mode, self.state = str(status.phase), str(status.mode), str(status.state)
        self.template, self.bindings = str(status.template), dict(status.bindings)
        self.u = tuple(float(v) for v in np.asarray(status.u, dtype=float).ravel())
        self.trigger = bool(status.trigger)
        self.whole_body = bool(getattr(getattr(sim, "platform", None), "enabled", False))
        self.target = self.bindings.get("object", "")
        result = status.inference
        if result is not None:
            self._tasks(result)
        if self.phase == "task":
            if self.selected is not None and hasattr(sim, "selected_task"):
                sim.selected_task = None  # started: a later reach is not started by it
            self._mappings(sim)
        device = str(getattr(sim, "device", "robot"))
        if device == "tablet":
            if self.device != "tablet":
                self.enter()
            chosen = self.navigate(self.u, self.trigger, self.time)
            if chosen is not None and self.phase != "task" and hasattr(sim, "selected_task"):
                sim.selected_task = chosen
        self.device = device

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
        self.highlight = min(self.highlight, max(len(rows) - 1, 0))
        if self.tab == 2:  # the expert tab's texts are built only when shown
            self.not_offered = [
                (s.task.id, "; ".join(s.why_not)) for s in result.statuses if not s.applicable
            ]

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

    # --- the 2-DoF + trigger input --------------------------------------------------------

    def enter(self) -> None:
        """The head switch made the tablet the device: the highlight starts at the most likely
        task, and what is held over the switch counts only after its release."""
        self.highlight, self._neutral, self._trigger_down = 0, False, True

    def navigate(self, u: Sequence[float], trigger: bool, time: float | None = None) -> str | None:
        """One input sample (the rule of the module docstring): a deflection of y moves the
        highlight (down for negative y), of x the tab; the trigger's press selects the
        highlighted task. ``time`` (s) enables the auto-repeat of a held deflection. Returns
        the task selected by this sample, if any."""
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
        if trigger and not self._trigger_down and self.tab == 1 and self.tasks:
            chosen = self.tasks[min(self.highlight, len(self.tasks) - 1)].id
            self.selected = chosen
        self._trigger_down = trigger
        return chosen

    def _step(self, x: float, y: float) -> None:
        if abs(y) >= abs(x):
            n = len(self.tasks)
            if n:
                self.highlight = (self.highlight + (1 if y < 0 else -1)) % n
        else:
            self.tab = (self.tab + (1 if x > 0 else -1)) % len(TABS)

    # --- as text (the panels' contents) ------------------------------------------------------

    def panel_a(self) -> str:
        devices = " | ".join(
            f"**[{DEVICE_NAMES[d]}]**" if d == self.device else DEVICE_NAMES[d] for d in DEVICES
        )
        if self.device == "robot":
            what = {
                "translation": "arm, translation",
                "rotation": "arm, rotation",
                "wheelchair": "the wheelchair, driving to the task",
            }.get(self.mode, "arm under shared control (SCT)")
        elif self.device == "tablet":
            what = "this tablet: y moves the highlight, x the tab, the trigger selects"
        elif self.device == "wheelchair":
            what = "the wheelchair"
        else:
            what = "nothing: the user's commands have no effect"
        wb = "**[WB]** on: the wheelchair follows the hand" if self.whole_body else "off"
        return (
            f"**A · Device:** {devices}  \n{what}  \nwhole-body motion: {wb}  \n"
            f"t = {self.time:.1f} s"
        )

    def panel_b(self) -> str:
        scheme = SCHEMES.get(self.mode, self.mode)
        lines = [f"**B · Control scheme:** {self.mode} — {scheme}"]
        lines += [f"- {m}" for m in self.mappings] if self.mode == "sct" else []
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
        lines = [f"**D** {tabs}", ""]  # a blank line: the rows are a Markdown list
        if self.tab == 0:
            lines += [f"- {'▶ ' if m == self.mode else ''}{m}: {s}" for m, s in SCHEMES.items()]
        elif self.tab == 1:
            if not self.tasks:
                lines.append("- (no task offered)")
            for i, row in enumerate(self.tasks):
                mark = "▶" if i == self.highlight else "·"
                chosen = " ✔ selected" if row.id == self.selected else ""
                auto = " (autostart)" if row.autostart else ""
                lines.append(f"- {mark} `{row.id}` {row.distance:.2f} m{auto}{chosen}")
        else:
            lines += [
                f"- `{r.id}`: distance {r.distance:.3f} m, constraint residual "
                + ("—" if r.residual is None else f"{r.residual:.3f}")
                for r in self.tasks
            ]
            lines += [f"- not offered {t}: {why}" for t, why in self.not_offered]
        return "\n".join(lines)

    def panel_e(self) -> str:
        lines = ["**E · World model**"]
        for name, state, _ in self.objects:
            mark = " ◀ target" if name == self.target and self.phase != "idle" else ""
            lines.append(f"- `{name}`: {state}{mark}")
        return "\n".join(lines)

    def panel_f(self) -> str:
        if self.phase == "task":
            return f"**F · Active task:** {self.template}({self.target}) — state **{self.state}**"
        if self.phase == "reach":
            return f"**F · Active task:** none — reaching towards {self.template}({self.target})"
        return "**F · Active task:** none"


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
        sim: The simulation (its ``selected_task`` is set by a selection).
        host: Address to bind (default loopback).
        port: Port (0: any free one).
        realtime: Pace the simulation to real time (a person watches it).
        refresh_hz: How often the page is updated (wall clock).
    """

    def __init__(
        self,
        sim: Any,
        *,
        host: str = "127.0.0.1",
        port: int = 0,
        realtime: bool = True,
        refresh_hz: float = 5.0,
        log: Callable[[str], None] | None = None,
    ) -> None:
        import sys

        from sctkit.edit.server import check_port, start_viser
        from sctkit.web_guard import HostGuard, guard_server

        check_port(host, port)
        self.sim, self.model = sim, TabletModel()
        self.realtime, self.period = realtime, 1.0 / refresh_hz
        self.lock = threading.Lock()
        self.server = start_viser(host, port)
        self.host, self.port = host, self.server.get_port()
        self.guard = HostGuard(host, self.port)
        """Only the user's own page is served (:mod:`sctkit.web_guard`)."""
        guard_server(
            self.server,
            self.guard,
            log or (lambda line: print(line, file=sys.stderr, flush=True)),
            "sct run --gui",
        )
        self.stopped = False
        self._pace: tuple[float, float] | None = None
        self._last_refresh = 0.0
        self._last_world = -1.0
        self._build()

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/{self.guard.query()}"

    def close(self) -> None:
        from sctkit.edit.server import stop_viser

        stop_viser(self.server)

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
            buttons = {
                "▲ up": (0.0, 1.0),
                "▼ down": (0.0, -1.0),
                "◀ left": (-1.0, 0.0),
                "▶ right": (1.0, 0.0),
            }
            for label, u in buttons.items():
                gui.add_button(label).on_click(self._pusher(u, False))
            gui.add_button("Trigger", color="green").on_click(self._pusher((0.0, 0.0), True))
            gui.add_button("Head switch").on_click(self._head_switch)
        self.refresh()

    # --- input ------------------------------------------------------------------------------

    def _pusher(self, u: tuple[float, float], trigger: bool) -> Callable[[Any], None]:
        def push(_: Any) -> None:
            self.input(u, trigger)

        return push

    def _head_switch(self, _: Any) -> None:
        """The page's head switch: the next device (``Simulation.device``)."""
        with self.lock:
            self.model.device = head_switch(self.sim)
            if self.model.device == "tablet":
                self.model.enter()
        self.refresh()

    def input(self, u: Sequence[float], trigger: bool) -> str | None:
        """One 2-DoF + trigger sample, then back to rest (a deflection or a press and release)."""
        with self.lock:
            chosen = self.model.navigate(u, trigger)
            self.model.navigate((0.0, 0.0), False)
            if chosen is not None:
                self.sim.selected_task = chosen
        self.refresh()
        return chosen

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

    def _draw_world(self) -> None:
        sc = self.server.scene
        for name, state, pos in self.model.objects:
            if pos is None:
                continue
            target = name == self.model.target
            sc.add_icosphere(
                f"/world/{name}", 0.06 if target else 0.04, _color(state, target), position=pos
            )
            sc.add_label(f"/world/{name}/label", f"{name}: {state}", position=(0.0, 0.0, 0.08))
