"""Docking: where the wheelchair should stand for a task, and the simulated person driving it
there (:class:`Driver`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from sctkit.control.velocity_integration import VelocityIntegrator
from sctkit.run.episode import (
    REACH_SPEED,
    ReplayEnded,
    Source,
    Status,
    _model_of,
)
from sctkit.run.person import Intent
from sctkit.runtime import se3
from sctkit.runtime.coordination import Device
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.se3 import Array
from sctkit.runtime.task import TaskRun
from sctkit.sim.plant import (
    _yaw,
)
from sctkit.sim.runner import Ride

if TYPE_CHECKING:
    from sctkit.run.simulation import Simulation

DOCK_X = 1.0
"""At a dock the task's target lies this far ahead of the chair's centre (m, in C): the arm's
base is 0.20 m ahead of it, so the arm reaches the target with room to pull it 0.25 m in."""

DOCK_Y = (-0.60, -0.10)
"""...and this far to the side (m, in C; the arm is on the right, at y = -0.32)."""

DOCK_TOLERANCE = (0.15, math.radians(25.0))
"""A chair within this of a dock (m, rad: the target within ``DOCK_X`` ± 0.15 m ahead and the
approach axis within 25° of the chair's heading) does not drive."""

STAND_TOLERANCE = (0.05, math.radians(5.0))
"""A chair within this (m, rad) of a template's ``dock`` frame does not drive: the dock of a
passage (a door) is on its centre line, with a few centimetres to spare on either side."""

LEAD_IN = 0.4
"""The chair drives to a template's ``dock`` from a stop this far (m) behind it, straight in
along its x axis, so that it hardly turns at the dock: a chair turning in place drifts on its
casters, too far for a dock on a door's centre line."""

LINE_UP_TURN = 0.5
"""...and the user turns it at most at this deflection on the way: turning in place at full
speed (0.5 rad/s) drifts 0.25 m in 60°, at half speed 5 cm (measured)."""

DRIVE_SPEED = (0.25, 0.5)
"""Direct wheelchair control: ``(v, ω)`` at full input (m/s, rad/s)."""

HAND_CLEARANCE = 0.30
"""How close (m) the hand's centre may come to the world's geoms' bounding boxes, as predicted,
while the chair turns in place: the fingers reach 8.5 cm past the palm, and a chair turning on
its casters drifts 0.2-0.3 m from its axle (measured)."""

DRIVING_DEVICES = (Device.ARM, Device.WHEELCHAIR)
"""The devices the simulated person switches between on the drive to a task: the arm to bring
the hand in, the wheelchair to drive (their head switch's presses, through the coordinator);
on the tablet or nothing, someone else's choice, the chair and the arm rest."""

DRIVE_SETTLE = 2.0
"""At most this long (s) the chair is given to come to rest after driving."""

TURN_TOLERANCE = math.radians(2.0)
"""A turn of the chair (to face the next stop, or to a dock's heading) is done when the
chair is within this of the heading. At a passage's dock (a door's: the last turn, onto its
heading) the person turns with care: it is done once the chair stands there..."""

REST_RATE = math.radians(3.0)
"""...turning slower than this (rad/s): the person lets go inside the tolerance and waits for
the chair to stop, then corrects if it coasted out. Ending the turn on the first step inside
it, at 0.3 rad/s, left the chair coasting on for 10 degrees off a door's heading (measured)."""

LINE_LOOKAHEAD = 0.5
"""The last leg to a passage's dock follows the dock's line at the least drive input, aiming
this far (m) down it from the chair. Steering at the dock point from 10 cm off the line
crossed it at 20 degrees and docked 16 cm off on the other side (measured); following the
line at full speed, the person's reaction lagged the chair and it overshot by 7 cm."""

REVERSE_MAX = 0.5
"""A stop less than this far (m) behind the chair is reached backing up, not by turning round
to it and back: after open_drawer the chair has to stand ~0.2 m further from the pulled-out
handle for close_drawer. Turning a full circle for it in front of the open drawer (kitchen
seeds 2 and 16), the arm knocked the drawer 3.5 cm in on the way round (seed 16), and
close_drawer failed on both seeds (measured)."""

TURN_LEAD = 0.5
"""The person judges a turn by where the chair will be this long (s) from now at its present
rate of turn (its coasting, and their own reaction): without it, correcting a coast at the
least input they give overshot again, back and forth by 4 degrees (measured)."""

DRIVE_HAND = np.array([0.70, -0.30, 1.05])
"""Where the user brings the hand (in C) before driving: in and up, above a table's things."""

DRIVE_STALL, DRIVE_PROGRESS = 3.0, 0.03
"""Seconds without the chair getting 3 cm closer (m), driving to a stop, after which the
person takes it as close as it gets (against an obstacle: the leg ends there)."""


class Driver:
    """The chair's docking and driving for one :class:`~sctkit.run.simulation.Simulation`."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim

    def dock(self, target: Array) -> tuple[float, float, float] | None:
        """Where the chair should stand for a task whose target is ``target`` (4×4, world):
        ``(x, y, yaw)`` in the world, facing the target's approach axis with the target
        :data:`DOCK_X` ahead and within :data:`DOCK_Y` to the side (the side nearest to where
        the chair is); ``None`` when the chair stands within :data:`DOCK_TOLERANCE` of that."""
        t_base = self.sim.base_pose()
        yaw = math.atan2(float(target[1, 0]), float(target[0, 0]))
        c, s = math.cos(yaw), math.sin(yaw)
        p = target[:2, 3]
        # the target in a chair frame turned to `yaw` at the chair's position
        rel = p - t_base[:2, 3]
        ahead, side = c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]
        turn = abs(math.remainder(yaw - _yaw(t_base), 2 * math.pi))
        lo, hi = DOCK_Y
        if (
            turn <= DOCK_TOLERANCE[1]
            and abs(ahead - DOCK_X) <= DOCK_TOLERANCE[0]
            and lo - 0.1 <= side <= hi + 0.1
        ):
            return None
        side = min(hi, max(lo, side))
        x = float(p[0] - c * DOCK_X + s * side)
        y = float(p[1] - s * DOCK_X - c * side)
        return x, y, yaw

    def stand(self, pose: Array) -> list[tuple[float, float, float]]:
        """Where the chair drives for a template's ``dock`` frame at ``pose`` (4×4, world):
        ``(x, y, yaw)`` stops, x its heading: none when it stands within
        :data:`STAND_TOLERANCE` of the dock; else the dock, after a stop :data:`LEAD_IN`
        behind it on its x axis unless the chair is on that line already, facing along it."""
        t_base = self.sim.base_pose()
        yaw = math.atan2(float(pose[1, 0]), float(pose[0, 0]))
        heading = np.array([math.cos(yaw), math.sin(yaw)])
        rel = t_base[:2, 3] - pose[:2, 3]
        behind = -float(rel @ heading)
        side = abs(float(rel @ np.array([-heading[1], heading[0]])))
        turn = abs(math.remainder(yaw - _yaw(t_base), 2 * math.pi))
        dock = (float(pose[0, 3]), float(pose[1, 3]), yaw)
        if side <= STAND_TOLERANCE[0] and turn <= STAND_TOLERANCE[1]:
            return [] if abs(behind) <= STAND_TOLERANCE[0] else [dock] if behind > 0 else []
        x, y = pose[:2, 3] - LEAD_IN * heading
        return [(float(x), float(y), yaw), dock]

    def _sweep_hits(self, t_base: Array, x_cmd: Array, angle: float) -> int:
        """How many of the hand's positions, every 5° of a turn in place by ``angle`` (about
        the rear axle), come within :data:`HAND_CLEARANCE` of the world's geoms (their
        bounding boxes): the way a person turns the chair is the way the arm has room."""
        m, d = self.sim.model, self.sim.data
        boxes = []
        for g in range(m.ngeom):
            if int(m.geom_type[g]) == mujoco.mjtGeom.mjGEOM_PLANE:
                continue
            if int(m.geom_bodyid[g]) in self.sim._robot_bodies:
                continue
            rot = d.geom_xmat[g].reshape(3, 3)
            centre = d.geom_xpos[g] + rot @ m.geom_aabb[g, :3]
            half = np.abs(rot) @ m.geom_aabb[g, 3:] + HAND_CLEARANCE
            boxes.append((centre, half))
        if not boxes:
            return 0
        lo = np.array([c - h for c, h in boxes])
        hi = np.array([c + h for c, h in boxes])
        yaw0 = _yaw(t_base)
        pivot = t_base[:2, 3] + self.sim._axle * np.array([math.cos(yaw0), math.sin(yaw0)])
        hand = x_cmd[:3, 3]
        # what the hand is near already (the table it leaves) does not decide the way
        start = (t_base @ np.append(hand, 1.0))[:3]
        away = ~np.all((lo <= start) & (start <= hi), axis=1)
        lo, hi = lo[away], hi[away]
        hits = 0
        for k in range(1, max(2, int(abs(angle) / math.radians(5.0))) + 1):
            yaw = yaw0 + angle * k / max(2, int(abs(angle) / math.radians(5.0)))
            c, s = math.cos(yaw), math.sin(yaw)
            origin = pivot - self.sim._axle * np.array([c, s])
            p = np.array(
                [
                    origin[0] + c * hand[0] - s * hand[1],
                    origin[1] + s * hand[0] + c * hand[1],
                    hand[2],
                ]
            )
            hits += int(np.any(np.all((lo <= p) & (p <= hi), axis=1)))
        return hits

    def _ride(self, x_cmd: Array, legs: Sequence[str]) -> None:
        """One tick while driving: the hand rides with the chair at ``x_cmd`` (base frame).

        The target is re-anchored to the chair at every tick (the interpolator restarted at
        it), not interpolated in the world at its velocity limit: a chair turning at 0.5 rad/s
        moves the hand faster than that, and the world-frame straight line from a lagging hand
        to its target cuts through the chair."""
        if legs and legs[0] != "hand":
            self.sim.interpolator.reset(self.sim.base_pose() @ x_cmd, self.sim.time)
        self.sim.tick()

    def _use(self, device: Device) -> bool:
        """The person's head switch, pressed until ``device`` (one of :data:`DRIVING_DEVICES`)
        is the coordinator's device, when it is the other of them; returns whether it is."""
        coordinator = self.sim.coordinator
        current = coordinator.state.device
        if current is not device and current in DRIVING_DEVICES:
            coordinator.head_switch()  # the presses of one step: the tablet never sees them
            while coordinator.state.device not in DRIVING_DEVICES:
                coordinator.head_switch()
        return coordinator.state.device is device

    def _drive(
        self,
        run: TaskRun,
        dock: tuple[float, float, float],
        *,
        user: Source,
        timeout: float,
        on_line: bool = False,
        careful: bool = False,
    ) -> tuple[bool, str]:
        """The user drives the chair to ``dock`` (direct wheelchair control through the
        platform's admittance): the hand in and up first (:data:`DRIVE_HAND`, direct control
        of the arm), then turn toward the dock, drive there, turn to its heading, the
        coordinator's device the arm and then the wheelchair (the person's head switch, back
        to the arm once the chair is at rest). The arm holds its pose in the chair frame
        meanwhile. ``on_line``: steer onto the dock's line on the
        way (:data:`LINE_UP_TURN`). ``careful`` (a passage's dock): the drive follows the
        dock's line (:data:`LINE_LOOKAHEAD`) until abreast of the dock, and the last turn ends
        with the chair at rest on the heading (:data:`TURN_TOLERANCE`)."""
        model = _model_of(user)
        t_base, t_base_world, ee = self.sim._sync_world(run)
        x_cmd = t_base_world @ ee
        vi = VelocityIntegrator(x_cmd, k_trans=REACH_SPEED)
        # the chair turns in place about its rear axle: steer the axle's midpoint to where it
        # is at the dock, so the last turn leaves it there
        axle = self.sim._axle

        def axle_point(x: float, y: float, yaw: float) -> Array:
            return np.array([x + axle * math.cos(yaw), y + axle * math.sin(yaw)])

        goal = axle_point(*dock)
        yaw0 = _yaw(t_base)
        gap0 = goal - axle_point(float(t_base[0, 3]), float(t_base[1, 3]), yaw0)
        behind = float(gap0 @ [math.cos(yaw0), math.sin(yaw0)]) < 0.0
        # +1 forward, -1 backing up (a stop close behind; not a passage's careful line)
        way_sign = -1.0 if behind and se3.norm(gap0) < REVERSE_MAX and not careful else 1.0
        legs = ["hand", "face", "drive", "heading"]
        yaw_u: float | None = None  # the chair's yaw, unwrapped: a turn may be the long way
        rate = 0.0  # its rate of turn (rad/s), from the last step
        turn_goal: float | None = None
        closest, closer_at = math.inf, self.sim.time  # the drive leg's progress
        dt_sct = 1.0 / SCT_RATE_HZ
        t0 = next_sct = self.sim.time
        index = len(self.sim.results)
        self.sim.events.append((self.sim.time, index, "drive"))
        n_inputs = run.interpreter.n_inputs
        drove = False  # the person switched to the wheelchair
        try:
            while legs:
                now = self.sim.time
                if now >= next_sct - 1e-9:
                    next_sct += dt_sct
                    t_base, t_base_world, ee = self.sim._sync_world(run)
                    yaw = _yaw(t_base)
                    if yaw_u is None:
                        yaw_u = yaw
                    else:
                        turned = math.remainder(yaw - yaw_u, 2 * math.pi)
                        yaw_u += turned
                        rate = turned / dt_sct
                    gap = goal - axle_point(float(t_base[0, 3]), float(t_base[1, 3]), yaw)
                    dist = se3.norm(gap)
                    leg = legs[0]
                    ideal = np.zeros(3)
                    if leg == "hand":
                        d = DRIVE_HAND - x_cmd[:3, 3]
                        n = se3.norm(d)
                        if n < 0.02:
                            legs.pop(0)
                        else:
                            ideal = d / n * min(1.0, max(model.min_speed, n / model.slow_down))
                    else:
                        aim, ahead = gap, 0.0
                        if careful:
                            # onto the dock's line: aim at the point LINE_LOOKAHEAD down the
                            # line from the chair (pure pursuit), not at the dock itself
                            hd = np.array([math.cos(dock[2]), math.sin(dock[2])])
                            ahead = float(gap @ hd)
                            aim = gap - hd * (ahead - LINE_LOOKAHEAD)
                        # the way the chair faces to drive at the aim (away from it backing up)
                        bearing = math.atan2(way_sign * aim[1], way_sign * aim[0])
                        if leg == "drive":
                            err = math.remainder(bearing - yaw, 2 * math.pi)
                        else:
                            if turn_goal is None:  # this turn's way: where the hand has room
                                want = dock[2] if leg == "heading" else bearing
                                if leg == "face" and dist <= 0.05:
                                    want = yaw
                                short = math.remainder(want - yaw, 2 * math.pi)
                                other = short - math.copysign(2 * math.pi, short)
                                way = min(
                                    (short, other),
                                    key=lambda a: (self._sweep_hits(t_base, x_cmd, a), abs(a)),
                                )
                                turn_goal = yaw_u + way
                            err = turn_goal - yaw_u
                        along = way_sign * float(gap @ [math.cos(yaw), math.sin(yaw)])
                        arrived = dist < 0.05 or along < 0.0
                        if leg == "drive" and careful:  # on the line: till abreast of the dock
                            along = ahead  # (less the 3 cm the chair coasts on after)
                            arrived = ahead < 0.03
                        if leg == "drive":
                            if dist < closest - DRIVE_PROGRESS:
                                closest, closer_at = dist, now
                            # stuck (the arm or a caster against an open door): as close as
                            # it gets; the next leg (or the task) goes on from here
                            arrived = arrived or now - closer_at > DRIVE_STALL
                        care = careful and leg != "drive"
                        if care:  # judged TURN_LEAD ahead; done once at rest inside it
                            ahead_err = err - TURN_LEAD * rate
                            hands_off = abs(ahead_err) < TURN_TOLERANCE
                            done = hands_off and abs(err) < TURN_TOLERANCE
                            done = done and abs(rate) < REST_RATE
                            err = ahead_err
                        else:
                            hands_off = done = (
                                arrived if leg == "drive" else abs(err) < TURN_TOLERANCE
                            )
                        if done:
                            legs.pop(0)
                            turn_goal = None
                        elif not hands_off:  # (hands off: the chair comes to rest)
                            turn = min(1.0, max(model.min_speed, abs(err) / 0.4))
                            if on_line:
                                turn = min(turn, LINE_UP_TURN)
                            ideal[1] = math.copysign(turn, err)
                            if leg == "drive":
                                ideal[0] = min(1.0, max(model.min_speed, along / 0.3))
                                if careful:  # slowly: the chair turns slowly while driving
                                    ideal[0] = model.min_speed
                                else:
                                    ideal[1] *= min(1.0, dist / 0.2)
                                ideal[0] *= way_sign
                    try:
                        u, _ = self.sim._command(user, Intent(ideal[:n_inputs]), now - t0)
                    except ReplayEnded:
                        return False, "the replay ended while driving"
                    uu = np.zeros(3)
                    wanted = Device.ARM if leg == "hand" else Device.WHEELCHAIR
                    drove = drove or wanted is Device.WHEELCHAIR
                    if self._use(wanted):
                        uu[: len(u)] = u  # on the tablet or nothing: the chair and arm rest
                    if leg == "hand":
                        self.sim.platform.command = None
                        f_v = t_base[:3, :3].T @ self.sim.controller.workspace.total_force
                        x_cmd = vi.step(uu, "translation", f_v, dt_sct).pose
                    else:
                        self.sim.platform.command = np.array(
                            [DRIVE_SPEED[0] * uu[0], DRIVE_SPEED[1] * uu[1]]
                        )
                    self.sim.interpolator.set_target(t_base @ x_cmd, now)
                    self.sim._sample(index, "drive", u, False, t_base @ x_cmd, ee, t_base)
                    if self.sim.observers:
                        mode = "translation" if leg == "hand" else "wheelchair"
                        self.sim._notify(
                            Status(
                                now,
                                "drive",
                                index,
                                run.template,
                                run.bindings,
                                "drive",
                                mode,
                                np.asarray(u, float),
                                False,
                            )
                        )
                    if now - t0 >= timeout:
                        return False, (
                            f"did not drive to the task within {timeout:g} s "
                            f"({dist:.2f} m and {math.degrees(dock[2] - yaw):.0f} deg to go)"
                        )
                if not legs:  # the last step's tick, as _ride's
                    self._ride(x_cmd, legs)
                elif legs[0] == "hand":
                    self.sim.advance(next_sct)
                else:
                    self.sim.advance(next_sct, ride=Ride(self.sim._base, x_cmd))
            # the user lets go; the chair comes to rest before the arm reaches from it. At a
            # passage's dock its brakes are on: the wheel loop's integral starts from zero.
            # Wound up while the last turn pressed the fingertips along a door's leaf, it
            # went on turning the chair after the user had let go (-26/+22 N m, 8 degrees
            # during the reach, measured). (Every dock's would be right too, but it moved
            # the drawer's and fridge's runs on a seed where they succeeded: not swept yet.)
            self.sim.platform.command = None
            if careful:
                self.sim.platform.pi.reset()
            settle = self.sim.time + DRIVE_SETTLE
            self.sim.advance(settle, ride=Ride(self.sim._base, x_cmd), settled=1e-3)
        finally:
            self.sim.platform.command = None
            if drove:  # at rest: the person switches back to the arm to reach
                self._use(Device.ARM)
        return True, ""
