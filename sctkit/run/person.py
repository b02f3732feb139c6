"""A simulated person with a low-DoF interface: intent, then what a human hand makes of it.

The user of §2 commands ``u ∈ [-1, 1]^n`` (n = 2 or 3 input DoFs) and a trigger. This module
models such a person in two layers.

**Intent** (:class:`Intent`): what the person wants at this SCT step, in input space. The
person knows the task and looks at the scene: in the active state they pursue the transition
that leads soonest to the template's end state and push the inputs in the direction that
brings its event closer. The direction is found the way a person learns it, by its effect:
each input axis is tried one step ahead through the state's own input mappings and active
constraints (``u = ±e_i``), and the central difference of the event's cost gives the
direction, ``u* = −∇c/|∇c|``, slowed to ``|u*| = clip(remaining / slow_down, min_speed, 1)``
close to the threshold. The cost of an event:

- ``distance`` between two frames below (above) a threshold: the distance (its negative);
- ``joint`` of a grasped articulated object above (below) a value: minus (plus) the joint
  position the EE pose implies (slide: the EE along the slide axis; hinge: the EE's angle
  about the hinge axis);
- ``any``: its first part that can be moved towards (a distance or joint); ``all``: likewise,
  and the person keeps pushing past the threshold until every part fired (the drawer's
  "close to the handle *and* touching it");
- ``hand``, ``sensor``, ``force``, ``timer`` alone: nothing to push, ``u* = 0`` (the robot or
  the world acts), except where a *goal* says otherwise.

What the events alone do not say, the template's state says in its ``user:`` block
(:mod:`sctkit.run.measures`): a *goal*, in a state left by the trigger, is a measure of the pose
to raise by (or to) a value, after which the person holds still ``hold`` seconds and presses
the trigger (optionally steering by another cost than the measure); an *aim* is a cost the
person lowers instead of the event's distance (putting an object back where it was picked up,
sideways first; bringing a bottle's tip beside and above a rim before tilting).

**The hand** (:class:`UserModel`): the intent reaches the input device late and imperfect:
a reaction delay, a first-order low-pass of the given bandwidth, white noise, a tremor (a
sinusoid per axis with random phase), and occasional wrong-direction episodes (a Poisson
process; for their duration the command is reversed); the result is clipped to ``[-1, 1]``.
The trigger is pressed ``trigger_delay`` after the (already delayed) intent asks for it, i.e.
``reaction_delay + trigger_delay`` after the person decided, and held for ``trigger_hold``.
Everything random comes from one ``numpy.random.Generator`` seeded by the
run's seed: the same seed gives the same inputs.

Models by name (:data:`USER_MODELS`; ``--user NAME[:key=value,...]`` overrides fields):
``default``, ``ideal`` (no delay, noise or errors), ``tremor``, ``sluggish``, and two that fail
on purpose for tests of failure detection: ``idle`` (gives no input) and ``stubborn`` (pushes
along one fixed direction, whatever the task needs).
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sctkit.dsl.templates import has_event
from sctkit.errors import UsageError
from sctkit.run import measures
from sctkit.run.measures import Measure
from sctkit.runtime import se3
from sctkit.runtime.events import distance
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.interpreter import CompiledState, SctInterpreter
from sctkit.runtime.scripted import _steps_to_end
from sctkit.runtime.se3 import Array

__all__ = [
    "USER_MODELS",
    "Goal",
    "Intent",
    "IntentModel",
    "SimulatedUser",
    "UserModel",
    "parse_user_model",
]


@dataclass(frozen=True)
class UserModel:
    """How a person's intent becomes device input (see the module docstring)."""

    name: str = "default"
    reaction_delay: float = 0.3
    """Seconds between intent and input."""
    bandwidth: float = 1.5
    """Cut-off (Hz) of the first-order low-pass of the person's motor output; 0 = none."""
    noise: float = 0.05
    """Standard deviation of white noise added per axis and step."""
    tremor: float = 0.04
    """Amplitude of the tremor sinusoid per axis."""
    tremor_frequency: float = 6.0
    """Tremor frequency (Hz)."""
    wrong_rate: float = 0.03
    """Wrong-direction episodes per second."""
    wrong_duration: float = 0.4
    """Length of a wrong-direction episode (s)."""
    trigger_delay: float = 0.4
    """Seconds from wanting the trigger to pressing it."""
    trigger_hold: float = 0.2
    """How long the trigger is held (s)."""
    slow_down: float = 0.05
    """Remaining distance (m, or rad) below which the person slows down."""
    min_speed: float = 0.3
    """The slowest deliberate deflection."""
    behaviour: str = "intent"
    """``intent`` (pursue the task), ``idle`` (no input) or ``stubborn`` (a fixed push)."""
    push: str = "task"
    """What the person's input goes for: ``task`` (the intent); ``body``: in a template's
    states, towards the nearest part of their own body (the adversary of the workspace
    boundaries, §2.3.3), with the model's delay, noise and tremor (a stubborn person at full
    deflection), having driven and reached to the task as intended; ``always``: at the body
    while reaching too (direct control)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) and (not math.isfinite(v) or v < 0):
                raise UsageError(f"user model '{self.name}': {f.name} must be >= 0, got {v!r}")
        if self.behaviour not in ("intent", "idle", "stubborn"):
            raise UsageError(
                f"user model '{self.name}': behaviour must be intent, idle or stubborn, "
                f"got {self.behaviour!r}"
            )
        if self.push not in ("task", "body", "always"):
            raise UsageError(
                f"user model '{self.name}': push must be task, body or always, got {self.push!r}"
            )


USER_MODELS: Mapping[str, UserModel] = {
    "default": UserModel(),
    "ideal": UserModel(
        name="ideal",
        reaction_delay=0.0,
        bandwidth=0.0,
        noise=0.0,
        tremor=0.0,
        wrong_rate=0.0,
        trigger_delay=0.0,
    ),
    "tremor": UserModel(name="tremor", tremor=0.25, tremor_frequency=5.0, noise=0.08),
    "sluggish": UserModel(name="sluggish", reaction_delay=0.6, bandwidth=0.7, min_speed=0.2),
    "idle": UserModel(name="idle", behaviour="idle"),
    "stubborn": UserModel(name="stubborn", behaviour="stubborn"),
}
"""The bundled user models."""


def parse_user_model(text: str) -> UserModel:
    """``NAME`` or ``NAME:key=value,key=value`` (fields of :class:`UserModel`).

    Raises:
        UsageError: An unknown model or field, or a value that is not a number.
    """
    name, _, rest = text.partition(":")
    base = USER_MODELS.get(name.strip())
    if base is None:
        raise UsageError(
            f"unknown user model '{name}'; models: {', '.join(USER_MODELS)} "
            "(optionally NAME:key=value,...)"
        )
    fields = {f.name: f for f in dataclasses.fields(UserModel) if f.name not in ("name",)}
    changes: dict[str, Any] = {}
    for item in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, value = item.partition("=")
        key = key.strip()
        if not eq or key not in fields:
            raise UsageError(
                f"user model '{name}': '{item}' is not key=value with a key of " + ", ".join(fields)
            )
        if fields[key].type in ("str", str):  # behaviour, push: words
            changes[key] = value.strip()
            continue
        try:
            changes[key] = float(value)
        except ValueError:
            raise UsageError(f"user model '{name}': {key}={value!r} is not a number") from None
    return dataclasses.replace(base, **changes)


# --- goals of states the events alone do not explain ---------------------------------------


@dataclass(frozen=True)
class Goal:
    """Raise ``measure`` by ``target`` from its value on entering the state (``relative``) or
    to ``target``; then hold still ``hold`` seconds and press the trigger."""

    measure: Measure
    target: float
    hold: float = 0.5
    relative: bool = True
    steer: Measure | None = None
    """The cost whose gradient gives the direction (default: ``-measure``)."""

    @classmethod
    def from_spec(cls, spec: Mapping[str, Any], spots: Mapping[str, Array]) -> Goal:
        """A goal of a compiled state's ``user.goal``."""
        steer = spec.get("steer")
        return cls(
            measures.measure(spec["measure"], spots),
            float(spec["by"] if "by" in spec else spec["to"]),
            hold=float(spec["hold"]),
            relative="by" in spec,
            steer=None if steer is None else measures.cost(steer, spots),
        )


