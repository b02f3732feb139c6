"""The SCT interpreter (§2.6.3): one active state, mappings, constraints, events, effects.

Each :meth:`SctInterpreter.step` (30 Hz) takes the user command ``u`` and the readings and:

1. applies the current state's input mappings in order to the previous ``X_sct``
   (Algorithm 1); with a ``max_lead`` and a measured EE pose, pulls the position back to
   within that distance of the measured one (:func:`leash`); then applies the active
   constraints in order (Algorithm 2);
2. evaluates the state's transitions in order; the first whose event fires is taken (at most
   one per step). With a measured EE pose the events also read the sensor ``ee_lag``: the
   distance of the measured EE's position from this step's ``X_sct``, so that a state can
   wait until the hand has got where its constraints put it;
3. on entering a state, applies its PDDL effects to the world state (through ``effects``),
   keeps track of objects the hand grasps or lets go, and publishes the state's robot
   parameters.

A step never raises on bad input: a NaN or missing command or reading holds the last valid
``X_sct`` and says so in :attr:`Step.problems`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np

from sctkit.runtime import se3
from sctkit.runtime.constraints import ActiveConstraint, constraint_from_json
from sctkit.runtime.events import Event, EventInput, Readings, compile_event
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.mappings import InputMapping, mapping_from_json
from sctkit.runtime.se3 import Array

SCT_RATE_HZ = 30.0
"""The SCT step rate of the spec (§2.3.5: T_s = 1/30 s)."""

EffectSink = Callable[[Mapping[str, Any], Mapping[str, str]], None]
"""Receives each effect literal (compiled dict) and the bindings (binding -> instance)."""


@dataclass(frozen=True)
class CompiledState:
    """A state, ready to step."""

    name: str
    mappings: tuple[InputMapping, ...]
    constraints: tuple[ActiveConstraint, ...]
    transitions: tuple[tuple[str, Event], ...]
    effects: tuple[Mapping[str, Any], ...]
    robot: Mapping[str, Any]
    max_lead: float | None = None
    """m: how far X_sct's position may lead the measured EE (None: unbounded)."""


_NO_READINGS = Readings()


class Step(NamedTuple):
    """What one step produced."""

    x: Array
    """``X_sct``: the desired EE pose in the base frame."""
    state: str
    """The active state after the step."""
    entered: str | None
    """The state entered during this step, if a transition fired."""
    finished: bool
    """True once the end state is reached."""
    problems: tuple[str, ...]
    """Why the pose was held (non-finite or missing input), empty when all was well."""


def compile_state(name: str, spec: Mapping[str, Any]) -> CompiledState:
    """A compiled FSM's state dict, with mappings, constraints and events built once."""
    return CompiledState(
        name=name,
        mappings=tuple(mapping_from_json(m) for m in spec.get("input_mappings", [])),
        constraints=tuple(constraint_from_json(c) for c in spec.get("active_constraints", [])),
        transitions=tuple((t["to"], compile_event(t["when"])) for t in spec.get("transitions", [])),
        effects=tuple(spec.get("effects", [])),
        robot=spec.get("robot", {}),
        max_lead=spec.get("max_lead"),
    )


def leash(x: Array, measured: Array, max_lead: float) -> Array:
    """``x`` pulled back towards the measured EE pose when its position lies further than
    ``max_lead`` from the measured one, position and orientation by the same fraction
    ``f = L/‖p − q‖``: ``p ← q + (p − q) f``, ``R ← slerp(R_q, R, f)``.

    The commanded position then never leads the robot by more than ``L``, so the impedance
    force the user's input can build up against something that does not give is at most
    ``K L``; the orientation's lead shrinks with it, so the moment does not wind up either (a
    rotation mapping about a hinge leads in both). With the position alone held back,
    open_door's push_open opened the door to 90-94 degrees on kitchen seeds 0-19; with both,
    to 99-104 degrees (measured).
    """
    p, q = x[:3, 3], measured[:3, 3]
    d = se3.norm(p - q)
    if d <= max_lead:
        return x
    f = max_lead / d
    out = x.copy()
    out[:3, 3] = q + (p - q) * f
    r = se3.slerp(se3.matrix_to_quat(measured[:3, :3]), se3.matrix_to_quat(x[:3, :3]), f)
    out[:3, :3] = se3.quat_to_matrix(r)
    return out


