"""Success of a task judged from the plant's state, as the template's ``success:`` declares.

A template reaching its end state says the user went through it; whether the task was done is
a fact of the simulated world. Each compiled check of the template's ``success`` list
(``schemas/template.schema.json#/$defs/success_check``) becomes one :class:`Check`, updated
every SCT step and asked once the end state is reached. The checks read the world through
:class:`Plant` (object and robot frame poses, joint positions, who holds what, contacts), never
through the state machine. A template that declares no check gives the third outcome,
``done``: it ran to its end, and nothing says whether that was a success.

==============  ==================================================================================
check           holds when
==============  ==================================================================================
held            the bound object is in the hand at the end
lifted          its origin is at least ``by`` above where it stood at the task's start, at the end
at_rest         it is out of the hand, its origin within ``within`` of the height of ``on``, its z
                axis within ``upright`` of vertical and its speed below ``speed``, at the end
joint           the articulated object's joint is above (below) the value at the end, or for
                ``for`` seconds in all
near            the two frames' origins are within ``within`` for ``for`` seconds in all
stream          a stream from ``from`` (flowing while its object leans past ``tilt`` with the frame
                above the opening) lands within ``within`` of ``into``'s axis for ``for`` seconds
passed          the robot frame got ``past`` beyond the object frame's y-z plane (along its -x),
                within half of ``width`` of its origin along y, at some moment
no_contact      no robot geom of part ``robot`` touched the object, except as ``allow`` says
==============  ==================================================================================
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, NamedTuple, Protocol

import numpy as np

from sctkit.run import stream
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = [
    "CHECK_BY_KIND",
    "Check",
    "Contact",
    "Outcome",
    "Plant",
    "Success",
]


class Contact(NamedTuple):
    """A robot geom touching an object's geom."""

    robot_geom: str
    """The robot geom's name (or ``a geom of <body>``)."""
    parts: frozenset[str]
    """The robot parts its body belongs to (``robot`` always)."""
    object_geom: str
    moving: bool
    """Whether the object's geom is on its moving part (a door's leaf, a button)."""


class Plant(Protocol):
    """What success checks read of the simulated world (world frame, SI units)."""

    @property
    def time(self) -> float:
        """Simulated time (s)."""

    @property
    def held(self) -> str | None:
        """The instance in the hand, if any."""

    def object_pose(self, instance: str) -> Array:
        """``T_world_obj`` (an articulated object's: its carcass)."""

    def frame_pose(self, instance: str, frame: str) -> Array:
        """The world pose of a frame of an instance."""

    def robot_frame_pose(self, name: str) -> Array:
        """The world pose of a robot frame."""

    def joint_position(self, instance: str) -> float:
        """An articulated instance's joint position (m or rad)."""

    def object_speed(self, instance: str) -> float:
        """The linear speed of an instance's origin (m/s)."""

    def attribute(self, instance: str, name: str) -> Any:
        """An attribute of the instance's database object (``None`` when it has none)."""

    def robot_contacts(self, instance: str) -> Iterable[Contact]:
        """The robot's contacts with the instance's bodies at this instant."""


class Outcome(NamedTuple):
    """How a task ended, as judged from the world."""

    outcome: str
    """``ok``, ``failed`` or ``done`` (its end state reached, no success declared)."""
    reason: str


NO_CRITERION = "no success criterion declared"
"""The reason of the ``done`` outcome."""


def _length(v: float) -> str:
    return f"{v * 100:.1f} cm"


def _angle(v: float) -> str:
    return f"{math.degrees(v):.0f}°"


def _for(what: str, have: float, need: float, best: str = "") -> tuple[bool, str]:
    """The result of a check that needs ``what`` for ``need`` seconds in all (``have``)."""
    if have >= need - 1e-9:
        return True, f"{what} for {have:.1f} s"
    return False, f"{what} for only {have:.1f} s (needs {need:g} s{'; ' + best if best else ''})"


class Check(abc.ABC):
    """One physical check of success (see the module docstring).

    Args:
        spec: The compiled check's body (the value under its kind).
        plant: The world to read.
        bindings: Template binding -> world instance.
    """

    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        self.spec, self.plant, self.bindings = spec, plant, bindings

    def update(self, dt: float, state: str) -> None:  # noqa: B027 - most judge at the end
        """Called every SCT step (``dt`` s since the last; ``state``: for the messages only)."""

    @abc.abstractmethod
    def result(self) -> tuple[bool, str]:
        """``(holds, what the world shows)``, asked once the end state is reached."""

    # -- reading frames
    def pose(self, ref: Mapping[str, Any]) -> Array:
        """The world pose of a compiled frame reference."""
        if "robot" in ref:
            return self.plant.robot_frame_pose(str(ref["robot"]))
        inst = self.bindings[str(ref["object"])]
        frame = ref.get("frame")
        return self.plant.object_pose(inst) if frame is None else self.plant.frame_pose(inst, frame)

    def name(self, ref: Mapping[str, Any]) -> str:
        """How a frame reference reads in a message."""
        if "robot" in ref:
            return f"the robot's '{ref['robot']}'"
        inst = self.bindings[str(ref["object"])]
        frame = ref.get("frame")
        return f"'{inst}'" if frame is None else f"the {frame} of '{inst}'"

    def tilt(self, inst: str) -> float:
        """Angle (rad) of the instance's z axis from vertical."""
        z = float(self.plant.object_pose(inst)[2, 2])
        return math.acos(max(-1.0, min(1.0, z)))


