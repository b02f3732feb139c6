"""The Fitts' law test run through direct control on the simulated robot (spec §1.3, §2.3.4).

The loop runs at the rates of ``sct run`` (:mod:`sctkit.run.simulation`):

- **30 Hz, the person and the interface.** The person sees the measured EE position ``p``
  (base frame) and pushes towards the target's centre ``g``: the ideal command is
  ``u* = (g − p)/‖g − p‖ · clip(‖g − p‖ / slow_down, min_speed, 1)`` (zero within 2 mm), the
  pacing of the user model (as in :meth:`Simulation.reach`). The
  :class:`~sctkit.run.person.SimulatedUser` turns it into ``u`` (reaction delay, bandwidth,
  noise, tremor, wrong-direction episodes); the :class:`~sctkit.fitts.interface.Interface`
  turns ``u`` into what the robot receives, ``u'``.
- **Direct control** (velocity integration, :class:`VelocityIntegrator`, translation mode, no
  boundaries): ``ẋ_d = k_trans u'``, ``x_d ← x_d + ẋ_d T_s``; the orientation stays the
  start's (palm forward). ``x_d`` is the interpolator's new target.
- **1 kHz**: interpolator → impedance controller → ``mj_step`` (``Simulation.advance``:
  the ticks up to the next SCT step, compiled where they can be).

**A goal** appears when the previous one is done (the first: once the robot has been brought
to the centre, untimed). It is *reached* when the measured EE stays within ``W/2`` of the
target's centre for the dwell time :data:`DWELL` (0.5 s), checked at every SCT step; leaving
the sphere restarts the dwell. Its **motion time** ``MT`` runs from the goal's appearance to
the SCT step at which the EE entered the sphere for the last time, i.e. the dwell is *not*
part of ``MT`` (the person's reaction time is). A goal not reached within ``timeout``
simulated seconds fails; the robot is then brought to its target automatically (untimed,
through the interpolator), so the next goal starts where the layout says.

Between two SCT steps the trial runs ``Simulation.advance`` (the session's 1 kHz ticks: hand
synergy, control loop, ``mj_step``).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from sctkit.control.velocity_integration import VelocityIntegrator
from sctkit.fitts.analysis import GoalResult
from sctkit.fitts.interface import Interface
from sctkit.fitts.layout import DEFAULT_WIDTH, Goal
from sctkit.run.person import Intent, SimulatedUser
from sctkit.run.simulation import Simulation
from sctkit.runtime import se3
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.se3 import Array
from sctkit.sim.runner import SimulationDiverged

__all__ = ["DWELL", "GOAL_TIMEOUT", "K_TRANS", "FittsStep", "FittsTrial"]

DWELL = 0.5
"""Seconds the EE must stay inside the target for the goal to count as reached."""
GOAL_TIMEOUT = 20.0
"""Simulated seconds after which a goal counts as failed."""
K_TRANS = 0.1
"""``k_trans`` (m/s): the largest EE speed of direct control, the interpolator's default
``v_max``."""
SETTLE_TOLERANCE = 0.003
"""The automatic positioning is done when the EE is this close (m) to its goal ..."""
SETTLE_SPEED = 0.005
"""... and slower than this (m/s)."""
SETTLE_TIMEOUT = 15.0
"""Simulated seconds the automatic positioning may take at most."""
STOP_DISTANCE = 0.002
"""The person gives no input this close (m) to the target's centre."""


@dataclass(frozen=True)
class FittsStep:
    """One SCT step of the test, as recorded."""

    t: float
    """Simulated time (s) since the test started."""
    goal: int
    ee: tuple[float, float, float]
    """The measured EE position (base frame, m)."""
    intended: tuple[float, float, float]
    """The person's command ``u`` (after the user model)."""
    u: tuple[float, float, float]
    """What the robot received, ``u'`` (after the interface)."""
    trigger: bool
    inside: bool
    """Whether the EE is within ``W/2`` of the target."""


def _xyz(v: Array) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