@dataclass(frozen=True)
class Intent:
    """What the person wants at one step."""

    u: Array
    """The ideal input (each entry in [-1, 1])."""
    trigger: bool = False
    """Whether they want to press the trigger now."""
    why: str = ""
    """What they are doing, for the record (``distance ee->object.grasp_side 0.132 m``)."""
    towards: Array | None = None
    """The input that takes the EE straight to the nearest part of the person's body (asked
    for by a user who pushes there: :attr:`UserModel.push`)."""


class IntentModel:
    """The person's intent in a running template (see the module docstring).

    Args:
        interpreter: The running template's interpreter (read, never stepped here).
        joints: Binding -> ``(kind, origin, axis)`` of a grasped articulated object: its joint
            frame's origin and axis in the base frame (``prismatic`` or ``revolute``).
        spots: Binding -> where the bound object stood when it was last picked up (base frame
            xyz of its origin), for the ``spot`` measure (putting it back there).
    """

    def __init__(
        self,
        interpreter: SctInterpreter,
        *,
        joints: Mapping[str, tuple[str, Array, Array]] | None = None,
        spots: Mapping[str, Array] | None = None,
        slow_down: float = 0.05,
        min_speed: float = 0.3,
        seen: FrameContext | None = None,
        body: Callable[[Array], float] | None = None,
    ) -> None:
        self.it = interpreter
        self.body = body
        """The distance of an EE pose (base frame) to the person's body: when given, every
        intent carries :attr:`Intent.towards`."""
        self.seen = interpreter.ctx if seen is None else seen
        """Where the person's goals and aims are measured: the world as they see it (the
        robot's own model, the interpreter's, unless the robot's world state is perceived)."""
        self.joints = dict(joints or {})
        self.spots = {b: np.asarray(p, float) for b, p in (spots or {}).items()}
        self._user: dict[str, tuple[Goal | None, Measure | None]] = {}
        """State -> its declared goal and aim, built on first entering it."""
        self.slow_down, self.min_speed = slow_down, min_speed
        self.to_end = _steps_to_end(interpreter.fsm)
        self._start_p = np.array(interpreter.x[:3, 3], dtype=float)
        self._frames = self.joints
        """The joint frames in the base frame as it is now (see :meth:`observe`)."""
        self._ref_p = self._start_p
        """Where the EE started, the zero of a revolute joint's angle, in the base frame now."""
        self.measured_x: Array | None = None
        """The measured EE pose (base frame) of :meth:`observe`: goals judge progress by it."""
        self.joint_offsets: dict[str, float] = {}
        """Binding -> measured joint position minus the one the EE pose implies (from
        :meth:`observe`), so a joint cost's threshold is the event's."""
        self._goal_state: str | None = None
        self._goal_start: float | None = None
        self._reached_at: float | None = None

    # -- costs ----------------------------------------------------------------------------
    def _joint_value(self, binding: str, x: Array) -> float | None:
        spec = self._frames.get(binding)
        if spec is None:
            return None
        kind, origin, axis = spec
        r = x[:3, 3] - origin
        if kind == "prismatic":
            return float(r @ axis)
        r = r - (r @ axis) * axis
        ref = self._ref_p - origin
        ref = ref - (ref @ axis) * axis
        return math.atan2(float(axis @ np.cross(ref, r)), float(ref @ r))

    def _cost(self, event: Mapping[str, Any]) -> tuple[Callable[[Array], float], float] | None:
        """``(cost of a pose, cost at which the event fires)`` or ``None`` (nothing to push)."""
        ((kind, v),) = event.items()
        if kind == "distance":
            ctx = self.it.ctx

            def dist(x: Array) -> float:
                return distance(v, ctx, x)

            if "below" in v:
                if (
                    v.get("measure", "position") == "position"
                    and not v.get("axis")
                    and v["from"] == {"robot": "ee"}
                    and v["to"] == self.it.fsm.get("target")
                ):
                    return self._line_up(v["to"]), float(v["below"])
                return dist, float(v["below"])
            return (lambda x: -dist(x)), -float(v["above"])
        if kind == "joint" and v["of"] in self.joints:
            binding = v["of"]

            def joint(x: Array) -> float:
                value = self._joint_value(binding, x)
                return 0.0 if value is None else value

            if "above" in v:
                return (lambda x: -joint(x)), -float(v["above"]) + self._joint_offset(binding)
            return joint, float(v["below"]) - self._joint_offset(binding)
        if kind in ("any", "all"):
            for part in v:
                found = self._cost(part)
                if found is not None:
                    return found
        return None

    def _line_up(self, ref: Mapping[str, Any]) -> Callable[[Array], float]:
        """Towards the task's target frame F the way one threads a hand onto a grasp: along its
        approach axis (x), lining up with the axis first: ``3 |r_⊥| + |r·x|``, ``r = p − p_F``."""
        ctx = self.it.ctx

        def cost(x: Array) -> float:
            f = ctx.resolve(ref, x)
            r = x[:3, 3] - f[:3, 3]
            along = float(r @ f[:3, 0])
            lateral = se3.norm(r - along * f[:3, 0])
            return 3.0 * lateral + abs(along)

        return cost

    def _joint_offset(self, binding: str) -> float:
        return self.joint_offsets.get(binding, 0.0)

    def observe(
        self,
        measured_x: Array,
        joints: Mapping[str, float],
        base_motion: Array | None = None,
    ) -> None:
        """What the person sees this step: the measured EE pose (base frame) and the joint
        positions of the bound articulated objects.

        Args:
            base_motion: ``T_{b b0}``, the start's base frame in the base frame now, when the
                wheelchair has moved since the task started: the joints are fixed in the
                world, so their frames move the other way in the base frame. Without it, a
                chair driven after the hand (a door pushed open) put the hinge where the
                chair had stood, and the person judged the door's angle about the wrong axis
                (and turned back at 85 degrees).
        """
        self.measured_x = measured_x
        if base_motion is not None:
            rot, shift = base_motion[:3, :3], base_motion[:3, 3]
            self._frames = {
                b: (kind, rot @ origin + shift, rot @ axis)
                for b, (kind, origin, axis) in self.joints.items()
            }
            self._ref_p = rot @ self._start_p + shift
        for binding, q in joints.items():
            implied = self._joint_value(binding, self.it.x)
            if implied is not None:
                self.joint_offsets[binding] = q - implied

    def _declared(self, name: str) -> tuple[Goal | None, Measure | None]:
        """The goal and the aim the state's ``user:`` declares (each ``None`` if not)."""
        found = self._user.get(name)
        if found is None:
            spec = self.it.fsm["states"][name].get("user") or {}
            goal, aim = spec.get("goal"), spec.get("aim")
            found = self._user[name] = (
                None if goal is None else Goal.from_spec(goal, self.spots),
                None if aim is None else measures.cost(aim, self.spots),
            )
        return found

    # -- the intent ---------------------------------------------------------------------------
    def _direction(
        self, state: CompiledState, cost: Callable[[Array], float], remaining: float
    ) -> Array:
        n = self.it.n_inputs
        grad = np.zeros(n)
        with self.it.ctx.steady(), self.seen.steady():  # nothing moves between predictions
            for i in range(n):
                e = np.zeros(n)
                e[i] = 1.0
                grad[i] = cost(self.it.predict(e, state)) - cost(self.it.predict(-e, state))
        norm = se3.norm(grad)
        if norm < 1e-9:
            return np.zeros(n)
        speed = min(1.0, max(self.min_speed, remaining / self.slow_down))
        out: Array = -grad / norm * speed
        return out

    def intent(self, time: float) -> Intent:
        """The intent now (``time`` in s, for the goals' hold timers)."""
        out = self._intent(time)
        body = self.body
        if body is None:
            return out
        state = self.it.states[self.it.state]
        towards = (
            self._direction(state, body, 1.0) if state.mappings else np.zeros(self.it.n_inputs)
        )
        return dataclasses.replace(out, towards=towards)

    def _intent(self, time: float) -> Intent:
        it = self.it
        n = it.n_inputs
        state = it.states[it.state]
        if not state.transitions:
            return Intent(np.zeros(n), why="done")
        if self._goal_state != it.state:
            self._goal_state, self._goal_start, self._reached_at = it.state, None, None
        spec = it.fsm["states"][it.state]["transitions"]
        best = min(spec, key=lambda t: self.to_end.get(t["to"], 10**6))
        event = best["when"]
        goal, aim = self._declared(it.state)
        if goal is not None and has_event(event, "trigger"):
            return self._pursue_goal(goal, state, time)
        if aim is not None and state.mappings:
            ctx = self.seen

            def aimed(x: Array) -> float:
                return aim(x, ctx)

            c = aimed(it.x)
            return Intent(self._direction(state, aimed, max(c, 1e-3)), why=f"aiming {c:.3f}")
        found = self._cost(event)
        if found is None or not state.mappings:
            return Intent(
                np.zeros(n), trigger=has_event(event, "trigger") and goal is None, why="waiting"
            )
        cost, fires_at = found
        c = cost(it.x)
        remaining = max(c - fires_at, 0.0)
        return Intent(self._direction(state, cost, max(remaining, 1e-3)), why=f"cost {c:.3f}")

    def _pursue_goal(self, goal: Goal, state: CompiledState, time: float) -> Intent:
        it = self.it
        n = it.n_inputs
        seen = it.x if self.measured_x is None else self.measured_x
        value = goal.measure(seen, self.seen)  # progress is judged by what the person sees
        if self._goal_start is None:
            self._goal_start = value if goal.relative else 0.0
        progress = value - self._goal_start
        if progress >= goal.target or self._reached_at is not None:
            if self._reached_at is None:
                self._reached_at = time
            waited = time - self._reached_at
            return Intent(
                np.zeros(n),
                trigger=waited >= goal.hold,
                why=f"holding ({waited:.1f} s)",
            )

        steer = goal.steer

        def cost(x: Array) -> float:
            return steer(x, self.seen) if steer is not None else -goal.measure(x, self.seen)

        remaining = goal.target - progress
        return Intent(self._direction(state, cost, remaining), why=f"goal {progress:.3f}")


