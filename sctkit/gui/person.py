"""A simulated person who starts a task from the tablet view with the 2-DoF + trigger input.

:class:`TabletUser` is a :class:`~sctkit.run.simulation.Source` in front of a
:class:`~sctkit.run.person.SimulatedUser`. It passes the user's reach through until, ``after``
seconds into a reach, the person chooses the task on the tablet instead (§2.1.2):

1. **switch**: one press of the head switch (:func:`~sctkit.gui.tablet.head_switch`) makes the
   tablet the controlled device (the simulation's coordinator; the arm rests); the person lets go;
2. **navigate**: the person reads the tablet (:class:`~sctkit.gui.tablet.TabletModel`: the
   tab, the task list, the highlighted row ``h``) and, with ``i`` the row of the wanted task:
   on another tab than the task list flicks x towards it; with ``h != i`` flicks y once (down,
   ``y = -1``, for ``i > h``), that is a full deflection for :data:`FLICK` s, then rests for
   the user's reaction delay plus :data:`LOOK` s before reading the tablet again; with
   ``h == i`` wants the trigger until the tablet shows it pressed;
3. **leave**: once the tablet shows the wanted task selected, the person lets go and, when
   the input is at rest, presses the head switch until the arm is the device again (one
   press per SCT step: tablet → wheelchair → nothing → arm).

With ``near`` (``sct run --user tablet``: :data:`NEAR`) the person first reaches on until the
tablet lists the task that close and lined up (:data:`NEAR_RESIDUAL`), so that it starts where
the reach would have started it. The simulation leaves every start to this person
(``selects_on_tablet``): no abbreviated selection, and a task offered by hand only waits for
theirs (:meth:`~sctkit.run.simulation.Simulation.await_selection`).

Every deflection and press goes through the wrapped user (its reaction delay, low-pass,
noise, tremor, wrong-direction episodes, trigger delay and hold), out of :meth:`command` into
the simulation, and from its :class:`~sctkit.run.simulation.Status` into
:meth:`TabletModel.navigate <sctkit.gui.tablet.TabletModel.navigate>`: the selection is made by
the tablet's navigation, never here. While the device is not the arm, what reaches a running
task is no input at all (``nothing`` of Fig. 5 A).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sctkit.gui.tablet import RELEASE, TABS, TabletModel, head_switch
from sctkit.run.person import Intent
from sctkit.runtime.coordination import Device, SelectTask
from sctkit.runtime.se3 import Array

__all__ = ["FLICK", "LOOK", "NEAR", "NEAR_RESIDUAL", "TabletUser"]

FLICK = 0.3
"""How long (s) the person deflects the input for one step of the highlight (shorter than the
tablet's auto-repeat delay)."""
NEAR = 0.3
"""How close (m) a person selecting every task on the tablet (``sct run --user tablet``) reaches
before selecting it: beyond the bundled autostart distances (at most 0.25 m)."""
NEAR_RESIDUAL = 0.15
"""...and how well lined up with the task's first state's constraints (the Expert tab's
residual, m and 0.1 m/rad): three times the bundled autostart residual."""
LOOK = 0.4
"""How long (s), after an input has taken effect, the person takes to read the tablet."""
GIVE_UP = 15.0
"""Seconds on the tablet after which a person who cannot find the task goes back to the arm."""


class TabletUser:
    """A person who selects a task on the tablet during a reach (see the module docstring).

    Args:
        user: The simulated user whose hand gives the input (``command(intent, time)``).
        sim: The simulation (its ``device`` is set by the head switch, its clock read).
        view: What the tablet shows (``TabletServer.model``, or a model an observer updates).
        want: The task id to select; ``None``: the task being reached for.
        after: Seconds into the reach at which the person turns to the tablet.
    """

    selects_on_tablet = True
    """The simulation leaves every selection to this person (no abbreviated one)."""

    def __init__(
        self,
        user: Any,
        sim: Any,
        view: TabletModel,
        *,
        want: str | None = None,
        after: float = 0.5,
        near: float | None = None,
    ) -> None:
        self.user, self.sim, self.view = user, sim, view
        self.want, self.after = want, float(after)
        self.near = near
        """Reach on until the tablet shows the wanted task this close (m), then select it
        (None: at ``after``); a task the list gives no distance is selected at once."""
        self.model = getattr(user, "model", None)
        """The wrapped user's model (lends its pacing to the intents, ``Source``)."""
        self.delay = float(getattr(self.model, "reaction_delay", 0.0))
        self.stage = "reach"
        """``reach``, ``switch``, ``navigate``, ``leave`` or ``done``."""
        self.log: list[tuple[float, str]] = []
        """``(time, what the person did)``."""
        self.chosen_row: int | None = None
        """The row of the task list the person pressed the trigger on."""
        self._reach_since: float | None = None
        self._since = 0.0
        self._until = 0.0
        self._flick: tuple[float, float] = (0.0, 0.0)
        self._trigger = False

    # ------------------------------------------------------------------ helpers
    def _now(self) -> float:
        return float(self.sim.time)

    def _note(self, what: str) -> None:
        self.log.append((self._now(), what))

    def _wanted(self) -> int | None:
        """The row of the wanted task in the task list the tablet shows."""
        rows = [
            r.event.task if isinstance(r.event, SelectTask) else None
            for r in self.view.rows(TABS.index("Tasks"))
        ]
        if self.want is not None:
            return rows.index(self.want) if self.want in rows else None
        head = f"{self.view.template}({self.view.bindings.get('object', '')}"
        return next(
            (
                i
                for i, r in enumerate(rows)
                if r is not None and (r == f"{head})" or r.startswith(f"{head},"))
            ),
            None,
        )

    def _close_enough(self, now: float) -> bool:
        """Whether the wanted task is near enough on the list to select it now (``near``);
        after :data:`GIVE_UP` seconds of reaching the person selects it from wherever."""
        if self.near is None or self._reach_since is None:
            return True
        if now - self._reach_since > GIVE_UP:
            return True
        row = self._wanted()
        if row is None:
            return False
        task = self._task(row)
        shown = next((r for r in self.view.tasks if r.id == task), None)
        if shown is None or not math.isfinite(shown.distance):
            return shown is not None
        # near, and the hand lined up as the task's first state wants it (the Expert tab's
        # residual): a task started with the hand beside the object, turned away, fails
        lined_up = shown.residual is not None and shown.residual <= NEAR_RESIDUAL
        return shown.distance <= self.near and lined_up

    def _task(self, row: int) -> str | None:
        event = self.view.rows(TABS.index("Tasks"))[row].event
        return event.task if isinstance(event, SelectTask) else None

    def _hand(self, n: int, time: float) -> tuple[Array, bool]:
        """The person's hand giving this step's tablet intent through the wrapped user."""
        ideal = np.zeros(n)
        if n > 0:
            ideal[0] = self._flick[0]
        if n > 1:
            ideal[1] = self._flick[1]
        u, trigger = self.user.command(Intent(ideal, self._trigger, "on the tablet"), time)
        return np.asarray(u, float), bool(trigger)

    # ------------------------------------------------------------------ the source
    def command(self, intent: Any, time: float) -> tuple[Array, bool]:
        """``(u, trigger)`` for this SCT step."""
        n = len(np.asarray(intent.u).ravel())
        now = self._now()
        view = self.view
        if self.stage == "reach":
            if view.phase == "reach":
                if self._reach_since is None:
                    self._reach_since = now
                if now - self._reach_since >= self.after - 1e-9 and self._close_enough(now):
                    self.stage, self._since = "switch", now
                    self._note(f"head switch → {head_switch(self.sim)}")
                    self._until = now + self.delay + LOOK  # lets go of the reach first
            if self.stage == "reach":
                u, trigger = self.user.command(intent, time)
                return np.asarray(u, float), bool(trigger)
        if self.stage in ("switch", "navigate"):
            return self._navigate(n, now, time)
        if self.stage == "leave":
            u, trigger = self._hand(n, time)
            at_rest = float(np.abs(u).max(initial=0.0)) < RELEASE and not trigger
            if at_rest and now >= self._until:
                device = head_switch(self.sim)
                self._note(f"head switch → {device}")
                if device is Device.ARM:
                    self.stage = "done"
            return np.zeros(n), False  # the person lets go of the tablet
        u, trigger = self.user.command(intent, time)
        return np.asarray(u, float), bool(trigger)

    def _navigate(self, n: int, now: float, time: float) -> tuple[Array, bool]:
        view = self.view
        if self.stage == "switch":
            if now >= self._until - 1e-9:
                self.stage = "navigate"
        elif self._flick != (0.0, 0.0):
            if now >= self._until - 1e-9:  # the deflection is over: rest until it shows
                self._flick, self._until = (0.0, 0.0), now + self.delay + LOOK
        elif self._trigger:
            if view.trigger or now >= self._until - 1e-9:  # pressed (or never: read again)
                self._trigger, self._until = False, now + self.delay + LOOK
        elif now >= self._until - 1e-9:  # reads the tablet and decides
            self._decide(now)
        return self._hand(n, time)

    def _decide(self, now: float) -> None:
        view, tasks = self.view, TABS.index("Tasks")
        want = self._wanted()
        if want is not None and view.selected is not None and view.selected == self._task(want):
            self.stage, self._until = "leave", now + self.delay + LOOK
            self._note(f"sees {view.selected} selected")
        elif now - self._since > GIVE_UP:
            self.stage, self._until = "leave", now
            self._note("gives up on the tablet")
        elif want is None:
            self._until = now + LOOK
        elif view.tab != tasks:
            self._flick, self._until = (1.0 if view.tab < tasks else -1.0, 0.0), now + FLICK
            self._note(f"flicks x {self._flick[0]:+.0f} (tab {TABS[view.tab]})")
        elif view.highlight != want:
            self._flick = (0.0, -1.0 if want > view.highlight else 1.0)
            self._until = now + FLICK
            self._note(f"flicks y {self._flick[1]:+.0f} (row {view.highlight} → {want})")
        else:
            self._trigger, self.chosen_row = True, want
            self._until = now + self.delay + 2.0  # wants it until the tablet shows the press
            self._note(f"pulls the trigger on row {want}")