@dataclass
class FittsTrial:
    """The test on one simulation (module docstring).

    Args:
        sim: The simulation (an empty world is enough); its chair does not move.
        user: The simulated user (3 inputs, ``dt`` = the SCT period).
        interface: What turns the user's command into the robot's.
        width: ``W`` (m).
        dwell: :data:`DWELL`.
        timeout: :data:`GOAL_TIMEOUT`.
        k_trans: :data:`K_TRANS`.
    """

    sim: Simulation
    user: SimulatedUser
    interface: Interface
    width: float = DEFAULT_WIDTH
    dwell: float = DWELL
    timeout: float = GOAL_TIMEOUT
    k_trans: float = K_TRANS
    steps: list[FittsStep] = field(default_factory=list)
    """Every SCT step of the timed goals."""
    wall: float = 0.0
    """Wall-clock seconds spent in :meth:`run`."""
    simulated: float = 0.0
    """Simulated seconds of :meth:`run` (positioning included)."""

    def __post_init__(self) -> None:
        sim = self.sim
        t_base = sim.base_pose()
        self._t_base = t_base
        self._t_base_world = se3.inverse(t_base)
        self._orientation = (self._t_base_world @ sim.ee_pose())[:3, :3].copy()
        self._vi: VelocityIntegrator | None = None
        self._t0: float | None = None

    # -- helpers -------------------------------------------------------------------------
    def _ee(self) -> Array:
        """The measured EE position in the base frame."""
        p: Array = (self._t_base_world @ self.sim.ee_pose())[:3, 3]
        return p

    def _pose(self, p: Sequence[float] | Array) -> Array:
        """The base-frame pose at ``p`` with the test's orientation."""
        x = np.eye(4)
        x[:3, :3] = self._orientation
        x[:3, 3] = np.asarray(p, dtype=float)
        return x

    def move_to(self, p: Sequence[float]) -> bool:
        """Bring the EE to ``p`` (base frame) through the interpolator, untimed; direct control
        then integrates from there. Returns whether it settled within :data:`SETTLE_TIMEOUT`."""
        sim = self.sim
        sim.interpolator.set_target(self._t_base @ self._pose(p), sim.time)
        goal = np.asarray(p, dtype=float)
        t_end = sim.time + SETTLE_TIMEOUT
        last = self._ee()
        settled = False
        n = max(1, round(1.0 / (SCT_RATE_HZ * sim.model.opt.timestep)))
        while sim.time < t_end:
            sim.advance(sim.time + n * sim.model.opt.timestep)
            now = self._ee()
            speed = float(np.linalg.norm(now - last)) * SCT_RATE_HZ
            last = now
            if float(np.linalg.norm(now - goal)) < SETTLE_TOLERANCE and speed < SETTLE_SPEED:
                settled = True
                break
        self._vi = VelocityIntegrator(self._pose(p), k_trans=self.k_trans)
        return settled

    # -- the test --------------------------------------------------------------------------
    def run(
        self,
        goals: Sequence[Goal],
        *,
        progress: Callable[[GoalResult, int], None] | None = None,
    ) -> list[GoalResult]:
        """Run ``goals`` in order; ``progress(result, n_goals)`` after each.

        The robot is first brought to the first goal's start. If the simulation diverges,
        that goal and the rest fail with its message.
        """
        wall0 = _time.perf_counter()
        sim0 = self.sim.time
        results: list[GoalResult] = []
        try:
            if goals:
                self.move_to(goals[0].start)
                self._t0 = self.sim.time
            for i, goal in enumerate(goals):
                result = self._goal(goal)
                results.append(result)
                if progress is not None:
                    progress(result, len(goals))
                if not result.completed and i + 1 < len(goals):
                    self.move_to(goal.target)
        except SimulationDiverged as exc:
            for goal in goals[len(results) :]:
                results.append(
                    GoalResult(
                        goal,
                        False,
                        None,
                        goal.index_of_difficulty(self.width),
                        reason=str(exc),
                    )
                )
        finally:
            self.wall += _time.perf_counter() - wall0
            self.simulated += self.sim.time - sim0
        return results

    def _goal(self, goal: Goal) -> GoalResult:
        sim, user, model = self.sim, self.user, self.user.model
        if self._vi is None or self._t0 is None:
            self.move_to(goal.start)
            self._t0 = sim.time
        vi = self._vi
        assert vi is not None  # set by move_to
        target = np.asarray(goal.target, dtype=float)
        radius = self.width / 2.0
        dt_sct = 1.0 / SCT_RATE_HZ
        t_goal = sim.time
        next_sct = t_goal
        entered: float | None = None
        path: list[tuple[float, float, float, float]] = []
        length = 0.0
        last_p: Array | None = None
        while True:
            now = sim.time
            if now >= next_sct - 1e-9:
                next_sct += dt_sct
                p = self._ee()
                if last_p is not None:
                    length += float(np.linalg.norm(p - last_p))
                last_p = p
                t_rel = now - self._t0
                path.append((t_rel, float(p[0]), float(p[1]), float(p[2])))
                gap = target - p
                dist = float(np.linalg.norm(gap))
                inside = dist <= radius
                if not inside:
                    entered = None
                elif entered is None:
                    entered = now
                if entered is not None and now - entered >= self.dwell - 1e-9:
                    return GoalResult(
                        goal,
                        True,
                        entered - t_goal,
                        goal.index_of_difficulty(self.width),
                        path_length=length,
                        path=path,
                    )
                if now - t_goal >= self.timeout - 1e-9:
                    closest = min(math.dist(goal.target, q[1:]) for q in path)
                    return GoalResult(
                        goal,
                        False,
                        None,
                        goal.index_of_difficulty(self.width),
                        reason=(
                            f"not reached within {self.timeout:g} s (closest "
                            f"{closest * 1000:.0f} mm from the centre, target radius "
                            f"{radius * 1000:.0f} mm)"
                        ),
                        path_length=length,
                        path=path,
                    )
                if dist > STOP_DISTANCE:
                    speed = min(1.0, max(model.min_speed, dist / max(model.slow_down, 1e-9)))
                    ideal = gap / dist * speed
                else:
                    ideal = np.zeros(3)
                intended, trigger = user.command(Intent(ideal), t_rel)
                u, trigger = self.interface.decode(intended, trigger, t_rel)
                cmd = np.zeros(3)
                cmd[: min(3, len(u))] = np.asarray(u, dtype=float)[:3]
                x_d = vi.step(cmd, "translation", None, dt_sct).pose
                sim.interpolator.set_target(self._t_base @ x_d, now)
                self.steps.append(
                    FittsStep(
                        t=t_rel,
                        goal=goal.index,
                        ee=_xyz(p),
                        intended=_xyz(np.asarray(intended, dtype=float)),
                        u=_xyz(cmd),
                        trigger=bool(trigger),
                        inside=inside,
                    )
                )
            sim.advance(next_sct)
