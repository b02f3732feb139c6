"""A run's world state from perception (``sct run --perception sim``), not from the simulator.

:class:`PerceivedWorld` gives the simulation (:meth:`Simulation._sync_world
<sctkit.run.simulation.Simulation._sync_world>`) what it takes from the world at each SCT step:

- **the chair's pose** from the wheel odometry (:class:`~sctkit.perception.odometry.WheelOdometry`
  on the wheel hinges' angles: quantised, miscalibrated, slipping; the heading from a yaw
  gyro's rate, biased and noisy), so it drifts;
- **the free objects' poses** from anchoring (:class:`~sctkit.perception.anchoring.Anchoring`)
  of what the camera sees, at :data:`RATE_HZ` of simulated time: render, detect, localize,
  anchor into the run's world state. The world file's instances are the prior map: adopted as
  anchors, moved when seen (the scenario's tasks name them). An anchor the arm hides (its
  projection on the robot's pixels) keeps its pose; one out of view does not age; one a task
  binds is never forgotten. A held object follows the hand at the grasp the anchored pose gave;
- **fixtures** (furniture, drawers, doors) where the world file maps them, through the
  odometry, corrected by each sighting of their handle (:meth:`PerceivedWorld._relocate_fixtures`);
  a moving part's handle where its articulation puts it at the measured joint position (the
  object database's kinematics and the joint's encoder, not a pose).

The control side is the robot's own: commands in the base frame reach the arm as they do
without perception. :meth:`PerceivedWorld.errors` is what the run's summary reports: per
object, the anchored pose's position and angle error against the truth over the run.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from sctkit.perception.camera import pixel_of
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = ["RATE_HZ", "PerceivedWorld"]

RATE_HZ = 5.0
"""Perception cycles per simulated second (each ~40 ms on one core)."""
RELOCATE_GAIN = 0.3
"""How far a fixture moves towards where a sighting of its handle puts it, once it has been
in view a while; the first sightings after :data:`REACQUIRE` s unseen are averaged (the n-th
moves it 1/n of the way): the chair drifted meanwhile, by up to tens of centimetres."""
REACQUIRE = 2.0
"""A fixture's handle unseen this long (s) is reacquired (see :data:`RELOCATE_GAIN`)."""
IN_HAND_GAIN = 0.3
"""How far a held object's grasp moves towards where a sighting in the hand puts it."""
MAX_IN_HAND = (0.03, math.radians(15))
"""A sighting in the hand further than this (m, rad) from the believed grasp is not taken."""
HAND_NEAR = 0.2
"""A handle sighting with the hand this near (m) is not taken: the hand hides part of the
thin bar, and the fit slides along what is left (the fridge 4-10 cm off after its swing)."""
MAX_RELOCATION = 0.5
"""A handle sighting further than this (m) from where its fixture is mapped is not its (the
odometry drifts 5-10 % of the way driven: 15-30 cm from the table to the door)."""


