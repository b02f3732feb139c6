"""Success of a task judged from the physics, not from the state machine.

A template reaching its end state says the user went through it; whether the task was done is
a fact of the simulated world. One :class:`Criterion` per template, updated every SCT step and
asked at the end:

==================  =========================================================================
template            succeeds when
==================  =========================================================================
pick                the object is in the hand (its grasp weld is active) and at least
                    :data:`LIFT_MIN` above where it stood
place, release      the object is out of the hand, upright (within :data:`UPRIGHT_MAX`),
                    at rest, its base within :data:`REST_TOLERANCE` of the surface's top
pour                the bottle tilted past 90°, its tip above the target's rim, and the stream
                    (:mod:`sctkit.sim.stream`: leaving the tip towards the opening, falling
                    ballistically) landing inside the rim, for :data:`POUR_MIN` in all
drink_from_*        the drinking edge (the mug's ``opening``, the bottle's ``tip``) within
                    :data:`MOUTH_RADIUS` of the ``mouth`` frame for :data:`SIP_MIN` in all
open_drawer         the drawer open by at least 15 cm; close_drawer: closed within 1 cm
open_fridge         the door open by at least 60°
open_door           the door open by at least 60°, the chair through the door frame (its centre
                    30 cm past the door plane, between the posts) and no robot geom touching
                    the door on the way but the hand on the leaf or the handle
==================  =========================================================================
"""

from __future__ import annotations

import abc
import math
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sctkit.runtime import se3
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.se3 import Array
from sctkit.runtime.task import TaskRun
from sctkit.sim import stream

if TYPE_CHECKING:
    from sctkit.sim.session import Simulation

__all__ = ["Criterion", "criterion_for"]

LIFT_MIN = 0.03
UPRIGHT_MAX = math.radians(10)
REST_TOLERANCE = 0.01
POUR_MIN = 1.0
MOUTH_RADIUS = 0.08
SIP_MIN = 0.5
DRAWER_OPEN = 0.15
DRAWER_CLOSED = 0.01
DOOR_OPEN = math.radians(60)
DOOR_PAST = 0.3
"""How far (m) the chair's centre must be past the door plane, between the posts."""
SCT_DT = 1.0 / SCT_RATE_HZ


class Criterion(abc.ABC):
    """Watches one task; :meth:`result` says whether the world shows it done, and why not."""

    def __init__(self, sim: Simulation, run: TaskRun) -> None:
        self.sim, self.run = sim, run
        self.obj = run.bindings["object"]
        self._frames: dict[tuple[str, str], Array] = {}

    def update(self, t: float) -> None:  # noqa: B027 - optional hook: most judge at the end
        """Called every SCT step with the task's elapsed time."""

    @abc.abstractmethod
    def result(self) -> tuple[bool, str]:
        """``(done, what the physics shows)``, asked once the end state is reached."""

    # -- helpers
    def pose(self, inst: str) -> Array:
        return self.sim.scene.object_pose(self.sim.data, inst)

    def frame(self, inst: str, name: str) -> Array:
        """World pose of a frame of an instance (static pose for articulated carcasses)."""
        offset = self._frames.get((inst, name))
        if offset is None:  # parsed once, used every SCT step
            data = self.sim.lib.objects[self.sim.world.object(inst).object]
            offset = self._frames[inst, name] = se3.from_json(data["frames"][name])
        return self.pose(inst) @ offset

    def tilt(self, inst: str) -> float:
        z = self.pose(inst)[:3, 2]
        return math.acos(max(-1.0, min(1.0, float(z[2]))))


class _Pick(Criterion):
    def __init__(self, sim: Simulation, run: TaskRun) -> None:
        super().__init__(sim, run)
        self.z0 = float(self.pose(self.obj)[2, 3])

    def result(self) -> tuple[bool, str]:
        rise = float(self.pose(self.obj)[2, 3]) - self.z0
        held = self.sim.held == self.obj
        if held and rise >= LIFT_MIN:
            return True, f"lifted {rise * 100:.1f} cm and held"
        if not held:
            return False, f"'{self.obj}' is not in the hand"
        return False, f"lifted only {rise * 100:.1f} cm (< {LIFT_MIN * 100:.0f} cm)"


