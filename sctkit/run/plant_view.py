"""The simulated plant as success checks read it (:class:`sctkit.run.success.Plant`)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sctkit.run.success import Contact
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array
from sctkit.sim.scene import SceneError

if TYPE_CHECKING:
    from sctkit.run.simulation import Simulation

__all__ = ["PlantView"]


def _subtree(m: Any, root: int) -> set[int]:
    """The body ``root`` and every body below it."""
    out = {root}
    for b in range(root + 1, m.nbody):  # MuJoCo orders bodies parents first
        if int(m.body_parentid[b]) in out:
            out.add(b)
    return out


class PlantView:
    """World-frame poses, joints, the hand and contacts of one :class:`Simulation`.

    Args:
        sim: The simulation.
        parts: Robot part -> the bodies naming it (each with the bodies below it), from the
            robot file's ``parts``.
    """

    def __init__(self, sim: Simulation, parts: dict[str, tuple[str, ...]]) -> None:
        self.sim = sim
        m = sim.model
        self._offsets: dict[tuple[str, str], Array] = {}
        robot = set(sim._robot_bodies)
        body_parts: dict[int, set[str]] = {b: {"robot"} for b in robot}
        for part, bodies in parts.items():
            for name in bodies:
                b = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name))
                if b < 0:
                    raise SceneError(f"robot part '{part}': the robot model has no body '{name}'")
                for sub in _subtree(m, b):
                    body_parts.setdefault(sub, {"robot"}).add(part)
        self._parts = {b: frozenset(p) for b, p in body_parts.items()}
        self._geom_names: dict[int, str] = {}
        self._bodies: dict[str, tuple[set[int], set[int]]] = {}
        """Instance -> (its fixed bodies, its moving bodies)."""
        for inst, so in sim.scene.objects.items():
            moving = set() if so.moving_body_id is None else _subtree(m, so.moving_body_id)
            self._bodies[inst] = (_subtree(m, so.body_id) - moving, moving)

    @property
    def time(self) -> float:
        return self.sim.time

    @property
    def held(self) -> str | None:
        return self.sim.held

    def object_pose(self, instance: str) -> Array:
        return self.sim.scene.object_pose(self.sim.data, instance)

    def frame_pose(self, instance: str, frame: str) -> Array:
        offset = self._offsets.get((instance, frame))
        if offset is None:  # parsed once, used every SCT step
            data = self.sim.lib.objects[self.sim.world.object(instance).object]
            offset = self._offsets[instance, frame] = se3.from_json(data["frames"][frame])
        pose: Array = self.object_pose(instance) @ offset
        return pose

    def robot_frame_pose(self, name: str) -> Array:
        if name == "ee":
            return self.sim.ee_pose()
        fixed = self.sim.lib.robot_frames.get(name)
        if fixed is None:
            raise SceneError(f"robot frame '{name}' moves and is not measured in the simulation")
        pose: Array = self.sim.base_pose() @ fixed
        return pose

    def joint_position(self, instance: str) -> float:
        return self.sim.scene.joint_position(self.sim.data, instance)

    def object_speed(self, instance: str) -> float:
        so = self.sim.scene.objects[instance]
        if so.kind != "free" or so.dof_adr is None:
            return 0.0
        return float(np.linalg.norm(self.sim.data.qvel[so.dof_adr : so.dof_adr + 3]))

    def attribute(self, instance: str, name: str) -> Any:
        data = self.sim.lib.objects[self.sim.world.object(instance).object]
        return (data.get("attributes") or {}).get(name)

    def _geom(self, g: int) -> str:
        """A geom's name as a message gives it (looked up once per geom)."""
        name = self._geom_names.get(g)
        if name is None:
            m = self.sim.model
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or (
                f"a geom of {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g]))}"
            )
            self._geom_names[g] = name
        return name

    def robot_contacts(self, instance: str) -> Iterator[Contact]:
        m, d = self.sim.model, self.sim.data
        fixed, moving = self._bodies[instance]
        mine = fixed | moving
        for c in d.contact[: d.ncon]:
            if c.dist > 0:
                continue
            g1, g2 = int(c.geom1), int(c.geom2)
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            for rg, rb, og, ob in ((g1, b1, g2, b2), (g2, b2, g1, b1)):
                parts = self._parts.get(rb)
                if parts is not None and ob in mine:
                    yield Contact(self._geom(rg), parts, self._geom(og), ob in moving)
