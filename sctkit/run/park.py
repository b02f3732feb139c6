"""The arm's home button between tasks: back out, lift clear of the free objects, and return to
the start posture in joint space (:class:`ArmPark`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sctkit.control.impedance import pose_error
from sctkit.runtime import se3
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.se3 import Array
from sctkit.sim.runner import Park

if TYPE_CHECKING:
    from sctkit.run.simulation import Simulation

PARK_TIME = 3.0
"""Seconds the arm takes back to its start posture (:meth:`Simulation.park`)."""

PARK_SETTLE = 0.5
"""...and then holds it, before Cartesian control resumes."""

PARK_CLEAR = (-0.12, 0.0, 0.08)
"""With the hand empty the park first backs it out by this (m, in the chair's frame: towards
the chair and up), then brings it :data:`PARK_RAISE` above the start posture's hand, both in
Cartesian space, then moves in joint space. From where a place leaves the hand, 8 cm back from
the object along the grasp, the joint path to the start posture swept the fingers through
the object just put down: on kitchen seeds 0 and 1 the bottle was knocked over and off the
table (it then rolled on across the floor) and the mug knocked over (measured)."""

PARK_RAISE = 0.25
"""How far (m) above the start posture's hand the park passes: the empty hand in Cartesian
space (the straight line to the start posture's hand itself passed the fingers over the
bottle's top, kitchen seed 1), the hand holding an object after drinking in joint space, through
the start posture with the hand this much higher, then down into it in :data:`PARK_LOWER` s."""

PARK_CLEARANCE = 0.05
"""How near (m) a joint-space leg of the park may bring the arm, the hand or the object in it to
a free object that is not held, on the straight joint path as the kinematics predict it
(:meth:`Simulation._clearance`). A leg that comes nearer is lifted (:data:`PARK_LIFTS`). After
drinking the arm is on its other elbow branch (a4 through 0, a6 at its limit), and the joint
path back to the start posture swung the hand through the bottle standing beside the mug's
place: it fell on 13 of 20 kitchen seeds (measured; the thumb 2 mm into it, seed 2)."""

PARK_LIFTS = (0.10, 0.20, 0.30)
"""The lifts (m) tried, lowest first, for a leg that comes nearer than :data:`PARK_CLEARANCE`:
the hand first goes this much straight up, same orientation, on its own elbow branch, in
:data:`PARK_LIFT_TIME` s, and the leg's swing across the branches runs from there."""

PARK_LIFT_TIME = 1.0
"""Seconds of the lift's own joint-space leg (:data:`PARK_LIFTS`)."""

PARK_LOWER = 1.5
"""Seconds from the raised start posture down into it (:data:`PARK_RAISE`)."""

PARK_AT = (0.02, math.radians(5.0))
"""Within this (m, rad) of where it backs out to, and of the raised hand pose, the empty hand
goes on (:data:`PARK_CLEAR`)."""

PARK_CLEAR_TIMEOUT = 6.0
"""At most this long (s) for each of the two Cartesian moves (the interpolator's default limits:
0.1 m/s, 0.5 rad/s)."""


Leg = tuple[Array, Array, float]
"""A joint-space leg of the park: from, to (the arm's joints), seconds."""


class ArmPark:
    """The park of one :class:`~sctkit.run.simulation.Simulation` (:meth:`park`)."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self._raised_q = self._raised_home()
        """The start posture with the hand :data:`PARK_RAISE` higher (the held park's via)."""

    def park(self, seconds: float = PARK_TIME, *, back_out: bool = True) -> None:
        """Bring the arm back to its start posture in joint space (the ``home`` keyframe),
        minimum-jerk over ``seconds``, then resume Cartesian control where the hand is.

        What the user's *home* button does between tasks: a 7-DoF arm driven in Cartesian
        space drifts through its null space task after task (a wrist turned half round after
        drinking, the elbow stretched after a place), and a posture that one task left is a
        poor start for the next. With the hand empty it first backs out and comes above the
        start posture's hand in Cartesian space (:meth:`_back_out`): the joint-space path from
        where a place leaves the hand swept the fingers through the object just put down. With
        an object in the hand it goes through the raised start posture (:data:`PARK_RAISE`).
        A joint-space leg that would pass the arm, the hand or the object in it within
        :data:`PARK_CLEARANCE` of a free object lifts the hand first, and is left out
        where no lift clears (:meth:`_lifted`).
        ``back_out=False``: the joint-space move alone."""
        loop = self.sim.loop
        self.sim._rest_platform()
        q0 = self.sim.data.qpos[loop.arm_qpos_index].copy()
        if float(np.abs(self.sim._home_q - q0).max()) < math.radians(2.0):
            return
        index = len(self.sim.results)
        self.sim.events.append((self.sim.time, index, "park"))
        if not back_out:
            legs = [(q0, self.sim._home_q, seconds)]
        elif self.sim.held is None:
            self._back_out(index)
            legs = self._lifted(
                self.sim.data.qpos[loop.arm_qpos_index].copy(), self.sim._home_q, seconds
            )
        else:  # through the raised start posture, then down into it
            legs = self._lifted(q0, self._raised_q, seconds)
            if legs:
                legs.append((self._raised_q, self.sim._home_q, PARK_LOWER))
        for start, goal, duration in legs:
            t0 = next_sct = self.sim.time
            loop.park = Park(t0, duration, start, goal)
            end = t0 + duration + PARK_SETTLE
            while self.sim.time < end - 1e-9:
                if self.sim.time >= next_sct - 1e-9:  # recorded at the SCT rate, like the rest
                    next_sct += 1.0 / SCT_RATE_HZ
                    ee = self.sim.ee_pose()
                    self.sim._sample(
                        index, "park", np.zeros(3), False, ee, ee, self.sim.base_pose()
                    )
                self.sim.advance(min(next_sct, end))
        loop.park = loop.joint_target = None
        pose = self.sim.ee_pose()
        self.sim.interpolator.reset(pose, self.sim.time)
        self.sim.controller.set_target(pose, self.sim.time)

    def _raised_home(self) -> Array:
        """The arm's joints holding the hand :data:`PARK_RAISE` above the start posture's, same
        orientation (:meth:`_lift` from the data's posture)."""
        return self._lift(self.sim.data.qpos[self.sim.loop.arm_qpos_index], PARK_RAISE)

    def _held_offset(self) -> tuple[int, Array] | None:
        """A free object in the hand: its free joint's ``qpos`` address and its pose in the
        hand body's frame, as its weld holds it (None with the hand empty or on a handle)."""
        if self.sim.held is None or self.sim.held not in self.sim._free_geoms:
            return None
        m, d = self.sim.model, self.sim.data
        obj = next(iter(self.sim._graspable[self.sim.held][0]))
        t_hand = se3.make(np.array(d.xpos[self.sim._hand]), np.array(d.xquat[self.sim._hand]))
        rel = se3.inverse(t_hand) @ se3.make(np.array(d.xpos[obj]), np.array(d.xquat[obj]))
        return int(m.jnt_qposadr[m.body_jntadr[obj]]), rel

    def _scratch(self, q: Array, held: tuple[int, Array] | None = None) -> Any:
        """A scratch copy of the data, its kinematics at the arm's joints ``q``; with
        ``held`` (:meth:`_held_offset`) the object in the hand moved with it."""
        m, d = self.sim.model, self.sim._scratch_data
        d.qpos[:] = self.sim.data.qpos
        d.qpos[self.sim.loop.arm_qpos_index] = q
        mujoco.mj_kinematics(m, d)
        if held is not None:
            adr, rel = held
            t = se3.make(np.array(d.xpos[self.sim._hand]), np.array(d.xquat[self.sim._hand])) @ rel
            d.qpos[adr : adr + 3] = t[:3, 3]
            d.qpos[adr + 3 : adr + 7] = se3.matrix_to_quat(t[:3, :3])
            mujoco.mj_kinematics(m, d)
        return d

    def _lift(self, q: Array, dz: float) -> Array:
        """The arm's joints holding the hand ``dz`` higher than the joints ``q`` hold it, same
        orientation: damped least squares on MuJoCo's kinematics (a scratch copy of the data,
        the chair where it is) on the controller's pose error, started from ``q`` (so on its
        elbow branch), within the joint ranges."""
        m = self.sim.model
        d = self._scratch(q)
        arm_q, arm_v = self.sim.loop.arm_qpos_index, self.sim.loop.arm_dof_index
        lo, hi = m.jnt_range[[int(j) for j in m.dof_jntid[arm_v]]].T
        goal = np.eye(4)
        goal[:3, :3] = d.site_xmat[self.sim._ee].reshape(3, 3)
        goal[:3, 3] = d.site_xpos[self.sim._ee]
        goal[2, 3] += dz
        pose, jp, jr = np.eye(4), np.zeros((3, m.nv)), np.zeros((3, m.nv))
        for _ in range(50):
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            pose[:3, :3] = d.site_xmat[self.sim._ee].reshape(3, 3)
            pose[:3, 3] = d.site_xpos[self.sim._ee]
            err = -pose_error(pose, goal)
            if se3.norm(err) < 1e-6:
                break
            mujoco.mj_jacSite(m, d, jp, jr, self.sim._ee)
            jac = np.vstack([jp[:, arm_v], jr[:, arm_v]])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), err)
            d.qpos[arm_q] = np.clip(d.qpos[arm_q] + dq, lo, hi)
        out: Array = d.qpos[arm_q].copy()
        return out

    def _clearance(self, start: Array, goal: Array, samples: int = 30) -> float:
        """The least distance (m, at most 0.2) between the arm, the hand and the object in it
        and the free objects not held, over the straight joint path ``start`` → ``goal``
        (``samples`` postures, the chair and the objects where they are)."""
        m = self.sim.model
        movers = [int(g) for g in self.sim._arm_geoms]
        obstacles: list[int] = []
        for inst, (geoms, _, _) in self.sim._free_geoms.items():
            (movers if inst == self.sim.held else obstacles).extend(int(g) for g in geoms)
        held = self._held_offset()
        least, distmax, ft = 0.2, 0.2, np.zeros(6)
        for s in np.linspace(0.0, 1.0, samples):
            d = self._scratch(start + s * (goal - start), held)
            for g in movers:
                for o in obstacles:
                    least = min(least, mujoco.mj_geomDistance(m, d, g, o, distmax, ft))
        return least

    def _lifted(self, start: Array, goal: Array, seconds: float) -> list[Leg]:
        """The joint-space leg ``start`` → ``goal`` as it is if it keeps :data:`PARK_CLEARANCE`
        from the free objects, else after the lowest of :data:`PARK_LIFTS` with which both legs
        do; if none does, no leg: the arm stays where it is, short of its start posture, rather
        than sweep through an object (kitchen seed 16: the chair left beside the table after
        the fridge, every lift still passed the thumb through the bottle)."""
        if self._clearance(start, goal) >= PARK_CLEARANCE:
            return [(start, goal, seconds)]
        for dz in PARK_LIFTS:
            up = self._lift(start, dz)
            if min(self._clearance(start, up), self._clearance(up, goal)) >= PARK_CLEARANCE:
                return [(start, up, PARK_LIFT_TIME), (up, goal, seconds)]
        return []

    def _back_out(self, index: int) -> None:
        """The empty hand backs out by :data:`PARK_CLEAR`, then goes to :data:`PARK_RAISE` above
        where the start posture holds it, both in Cartesian space at the interpolator's limits,
        each until the hand is within :data:`PARK_AT` of it (at most
        :data:`PARK_CLEAR_TIMEOUT`), recorded as part of the park."""
        t_base = self.sim.base_pose()
        cleared = self.sim.ee_pose()
        cleared[:3, 3] += t_base[:3, :3] @ np.asarray(PARK_CLEAR)
        raised = self.sim._home_ee.copy()
        raised[2, 3] += PARK_RAISE
        targets = [cleared, t_base @ raised]
        for target in targets:
            end = self.sim.time + PARK_CLEAR_TIMEOUT
            while self.sim.time < end - 1e-9:
                ee = self.sim.ee_pose()
                off, turn = se3.distance(ee, target)
                if off <= PARK_AT[0] and turn <= PARK_AT[1]:
                    break
                self.sim.interpolator.set_target(target, self.sim.time)
                self.sim._sample(index, "park", np.zeros(3), False, target, ee, t_base)
                self.sim.advance(min(self.sim.time + 1.0 / SCT_RATE_HZ, end))
