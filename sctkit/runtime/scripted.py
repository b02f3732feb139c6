"""A scripted user and scripted sensors that drive any template to its end state.

For tests and benchmarks without physics: at each step the script picks the transition of the
current state that leads soonest to the end state and produces what fires its event. Distance
events are reached by *moving*: the script tries each input direction through the state's own
input mappings and active constraints and takes the one that gets closest, so a template whose
mappings or constraints do not let the user reach a threshold never finishes. Everything else
(the hand's state, forces, sensors, joints, the trigger) is simply read as firing.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Mapping
from typing import Any

import numpy as np

from sctkit.runtime.events import Readings, distance
from sctkit.runtime.interpreter import CompiledState, SctInterpreter
from sctkit.runtime.se3 import AXES, Array


def _steps_to_end(fsm: Mapping[str, Any]) -> dict[str, int]:
    back: dict[str, list[str]] = {s: [] for s in fsm["states"]}
    for s, spec in fsm["states"].items():
        for t in spec["transitions"]:
            back[t["to"]].append(s)
    dist = {fsm["end"]: 0}
    todo = deque([fsm["end"]])
    while todo:
        s = todo.popleft()
        for p in back[s]:
            if p not in dist:
                dist[p] = dist[s] + 1
                todo.append(p)
    return dist


class ScriptedUser:
    """Produces ``(u, readings)`` that drive ``interpreter`` towards its end state."""

    def __init__(self, interpreter: SctInterpreter, *, speed: float = 1.0) -> None:
        self.it = interpreter
        self.speed = speed
        self.to_end = _steps_to_end(interpreter.fsm)
        n = interpreter.n_inputs
        eye = np.eye(n)
        candidates = [np.zeros(n)]
        for i in range(n):
            candidates += [eye[i], -eye[i]]
        for i, j in itertools.combinations(range(n), 2):
            for si, sj in itertools.product((1, -1), repeat=2):
                candidates.append(si * eye[i] + sj * eye[j])
        self.candidates = [c * speed for c in candidates]

    def _transition(self, state: CompiledState) -> Mapping[str, Any]:
        spec = self.it.fsm["states"][state.name]["transitions"]
        best: Mapping[str, Any] = min(spec, key=lambda t: self.to_end.get(t["to"], 10**6))
        return best["when"]  # type: ignore[no-any-return]

    def _predict(self, state: CompiledState, u: Array) -> Array:
        return self.it.predict(u, state)

    def _measure(self, spec: Mapping[str, Any], x: Array) -> float:
        return distance(spec, self.it.ctx, x)

    def _move(self, state: CompiledState, spec: Mapping[str, Any]) -> Array:
        sign = 1.0 if "below" in spec else -1.0
        best, best_u = None, self.candidates[0]
        with self.it.ctx.steady():  # nothing moves between the candidates' predictions
            for u in self.candidates:
                value = sign * self._measure(spec, self._predict(state, u))
                if best is None or value < best - 1e-12:
                    best, best_u = value, u
        return best_u

    def _fire(self, event: Mapping[str, Any], state: CompiledState, out: dict[str, Any]) -> None:
        ((kind, v),) = event.items()
        if kind == "distance":
            out.setdefault("u", self._move(state, v))
        elif kind in {"force", "sensor", "joint"}:
            value = v["below"] * 0.5 - 1e-3 if "below" in v else v["above"] * 1.5 + 1e-2
            if kind == "force":
                axis = AXES[v["axis"]] if v.get("axis") else AXES["x"]
                out["force"] = axis * value
            elif kind == "sensor":
                out.setdefault("sensors", {})[v["name"]] = value
            else:
                out.setdefault("joints", {})[v["of"]] = value
        elif kind == "hand":
            out["hand"] = v
        elif kind == "trigger":
            out["trigger"] = True
        elif kind == "all":
            for part in v:
                self._fire(part, state, out)
        elif kind == "any":
            self._fire(v[0], state, out)
        # timer: wait

    def command(self) -> tuple[Array, Readings]:
        """The user command and readings for the next step."""
        state = self.it.states[self.it.state]
        out: dict[str, Any] = {}
        if state.transitions:
            self._fire(self._transition(state), state, out)
        u = out.pop("u", np.zeros(self.it.n_inputs))
        return u, Readings(**out)