def _full(u: Array | None, n: int) -> Array:
    """``u`` at full deflection (zeros when there is none)."""
    if u is None:
        return np.zeros(n)
    norm = se3.norm(u)
    return np.zeros(n) if norm < 1e-9 else np.asarray(u, float) / norm


class SimulatedUser:
    """Intent → device input with the imperfections of :class:`UserModel`, seeded.

    Call :meth:`command` once per SCT step with the intent of that step. The person's own
    timing (wrong-direction episodes, the trigger, the tremor) runs on a clock of its own that
    advances one step per call: the callers' times restart with every phase (driving,
    reaching, each task), and an episode timed on such a clock outlived its phase. A wrong
    episode begun late in a reach reversed the whole next task: the drawer's and fridge's
    approach timeouts of the kitchen sweep.
    """

    def __init__(self, model: UserModel, n_inputs: int, dt: float, seed: int = 0) -> None:
        self.model, self.n, self.dt = model, int(n_inputs), float(dt)
        self.rng = np.random.default_rng(seed)
        self._phase = self.rng.uniform(0, 2 * math.pi, self.n)
        delay_steps = round(model.reaction_delay / self.dt)
        idle = Intent(np.zeros(self.n))
        self._queue: deque[Intent] = deque([idle] * delay_steps, maxlen=delay_steps + 1)
        self._lpf = np.zeros(self.n)
        self._alpha = (
            1.0 if model.bandwidth <= 0 else 1.0 - math.exp(-2 * math.pi * model.bandwidth * dt)
        )
        self._wrong_until = -1.0
        self._trigger_wanted_at: float | None = None
        self._trigger_until = -1.0
        self._stubborn = self.rng.normal(size=self.n)
        self._stubborn /= max(float(np.linalg.norm(self._stubborn)), 1e-9)
        self.wrong_episodes = 0
        self._steps = 0

    def command(self, intent: Intent, time: float) -> tuple[Array, bool]:
        """``(u, trigger)`` for this step. ``time`` (s, the caller's) is not used for the
        person's own timing, which counts calls (``dt`` each)."""
        del time  # the person's clock: monotonic across the callers' phases
        time = self._steps * self.dt
        self._steps += 1
        m = self.model
        if m.behaviour == "idle":
            return np.zeros(self.n), False
        # a person who pushes at their body does so whenever the arm is theirs (an intent with
        # ``towards``); driving the chair to a task, they drive
        if m.behaviour == "stubborn":
            if m.push != "task":
                if intent.towards is None:
                    return np.asarray(intent.u, float).copy(), False
                return _full(intent.towards, self.n), False
            return self._stubborn.copy(), False
        self._queue.append(intent)
        delayed = self._queue[0]
        if m.push != "task" and delayed.towards is not None:
            ideal = _full(delayed.towards, self.n)
        else:
            ideal = np.asarray(delayed.u, float)
        wrong = m.wrong_rate > 0 and time >= self._wrong_until
        if wrong and self.rng.random() < m.wrong_rate * self.dt:
            self._wrong_until = time + m.wrong_duration
            self.wrong_episodes += 1
        if time < self._wrong_until:
            ideal = -ideal
        self._lpf = self._lpf + self._alpha * (ideal - self._lpf)
        u = self._lpf.copy()
        if m.noise > 0:
            u += self.rng.normal(0.0, m.noise, self.n)
        if m.tremor > 0:
            u += m.tremor * np.sin(2 * math.pi * m.tremor_frequency * time + self._phase)
        # np.clip's result by its two ufuncs (np.clip itself is several Python calls deep)
        np.minimum(np.maximum(u, -1.0, out=u), 1.0, out=u)
        trigger = False
        if delayed.trigger:
            if self._trigger_wanted_at is None:
                self._trigger_wanted_at = time
            if time - self._trigger_wanted_at >= m.trigger_delay - 1e-9:
                self._trigger_until = time + m.trigger_hold
                self._trigger_wanted_at = None
        else:
            self._trigger_wanted_at = None
        if time < self._trigger_until - 1e-9:
            trigger = True
        return u, trigger