class Held(Check):
    def result(self) -> tuple[bool, str]:
        inst = self.bindings[str(self.spec)]
        if self.plant.held == inst:
            return True, "held"
        return False, f"'{inst}' is not in the hand"


class Lifted(Check):
    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        super().__init__(spec, plant, bindings)
        self.inst = bindings[spec["object"]]
        self.z0 = float(plant.object_pose(self.inst)[2, 3])

    def result(self) -> tuple[bool, str]:
        rise = float(self.plant.object_pose(self.inst)[2, 3]) - self.z0
        by = float(self.spec["by"])
        if rise >= by:
            return True, f"lifted {_length(rise)}"
        return False, f"'{self.inst}' lifted only {_length(rise)} (needs {_length(by)})"


class AtRest(Check):
    def result(self) -> tuple[bool, str]:
        inst = self.bindings[self.spec["object"]]
        on = self.spec["on"]
        gap = float(self.plant.object_pose(inst)[2, 3] - self.pose(on)[2, 3])
        tilt = self.tilt(inst)
        speed = self.plant.object_speed(inst)
        where = self.name(on)
        if self.plant.held == inst:
            return False, f"'{inst}' is still in the hand"
        if abs(gap) > self.spec["within"]:
            return False, f"'{inst}' is {gap * 100:.1f} cm from the height of {where}"
        if tilt > self.spec["upright"]:
            return False, f"'{inst}' stands tilted by {_angle(tilt)}"
        if speed > self.spec["speed"]:
            return False, f"'{inst}' is still moving ({speed:.2f} m/s)"
        return True, f"standing on {where} ({gap * 1000:+.0f} mm, {_angle(tilt)})"


class Joint(Check):
    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        super().__init__(spec, plant, bindings)
        self.inst = bindings[spec["of"]]
        self.above = "above" in spec
        self.bound = float(spec["above" if self.above else "below"])
        self.fmt = _length if spec.get("type") == "prismatic" else _angle
        self.held_for = 0.0
        self.best = -math.inf if self.above else math.inf

    def _holds(self, v: float) -> bool:
        return v >= self.bound if self.above else v <= self.bound

    def update(self, dt: float, state: str) -> None:
        if self.spec.get("for") is None:
            return  # judged at the end alone
        v = self.plant.joint_position(self.inst)
        self.best = max(self.best, v) if self.above else min(self.best, v)
        if self._holds(v):
            self.held_for += dt

    def result(self) -> tuple[bool, str]:
        word = "open" if self.above else "closed to"
        need = f"{'>=' if self.above else '<='} {self.fmt(self.bound)}"
        duration = self.spec.get("for")
        if duration is None:
            v = self.plant.joint_position(self.inst)
            if self._holds(v):
                return True, f"{word} {self.fmt(v)}"
            return False, f"'{self.inst}' {word} {self.fmt(v)}, needs {need}"
        where = f"'{self.inst}' {'beyond' if self.above else 'within'} {self.fmt(self.bound)}"
        best = f"{'furthest' if self.above else 'least'} {self.fmt(self.best)}"
        return _for(where, self.held_for, float(duration), best)


class Near(Check):
    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        super().__init__(spec, plant, bindings)
        self.near_for = 0.0
        self.closest = math.inf

    def update(self, dt: float, state: str) -> None:
        d = se3.norm(self.pose(self.spec["from"])[:3, 3] - self.pose(self.spec["to"])[:3, 3])
        self.closest = min(self.closest, d)
        if d <= self.spec["within"]:
            self.near_for += dt

    def result(self) -> tuple[bool, str]:
        what = f"{self.name(self.spec['from'])} within {_length(self.spec['within'])} of " + (
            self.name(self.spec["to"])
        )
        return _for(what, self.near_for, self.spec["for"], f"closest {_length(self.closest)}")


class Stream(Check):
    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        super().__init__(spec, plant, bindings)
        self.source = bindings[spec["from"]["object"]]
        self.target = bindings[spec["into"]["object"]]
        within = spec.get("within")
        if within is None:  # validation made sure every possible target has one
            within = float(plant.attribute(self.target, "radius"))
        self.within = float(within)
        self.poured = 0.0

    def landing(self) -> float | None:
        """How far from the opening's axis the stream lands; None when nothing flows."""
        if self.tilt(self.source) <= self.spec["tilt"]:
            return None
        offset = self.pose(self.spec["from"])[:3, 3] - self.pose(self.spec["into"])[:3, 3]
        return stream.miss(offset)

    def update(self, dt: float, state: str) -> None:
        hit = self.landing()
        if hit is not None and hit <= self.within:
            self.poured += dt

    def result(self) -> tuple[bool, str]:
        return _for(f"poured into '{self.target}'", self.poured, self.spec["for"])