class _Place(Criterion):
    def result(self) -> tuple[bool, str]:
        surface = self.run.bindings["surface"]
        top = float(self.frame(surface, "top")[2, 3])
        pose = self.pose(self.obj)
        gap = float(pose[2, 3]) - top
        tilt = self.tilt(self.obj)
        adr = self.sim.scene.objects[self.obj].dof_adr or 0
        speed = float(np.linalg.norm(self.sim.data.qvel[adr : adr + 3]))
        if self.sim.held == self.obj:
            return False, f"'{self.obj}' is still in the hand"
        if abs(gap) > REST_TOLERANCE:
            return False, f"'{self.obj}' is {gap * 100:.1f} cm from the top of '{surface}'"
        if tilt > UPRIGHT_MAX:
            return False, f"'{self.obj}' stands tilted by {math.degrees(tilt):.0f}°"
        if speed > 0.05:
            return False, f"'{self.obj}' is still moving ({speed:.2f} m/s)"
        return True, f"standing on '{surface}' ({gap * 1000:+.0f} mm, {math.degrees(tilt):.0f}°)"


class _Pour(Criterion):
    def __init__(self, sim: Simulation, run: TaskRun) -> None:
        super().__init__(sim, run)
        self.target = run.bindings["target"]
        attrs = sim.lib.objects[sim.world.object(self.target).object].get("attributes", {})
        self.radius = float(attrs.get("radius", 0.04))
        self.poured = 0.0

    def landing(self) -> tuple[float, float] | None:
        """Where the stream lands, as (distance from the opening's axis, drop), or None when
        nothing flows (not tilted past 90°, or the tip below the rim)."""
        if self.tilt(self.obj) <= math.pi / 2:
            return None
        offset = self.frame(self.obj, "tip")[:3, 3] - self.frame(self.target, "opening")[:3, 3]
        miss = stream.miss(offset)
        return None if miss is None else (miss, float(offset[2]))

    def update(self, t: float) -> None:
        hit = self.landing()
        if hit is not None and hit[0] <= self.radius:
            self.poured += SCT_DT

    def result(self) -> tuple[bool, str]:
        if self.poured >= POUR_MIN:
            return True, f"poured over '{self.target}' for {self.poured:.1f} s"
        return False, f"tilted over '{self.target}' for only {self.poured:.1f} s"


class _Drink(Criterion):
    def __init__(self, sim: Simulation, run: TaskRun, edge: str) -> None:
        super().__init__(sim, run)
        self.edge = edge
        self.sipped = 0.0
        self.closest = math.inf

    def update(self, t: float) -> None:
        edge = self.frame(self.obj, self.edge)[:3, 3]
        mouth = self.sim.base_pose() @ self.run.ctx.resolve({"robot": "mouth"}, np.eye(4))
        dist = float(np.linalg.norm(edge - mouth[:3, 3]))
        self.closest = min(self.closest, dist)
        if dist <= MOUTH_RADIUS:
            self.sipped += SCT_DT

    def result(self) -> tuple[bool, str]:
        if self.sipped >= SIP_MIN:
            return True, f"at the mouth for {self.sipped:.1f} s"
        return False, (
            f"at the mouth for only {self.sipped:.1f} s (closest {self.closest * 100:.0f} cm)"
        )


class _Joint(Criterion):
    def __init__(self, sim: Simulation, run: TaskRun, bound: float, above: bool) -> None:
        super().__init__(sim, run)
        self.bound, self.above = bound, above
        jid = sim.scene.objects[self.obj].joint_id
        self.revolute = jid is not None and (
            int(sim.model.jnt_type[jid]) == mujoco.mjtJoint.mjJNT_HINGE
        )

    def value(self) -> float:
        return self.sim.scene.joint_position(self.sim.data, self.obj)

    def _fmt(self, v: float) -> str:
        return f"{math.degrees(v):.0f}°" if self.revolute else f"{v * 100:.1f} cm"

    def result(self) -> tuple[bool, str]:
        v = self.value()
        ok = v >= self.bound if self.above else v <= self.bound
        word = "open" if self.above else "closed to"
        if ok:
            return True, f"{word} {self._fmt(v)}"
        need = f"{'>=' if self.above else '<='} {self._fmt(self.bound)}"
        return False, f"{word} {self._fmt(v)}, needs {need}"


