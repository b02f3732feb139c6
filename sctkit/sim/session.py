"""A template run end to end in simulation: world → scene → SCT → controller → MuJoCo → events.

:class:`Simulation` holds one MuJoCo scene of a world, the arm's impedance controller, the frame
interpolator and the 1 kHz :class:`~sctkit.sim.runner.ControlLoop`; :meth:`Simulation.run_task`
runs one template on it, the spec's loop at its three rates:

- **30 Hz, the SCT step.** The sensors are read (below); the world state learns the chair's
  pose (odometry: the base body's pose) and the free objects' poses; the user (a
  :class:`~sctkit.sim.user.SimulatedUser` following an :class:`~sctkit.sim.user.IntentModel`,
  or the rows of a replay file) gives ``u`` and the trigger; the interpreter steps and its
  ``X_sct`` (base frame) becomes, in the world, the interpolator's new target. On entering a
  state its ``robot`` parameters are applied: stiffness and damping ratio of the impedance,
  the elbow target of the null-space task, the hand command.
- **10 Hz, task inference**, while the user reaches for a task (:meth:`Simulation.reach`): a
  cycle on the commanded EE pose, until it starts the task. Once a template runs, nothing
  here reads the inference's proposals (no tablet view yet), so it is not cycled then.
- **1 kHz, the control tick**: interpolator → impedance controller → ``mj_step`` with the
  divergence guard (:class:`~sctkit.sim.runner.SimulationDiverged` ends the run with a report).

**Sensors → readings** (:class:`~sctkit.runtime.events.Readings`):

- ``force``: the external force on the hand, estimated from the contacts of the hand's bodies
  and of the object it holds with everything else (the wrench an F/T sensor compensated for
  the load would see), in the EE frame;
- ``tof``: the rangefinder between the fingers (its cut-off, 2 m, when it sees nothing);
- ``hand_closure``: the grasp tendon's position over its range, 0 (open) to 1 (closed);
- ``ee``: the measured EE pose (the interpreter's ``max_lead`` and sensor ``ee_lag`` read it);
- ``hand``: ``open`` once an *open* command has opened the hand; while closing, ``grasped``
  once at least two of thumb and fingers touch one object (a free object or an articulated
  object's moving part), ``empty`` when the hand closed on nothing. ``grasped`` activates the
  object's grasp weld (``grasp/<instance>``, :mod:`sctkit.sim.scene`) at the relative pose of
  that moment; an *open* command releases it. A free object held so leaves the robot's
  contacts and the fingers are locked round it (:data:`HELD_CONTACT_BITS`, ``hand_lock``).
- ``joints``: the joint position of each bound articulated object.

A task ends when its end state is reached (then its success is judged from physics by
:mod:`sctkit.sim.criteria`), when ``timeout`` simulated seconds pass (failed: where it was
stuck), when the replay rows run out, or when the simulation diverges.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import mujoco
import numpy as np

from sctkit.control.impedance import ImpedanceController, pose_error
from sctkit.control.interpolator import FrameInterpolator
from sctkit.control.platform import PlatformController
from sctkit.control.velocity_integration import VelocityIntegrator
from sctkit.run.success import Success
from sctkit.runtime import se3
from sctkit.runtime.events import Readings
from sctkit.runtime.input_file import InputRow
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.sim.plant_view import PlantView
from sctkit.sim.runner import ControlLoop, HandDrive, Park, Ride, SimulationDiverged
from sctkit.sim.scene import HAND_BODY, ROBOT_BASE_BODY, Scene, SceneError, build_scene
from sctkit.sim.user import Intent, IntentModel, UserModel

__all__ = [
    "Observer",
    "Replay",
    "ReplayEnded",
    "Sample",
    "Simulation",
    "Source",
    "Status",
    "TaskResult",
]

INFERENCE_RATE_HZ = 10.0
HAND_EFFORT = 3.0
"""Largest grasp synergy command (N m on the tendon): the grip force once the fingers stall."""
HAND_SPEED = 2.0
"""Synergy speed (rad/s of the tendon) while opening or closing: about 0.6 s end to end."""
HAND_GAIN = 1.5
"""Velocity loop gain of the synergy (N m per rad/s)."""
REACH_SPEED = 0.08
"""``k_trans`` (m/s) of direct control while reaching for a task's start."""
REACH_BACK = 0.10
"""The reach aims this far (m) back from the task's target along its approach axis (x): the
open fingers reach 8.5 cm past the palm, which stops 2 cm short of a graspable; the arm does
not reach much closer to the chair with the palm forward."""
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
SELECT_AFTER = 2.0
"""Seconds at the aim, hand turned, without an automatic start, after which the simulated
person selects the task on the tablet (a task whose first state's constraints are not met at
the aim, or one task inference ranks below another)."""
TURNED = (0.05, 0.1)
"""At the aim the person turns the hand until it is within the first angle (rad) of the
target's orientation, and turns again only once it is off by more than the second. Their
least input (``min_speed`` of ``k_rot``: 0.15 rad/s) runs on for the reaction delay (0.3 s)
after they change it, ~0.045 rad, so at 0.02 rad they circled the target: on kitchen seed 16
close_drawer's reach stayed 0.029-0.039 rad off for 51 s and the task was never selected
(measured). The task's own constraints turn the hand the rest of the way."""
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
HAND_CLEARANCE = 0.30
"""How close (m) the hand's centre may come to the world's geoms' bounding boxes, as predicted,
while the chair turns in place: the fingers reach 8.5 cm past the palm, and a chair turning on
its casters drifts 0.2-0.3 m from its axle (measured)."""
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
DRIVE_STALL, DRIVE_PROGRESS = 3.0, 0.03
"""Seconds without the chair getting 3 cm closer (m), driving to a stop, after which the
person takes it as close as it gets (the least drive input moves it 7.5 cm/s; against an
obstacle it crept 6 mm/s). The way from the open fridge to the door's lead-in stop ran
the hand into the fridge's leaf: the chair pushed on until the drive timed out (measured),
or, before the anti-tippers, reared over onto its back."""
TURN_LEAD = 0.5
"""The person judges a turn by where the chair will be this long (s) from now at its present
rate of turn (its coasting, and their own reaction): without it, correcting a coast at the
least input they give overshot again, back and forth by 4 degrees (measured)."""
DRIVE_HAND = np.array([0.70, -0.30, 1.05])
"""Where the user brings the hand (in C) before driving: in and up, above a table's things."""
MOVING_FRAME = "handle"
"""The frame of an articulated object that sits on its moving part (:mod:`sctkit.sim.scene`
puts the handle there): in a task it follows the joint."""
TOF_BLIND_CLOSURE = 0.3
"""Above this closure the rangefinder's ray meets the closing fingers: it reads its cut-off."""
FINGERS = ("thumb", "finger_1", "finger_2")
"""The hand's finger joints, each of :data:`FINGER_BODIES`."""
FINGER_BODIES = ("thumb_link", "finger_1_link", "finger_2_link")
HAND_BODIES = (HAND_BODY, *FINGER_BODIES)
HELD_CONTACT_BITS = (4, 1)
"""``(contype, conaffinity)`` of a free object's geoms while it is welded in the hand: the
world's geoms (contype 1, the floor's too) and other objects', never the robot's (contype 2 /
conaffinity 1, ``robot/edan.xml``: ``4 & 1 == 2 & 1 == 0``). The weld holds it; the fingers'
contacts on it only fought the weld (their friction turned it in the grasp) and cost a fifth
of a tick while it was held. The equality ``hand_lock`` holds the fingers where they closed on
it, and the synergy rests."""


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
    """The control scheme: ``translation``/``rotation`` (direct control) or ``sct``."""
    u: Array
    trigger: bool
    inference: Any = None
    """The last task inference result while reaching (``None`` in a task)."""