class Passed(Check):
    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        super().__init__(spec, plant, bindings)
        self._plane_inv = se3.inverse(self.pose(spec["plane"]))
        self.through = False
        self.furthest = -math.inf

    def update(self, dt: float, state: str) -> None:
        p = self.pose(self.spec["frame"])[:3, 3]
        local = self._plane_inv @ np.append(p, 1.0)
        inside = abs(float(local[1])) < self.spec["width"] / 2
        if inside:
            self.furthest = max(self.furthest, -float(local[0]))
        if inside and -float(local[0]) > self.spec["past"]:
            self.through = True

    def result(self) -> tuple[bool, str]:
        what = f"{self.name(self.spec['frame'])} through {self.name(self.spec['plane'])}"
        if self.through:
            return True, what
        got = "" if self.furthest == -math.inf else f"; furthest {_length(self.furthest)}"
        return False, (
            f"{self.name(self.spec['frame'])} did not get {_length(self.spec['past'])} past "
            f"{self.name(self.spec['plane'])} between its sides{got}"
        )


class NoContact(Check):
    """The first contact that is not allowed is kept; an ``until: let_go`` allowance ends
    once the object has been held, let go of, and the allowed part touches it no more."""

    def __init__(self, spec: Mapping[str, Any], plant: Plant, bindings: Mapping[str, str]):
        super().__init__(spec, plant, bindings)
        self.inst = bindings[spec["with"]]
        self.part = str(spec.get("robot", "robot"))
        self.allow = list(spec.get("allow") or [])
        self.grasped = self.released = False
        self.over = [False] * len(self.allow)
        """Per allowance: whether its ``until`` has come."""
        self.collision: str | None = None

    def _allowed(self, c: Contact) -> int | None:
        for i, a in enumerate(self.allow):
            if a["robot"] not in c.parts or self.over[i]:
                continue
            on = a.get("on", "any")
            if on == "any" or (on == "moving") == c.moving:
                return i
        return None

    def update(self, dt: float, state: str) -> None:
        held = self.plant.held == self.inst
        self.released = self.released or (self.grasped and not held)
        self.grasped = self.grasped or held
        touching = [False] * len(self.allow)
        for c in self.plant.robot_contacts(self.inst):
            if self.part not in c.parts:
                continue
            i = self._allowed(c)
            if i is not None:
                touching[i] = True
                continue
            if self.collision is None:
                self.collision = (
                    f"{c.robot_geom} touched {c.object_geom} at {self.plant.time:.1f} s "
                    f"(state '{state}')"
                )
        for i, a in enumerate(self.allow):
            if a.get("until") == "let_go" and self.released:
                # let go: the part may stay on the object only until it has moved off it
                self.over[i] = self.over[i] or not any(
                    touching[j] for j, b in enumerate(self.allow) if b["robot"] == a["robot"]
                )

    def result(self) -> tuple[bool, str]:
        if self.collision is not None:
            return False, f"the robot collided with '{self.inst}': {self.collision}"
        return True, f"no contact with '{self.inst}' but those allowed"


CHECK_BY_KIND: Mapping[str, Callable[[Any, Plant, Mapping[str, str]], Check]] = {
    "held": Held,
    "lifted": Lifted,
    "at_rest": AtRest,
    "joint": Joint,
    "near": Near,
    "stream": Stream,
    "passed": Passed,
    "no_contact": NoContact,
}
"""Check kind (the key in the template's ``success`` list) -> its class."""


class Success:
    """A template's success checks for one task run.

    Args:
        checks: The compiled ``success`` list (``None``: none declared).
        plant: The world.
        bindings: Template binding -> world instance.
    """

    def __init__(
        self,
        checks: Sequence[Mapping[str, Any]] | None,
        plant: Plant,
        bindings: Mapping[str, str],
    ) -> None:
        self.declared = checks is not None
        self.checks: list[Check] = []
        for check in checks or ():
            ((kind, spec),) = check.items()
            self.checks.append(CHECK_BY_KIND[kind](spec, plant, bindings))

    def update(self, dt: float, state: str) -> None:
        for c in self.checks:
            c.update(dt, state)

    def result(self) -> Outcome:
        """Asked once the end state is reached: ``ok`` when every check holds (the first
        that does not is the reason of ``failed``), ``done`` when none is declared."""
        if not self.declared:
            return Outcome("done", NO_CRITERION)
        said: list[str] = []
        for c in self.checks:
            ok, why = c.result()
            if not ok:
                return Outcome("failed", f"{', '.join([*said, why])}" if said else why)
            said.append(why)
        return Outcome("ok", ", ".join(said))