class _Door(_Joint):
    """Open by :data:`DOOR_OPEN`, the chair's centre :data:`DOOR_PAST` past the door plane
    between the posts, and no robot geom touching the door on the way, except the hand (palm,
    fingers): it may touch the leaf and its handle at any time (it pushes and holds them, and
    opening it on the leaf touches it), and the frame until it has let go of the door and moved
    off it (it reaches for the handle beside the post). The first collision is the reason of a
    failure."""

    def __init__(self, sim: Simulation, run: TaskRun) -> None:
        super().__init__(sim, run, DOOR_OPEN, True)
        # the door plane: the carcass origin, its x axis the side the user starts on
        self.door = self.pose(self.obj)
        self._door_inv = se3.inverse(self.door)
        attrs = sim.lib.objects[sim.world.object(self.obj).object].get("attributes", {})
        self.half_width = float(attrs.get("width", 0.9)) / 2
        self.through = False
        so = sim.scene.objects[self.obj]
        m = sim.model
        self._frame = {so.body_id}
        self._moving = {so.moving_body_id} if so.moving_body_id is not None else set()
        self._robot = set(sim._robot_bodies)
        self._hand = set(sim._hand_bodies)
        self._names = {
            g: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom {g}"
            for g in range(m.ngeom)
            if int(m.geom_bodyid[g]) in self._frame | self._moving | self._robot
        }
        self.grasped = self.released = self.clear = False
        """Whether the hand has held the door, let go of it since, and been off it since."""
        self.collision: str | None = None
        """The first collision of the robot with the door (what, when, in which state)."""

    def _robot_geom(self, g: int) -> str:
        name = mujoco.mj_id2name(self.sim.model, mujoco.mjtObj.mjOBJ_GEOM, g)
        if name:
            return str(name)
        body = int(self.sim.model.geom_bodyid[g])
        return f"a geom of {mujoco.mj_id2name(self.sim.model, mujoco.mjtObj.mjOBJ_BODY, body)}"

    def update(self, t: float) -> None:
        base = self.sim.base_pose()[:3, 3]
        local = self._door_inv @ np.append(base, 1.0)
        # the chair's centre DOOR_PAST past the door plane, inside the opening
        if local[0] < -DOOR_PAST and abs(local[1]) < self.half_width:
            self.through = True
        held = self.sim.held == self.obj
        self.released = self.released or (self.grasped and not held)
        self.grasped = self.grasped or held
        if self.collision is None:
            self.collision = self.touching(t)

    def touching(self, t: float) -> str | None:
        """The robot touching the door at this instant (``None``: it does not)."""
        m, d = self.sim.model, self.sim.data
        door = self._frame | self._moving
        hand_on_door = False
        for c in d.contact[: d.ncon]:
            if c.dist > 0:
                continue
            g1, g2 = int(c.geom1), int(c.geom2)
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            for rg, rb, og, ob in ((g1, b1, g2, b2), (g2, b2, g1, b1)):
                if rb not in self._robot or ob not in door:
                    continue
                if rb in self._hand and (ob in self._moving or not self.clear):
                    hand_on_door = True
                    continue  # the hand working at the door: reaching, pushing, holding
                state = self.run.interpreter.state
                return (
                    f"{self._robot_geom(rg)} touched {self._names[og]} at {t:.1f} s "
                    f"(state '{state}')"
                )
        # let go and moved off the door: from now on the hand must not touch it either
        self.clear = self.clear or (self.released and not hand_on_door)
        return None

    def result(self) -> tuple[bool, str]:
        ok, why = super().result()
        if not ok:
            return ok, why
        if self.collision is not None:
            return False, f"{why}, but the robot collided with the door: {self.collision}"
        if not self.through:
            return False, f"{why}, but the wheelchair did not pass through the door frame"
        return True, f"{why}, the wheelchair through the door frame without collision"


def criterion_for(template: str, sim: Simulation, run: TaskRun) -> Criterion:
    """The criterion of a bundled template (an unknown template: the end state suffices)."""
    table: dict[str, Any] = {
        "pick": lambda: _Pick(sim, run),
        "place": lambda: _Place(sim, run),
        "release": lambda: _Place(sim, run),
        "pour": lambda: _Pour(sim, run),
        "drink_from_mug": lambda: _Drink(sim, run, "opening"),
        "drink_from_bottle": lambda: _Drink(sim, run, "tip"),
        "open_drawer": lambda: _Joint(sim, run, DRAWER_OPEN, True),
        "close_drawer": lambda: _Joint(sim, run, DRAWER_CLOSED, False),
        "open_fridge": lambda: _Joint(sim, run, DOOR_OPEN, True),
        "open_door": lambda: _Door(sim, run),
    }
    make = table.get(template)
    if make is None:
        return _EndState(sim, run)
    out: Criterion = make()
    return out


class _EndState(Criterion):
    def result(self) -> tuple[bool, str]:
        return True, "end state reached (no physical criterion for this template)"
