"""The simulated plant: one MuJoCo scene of a world, with the robot's controller, its sensors
and its hand, and nothing of a run.

:class:`Plant` holds the scene (:mod:`sctkit.sim.scene`), the arm's impedance controller, the
frame interpolator, the platform and the 1 kHz :class:`~sctkit.sim.runner.ControlLoop`; it
reads the sensors into :class:`~sctkit.runtime.events.Readings` (the external force on the
hand, the time-of-flight between the fingers, the hand's closure and state, the bound
articulated objects' joints), applies a template state's ``robot`` parameters (stiffness,
damping, elbow target, whole-body motion, the hand command), closes, welds and releases the
hand on an object, and advances the clock tick by tick. What a run does with it (reaching,
driving, parking, the episode, judging success) is :mod:`sctkit.run`.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from sctkit.control.impedance import ImpedanceController
from sctkit.control.interpolator import FrameInterpolator
from sctkit.control.platform import PlatformController
from sctkit.control.workspace import BoundaryFile, boundary_file
from sctkit.runtime import se3
from sctkit.runtime.events import Readings
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.sim.runner import ControlLoop, HandDrive, Ride
from sctkit.sim.scene import (
    HAND_BODY,
    PERSON_PREFIX,
    ROBOT_BASE_BODY,
    Scene,
    SceneError,
    build_scene,
)

__all__ = ["Plant"]

HAND_EFFORT = 3.0
"""Largest grasp synergy command (N m on the tendon): the grip force once the fingers stall."""

HAND_SPEED = 2.0
"""Synergy speed (rad/s of the tendon) while opening or closing: about 0.6 s end to end."""

HAND_GAIN = 1.5
"""Velocity loop gain of the synergy (N m per rad/s)."""

FINGERTIP = 0.09
"""From a finger's joint to its tip (m; the finger geoms of ``robot/edan.xml``): a grasp's
``force`` at each fingertip is ``force × FINGERTIP`` on each finger joint."""

CLOSURE_SLOWDOWN = 0.1
"""Over this last fraction of a grasp's ``closure`` the synergy slows to rest at it."""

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


def _in_subtree(m: Any, body: int, root: int) -> bool:
    """Whether ``body`` is ``root`` or below it in the model's kinematic tree."""
    while body > 0:
        if body == root:
            return True
        body = int(m.body_parentid[body])
    return False


def _yaw(t: Array) -> float:
    return math.atan2(float(t[1, 0]), float(t[0, 0]))


EXTERNAL_TIME_CONSTANT = 0.3
"""Seconds: the low-pass of ``τ_b^ext``. The drawer's shutting knocked the hand with 50-70 N
for a few ticks; a person's push lasts."""


