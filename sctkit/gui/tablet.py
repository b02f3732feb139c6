"""The tablet view of §2.1.2 (Fig. 5), served beside a simulation (``sct run --gui``).

:class:`TabletModel` is the view's content, updated from the simulation's observer hook
(:attr:`sctkit.sim.session.Simulation.observers`, one call per 30 Hz SCT step with a
:class:`~sctkit.sim.session.Status`), and testable without a browser. Its panels:

- **A** the device the user controls (the arm in translation or rotation, cycled by the head
  switch; the SCT while a task runs), with the whole-body (wheelchair) state;
- **B** the control scheme: which input DoF moves what;
- **C** the decoded command ``u`` per DoF against the activity threshold, and the trigger;
- **D** tabs: the control schemes, the task list of task inference (every offered task, most
  likely first, each selectable even when not the most likely) and expert information (why
  the other tasks are not offered, distances, residuals);
- **E** the world model: the objects coloured by state (held, target of the current task,
  true unary facts), the current task's target highlighted;
- **F** the active task and its current state.

It is operated with the 2-DoF + trigger input as the spec describes (:meth:`TabletModel.
navigate`): y moves the highlight through the task list, x switches the tab of D, and the
trigger selects the highlighted task. A selection sets ``Simulation.selected_task``, which the
simulation honours while reaching (the task starts by hand, as from the task list of §2.5).

:class:`TabletServer` serves the model with viser (bound to 127.0.0.1 by default) and paces
the simulation to real time, so that a person can follow it; the page has buttons that give the
same 2-DoF deflections and trigger presses.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["ACTIVITY_THRESHOLD", "TABS", "TabletModel", "TabletServer", "TaskRow"]

ACTIVITY_THRESHOLD = 0.1
"""|u| above which a DoF counts as active (panel C's indicator)."""
DEFLECTION = 0.5
"""A 2-DoF deflection beyond this moves the highlight once (until the input returns)."""
TABS = ("Control schemes", "Tasks", "Expert")
"""The tabs of panel D, in the order x moves through them."""
SCHEMES = {
    "translation": "u[0] → x, u[1] → y, u[2] → z (base frame), velocity integration",
    "rotation": "u[0] → roll, u[1] → pitch, u[2] → yaw about the EE, velocity integration",
    "sct": "the state's input mappings (shared control)",
}
"""The control schemes the head switch cycles through (panel B and tab D1)."""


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

    # --- from the simulation -----------------------------------------------------------

    def update(self, sim: Any, status: Any) -> None:
        """Take one :class:`~sctkit.sim.session.Status` of the simulation."""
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
        self.mappings = [
            f"{m.get('type')} in {m.get('frame')}"
            + (f", gain {dict(m['gain'])}" if isinstance(m.get("gain"), dict) else "")
            for m in spec.get("input_mappings") or ()
        ]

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

    def navigate(self, u: Sequence[float], trigger: bool) -> str | None:
        """One input sample: a deflection of y moves the highlight (down for negative y), of
        x the tab; the trigger's press selects the highlighted task. Returns the task
        selected by this sample, if any."""
        x, y = (float(u[0]) if len(u) > 0 else 0.0), (float(u[1]) if len(u) > 1 else 0.0)
        if max(abs(x), abs(y)) < DEFLECTION:
            self._neutral = True
        elif self._neutral:
            self._neutral = False
            if abs(y) >= abs(x):
                n = len(self.tasks)
                if n:
                    self.highlight = (self.highlight + (1 if y < 0 else -1)) % n
            else:
                self.tab = (self.tab + (1 if x > 0 else -1)) % len(TABS)
        chosen = None
        if trigger and not self._trigger_down and self.tab == 1 and self.tasks:
            chosen = self.tasks[min(self.highlight, len(self.tasks) - 1)].id
            self.selected = chosen
        self._trigger_down = trigger
        return chosen

    # --- as text (the panels' contents) ------------------------------------------------------

    def panel_a(self) -> str:
        device = {"translation": "arm, translation", "rotation": "arm, rotation"}.get(
            self.mode, "arm under shared control (SCT)"
        )
        wb = "on: the wheelchair follows the hand" if self.whole_body else "off"
        return f"**A · Device:** {device}  \nwhole-body motion: {wb}  \nt = {self.time:.1f} s"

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
        from sctkit.edit.server import check_port, start_viser

        check_port(host, port)
        self.sim, self.model = sim, TabletModel()
        self.realtime, self.period = realtime, 1.0 / refresh_hz
        self.lock = threading.Lock()
        self.server = start_viser(host, port)
        self.host, self.port = host, self.server.get_port()
        self.stopped = False
        self._pace: tuple[float, float] | None = None
        self._last_refresh = 0.0
        self._last_world = -1.0
        self._build()

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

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
        self.refresh()

    # --- input ------------------------------------------------------------------------------

    def _pusher(self, u: tuple[float, float], trigger: bool) -> Callable[[Any], None]:
        def push(_: Any) -> None:
            self.input(u, trigger)

        return push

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