class PerceivedWorld:
    """Odometry and anchoring for a :class:`~sctkit.sim.plant.Plant` (see the module)."""

    def __init__(self, plant: Any, *, seed: int = 0, rate_hz: float = RATE_HZ) -> None:
        import mujoco

        from sctkit.control.platform import DiffDrive
        from sctkit.perception.anchoring import Anchoring
        from sctkit.perception.odometry import WheelOdometry
        from sctkit.perception.parameters import anchoring_parameters, odometry_parameters
        from sctkit.perception.pipeline import ScenePerception

        self.plant = plant
        self.perception = ScenePerception(plant, seed=seed)
        self.anchoring = Anchoring(
            plant.world, anchoring_parameters(plant.lib), categories=self.perception.movable
        )
        m = plant.model
        self._wheels = [
            int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)])
            for n in ("wheel_l", "wheel_r")
        ]
        q = plant.data.qpos
        self.odometry = WheelOdometry(
            DiffDrive.from_model(m),
            plant.base_pose(),
            odometry_parameters(plant.lib),
            phi=(float(q[self._wheels[0]]), float(q[self._wheels[1]])),
            axle=plant._axle,
        )
        self._yaw = _heading(plant.base_pose())
        self._t = plant.time
        self.period = 1.0 / rate_hz
        self._next = plant.time
        self._errors: dict[str, list[tuple[float, float]]] = {}
        self.last: Any = None
        """The latest :class:`~sctkit.perception.pipeline.Cycle` (the tablet's camera panel)."""
        self.seen: Any = None
        """The running task's frames as the simulator has them (a
        :class:`~sctkit.runtime.frames.FrameContext`): what the simulated person sees."""
        self.grasped: set[str] = set()
        """Instances whose grasp was measured when the hand closed on them (the simulation's)."""
        self.cycles = 0
        self.relocations = 0
        """Fixture corrections from their handles' sightings."""
        self._sighted: dict[str, tuple[float, int]] = {}
        """Fixture -> when its handle was last sighted, and sightings since reacquired."""
        self.in_hand = 0
        """Grasp corrections from sightings of the held object in the hand."""
        self.ms = 0.0
        """Wall milliseconds spent in perception cycles."""

    def close(self) -> None:
        self.perception.close()

    def base(self) -> Array:
        """``T_world_base`` from odometry, the wheels read now."""
        plant = self.plant
        q = plant.data.qpos
        yaw = _heading(plant.base_pose())  # what the yaw gyro integrates, with its errors
        turn = math.remainder(yaw - self._yaw, math.tau)
        dt = max(0.0, plant.time - self._t)
        self._yaw, self._t = yaw, plant.time
        return self.odometry.update(
            float(q[self._wheels[0]]), float(q[self._wheels[1]]), turn=turn, dt=dt
        )

    def step(self, in_task: Mapping[str, str], t_world_base: Array) -> None:
        """A perception cycle, if one is due (``in_task``: the running task's bindings)."""
        plant = self.plant
        if plant.time < self._next - 1e-9:
            return
        import time

        self._next += self.period * max(1, math.floor((plant.time - self._next) / self.period) + 1)
        t0 = time.perf_counter()
        t_base_ee = se3.inverse(plant.base_pose()) @ plant.ee_pose()  # the arm's kinematics
        world = plant.world
        held = {
            o.object: (name, t_base_ee @ o.T_ee_obj)
            for name, o in world.objects.items()
            if o.held_by is not None and o.T_ee_obj is not None
        }
        cycle = self.last = self.perception.cycle({k: p for k, (_, p) in held.items()})
        frame = cycle.frame
        occluded = []
        for name, obj in world.objects.items():
            if obj.pose is None or frame.robot is None:
                continue
            uv = pixel_of(frame, t_world_base, obj.pose[:3, 3])
            if uv is not None and frame.robot[uv[1], uv[0]]:
                occluded.append(name)

        def in_view(xyz: Array) -> bool:
            return pixel_of(frame, t_world_base, xyz) is not None

        self.anchoring.update(
            plant.time,
            t_world_base,
            cycle.observations(),
            in_task=set(in_task.values()),
            occluded=occluded,
            in_view=in_view,
            T_base_ee=t_base_ee,
        )
        self._relocate_fixtures(cycle, t_world_base, t_base_ee)
        for loc in cycle.accepted:  # an object seen in the hand: how it sits there now
            if not loc.in_hand or loc.detection.category not in held or loc.pose is None:
                continue
            name, _ = held[loc.detection.category]
            obj = world.object(name)
            if obj.held_by is None or obj.T_ee_obj is None:
                continue
            seen = se3.inverse(t_base_ee) @ loc.pose
            jump = se3.distance(seen, obj.T_ee_obj)
            if jump[0] > MAX_IN_HAND[0] or jump[1] > MAX_IN_HAND[1]:
                continue  # a fit that slid onto the fingers or the arm, not a slip in the hand
            world.attach(name, obj.held_by, _blend(obj.T_ee_obj, seen, IN_HAND_GAIN))
            self.in_hand += 1
        self.ms += (time.perf_counter() - t0) * 1e3
        self.cycles += 1
        self._measure()

    def _relocate_fixtures(self, cycle: Any, t_world_base: Array, t_base_ee: Array) -> None:
        """A fixture whose handle is seen is moved to where the handle says it is: its origin
        = the handle's world pose (through odometry) @ the handle's pose on the fixture at
        its joint's position (the object database's kinematics). Upright, filtered
        (:data:`RELOCATE_GAIN`): the map corrected by what is seen. Not while the hand holds the
        handle or is at it (:data:`HAND_NEAR`)."""
        plant = self.plant
        world = plant.world
        for loc in cycle.accepted:
            d = loc.detection
            if d.part != "handle" or loc.pose is None:
                continue
            mine = [
                n
                for n, o in world.objects.items()
                if o.object == d.category and o.pose is not None and n in plant._moving
            ]
            if not mine:
                continue
            seen = t_world_base @ loc.pose
            name = min(mine, key=lambda n: se3.norm(world.object(n).pose[:3, 3] - seen[:3, 3]))
            if plant.held == name or se3.norm(loc.pose[:3, 3] - t_base_ee[:3, 3]) < HAND_NEAR:
                continue  # in the hand, or at it: the hand says where the handle is
            t_obj_handle = plant.handle_in_object(name)  # the kinematics
            measured = seen @ se3.inverse(t_obj_handle)
            old = world.object(name).pose
            if se3.norm(measured[:3, 3] - old[:3, 3]) > MAX_RELOCATION:
                continue  # not this fixture's handle, or a bad fit
            last, n = self._sighted.get(name, (-math.inf, 0))
            n = 1 if plant.time - last > REACQUIRE else n + 1
            self._sighted[name] = (plant.time, n)
            gain = max(RELOCATE_GAIN, 1.0 / n)
            yaw_old, yaw_new = _heading(old), _heading(measured)
            yaw = yaw_old + gain * math.remainder(yaw_new - yaw_old, math.tau)
            pose = np.array(old, dtype=float)
            pose[:3, :3] = (
                se3.rpy_matrix(0.0, 0.0, yaw) @ se3.rpy_matrix(0.0, 0.0, -yaw_old) @ (old[:3, :3])
            )
            pose[:2, 3] = old[:2, 3] + gain * (measured[:2, 3] - old[:2, 3])
            world.move(name, pose)
            self.relocations += 1

    def _measure(self) -> None:
        """The anchored free objects' errors against the truth, now."""
        plant = self.plant
        for inst, target in self.perception.targets.items():
            if target.part != "object" or inst not in plant.world.objects:
                continue
            obj = plant.world.object(inst)
            if obj.pose is None:
                continue
            truth = plant.scene.object_pose(plant.data, inst)
            pose = obj.pose
            if obj.held_by is not None and obj.T_ee_obj is not None:
                pose = (
                    plant.world.T_world_base
                    @ se3.inverse(plant.base_pose())
                    @ (plant.ee_pose() @ obj.T_ee_obj)
                )
            tilt = math.acos(float(np.clip(truth[:3, 2] @ pose[:3, 2], -1.0, 1.0)))
            err = float(np.linalg.norm(truth[:3, 3] - pose[:3, 3]))
            self._errors.setdefault(inst, []).append((err, tilt))

    def errors(self) -> dict[str, dict[str, float]]:
        """Per object: mean and worst position (m) and angle (rad) error of its anchored pose."""
        out = {}
        for inst, errs in sorted(self._errors.items()):
            e = np.asarray(errs)
            out[inst] = {
                "position_mean_m": float(e[:, 0].mean()),
                "position_worst_m": float(e[:, 0].max()),
                "angle_mean_rad": float(e[:, 1].mean()),
                "angle_worst_rad": float(e[:, 1].max()),
                "samples": len(errs),
            }
        return out

    def events(self) -> dict[str, int]:
        """How many anchoring events of each kind the run had."""
        return {str(k): v for k, v in sorted(self.anchoring.counts.items())}


def _blend(a: Array, b: Array, gain: float) -> Array:
    """``gain`` of the way from pose ``a`` to ``b`` (position linearly, rotation by slerp)."""
    out = np.array(a, dtype=float)
    out[:3, 3] = a[:3, 3] + gain * (b[:3, 3] - a[:3, 3])
    q = se3.slerp(se3.matrix_to_quat(a[:3, :3]), se3.matrix_to_quat(b[:3, :3]), gain)
    out[:3, :3] = se3.quat_to_matrix(q)
    return out


def _heading(t: Array) -> float:
    return math.atan2(float(t[1, 0]), float(t[0, 0]))