class Plant:
    """One simulated world: scene, controller, interpolator and the 1 kHz loop.

    Args:
        lib: The runtime library.
        world: The world state (its instances are placed in the scene).
        keyframe: The robot's start posture.
    """

    def __init__(self, lib: RuntimeLibrary, world: WorldState, *, keyframe: str = "home") -> None:
        self.lib, self.world = lib, world
        self.scene: Scene = build_scene(lib, world)
        m = self.scene.model
        self.model = m
        self.data = self.scene.make_data(keyframe)
        config = None
        if lib.controller is not None:  # the library's controller file, checked by validate
            from sctkit.control.gains import parse_controller_config

            config = parse_controller_config(dict(lib.controller), lib.controller_source)
        self.controller = ImpedanceController(m, config=config)
        self.controller.compute(self.data.qpos, self.data.qvel, 0.0)
        home = self.controller.last["ee_pose"].copy()
        self.interpolator = FrameInterpolator(home, t0=0.0)
        self._interpolator_limits = self.interpolator.limits
        """The interpolator's limits outside a state that sets its own (``robot.interpolator``)."""
        self.controller.set_target(home, 0.0)
        self.platform = PlatformController.from_model(m, self.controller.config.platform)
        self.platform.enabled = False  # whole-body mode only where a state asks for it
        self._platform_defaults = self.platform.gains
        self.loop = ControlLoop(
            m, self.data, self.controller, platform=self.platform, interpolator=self.interpolator
        )
        self.ticks_s = 0.0
        """Wall seconds in :meth:`advance` (the 1 kHz ticks, compiled or not, and their
        Python)."""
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
        self.open_gates: tuple[str, ...] = ()
        """The workspace boundary gates the running state opens (none between tasks)."""
        self.boundaries: BoundaryFile | None = (
            None if lib.boundaries is None else boundary_file(lib.boundaries)
        )
        """The library's workspace boundaries (``robot/boundaries.yaml``): always on, in the
        chair's frame, but for the zones an open gate opens."""
        self._set_zones()
        person = [
            name
            for i in range(m.nsensor)
            if (name := mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SENSOR, i) or "").startswith(
                PERSON_PREFIX
            )
        ]
        self.loop.watch(person)
        self._person_geoms = {
            i: name[len(PERSON_PREFIX) :]
            for i in range(m.ngeom)
            if (name := mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or "").startswith(
                PERSON_PREFIX
            )
        }
        self._person_met: dict[str, str] = {}
        """Segment -> the robot geom that first met it since :meth:`take_person_contacts`."""
        self._ext_filtered = np.zeros(2)
        """``τ_b^ext`` low-passed (:meth:`external_platform_force`)."""
        self.yields = True
        """Whether the chair yields to a push on the hand (the state's ``whole_body.yields``)."""
        self.person_total = 0
        """Contacts of the robot with the person over the whole run."""
        self.person_worst = 0.0
        """The deepest of them (m)."""
        self.person_met: dict[str, str] = {}
        """Over the whole run: segment -> the robot geom that first met it."""
        self._scratch_data = mujoco.MjData(m)
        """Posture checks and inverse kinematics of the park (:meth:`_scratch`)."""
        arm_root = int(m.jnt_bodyid[m.dof_jntid[self.loop.arm_dof_index[0]]])
        self._arm_geoms = np.flatnonzero([_in_subtree(m, int(b), arm_root) for b in m.geom_bodyid])
        """The geoms of the arm's links and the hand (what a park moves)."""
        self.hand_command = "open"
        self.hand_velocity: float | None = None
        """Direct grasp control (§2.3.4): the synergy's velocity (rad/s of the tendon) the user
        commands; None: the hand follows :attr:`hand_command`."""
        self.speed_scale = 1.0
        """The user's factor (at most 1) on the interpolator's velocity limits (§2.2)."""
        self._grasp_contacts = 0
        self._closing_since = 0.0
        self._gripping = False
        """Two fingers on an object (the last sample): the synergy presses at its grip."""
        self.grasp_closure = 1.0
        """The closure the synergy closes to (the object database's grasp ``closure``; 1 when
        the template names no grasp): reached with two fingers on nothing, the grasp is empty."""
        self.grasp_effort = HAND_EFFORT
        """The synergy's largest command while closed (N m on the tendon): the grasp's
        ``force`` at each fingertip, :data:`HAND_EFFORT` when the template names none."""
        # the tendon's share of a finger joint's torque (the thumb's coefficient in the fixed
        # tendon): a torque τ on each finger is τ / share on the tendon
        self._finger_share = float(m.wrap_prm[m.tendon_adr[self._tendon]])
        self._hand_limit = float(m.actuator_ctrlrange[self._hand_act, 1])
        self.loop.warm()  # the compiled ticks loaded with the scene, not in the first step

    def _id(self, kind: Any, name: str) -> int:
        i = int(mujoco.mj_name2id(self.model, kind, name))
        if i < 0:
            raise SceneError(f"the simulation needs {name!r} in the robot model")
        return i

    @property
    def time(self) -> float:
        return float(self.data.time)

    def base_pose(self) -> Array:
        """``T_world_base`` from the simulation (the odometry of the spec)."""
        d = self.data
        return se3.make(d.xpos[self._base], d.xquat[self._base])  # make copies the values

    def handle_pose(self, instance: str) -> Array:
        """An articulated instance's handle frame (``MOVING_FRAME``) in the world, where its
        moving part is now.

        Raises:
            KeyError: An instance without a moving part with a handle.
        """
        body, t_moving_handle, _ = self._moving[instance]
        d = self.data
        return se3.make(d.xpos[body], d.xquat[body]) @ t_moving_handle

    def handle_in_object(self, instance: str) -> Array:
        """The handle frame in the articulated instance's own frame, where its moving part is
        now: the articulation's kinematics at the joint's position, no world pose in it.

        Raises:
            KeyError: An instance without a moving part with a handle.
        """
        body, t_moving_handle, t_obj_world = self._moving[instance]
        d = self.data
        # (T_obj_world @ T_world_moving) @ T_moving_handle: the product the sweeps were run with
        out: Array = t_obj_world @ se3.make(d.xpos[body], d.xquat[body]) @ t_moving_handle
        return out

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

    def direct_grasp(self) -> str | None:
        """One 30 Hz sample of direct grasp control (:attr:`hand_velocity`): the hand's state
        as :meth:`readings` has it, with the weld and release of a template's close and open
        (:meth:`_update_hand`)."""
        return self._update_hand(self._contacts()[0], self.closure())

    def _update_hand(self, touching: Mapping[str, set[int]], closure: float) -> str | None:
        if self.hand_velocity is not None:
            return self._update_direct(touching, closure)
        if self.hand_command == "open":
            self._grasp_contacts = 0
            self._gripping = False
            return "open" if closure < 0.1 else None
        if self.held is not None:
            self._gripping = True
            return "grasped"
        if self._two_fingers(touching, counting=True):
            return "grasped"
        if closure > self.grasp_closure - 0.05 and self.time - self._closing_since > 0.3:
            return "empty"
        return None

    def _update_direct(self, touching: Mapping[str, set[int]], closure: float) -> str | None:
        """The hand under the user's velocity (§2.3.4): opening lets go of what it holds;
        closing with two fingers on an object for 0.1 s welds it, with the defaults of a close
        that names no grasp; a held object stays held while the input is not opening."""
        if self.hand_velocity is None:
            return None
        if self.hand_velocity < 0.0:
            if self.held is not None:
                self.release()
                self.hand_command = "open"
            self._grasp_contacts, self._gripping = 0, False
            return "open" if closure < 0.1 else None
        if self.held is not None:
            self._gripping = True
            return "grasped"
        if self._two_fingers(touching, counting=self.hand_velocity > 0.0):
            self.grasp_closure, self.grasp_effort = 1.0, HAND_EFFORT
            self.hand_command = "hold"  # a template started next finds it held
            return "grasped"
        return None

    def _two_fingers(self, touching: Mapping[str, set[int]], *, counting: bool) -> bool:
        """Two fingers on an object: the synergy grips it; 0.1 s of that while ``counting``
        (the hand closing) welds it. Whether it was welded now."""
        grasp = [inst for inst, fingers in touching.items() if len(fingers) >= 2]
        self._gripping = bool(grasp)
        self._grasp_contacts = self._grasp_contacts + 1 if grasp and counting else 0
        if self._grasp_contacts >= 3:  # 3 samples at 30 Hz
            self._weld(grasp[0])
            return True
        return False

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

    def _apply_robot(self, params: Mapping[str, Any]) -> None:
        ctl = self.controller
        # the workspace gates the state opens (robot/boundaries.yaml); a state that lists none
        # closes them all
        gates = tuple(str(g) for g in params.get("gates") or ())
        if gates != self.open_gates:
            self.open_gates = gates
            self._set_zones()
        # the state's interpolator limits (§2.3.5), the defaults in a state without them;
        # re-planned only on a change (the segment restarts from the reference)
        self._apply_interpolator(params)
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
                **{k: float(v) for k, v in whole_body.items() if k not in ("enabled", "yields")}
            )
            self.platform.enabled = bool(whole_body.get("enabled", True))
            self.yields = bool(whole_body.get("yields", True))
        hand = params.get("hand")
        command = hand.get("command") if isinstance(hand, Mapping) else hand
        if command in ("open", "close", "hold"):
            if command == "open":
                self.release()
                self.grasp_closure, self.grasp_effort = 1.0, HAND_EFFORT
            elif command == "close":
                if self.hand_command == "open":
                    self._grasp_contacts = 0
                    self._closing_since = self.time
                grasp = hand.get("grasp") if isinstance(hand, Mapping) else None
                self._set_grasp(grasp if isinstance(grasp, Mapping) else {})
            self.hand_command = str(command)

    def _set_grasp(self, grasp: Mapping[str, Any]) -> None:
        """A grasp configuration of the object database (``closure``, ``force``): how far the
        synergy closes, and how hard it then grips. Without one it closes all the way at
        :data:`HAND_EFFORT`; the actuator's range bounds the grip."""
        self.grasp_closure = float(np.clip(grasp.get("closure", 1.0), 0.0, 1.0))
        force = float(grasp.get("force") or 0.0)
        effort = force * FINGERTIP / self._finger_share if force > 0 else HAND_EFFORT
        self.grasp_effort = min(effort, self._hand_limit)

    def external_platform_force(self, dt: float = 0.0) -> Array:
        """``τ_b^ext`` of §2.3.2 from the arm's joint torques (the last step's): the EE wrench
        that explains what the model does not, on the platform, low-passed over ``dt`` (s) with
        :data:`EXTERNAL_TIME_CONSTANT` (a knock is not a push), less the deadband of the
        controller file (``platform.external_deadband``) on each component."""
        from sctkit.control.external import ee_wrench, external_joint_torques, platform_forces_of

        m, d = self.model, self.data
        dofs = self.loop.arm_dof_index
        wrench = ee_wrench(m, d, self._ee, dofs, external_joint_torques(m, d, dofs))
        raw = platform_forces_of(wrench, d.site_xpos[self._ee], self.base_pose())
        alpha = 1.0 - math.exp(-max(dt, 0.0) / EXTERNAL_TIME_CONSTANT)
        self._ext_filtered = self._ext_filtered + alpha * (raw - self._ext_filtered)
        band = np.asarray(self.platform.gains.external_deadband, float)
        f = self._ext_filtered
        out: Array = np.sign(f) * np.maximum(np.abs(f) - band, 0.0)
        return out

    def body_distance(self, x: Array) -> float:
        """How far an EE pose (base frame) is from the person's body (m; < 0 inside it)."""
        segments = self.boundaries.person if self.boundaries is not None else ()
        p = x[:3, 3]
        return min((-b.penetration(p)[0] for b in segments), default=math.inf)

    def towards_body(self, x: Array) -> Array:
        """The unit direction (base frame) from an EE pose to the nearest part of the body."""
        segments = self.boundaries.person if self.boundaries is not None else ()
        if not segments:
            return np.zeros(3)
        p = x[:3, 3]
        _, normal = max((b.penetration(p) for b in segments), key=lambda dn: dn[0])
        out: Array = -normal
        return out

    def _set_zones(self) -> None:
        """The boundaries that act with :attr:`open_gates` open, into the control loop."""
        if self.boundaries is not None:
            self.loop.set_zones(self.boundaries.active(self.open_gates))

    def _apply_interpolator(self, params: Mapping[str, Any]) -> None:
        """The state's interpolator limits (§2.3.5), the defaults in a state without them, times
        :attr:`speed_scale`; re-planned only on a change (the segment restarts from the
        reference)."""
        limits = self._interpolator_limits
        ip = params.get("interpolator")
        if isinstance(ip, Mapping):
            limits = (
                float(ip.get("max_velocity") or limits[0]),
                float(ip.get("max_angular_velocity") or limits[1]),
            )
        if self.speed_scale != 1.0:
            limits = (limits[0] * self.speed_scale, limits[1] * self.speed_scale)
        if limits != self.interpolator.limits:
            self.interpolator.set_limits(*limits)

    def tick(self) -> None:
        """One 1 kHz tick: the hand's synergy loop, then the control loop and ``mj_step``."""
        self._hand_tick()
        self.loop.step()

    def _hand_drive(self) -> HandDrive:
        """The synergy's velocity loop: close or open at :data:`HAND_SPEED`, at most
        :data:`HAND_EFFORT` (the grip once the fingers stall on an object); none while
        ``hand_lock`` holds the fingers round a free object."""
        if self.hand_velocity is not None:  # the user's direct grasp control
            if self.data.eq_active[self._hand_lock] and self.hand_velocity >= 0.0:
                # round a held free object: closing further does nothing (opening releases it)
                return HandDrive(self._tendon, self._hand_act, 0.0, HAND_GAIN, 0.0)
            return HandDrive(
                self._tendon, self._hand_act, self.hand_velocity, HAND_GAIN, HAND_EFFORT
            )
        if self.hand_command == "open":
            return HandDrive(self._tendon, self._hand_act, -HAND_SPEED, HAND_GAIN, HAND_EFFORT)
        if self.data.eq_active[self._hand_lock]:
            return HandDrive(self._tendon, self._hand_act, 0.0, HAND_GAIN, 0.0)  # it rests
        if self._gripping:  # stalled on an object: the loop saturates at the grip
            v_grip = HAND_SPEED + self.grasp_effort / HAND_GAIN
            return HandDrive(self._tendon, self._hand_act, v_grip, HAND_GAIN, self.grasp_effort)
        # closing: at full speed, slowing over the grasp closure's last tenth to rest at it
        short = (self.grasp_closure - self.closure()) / CLOSURE_SLOWDOWN
        v_des = HAND_SPEED * float(np.clip(short, 0.0, 1.0))
        return HandDrive(self._tendon, self._hand_act, v_des, HAND_GAIN, self.grasp_effort)

    def _hand_tick(self) -> None:
        self._hand_drive().tick(self.data)

    def advance(self, until: float, ride: Ride | None = None, *, settled: float = 0.0) -> None:
        """Ticks (the hand's loop, the control loop and ``mj_step``) until the clock reaches
        ``until``: :meth:`tick` repeated (:meth:`_ride` with ``ride``), compiled where it can
        be (:meth:`~sctkit.sim.runner.ControlLoop.advance`, also for ``settled``); the wall
        seconds go to :attr:`ticks_s`."""
        t0 = _time.perf_counter()
        pc = self.platform
        # a held fixture's pull on the hand is the task's own (its whole-body boundaries move
        # the chair), as is a push the state makes on purpose (whole_body.yields: false): the
        # chair yields to what else pushes the hand
        fixture = self.held is not None and self.held not in self._free_geoms
        if pc.enabled and self.yields and not fixture and pc.gains.external_force:
            pc.tau_ext = self.external_platform_force(until - self.time)
        else:
            pc.tau_ext, self._ext_filtered = np.zeros(2), np.zeros(2)
        self.loop.advance(until, self._hand_drive(), ride, settled=settled)
        self.ticks_s += _time.perf_counter() - t0
        if self.loop.watch_state[:, 0].any():
            self._name_person_contacts()

    def _name_person_contacts(self) -> None:
        """Which robot geom touches which segment of the person now (the first of each)."""
        m, d = self.model, self.data
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            for pg, rg in ((g1, g2), (g2, g1)):
                seg = self._person_geoms.get(pg)
                if seg is not None and seg not in self._person_met:
                    body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[rg]))
                    geom = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, rg)
                    self._person_met[seg] = geom or f"a geom of {body}"

    def take_person_contacts(self) -> tuple[int, float, str]:
        """The robot's contacts with the person begun since the last call: how many, the
        deepest penetration (m) and where (``torso by palm, head``); then starts afresh."""
        state, names = self.loop.watch_state, self.loop.watched
        count = int(state[:, 1].sum())
        worst = float(state[:, 2].max(initial=0.0))
        where = list(
            dict.fromkeys(
                names[k][len(PERSON_PREFIX) :].partition("@")[0]
                for k in range(len(names))
                if state[k, 1] > 0
            )
        )
        said = ", ".join(
            f"{seg} by {self._person_met[seg]}" if seg in self._person_met else seg for seg in where
        )
        self.person_total += count
        self.person_worst = max(self.person_worst, worst)
        for seg in where:
            self.person_met.setdefault(seg, self._person_met.get(seg, "the robot"))
        state[:, 1:] = 0.0
        self._person_met = {}
        return count, worst, said

    def _penetration(self) -> float:
        """The deepest penetration of a virtual boundary since the last call, over every
        control tick (m; its clearance included)."""
        ws = self.controller.workspace
        worst, ws.worst = ws.worst, 0.0
        return worst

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

    def _rest_platform(self) -> None:
        """The chair rests (no whole-body motion, the default boundaries): between tasks and at
        a task's start. A task that ended in a whole-body state (open_fridge's swing) left the
        platform following the hand, and the reach for the door's handle then turned the chair
        45 degrees off its dock (measured)."""
        self.platform.enabled, self.platform.gains = False, self._platform_defaults
        self.yields = True