Observer = Callable[["Simulation", Status], None]
"""Called once per SCT step (30 Hz) with the simulation and its :class:`Status`."""


class ReplayEnded(Exception):
    """The replay file has no row for this step."""


class Replay:
    """Recorded input rows fed back in order, one per SCT step (``--replay``); the same
    ``command(intent, time)`` as :class:`~sctkit.sim.user.SimulatedUser`."""

    def __init__(self, rows: Sequence[InputRow]) -> None:
        self.rows, self.used = list(rows), 0

    def command(self, intent: Any, time: float) -> tuple[Array, bool]:
        if self.used >= len(self.rows):
            raise ReplayEnded
        row = self.rows[self.used]
        self.used += 1
        return np.asarray(row.u, float), bool(row.readings.trigger)


class Source(Protocol):
    """Where a run's input comes from: a :class:`~sctkit.sim.user.SimulatedUser`, a
    :class:`Replay`, or any interface in front of a simulated user (the sEMG decoder).

    A source with a ``model`` attribute (a :class:`~sctkit.sim.user.UserModel`) lends its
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


Leg = tuple[Array, Array, float]
"""A joint-space leg of the park: from, to (the arm's joints), seconds."""


def _in_subtree(m: Any, body: int, root: int) -> bool:
    """Whether ``body`` is ``root`` or below it in the model's kinematic tree."""
    while body > 0:
        if body == root:
            return True
        body = int(m.body_parentid[body])
    return False


def _yaw(t: Array) -> float:
    return math.atan2(float(t[1, 0]), float(t[0, 0]))


class Simulation:
    """One simulated world: scene, controller, interpolator and the 1 kHz loop.

    Args:
        lib: The runtime library.
        world: The world state (its instances are placed in the scene; it is updated as the
            simulation runs).
        keyframe: The robot's start posture.
    """

    def __init__(self, lib: RuntimeLibrary, world: WorldState, *, keyframe: str = "home") -> None:
        self.lib, self.world = lib, world
        self.scene: Scene = build_scene(lib, world)
        m = self.scene.model
        self.model = m
        self.data = self.scene.make_data(keyframe)
        self.controller = ImpedanceController(m)
        self.controller.compute(self.data.qpos, self.data.qvel, 0.0)
        home = self.controller.last["ee_pose"].copy()
        self.interpolator = FrameInterpolator(home, t0=0.0)
        self.controller.set_target(home, 0.0)
        self.platform = PlatformController.from_model(m, self.controller.config.platform)
        self.platform.enabled = False  # whole-body mode only where a state asks for it
        self._platform_defaults = self.platform.gains
        self.loop = ControlLoop(
            m, self.data, self.controller, platform=self.platform, interpolator=self.interpolator
        )
        self._base = self._id(mujoco.mjtObj.mjOBJ_BODY, ROBOT_BASE_BODY)
        self._ee = self._id(mujoco.mjtObj.mjOBJ_SITE, self.controller.ee_site)
        self._hand_act = self._id(mujoco.mjtObj.mjOBJ_ACTUATOR, "hand")
        self._tof = int(m.sensor_adr[self._id(mujoco.mjtObj.mjOBJ_SENSOR, "tof")])
        self._tof_cutoff = float(m.sensor_cutoff[self._id(mujoco.mjtObj.mjOBJ_SENSOR, "tof")])
        self._grasp = int(m.sensor_adr[self._id(mujoco.mjtObj.mjOBJ_SENSOR, "grasp")])
        self._tendon = self._id(mujoco.mjtObj.mjOBJ_TENDON, "grasp")
        thumb = self._id(mujoco.mjtObj.mjOBJ_JOINT, "thumb")
        self._closure_range = (float(m.jnt_range[thumb, 0]), float(m.jnt_range[thumb, 1]))
        self._hand_bodies = {self._id(mujoco.mjtObj.mjOBJ_BODY, n) for n in HAND_BODIES}
        self._fingers = {self._id(mujoco.mjtObj.mjOBJ_BODY, n) for n in FINGER_BODIES}
        self._hand = self._id(mujoco.mjtObj.mjOBJ_BODY, HAND_BODY)
        self._home_q = self.data.qpos[self.loop.arm_qpos_index].copy()
        """The arm's joints in the start posture (:meth:`park` returns to it)."""
        self._home_ee = se3.inverse(self.base_pose()) @ self.ee_pose()
        """The EE in the chair's frame in the start posture."""
        # the rear axle's x in the base frame (the wheels are bodies of the base)
        self._axle = float(m.body_pos[self._id(mujoco.mjtObj.mjOBJ_BODY, "wheel_left")][0])
        robot_root = self._base
        self._robot_bodies = {b for b in range(m.nbody) if int(m.body_rootid[b]) == robot_root}
        # instance -> (bodies that count as "the object" for a grasp, its grasp weld)
        self._graspable: dict[str, tuple[set[int], int]] = {}
        for inst, so in self.scene.objects.items():
            if so.grasp_weld is None:
                continue
            bodies = {so.moving_body_id if so.moving_body_id is not None else so.body_id}
            self._graspable[inst] = (bodies, so.grasp_weld)
        self._owner = {b: inst for inst, (bodies, _) in self._graspable.items() for b in bodies}
        # a free instance's geoms and their contact bits (off the robot while it is held)
        self._free_geoms: dict[str, tuple[Any, Any, Any]] = {}  # geom ids, contype, conaffinity
        for inst, so in self.scene.objects.items():
            if so.kind == "free" and inst in self._graspable:
                geoms = np.flatnonzero(np.isin(m.geom_bodyid, list(self._graspable[inst][0])))
                self._free_geoms[inst] = (
                    geoms,
                    m.geom_contype[geoms].copy(),
                    m.geom_conaffinity[geoms].copy(),
                )
        self._hand_lock = self._id(mujoco.mjtObj.mjOBJ_EQUALITY, "hand_lock")
        self._finger_qpos = [
            int(m.jnt_qposadr[self._id(mujoco.mjtObj.mjOBJ_JOINT, n)]) for n in FINGERS
        ]
        self._thumb_qpos = self._finger_qpos[0]
        # instance -> (moving body, T_moving_handle, T_obj_world) of each articulated object
        self._moving: dict[str, tuple[int, Array, Array]] = {}
        for inst, so in self.scene.objects.items():
            origin = world.object(inst).pose
            handle = (lib.objects[world.object(inst).object].get("frames") or {}).get(MOVING_FRAME)
            if so.moving_body_id is None or origin is None or handle is None:
                continue
            b = so.moving_body_id
            t_world_moving = se3.make(self.data.xpos[b], self.data.xquat[b])
            self._moving[inst] = (
                b,
                se3.inverse(t_world_moving) @ origin @ se3.from_json(handle),
                se3.inverse(origin),
            )
        self.held: str | None = None
        """The instance welded to the hand."""
        self._scratch_data = mujoco.MjData(m)
        """Posture checks and inverse kinematics of the park (:meth:`_scratch`)."""
        arm_root = int(m.jnt_bodyid[m.dof_jntid[self.loop.arm_dof_index[0]]])
        self._arm_geoms = np.flatnonzero([_in_subtree(m, int(b), arm_root) for b in m.geom_bodyid])
        """The geoms of the arm's links and the hand (what a park moves)."""
        self._raised_q = self._raised_home()
        """The start posture with the hand :data:`PARK_RAISE` higher (the held park's via)."""
        self.hand_command = "open"
        self._grasp_contacts = 0
        self._closing_since = 0.0
        self.samples: list[Sample] = []
        self.results: list[TaskResult] = []
        self.events: list[tuple[float, int, str]] = []
        """``(time, task index, state entered)``."""
        self.wall = 0.0
        """Wall-clock seconds spent in :meth:`reach` and :meth:`run_task`."""
        self.cpu = 0.0
        """This thread's CPU seconds in the same calls: :attr:`wall` less the time the
        operating system gave the core to other processes (a shared machine's)."""
        self.selected_task: str | None = None
        """A task id chosen by the user on the tablet view: reaching for it starts it at once."""
        self.device: str = "robot"
        """The device the user's input controls, cycled by the head switch (§2.1.2): ``robot``,
        ``tablet``, ``wheelchair`` or ``nothing``; set by an observer (the tablet view) or a
        scripted user. While reaching, only ``robot`` moves the arm; the input reaches the
        observers in the :class:`Status` (``u`` and the trigger) whatever the device."""
        self.observers: list[Observer] = []
        """Called at every SCT step of :meth:`reach` and :meth:`run_task` (:data:`Observer`)."""
        self.plant_view = PlantView(self, dict(lib.robot_parts))
        """The plant as success checks read it."""

    def _notify(self, status: Status) -> None:
        for observer in self.observers:
            observer(self, status)

    def _id(self, kind: Any, name: str) -> int:
        i = int(mujoco.mj_name2id(self.model, kind, name))
        if i < 0:
            raise SceneError(f"the simulation needs {name!r} in the robot model")
        return i

    # ------------------------------------------------------------------ reading the plant
    @property
    def time(self) -> float:
        return float(self.data.time)

    def base_pose(self) -> Array:
        """``T_world_base`` from the simulation (the odometry of the spec)."""
        d = self.data
        return se3.make(d.xpos[self._base], d.xquat[self._base])  # make copies the values

    def ee_pose(self) -> Array:
        """The measured EE pose in the world frame."""
        d = self.data
        a, b, c, e, f, g, h, i, j = d.site_xmat[self._ee].tolist()
        x, y, z = d.site_xpos[self._ee].tolist()
        return np.array([[a, b, c, x], [e, f, g, y], [h, i, j, z], [0.0, 0.0, 0.0, 1.0]])

    def closure(self) -> float:
        lo, hi = self._closure_range
        return float((self.data.sensordata[self._grasp] - lo) / (hi - lo))

    def _contacts(self) -> tuple[dict[str, set[int]], Array]:
        """Finger bodies touching each graspable instance; the external force on the hand and
        the held object (world frame)."""
        m, d = self.model, self.data
        touching: dict[str, set[int]] = {}
        force = np.zeros(3)
        held_bodies = self._graspable[self.held][0] if self.held else set()
        mine = self._hand_bodies | held_bodies
        wrench = np.zeros(6)
        n = d.ncon
        if not n:
            return touching, force
        contacts = d.contact  # its fields as arrays: one struct per contact costs ~4 µs
        for i, (b1, b2) in enumerate(m.geom_bodyid[contacts.geom[:n]].tolist()):
            for fb, ob in ((b1, b2), (b2, b1)):
                if fb in self._fingers and ob in self._owner:
                    touching.setdefault(self._owner[ob], set()).add(fb)
            in1, in2 = b1 in mine, b2 in mine
            if in1 == in2:
                continue
            other = b2 if in1 else b1
            if other in self._robot_bodies:
                continue
            mujoco.mj_contactForce(m, d, i, wrench)
            frame = contacts.frame[i].reshape(3, 3)
            f_world = frame.T @ wrench[:3]  # force on geom2 from geom1... see below
            # MuJoCo's contact force acts on geom2 along +normal (from geom1 to geom2): the
            # force on "mine" is +f when mine is geom2, -f when mine is geom1.
            force += f_world if in2 else -f_world
        return touching, force

    def readings(self, run: TaskRun, ee: Array | None = None) -> Readings:
        """The sensor readings of this instant for ``run``'s bindings (``ee``: the measured EE
        pose in the world, when the caller has it)."""
        d = self.data
        touching, f_world = self._contacts()
        ee = self.ee_pose() if ee is None else ee
        force = ee[:3, :3].T @ f_world
        tof = float(d.sensordata[self._tof])
        closure = self.closure()
        if tof < 0 or closure > TOF_BLIND_CLOSURE:  # nothing in range, or it sees the fingers
            tof = self._tof_cutoff
        hand = self._update_hand(touching, closure)
        joints = {}
        for binding, inst in run.bindings.items():
            so = self.scene.objects.get(inst)
            if so is not None and so.kind == "articulated":
                joints[binding] = self.scene.joint_position(d, inst)
        return Readings(
            force=force,
            sensors={"tof": tof, "hand_closure": closure},
            hand=hand,
            joints=joints,
        )

    def _update_hand(self, touching: Mapping[str, set[int]], closure: float) -> str | None:
        if self.hand_command == "open":
            self._grasp_contacts = 0
            return "open" if closure < 0.1 else None
        if self.held is not None:
            return "grasped"
        grasp = [inst for inst, fingers in touching.items() if len(fingers) >= 2]
        self._grasp_contacts = self._grasp_contacts + 1 if grasp else 0
        if grasp and self._grasp_contacts >= 3:  # 0.1 s of a two-finger contact
            self._weld(grasp[0])
            return "grasped"
        if closure > 0.95 and self.time - self._closing_since > 0.3:
            return "empty"
        return None

    def _weld(self, inst: str) -> None:
        """Activate ``inst``'s grasp weld at the current relative pose."""
        m, d = self.model, self.data
        bodies, eq = self._graspable[inst]
        obj = next(iter(bodies))
        t_hand = se3.make(np.array(d.xpos[self._hand]), np.array(d.xquat[self._hand]))
        t_obj = se3.make(np.array(d.xpos[obj]), np.array(d.xquat[obj]))
        rel = se3.inverse(t_hand) @ t_obj
        m.eq_data[eq, 0:3] = 0.0
        m.eq_data[eq, 3:6] = rel[:3, 3]
        m.eq_data[eq, 6:10] = se3.matrix_to_quat(rel[:3, :3])
        d.eq_active[eq] = 1
        self.held = inst
        free = self._free_geoms.get(inst)
        if free is not None:  # held by the weld alone, the fingers still where they closed
            m.geom_contype[free[0]], m.geom_conaffinity[free[0]] = HELD_CONTACT_BITS
            m.eq_data[self._hand_lock, 0] = d.qpos[self._thumb_qpos]
            d.eq_active[self._hand_lock] = 1

    def release(self) -> None:
        """Deactivate the grasp weld (the hand opens)."""
        if self.held is not None:
            m, d = self.model, self.data
            d.eq_active[self._graspable[self.held][1]] = 0
            free = self._free_geoms.get(self.held)
            if free is not None:
                geoms, contype, conaffinity = free
                m.geom_contype[geoms], m.geom_conaffinity[geoms] = contype, conaffinity
                d.eq_active[self._hand_lock] = 0
            self.held = None

    def put_in_hand(self, inst: str, t_ee_obj: Array) -> None:
        """Teleport ``inst`` into the hand at ``T_ee_obj``, close the fingers on it and weld it
        (a task that starts with the object held, when no pick ran before)."""
        so = self.scene.objects[inst]
        if so.kind != "free" or so.qpos_adr is None or so.dof_adr is None:
            raise ValueError(f"'{inst}' cannot be put in the hand (not a free object)")
        pose = self.ee_pose() @ t_ee_obj
        adr = so.qpos_adr
        self.data.qpos[adr : adr + 3] = pose[:3, 3]
        self.data.qpos[adr + 3 : adr + 7] = se3.matrix_to_quat(pose[:3, :3])
        self.data.qvel[so.dof_adr : so.dof_adr + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._close_on(inst)
        self.hand_command = "hold"
        self._weld(inst)

    def _close_on(self, inst: str) -> None:
        """Close the fingers (their posture, not a motion) until two of them touch ``inst``,
        as the synergy would have: ``hand_lock`` then holds them there. Without it a hand open
        when the object was put in held it open round the object."""
        m, d = self.model, self.data
        lo, hi = self._closure_range
        for q in np.linspace(max(lo, float(d.qpos[self._thumb_qpos])), hi, 71):
            d.qpos[self._finger_qpos] = q  # the fingers follow the thumb (joint equalities)
            mujoco.mj_forward(m, d)
            if len(self._contacts()[0].get(inst, ())) >= 2:
                return

    # ------------------------------------------------------------------ applying a state
    def _apply_robot(self, params: Mapping[str, Any]) -> None:
        ctl = self.controller
        stiff = params.get("stiffness")
        if isinstance(stiff, Mapping):
            kt = float(stiff.get("translation", ctl.stiffness[0, 0]))
            kr = float(stiff.get("rotation", ctl.stiffness[3, 3]))
            ctl.stiffness = np.diag([kt, kt, kt, kr, kr, kr])
        if "damping" in params:
            ctl.damping_ratio = float(params["damping"])
        elbow = params.get("elbow")
        if isinstance(elbow, str):
            ctl.null_space.set_named_target(elbow)
        whole_body = params.get("whole_body")
        if isinstance(whole_body, Mapping):
            # §2.3.2: the chair follows the hand out of the state's boundaries (or rests)
            self.platform.gains = self._platform_defaults
            self.platform.set_boundaries(
                **{k: float(v) for k, v in whole_body.items() if k != "enabled"}
            )
            self.platform.enabled = bool(whole_body.get("enabled", True))
        hand = params.get("hand")
        command = hand.get("command") if isinstance(hand, Mapping) else hand
        if command in ("open", "close", "hold"):
            if command == "open":
                self.release()
            elif command == "close" and self.hand_command == "open":
                self._grasp_contacts = 0
                self._closing_since = self.time
            self.hand_command = str(command)

    def _sync_world(self, run: TaskRun) -> tuple[Array, Array, Array]:
        """The chair's and the free objects' poses into the world state and the task's frames.

        Returns:
            ``T_world_base``, its inverse, and the measured EE pose in the world: what the
            rest of the step needs, read once.
        """
        world = self.world
        t_base = self.base_pose()
        # on floats: the chair moved by more than 1e-6 in any entry (three numpy calls cost more)
        now, known = t_base.tolist(), world.T_world_base.tolist()
        if any(
            abs(a - b) > 1e-6
            for ra, rb in zip(now, known, strict=True)
            for a, b in zip(ra, rb, strict=True)
        ):
            world.move_base(t_base)
        t_base_world = se3.inverse(t_base)
        ctx = run.ctx
        ee = self.ee_pose()
        ee_base: Array | None = None  # the EE in the base frame, for a held object only
        for binding, inst in run.bindings.items():
            so = self.scene.objects.get(inst)
            if so is None:
                continue
            if so.kind != "free":
                # fixed in the world, so moving in the base frame as the chair drives; an
                # articulated object's handle moves with its joint
                origin = world.object(inst).pose
                if origin is not None:
                    ctx.objects[binding] = t_base_world @ origin
                moving = self._moving.get(inst)
                if moving is not None and binding in ctx.frames:
                    body, t_moving_handle, t_obj_world = moving
                    t_world_moving = se3.make(self.data.xpos[body], self.data.xquat[body])
                    frames = ctx.frames[binding] = dict(ctx.frames[binding])
                    handle = frames[MOVING_FRAME] = t_obj_world @ t_world_moving @ t_moving_handle
                    # the world model sees the handle where it is (task inference measures
                    # the distance to it there); a change under 1 mm is not news
                    seen = world.object(inst).frames.get(MOVING_FRAME)
                    if seen is None or se3.norm(seen[:3, 3] - handle[:3, 3]) > 1e-3:
                        world.move_frame(inst, MOVING_FRAME, handle)
                continue
            pose = t_base_world @ self.scene.object_pose(self.data, inst)
            if binding in ctx.held:
                if self.held == inst:  # the grasp as it is, not as the commanded pose implied
                    if ee_base is None:
                        ee_base = t_base_world @ ee
                    ctx.held[binding] = se3.inverse(ee_base) @ pose
                continue
            ctx.objects[binding] = pose
        return t_base, t_base_world, ee

    def _sample(
        self,
        task: int,
        state: str,
        u: Array,
        trigger: bool,
        x_sct: Array,
        ee: Array,
        t_base: Array,
        residual: float = 0.0,
    ) -> float:
        """Record one SCT step; returns the boundary penetration of this instant."""
        penetration = self._penetration()
        tau = self.controller.last.get("tau")
        self.samples.append(
            Sample(
                t=self.time,
                task=task,
                state=state,
                u=np.array(u, float),
                trigger=trigger,
                x_sct=x_sct,
                ee=ee,
                tau=np.zeros(7) if tau is None else tau.copy(),
                base=np.array([t_base[0, 3], t_base[1, 3], _yaw(t_base)]),
                residual=residual,
                penetration=penetration,
            )
        )
        return penetration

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
        loop = self.loop
        self._rest_platform()
        q0 = self.data.qpos[loop.arm_qpos_index].copy()
        if float(np.abs(self._home_q - q0).max()) < math.radians(2.0):
            return
        index = len(self.results)
        self.events.append((self.time, index, "park"))
        if not back_out:
            legs = [(q0, self._home_q, seconds)]
        elif self.held is None:
            self._back_out(index)
            legs = self._lifted(self.data.qpos[loop.arm_qpos_index].copy(), self._home_q, seconds)
        else:  # through the raised start posture, then down into it
            legs = self._lifted(q0, self._raised_q, seconds)
            if legs:
                legs.append((self._raised_q, self._home_q, PARK_LOWER))
        for start, goal, duration in legs:
            t0 = next_sct = self.time
            loop.park = Park(t0, duration, start, goal)
            end = t0 + duration + PARK_SETTLE
            while self.time < end - 1e-9:
                if self.time >= next_sct - 1e-9:  # recorded at the SCT rate, like the rest
                    next_sct += 1.0 / SCT_RATE_HZ
                    ee = self.ee_pose()
                    self._sample(index, "park", np.zeros(3), False, ee, ee, self.base_pose())
                self.advance(min(next_sct, end))
        loop.park = loop.joint_target = None
        pose = self.ee_pose()
        self.interpolator.reset(pose, self.time)
        self.controller.set_target(pose, self.time)

    def _raised_home(self) -> Array:
        """The arm's joints holding the hand :data:`PARK_RAISE` above the start posture's, same
        orientation (:meth:`_lift` from the data's posture)."""
        return self._lift(self.data.qpos[self.loop.arm_qpos_index], PARK_RAISE)

    def _held_offset(self) -> tuple[int, Array] | None:
        """A free object in the hand: its free joint's ``qpos`` address and its pose in the
        hand body's frame, as its weld holds it (None with the hand empty or on a handle)."""
        if self.held is None or self.held not in self._free_geoms:
            return None
        m, d = self.model, self.data
        obj = next(iter(self._graspable[self.held][0]))
        t_hand = se3.make(np.array(d.xpos[self._hand]), np.array(d.xquat[self._hand]))
        rel = se3.inverse(t_hand) @ se3.make(np.array(d.xpos[obj]), np.array(d.xquat[obj]))
        return int(m.jnt_qposadr[m.body_jntadr[obj]]), rel

    def _scratch(self, q: Array, held: tuple[int, Array] | None = None) -> Any:
        """A scratch copy of the data, its kinematics at the arm's joints ``q``; with
        ``held`` (:meth:`_held_offset`) the object in the hand moved with it."""
        m, d = self.model, self._scratch_data
        d.qpos[:] = self.data.qpos
        d.qpos[self.loop.arm_qpos_index] = q
        mujoco.mj_kinematics(m, d)
        if held is not None:
            adr, rel = held
            t = se3.make(np.array(d.xpos[self._hand]), np.array(d.xquat[self._hand])) @ rel
            d.qpos[adr : adr + 3] = t[:3, 3]
            d.qpos[adr + 3 : adr + 7] = se3.matrix_to_quat(t[:3, :3])
            mujoco.mj_kinematics(m, d)
        return d

    def _lift(self, q: Array, dz: float) -> Array:
        """The arm's joints holding the hand ``dz`` higher than the joints ``q`` hold it, same
        orientation: damped least squares on MuJoCo's kinematics (a scratch copy of the data,
        the chair where it is) on the controller's pose error, started from ``q`` (so on its
        elbow branch), within the joint ranges."""
        m = self.model
        d = self._scratch(q)
        arm_q, arm_v = self.loop.arm_qpos_index, self.loop.arm_dof_index
        lo, hi = m.jnt_range[[int(j) for j in m.dof_jntid[arm_v]]].T
        goal = np.eye(4)
        goal[:3, :3] = d.site_xmat[self._ee].reshape(3, 3)
        goal[:3, 3] = d.site_xpos[self._ee]
        goal[2, 3] += dz
        pose, jp, jr = np.eye(4), np.zeros((3, m.nv)), np.zeros((3, m.nv))
        for _ in range(50):
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            pose[:3, :3] = d.site_xmat[self._ee].reshape(3, 3)
            pose[:3, 3] = d.site_xpos[self._ee]
            err = -pose_error(pose, goal)
            if se3.norm(err) < 1e-6:
                break
            mujoco.mj_jacSite(m, d, jp, jr, self._ee)
            jac = np.vstack([jp[:, arm_v], jr[:, arm_v]])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), err)
            d.qpos[arm_q] = np.clip(d.qpos[arm_q] + dq, lo, hi)
        out: Array = d.qpos[arm_q].copy()
        return out

    def _clearance(self, start: Array, goal: Array, samples: int = 30) -> float:
        """The least distance (m, at most 0.2) between the arm, the hand and the object in it
        and the free objects not held, over the straight joint path ``start`` → ``goal``
        (``samples`` postures, the chair and the objects where they are)."""
        m = self.model
        movers = [int(g) for g in self._arm_geoms]
        obstacles: list[int] = []
        for inst, (geoms, _, _) in self._free_geoms.items():
            (movers if inst == self.held else obstacles).extend(int(g) for g in geoms)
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
        t_base = self.base_pose()
        cleared = self.ee_pose()
        cleared[:3, 3] += t_base[:3, :3] @ np.asarray(PARK_CLEAR)
        raised = self._home_ee.copy()
        raised[2, 3] += PARK_RAISE
        targets = [cleared, t_base @ raised]
        for target in targets:
            end = self.time + PARK_CLEAR_TIMEOUT
            while self.time < end - 1e-9:
                ee = self.ee_pose()
                off, turn = se3.distance(ee, target)
                if off <= PARK_AT[0] and turn <= PARK_AT[1]:
                    break
                self.interpolator.set_target(target, self.time)
                self._sample(index, "park", np.zeros(3), False, target, ee, t_base)
                self.advance(min(self.time + 1.0 / SCT_RATE_HZ, end))

    def _rest_platform(self) -> None:
        """The chair rests (no whole-body motion, the default boundaries): between tasks and at
        a task's start. A task that ended in a whole-body state (open_fridge's swing) left the
        platform following the hand, and the reach for the door's handle then turned the chair
        45 degrees off its dock (measured)."""
        self.platform.enabled, self.platform.gains = False, self._platform_defaults

    def tick(self) -> None:
        """One 1 kHz tick: the hand's synergy loop, then the control loop and ``mj_step``."""
        self._hand_tick()
        self.loop.step()

    # ------------------------------------------------------------------ reaching a task's start
    def reach(
        self,
        template: str,
        bindings: Mapping[str, str],
        *,
        user: Source,
        inference: Any,
        timeout: float = 30.0,
    ) -> tuple[bool, str]:
        """Direct control towards the task's target until task inference starts it.

        The spec's loop: the user moves the hand freely (velocity integration, §2.3.4, in
        translation) and task inference, at 10 Hz, auto-starts the task once the EE is within
        its autostart distance and residual. The simulated user aims :data:`REACH_BACK` in
        front of the target along its approach axis, backing out along that axis first, and at
        the aim turns the hand to the target's orientation if it is not started by then (task
        inference runs all along, but the person is heading for the task only on the last leg,
        so an autostart counts only there). Returns ``(started, why not)``; a task
        the inference does not offer automatically skips the reach.
        """
        task = next(
            (
                t
                for t in inference.tasks
                if t.template == template and dict(t.bindings) == dict(bindings)
            ),
            None,
        )
        target_ref = task.fsm.get("target", {}) if task is not None else {}
        self._rest_platform()  # while the user drives and reaches
        if task is None or task.autostart is None or target_ref.get("object") != "object":
            # started by hand from the task list: a task offered only by hand, or one whose
            # target is not on its object (place's surface.top, drink's mouth) and so gives
            # no pose to reach for
            return True, ""
        wall0, cpu0 = _time.perf_counter(), _time.thread_time()
        try:
            return self._reach(
                task,
                TaskRun(self.lib, self.world, template, bindings),
                user=user,
                inference=inference,
                timeout=timeout,
            )
        except SimulationDiverged as exc:
            return False, str(exc)
        finally:
            self.wall += _time.perf_counter() - wall0
            self.cpu += _time.thread_time() - cpu0

    def dock(self, target: Array) -> tuple[float, float, float] | None:
        """Where the chair should stand for a task whose target is ``target`` (4×4, world):
        ``(x, y, yaw)`` in the world, facing the target's approach axis with the target
        :data:`DOCK_X` ahead and within :data:`DOCK_Y` to the side (the side nearest to where
        the chair is); ``None`` when the chair stands within :data:`DOCK_TOLERANCE` of that."""
        t_base = self.base_pose()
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
        t_base = self.base_pose()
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
        m, d = self.model, self.data
        boxes = []
        for g in range(m.ngeom):
            if int(m.geom_type[g]) == mujoco.mjtGeom.mjGEOM_PLANE:
                continue
            if int(m.geom_bodyid[g]) in self._robot_bodies:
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
        pivot = t_base[:2, 3] + self._axle * np.array([math.cos(yaw0), math.sin(yaw0)])
        hand = x_cmd[:3, 3]
        # what the hand is near already (the table it leaves) does not decide the way
        start = (t_base @ np.append(hand, 1.0))[:3]
        away = ~np.all((lo <= start) & (start <= hi), axis=1)
        lo, hi = lo[away], hi[away]
        hits = 0
        for k in range(1, max(2, int(abs(angle) / math.radians(5.0))) + 1):
            yaw = yaw0 + angle * k / max(2, int(abs(angle) / math.radians(5.0)))
            c, s = math.cos(yaw), math.sin(yaw)
            origin = pivot - self._axle * np.array([c, s])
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
            self.interpolator.reset(self.base_pose() @ x_cmd, self.time)
        self.tick()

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
        of the arm), then turn toward the dock, drive there, turn to its heading. The arm holds
        its pose in the chair frame meanwhile. ``on_line``: steer onto the dock's line on the
        way (:data:`LINE_UP_TURN`). ``careful`` (a passage's dock): the drive follows the
        dock's line (:data:`LINE_LOOKAHEAD`) until abreast of the dock, and the last turn ends
        with the chair at rest on the heading (:data:`TURN_TOLERANCE`)."""
        model = _model_of(user)
        t_base, t_base_world, ee = self._sync_world(run)
        x_cmd = t_base_world @ ee
        vi = VelocityIntegrator(x_cmd, k_trans=REACH_SPEED)
        # the chair turns in place about its rear axle: steer the axle's midpoint to where it
        # is at the dock, so the last turn leaves it there
        axle = self._axle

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
        closest, closer_at = math.inf, self.time  # the drive leg's progress
        dt_sct = 1.0 / SCT_RATE_HZ
        t0 = next_sct = self.time
        index = len(self.results)
        self.events.append((self.time, index, "drive"))
        n_inputs = run.interpreter.n_inputs
        try:
            while legs:
                now = self.time
                if now >= next_sct - 1e-9:
                    next_sct += dt_sct
                    t_base, t_base_world, ee = self._sync_world(run)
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
                        u, _ = user.command(Intent(ideal[:n_inputs]), now - t0)
                    except ReplayEnded:
                        return False, "the replay ended while driving"
                    uu = np.zeros(3)
                    uu[: len(u)] = u
                    if leg == "hand":
                        self.platform.command = None
                        x_cmd = vi.step(uu, "translation", None, dt_sct).pose
                    else:
                        self.platform.command = np.array(
                            [DRIVE_SPEED[0] * uu[0], DRIVE_SPEED[1] * uu[1]]
                        )
                    self.interpolator.set_target(t_base @ x_cmd, now)
                    self._sample(index, "drive", u, False, t_base @ x_cmd, ee, t_base)
                    if self.observers:
                        mode = "translation" if leg == "hand" else "wheelchair"
                        self._notify(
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
                    self.advance(next_sct)
                else:
                    self.advance(next_sct, ride=Ride(self._base, x_cmd))
            # the user lets go; the chair comes to rest before the arm reaches from it. At a
            # passage's dock its brakes are on: the wheel loop's integral starts from zero.
            # Wound up while the last turn pressed the fingertips along a door's leaf, it
            # went on turning the chair after the user had let go (-26/+22 N m, 8 degrees
            # during the reach, measured). (Every dock's would be right too, but it moved
            # the drawer's and fridge's runs on a seed where they succeeded: not swept yet.)
            self.platform.command = None
            if careful:
                self.platform.pi.reset()
            settle = self.time + DRIVE_SETTLE
            self.advance(settle, ride=Ride(self._base, x_cmd), settled=1e-3)
        finally:
            self.platform.command = None
        return True, ""

    def _reach(
        self, task: Any, run: TaskRun, *, user: Source, inference: Any, timeout: float
    ) -> tuple[bool, str]:
        model = _model_of(user)
        _, t_base_world, ee = self._sync_world(run)
        x = t_base_world @ ee
        target = run.ctx.resolve(run.fsm["target"], x)
        on_line = "dock" in run.fsm  # the template says where the chair stands (a door's)
        if on_line:
            stops = self.stand(self.base_pose() @ run.ctx.resolve(run.fsm["dock"], x))
        else:
            dock = self.dock(self.base_pose() @ target)
            stops = [] if dock is None else [dock]
        for k, stop in enumerate(stops):
            last = on_line and k == len(stops) - 1  # a passage's dock itself
            driven, why = self._drive(
                run, stop, user=user, timeout=timeout, on_line=on_line, careful=last
            )
            if not driven:
                return False, why
        if stops:
            _, t_base_world, ee = self._sync_world(run)
            x = t_base_world @ ee
            target = run.ctx.resolve(run.fsm["target"], x)
        approach = target[:3, 0]
        aim = target[:3, 3] - REACH_BACK * approach
        # first back out along the approach axis to the plane of the aim, then slide across in
        # it: a hand ahead of the object never sweeps through it
        waypoints = [x[:3, 3] + float((aim - x[:3, 3]) @ approach) * approach, aim]
        # at the aim the hand turns as the task's first state holds it (its constraints on the
        # aim): close_drawer's open hand a quarter turn from the handle's frame, 85 degrees
        # off it, so that task inference (residual 0.148 there) can start it
        held = target.copy()
        held[:3, 3] = aim
        try:
            for c in run.interpreter.states[str(run.fsm["start"])].constraints:
                held = c.apply(held, run.ctx)
        except (ValueError, ArithmeticError, LookupError):
            held = target  # a constraint that cannot be evaluated there: the target's own
        target = target.copy()
        target[:3, :3] = held[:3, :3]
        vi = VelocityIntegrator(x, k_trans=REACH_SPEED)
        index = len(self.results)
        self.events.append((self.time, index, "reach"))
        t0 = self.time
        dt_sct = 1.0 / SCT_RATE_HZ
        next_sct = next_inf = t0
        x_cmd = x
        n_inputs = run.interpreter.n_inputs
        r = None
        aimed_since: float | None = None
        turning = True  # at the aim: until within TURNED[0], and again beyond TURNED[1]
        while True:
            now = self.time
            if now >= next_inf - 1e-9:
                next_inf += 1.0 / INFERENCE_RATE_HZ
                r = inference.cycle(x_cmd)
                if self.selected_task == task.id:  # chosen on the tablet (sctkit.gui)
                    return True, ""
                lined_up = len(waypoints) == 1  # on the last leg, behind the target
                if lined_up and r.autostart is not None and r.autostart.id == task.id:
                    return True, ""
            if now >= next_sct - 1e-9:
                next_sct += dt_sct
                t_base, _, ee = self._sync_world(run)
                gap = waypoints[0] - x_cmd[:3, 3]
                dist = se3.norm(gap)
                if dist < 0.02 and len(waypoints) > 1:
                    waypoints.pop(0)
                    gap = waypoints[0] - x_cmd[:3, 3]
                    dist = se3.norm(gap)
                # at the aim and still not started: the hand is turned away from the target;
                # the person switches to rotation (the head switch of §2.1.2) and turns it
                at_aim = len(waypoints) == 1 and dist < 0.01
                turn, still = turn_intent(target, x_cmd, turning, model.min_speed)
                if at_aim:
                    turning = still
                if at_aim and not turning and r is not None:
                    # at the aim, turned, and still not started automatically: the person
                    # picks it from the tablet's task list (selectable even when it is not
                    # the most likely, §2.1.2) once it is offered
                    aimed_since = now if aimed_since is None else aimed_since
                    if now - aimed_since >= SELECT_AFTER and r.status(task.id).applicable:
                        self.events.append((now, index, "selected"))
                        return True, ""
                else:
                    aimed_since = None
                mode = "rotation" if at_aim and turning else "translation"
                if mode == "rotation":
                    ideal = turn
                elif dist > 2e-3:
                    speed = min(1.0, max(model.min_speed, dist / model.slow_down))
                    ideal = gap / dist * speed
                else:
                    ideal = np.zeros(3)
                try:
                    u, trigger = user.command(Intent(ideal[:n_inputs]), now - t0)
                except ReplayEnded:
                    return False, "the replay ended while reaching"
                uu = np.zeros(3)
                if self.device == "robot":  # another device (the tablet): the arm rests
                    uu[: len(u)] = u
                x_cmd = vi.step(uu, mode, None, dt_sct).pose
                self.interpolator.set_target(t_base @ x_cmd, now)
                self._sample(index, "reach", u, False, t_base @ x_cmd, ee, t_base)
                if self.observers:
                    self._notify(
                        Status(
                            now,
                            "reach",
                            index,
                            run.template,
                            run.bindings,
                            "reach",
                            mode,
                            np.asarray(u, float),
                            bool(trigger),
                            r,
                        )
                    )
                if now - t0 >= timeout:
                    st = inference.cycle(x_cmd).status(task.id)
                    return False, (
                        f"not started by task inference after {timeout:g} s of reaching: "
                        + "; ".join(st.why_not)
                    )
            self.advance(min(next_inf, next_sct))

    # ------------------------------------------------------------------ one task
    def run_task(
        self,
        template: str,
        bindings: Mapping[str, str],
        *,
        user: Source,
        timeout: float = 60.0,
        spots: Mapping[str, Array] | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> TaskResult:
        """Run ``template`` on ``bindings`` until it ends, fails or times out.

        Args:
            template: The template's name.
            bindings: ``object`` and each argument -> world instance.
            user: The simulated user, or a :class:`Replay` of recorded rows.
            timeout: Simulated seconds after which the task counts as failed.
            spots: Binding -> where the bound object stood when it was last picked up (world
                xyz of its origin): the simulated person's ``spot`` measure.
            progress: Called with the task's elapsed simulated time, about once a second.
        """
        index = len(self.results)
        run = TaskRun(self.lib, self.world, template, bindings)
        t_base, t_base_world, ee = self._sync_world(run)
        run.start(t_base_world @ ee)
        t_base0 = t_base
        it = run.interpreter
        success = Success(run.fsm.get("success"), self.plant_view, run.bindings)
        spots_base = {b: (t_base_world @ np.append(p, 1.0))[:3] for b, p in (spots or {}).items()}
        model = _model_of(user)
        intent = IntentModel(
            it,
            joints=self._joint_frames(run, t_base_world),
            spots=spots_base,
            slow_down=model.slow_down,
            min_speed=model.min_speed,
        )
        self._rest_platform()  # unless a state asks for whole-body motion
        self._apply_robot(it.robot_parameters)
        self.events.append((self.time, index, it.state))
        states = [(0.0, it.state)]
        t0 = self.time
        dt_sct = 1.0 / SCT_RATE_HZ
        next_sct = t0
        next_progress = t0 + 1.0
        path = effort = max_res = max_pen = 0.0
        last_p = ee[:3, 3].copy()
        reason = ""
        finished = False
        wall0, cpu0 = _time.perf_counter(), _time.thread_time()
        try:
            while True:
                now = self.time
                if now >= next_sct - 1e-9:
                    next_sct += dt_sct
                    t_base, t_base_world, ee = self._sync_world(run)
                    readings = self.readings(run, ee)
                    x_meas = t_base_world @ ee
                    intent.observe(x_meas, readings.joints, t_base_world @ t_base0)
                    try:
                        u, trigger = user.command(intent.intent(now - t0), now - t0)
                    except ReplayEnded:
                        reason = f"the replay ended in state '{it.state}'"
                        break
                    step = run.step(u, replace(readings, trigger=trigger, ee=x_meas))
                    if step.entered is not None:
                        self._apply_robot(it.robot_parameters)
                        self.events.append((now, index, step.entered))
                        states.append((now - t0, step.entered))
                    target = t_base @ step.x
                    self.interpolator.set_target(target, now)
                    p = ee[:3, 3]
                    path += se3.norm(p - last_p)
                    last_p = p.copy()
                    effort += se3.norm(u) * dt_sct
                    res = 0.0
                    for c in it.states[it.state].constraints:
                        try:  # noqa: SIM105 - a suppress() per constraint costs more than this
                            res = max(res, float(c.residual(x_meas, it.ctx)))
                        except (ValueError, ArithmeticError, LookupError):
                            pass
                    max_res = max(max_res, res)
                    pen = self._sample(index, it.state, u, trigger, target, ee, t_base, res)
                    max_pen = max(max_pen, pen)
                    success.update(dt_sct, it.state)
                    if self.observers:
                        self._notify(
                            Status(
                                now,
                                "task",
                                index,
                                template,
                                run.bindings,
                                it.state,
                                "sct",
                                np.asarray(u, float),
                                bool(trigger),
                            )
                        )
                    if step.finished:
                        finished = True
                        break
                    if now - t0 >= timeout:
                        reason = (
                            f"timed out after {timeout:g} s in state '{it.state}' "
                            f"(user input effort {effort:.1f} s)"
                        )
                        break
                if progress is not None and now >= next_progress:
                    next_progress += 1.0
                    progress(now - t0)
                self.advance(next_sct)
        except SimulationDiverged as exc:
            reason = str(exc)
        self.wall += _time.perf_counter() - wall0
        self.cpu += _time.thread_time() - cpu0
        outcome = "failed"
        if finished:
            outcome, reason = success.result()
        result = TaskResult(
            task=f"{template}({bindings['object']})",
            template=template,
            bindings=dict(bindings),
            outcome=outcome,
            reason=reason,
            duration=self.time - t0,
            path_length=path,
            effort=effort,
            max_residual=max_res,
            max_penetration=max_pen,
            states=states,
        )
        self.results.append(result)
        return result

    def _hand_drive(self) -> HandDrive:
        """The synergy's velocity loop: close or open at :data:`HAND_SPEED`, at most
        :data:`HAND_EFFORT` (the grip once the fingers stall on an object); none while
        ``hand_lock`` holds the fingers round a free object."""
        v_des = -HAND_SPEED if self.hand_command == "open" else HAND_SPEED
        if self.hand_command != "open" and self.data.eq_active[self._hand_lock]:
            return HandDrive(self._tendon, self._hand_act, 0.0, HAND_GAIN, 0.0)  # it rests
        return HandDrive(self._tendon, self._hand_act, v_des, HAND_GAIN, HAND_EFFORT)

    def _hand_tick(self) -> None:
        self._hand_drive().tick(self.data)

    def advance(self, until: float, ride: Ride | None = None, *, settled: float = 0.0) -> None:
        """Ticks (the hand's loop, the control loop and ``mj_step``) until the clock reaches
        ``until``: :meth:`tick` repeated (:meth:`_ride` with ``ride``), compiled where it can
        be (:meth:`~sctkit.sim.runner.ControlLoop.advance`, also for ``settled``)."""
        self.loop.advance(until, self._hand_drive(), ride, settled=settled)

    def _penetration(self) -> float:
        """The deepest penetration of a virtual boundary at the last control tick (m)."""
        return max((c.depth for c in self.controller.workspace.contacts), default=0.0)

    def _joint_frames(
        self, run: TaskRun, t_base_world: Array
    ) -> dict[str, tuple[str, Array, Array]]:
        """Binding -> (kind, origin, axis) in the base frame of each articulated binding."""
        out: dict[str, tuple[str, Array, Array]] = {}
        for binding, inst in run.bindings.items():
            so = self.scene.objects.get(inst)
            if so is None or so.kind != "articulated" or so.joint_id is None:
                continue
            m, d = self.model, self.data
            jid = so.joint_id
            body = int(m.jnt_bodyid[jid])
            rot = d.xmat[body].reshape(3, 3)
            axis_w = rot @ m.jnt_axis[jid]
            origin_w = d.xanchor[jid]
            kind = (
                "prismatic" if int(m.jnt_type[jid]) == mujoco.mjtJoint.mjJNT_SLIDE else "revolute"
            )
            out[binding] = (
                kind,
                (t_base_world @ np.append(origin_w, 1.0))[:3],
                t_base_world[:3, :3] @ axis_w,
            )
        return out