class SctInterpreter:
    """Runs one compiled template for one object (a ``fsm/<template>/<object>.json``)."""

    def __init__(
        self,
        fsm: Mapping[str, Any],
        ctx: FrameContext,
        *,
        bindings: Mapping[str, str] | None = None,
        effects: EffectSink | None = None,
        dt: float = 1.0 / SCT_RATE_HZ,
    ) -> None:
        """Build the interpreter.

        Args:
            fsm: The compiled state machine.
            ctx: Frames of the robot and the bound objects (updated as objects are grasped).
            bindings: Binding name -> world instance, for the effects (default: the names).
            effects: Where state effects go (typically ``WorldState.apply``).
            dt: The step period.
        """
        self.fsm = fsm
        self.ctx = ctx
        self.dt = dt
        self.bindings = dict(bindings or {b: b for b in fsm["bindings"]})
        self._sink = effects
        self.states = {n: compile_state(n, s) for n, s in fsm["states"].items()}
        self.n_inputs = int(fsm["inputs"])
        self.start_state: str = fsm["start"]
        self.end_state: str = fsm["end"]
        self.state: str = self.start_state
        self.x: Array = np.eye(4)
        self.time_in_state = 0.0
        self.history: list[tuple[float, str]] = []
        self.time = 0.0
        self._hand = self._hand_binding()

    def _hand_binding(self) -> str | None:
        """The binding that names the robot's hand in ``grasped <object> <hand>`` effects."""
        for name, cls in self.fsm["bindings"].items():
            if cls == "_hand":
                return str(name)
        return None

    @property
    def robot_parameters(self) -> Mapping[str, Any]:
        """The active state's robot parameters (stiffness, elbow, hand, whole body, ...)."""
        return self.states[self.state].robot

    @property
    def finished(self) -> bool:
        return self.state == self.end_state

    def start(self, x0: Array) -> Step:
        """Enter the start state with the current EE pose ``x0``."""
        self.x = np.array(x0, dtype=float)
        self.time = 0.0
        self.history.clear()
        self._enter(self.start_state)
        return Step(self.x.copy(), self.state, self.state, self.finished, ())

    def _enter(self, name: str) -> None:
        self.state = name
        self.time_in_state = 0.0
        self.history.append((self.time, name))
        for lit in self.states[name].effects:
            self._track_grasp(lit)
            if self._sink is not None:
                self._sink(lit, self.bindings)

    def _track_grasp(self, lit: Mapping[str, Any]) -> None:
        """A grasped object moves with the EE from now on; a released one stays where it is."""
        if lit["predicate"] != "grasped" or len(lit["args"]) != 2:
            return
        obj = lit["args"][0]
        if lit["positive"]:
            self.ctx.held[obj] = se3.inverse(self.x) @ self.ctx.object_pose(obj, self.x)
        elif obj in self.ctx.held:
            self.ctx.objects[obj] = self.ctx.object_pose(obj, self.x)
            del self.ctx.held[obj]

    def predict(self, u: Array, state: CompiledState | None = None) -> Array:
        """``X`` one step ahead with input ``u`` through a state's mappings and constraints
        (the active state's by default), without stepping: how a user learns what an input
        does.

        Raises:
            ValueError, ArithmeticError, LookupError: A degenerate pose (as in :meth:`step`).
        """
        state = self.states[self.state] if state is None else state
        x = self.x
        for m in state.mappings:
            x = m.apply(u, x, self.ctx, self.dt)
        for c in state.constraints:
            x = c.apply(x, self.ctx)
        return x

    def step(self, u: Sequence[float] | Array | None, readings: Readings | None = None) -> Step:
        """One SCT step; see the module docstring. Never raises on bad input."""
        self.time += self.dt
        self.time_in_state += self.dt
        readings = readings or _NO_READINGS
        problems: list[str] = []
        uu = None if u is None else np.asarray(u, dtype=float)
        if uu is None or uu.shape != (self.n_inputs,):
            problems.append(
                f"input must have {self.n_inputs} values, got {'none' if uu is None else uu.size}"
            )
        elif not se3.all_finite(uu):
            problems.append("input is not finite")
        problems += readings.problems()
        if self.finished:
            return Step(self.x.copy(), self.state, None, True, tuple(problems))
        state = self.states[self.state]
        if not problems and uu is not None:
            try:
                x = self.x
                for m in state.mappings:
                    x = m.apply(uu, x, self.ctx, self.dt)
                if state.max_lead is not None and readings.ee is not None:
                    x = leash(x, readings.ee, state.max_lead)
                for c in state.constraints:
                    x = c.apply(x, self.ctx)
            except (ValueError, ArithmeticError, LookupError) as exc:  # a degenerate pose
                problems.append(f"step failed: {exc}")
            else:
                if x is self.x:
                    pass  # nothing moved it: it is as orthonormal as it was
                elif se3.all_finite(x):
                    # re-orthonormalise: thousands of composed rotations drift off SO(3)
                    x = x.copy()
                    x[:3, :3] = se3.quat_to_matrix(se3.matrix_to_quat(x[:3, :3]))
                    self.x = x
                else:
                    problems.append("the step produced a non-finite pose")
        entered = None
        if not problems:
            if readings.ee is not None:  # the sensor ee_lag: the hand from this step's X_sct
                lag = se3.norm(readings.ee[:3, 3] - self.x[:3, 3])
                readings = replace(readings, sensors={**readings.sensors, "ee_lag": lag})
            event_input = EventInput(self.x, self.ctx, readings, self.time_in_state)
            for to, fires in state.transitions:
                if fires(event_input):
                    self._enter(to)
                    entered = to
                    break
        return Step(self.x.copy(), self.state, entered, self.finished, tuple(problems))
