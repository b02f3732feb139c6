"""What one run is made of: its samples, task results and status, and where its input comes
from (a simulated person, a replay)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from sctkit.run.person import UserModel
from sctkit.runtime import se3
from sctkit.runtime.input_file import InputRow
from sctkit.runtime.se3 import Array

REACH_SPEED = 0.08
"""``k_trans`` (m/s) of direct control while reaching for a task's start."""

TURNED = (0.05, 0.1)
"""At the aim the person turns the hand until it is within the first angle (rad) of the
target's orientation, and turns again only once it is off by more than the second. Their
least input (``min_speed`` of ``k_rot``: 0.15 rad/s) runs on for the reaction delay (0.3 s)
after they change it, ~0.045 rad, so at 0.02 rad they circled the target: on kitchen seed 16
close_drawer's reach stayed 0.029-0.039 rad off for 51 s and the task was never selected
(measured). The task's own constraints turn the hand the rest of the way."""


@dataclass
class Sample:
    """One SCT step of a run, as recorded."""

    t: float
    task: int
    state: str
    u: Array
    trigger: bool
    x_sct: Array
    """``X_sct`` in the world frame (4×4)."""
    ee: Array
    """The measured EE pose in the world frame (4×4)."""
    tau: Array
    base: Array
    """The chair's ``(x, y, yaw)`` in the world."""
    residual: float
    penetration: float


@dataclass
class TaskResult:
    """What one task run did."""

    task: str
    """``template(object)``."""
    template: str
    bindings: Mapping[str, str]
    outcome: str
    """``ok``, ``failed``, or ``done``: its end state reached with no success declared."""
    reason: str
    """Why it failed, or what the physics showed when it succeeded."""
    duration: float = 0.0
    path_length: float = 0.0
    """Length of the measured EE path (m)."""
    effort: float = 0.0
    """User input effort: ``∫ |u| dt`` (s)."""
    max_residual: float = 0.0
    """Largest residual of the measured EE pose to the active constraints (m, 0.1 m/rad)."""
    max_penetration: float = 0.0
    """Largest penetration of a virtual workspace boundary (m)."""
    person_contacts: int = 0
    """Contacts of the robot with the person's body begun since the last task ended (safety
    events: a task with one fails)."""
    person_penetration: float = 0.0
    """The deepest of them (m)."""
    person_where: str = ""
    """Where: the body's segments and the robot's geoms that met, the first time each did."""
    states: list[tuple[float, str]] = field(default_factory=list)
    """``(time, state)`` on every state entered."""

    @property
    def success(self) -> bool:
        """Whether the world shows the task done (``outcome`` ``ok``)."""
        return self.outcome == "ok"

    @property
    def failed(self) -> bool:
        return self.outcome == "failed"

    def row(self) -> dict[str, Any]:
        """The table row (JSON-ready)."""
        return {
            "task": self.task,
            "outcome": self.outcome,
            "success": self.success,
            "duration_s": round(self.duration, 3),
            "path_m": round(self.path_length, 3),
            "effort_s": round(self.effort, 3),
            "max_residual": round(self.max_residual, 4),
            "max_penetration_m": round(self.max_penetration, 4),
            "person_contacts": self.person_contacts,
            "person_penetration_m": round(self.person_penetration, 4),
            "person_where": self.person_where,
            "reason": self.reason,
        }


@dataclass
class Status:
    """What the loop is doing at one SCT step, for observers (the tablet view, a viewer)."""

    time: float
    """Simulated time (s)."""
    phase: str
    """``reach`` (direct control towards a task, task inference cycling) or ``task``."""
    task: int
    """Index of the task in this simulation's sequence."""
    template: str
    bindings: Mapping[str, str]
    state: str
    """The template's state (``reach`` while reaching)."""
    mode: str
    """The control scheme: ``translation``/``rotation``/``grasp`` (direct control), ``sct``
    in a task, ``wheelchair`` while the person drives the chair to a task."""
    u: Array
    trigger: bool
    inference: Any = None
    """The last task inference result while reaching (``None`` in a task)."""


Observer = Callable[[Any, Status], None]
"""Called once per SCT step (30 Hz) with the simulation
(:class:`~sctkit.run.simulation.Simulation`) and its :class:`Status`."""


class ReplayEnded(Exception):
    """The replay file has no row for this step."""


class Replay:
    """Recorded input rows fed back in order, one per SCT step (``--replay``); the same
    ``command(intent, time)`` as :class:`~sctkit.run.person.SimulatedUser`."""

    def __init__(self, rows: Sequence[InputRow]) -> None:
        self.rows, self.used = list(rows), 0

    def command(self, intent: Any, time: float) -> tuple[Array, bool]:
        if self.used >= len(self.rows):
            raise ReplayEnded
        row = self.rows[self.used]
        self.used += 1
        return np.asarray(row.u, float), bool(row.readings.trigger)


class Source(Protocol):
    """Where a run's input comes from: a :class:`~sctkit.run.person.SimulatedUser`, a
    :class:`Replay`, or any interface in front of a simulated user (the sEMG decoder).

    A source with a ``model`` attribute (a :class:`~sctkit.run.person.UserModel`) lends its
    pacing (``slow_down``, ``min_speed``) to the intents it is given.
    """

    def command(self, intent: Any, time: float) -> tuple[Array, bool]:
        """``(u, trigger)`` for this SCT step."""
        ...


def turn_intent(target: Array, x: Array, turning: bool, min_speed: float) -> tuple[Array, bool]:
    """The person's rotation input towards ``target``'s orientation from ``x`` (4x4 poses, or
    3x3 rotations, in one frame): an angular direction (base axes) scaled to
    ``clip(angle / 0.3 rad, min_speed, 1)``, and whether they are (still) turning:
    :data:`TURNED`'s hysteresis on the angle, ``turning`` what they were doing before."""
    rot = target[:3, :3] @ x[:3, :3].T
    q = se3.matrix_to_quat(rot)  # w >= 0
    angle = 2.0 * math.atan2(se3.norm(q[1:]), float(q[0]))
    still = angle > TURNED[1] or (turning and angle > TURNED[0])
    axis = q[1:] / max(se3.norm(q[1:]), 1e-12)
    return axis * min(1.0, max(min_speed, angle / 0.3)), still


def _model_of(user: Source) -> UserModel:
    """The user model behind a source (a replay's intents are not used: the defaults)."""
    model = getattr(user, "model", None)
    return model if isinstance(model, UserModel) else UserModel()
