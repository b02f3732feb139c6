"""A template run end to end in simulation: world → scene → SCT → controller → MuJoCo → events.

:class:`Simulation` holds one MuJoCo scene of a world, the arm's impedance controller, the frame
interpolator and the 1 kHz :class:`~sctkit.sim.runner.ControlLoop`; :meth:`Simulation.run_task`
runs one template on it, the spec's loop at its three rates:

- **30 Hz, the SCT step.** The sensors are read (below); the world state learns the chair's
  pose (odometry: the base body's pose) and the free objects' poses; the user (a
  :class:`~sctkit.run.person.SimulatedUser` following an :class:`~sctkit.run.person.IntentModel`,
  or the rows of a replay file) gives ``u`` and the trigger; the interpreter steps and its
  ``X_sct`` (base frame) becomes, in the world, the interpolator's new target. On entering a
  state its ``robot`` parameters are applied: stiffness and damping ratio of the impedance,
  the elbow target of the null-space task, the hand command.
- **10 Hz, task inference**, while the user reaches for a task (:meth:`Simulation.reach`): a
  cycle on the commanded EE pose, until it starts the task. Once a template runs it is cycled
  only for observers (the tablet view's task list), given ``inference``.

**Coordination** (§2.2): :attr:`Simulation.coordinator` holds the device the user controls,
the control scheme, the interpolators' speed, the wheelchair's mode and the running task. The
user's input goes to that device: the arm (direct translation, rotation or grasp while
reaching, the template's input mappings in a task), the wheelchair (driven through the
platform's admittance, the arm riding with it; the simulated person's drive to a task switches
to it with the head switch, :mod:`sctkit.run.driving`), the tablet or nothing (the arm rests, the
template sees no input). Task inference's autostart, a selection on the tablet (or the
simulated person's, abbreviated) and a template's end are its events; a task cancelled on
the tablet ends at once, failed.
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
  Under direct grasp control the user's closing input welds alike and their opening input
  releases (:meth:`~sctkit.sim.plant.Plant.direct_grasp`), so a person can pick an object
  up with direct translation and grasp alone.
- ``joints``: the joint position of each bound articulated object.

A task ends when its end state is reached (then its success is judged from physics by
:mod:`sctkit.sim.criteria`), when ``timeout`` simulated seconds pass (failed: where it was
stuck), when the replay rows run out, or when the simulation diverges.
"""

from __future__ import annotations

import copy
import time as _time
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from sctkit.control.velocity_integration import VelocityIntegrator
from sctkit.run.driving import (
    DRIVE_SETTLE,
    DRIVE_SPEED,
    Driver,
)
from sctkit.run.episode import (
    REACH_SPEED,
    Observer,
    Replay,
    ReplayEnded,
    Sample,
    Source,
    Status,
    TaskResult,
    _model_of,
    turn_intent,
)
from sctkit.run.park import (
    PARK_TIME,
    ArmPark,
)
from sctkit.run.perceived import PerceivedWorld
from sctkit.run.person import Intent, IntentModel
from sctkit.run.plant_view import PlantView
from sctkit.run.success import Success
from sctkit.runtime import se3
from sctkit.runtime.coordination import (
    Cancel,
    CoordinationEvent,
    CoordinationState,
    Coordinator,
    Device,
    IllegalEvent,
    PlatformMotion,
    Scheme,
    SelectScheme,
    SelectTask,
    TaskFinished,
    TaskStartedByInference,
)
from sctkit.runtime.inference import task_id
from sctkit.runtime.interpreter import SCT_RATE_HZ
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.sim.plant import (
    HAND_SPEED,
    MOVING_FRAME,
    Plant,
    _yaw,
)
from sctkit.sim.runner import Ride, SimulationDiverged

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

REACH_BACK = 0.10
"""The reach aims this far (m) back from the task's target along its approach axis (x): the
open fingers reach 8.5 cm past the palm, which stops 2 cm short of a graspable; the arm does
not reach much closer to the chair with the palm forward."""

K_ROT = 0.5
"""``k_rot`` (rad/s) of direct control while reaching (the velocity integrator's default)."""

K_GRASP = HAND_SPEED
"""``k_grasp``: the synergy's tendon velocity (rad/s) at full deflection in direct grasp
control, the speed of the hand's own open and close commands."""

CHAIR_AT_REST = 1e-3
"""The chair's desired twist (m/s, rad/s) under which a chair the user let go of is at rest."""

COSTS = ("sct_step", "user", "inference", "perception", "world_sync", "recording")
"""The parts of the 30 Hz and 10 Hz loop :attr:`Simulation.costs` times (the 1 kHz ticks are
:attr:`~sctkit.sim.plant.Plant.ticks_s` and the control loop's ``timer``)."""

SELECT_AFTER = 2.0
"""Seconds at the aim, hand turned, without an automatic start, after which the simulated
person selects the task on the tablet (a task whose first state's constraints are not met at
the aim, or one task inference ranks below another)."""


class Simulation(Plant):
    """A :class:`~sctkit.sim.plant.Plant` driven through an episode: reaching for tasks, driving
    the chair, parking the arm, running templates with a simulated person, recording.

    Args:
        lib: The runtime library.
        world: The world state (its instances are placed in the scene; it is updated as the
            simulation runs).
        keyframe: The robot's start posture.
    """

    def __init__(self, lib: RuntimeLibrary, world: WorldState, *, keyframe: str = "home") -> None:
        super().__init__(lib, world, keyframe=keyframe)
        self.samples: list[Sample] = []
        self.results: list[TaskResult] = []
        self.events: list[tuple[float, int, str]] = []
        """``(time, task index, state entered)``."""
        self.wall = 0.0
        """Wall-clock seconds spent in :meth:`reach` and :meth:`run_task`."""
        self.cpu = 0.0
        """This thread's CPU seconds in the same calls: :attr:`wall` less the time the
        operating system gave the core to other processes (a shared machine's)."""
        self.costs = dict.fromkeys(COSTS, 0.0)
        """Wall seconds spent in each part of :data:`COSTS` (:meth:`components_ms_per_s`)."""
        self.worst_penetration = 0.0
        """The deepest penetration of a workspace boundary over the run, every phase (m)."""
        self.coordinator = Coordinator(CoordinationState(device=Device.ARM))
        """The one source of the device the user controls, the control scheme, the
        interpolators' speed, the wheelchair's mode and the running task (§2.2); events come
        from the tablet view, a scripted user and this loop. The user's input goes to the
        device: the arm (direct control, or the running task's template), the wheelchair
        (driven through the platform's admittance), the tablet (it reaches the observers in
        each :class:`Status`, whatever the device) or nothing."""
        self._user_drives = False  # the platform's command is the user's (device wheelchair)
        self._coasting = False  # the chair the user drove is not at rest yet
        self._ride_pose = np.eye(4)  # where the hand rides with the chair (base frame)
        self.observers: list[Observer] = []
        """Called at every SCT step of :meth:`reach` and :meth:`run_task` (:data:`Observer`)."""
        self.plant_view = PlantView(self, dict(lib.robot_parts))
        """The plant as success checks read it."""
        self.parking = ArmPark(self)
        """The home button between tasks."""
        self.driving = Driver(self)
        """Docking and driving the chair."""
        self.perceived: PerceivedWorld | None = None
        """The world state from perception (odometry, camera, anchoring) instead of the
        simulator's truth (:mod:`sctkit.run.perceived`); None: the truth."""

    # ------------------------------------------------------------------ parking and driving
    def park(self, seconds: float = PARK_TIME, *, back_out: bool = True) -> None:
        """:meth:`ArmPark.park <sctkit.run.park.ArmPark.park>`, timed into :attr:`wall` and
        :attr:`cpu` (its simulated seconds count in :attr:`time`)."""
        wall0, cpu0 = _time.perf_counter(), _time.thread_time()
        try:
            self.parking.park(seconds, back_out=back_out)
        finally:
            self.wall += _time.perf_counter() - wall0
            self.cpu += _time.thread_time() - cpu0

    def dock(self, target: Array) -> tuple[float, float, float] | None:
        """:meth:`Driver.dock <sctkit.run.driving.Driver.dock>`."""
        return self.driving.dock(target)

    def stand(self, pose: Array) -> list[tuple[float, float, float]]:
        """:meth:`Driver.stand <sctkit.run.driving.Driver.stand>`."""
        return self.driving.stand(pose)

    def _drive(
        self, run: TaskRun, dock: tuple[float, float, float], **kwargs: Any
    ) -> tuple[bool, str]:
        return self.driving._drive(run, dock, **kwargs)

    # ------------------------------------------------------------------ the user's device
    def _chair_input(self, u: Array, state: CoordinationState) -> bool:
        """The wheelchair as the device: ``u`` drives it through the platform's admittance,
        ``u[0]`` forward in translation, ``u[1]`` turning in rotation (the axes the simulated
        person drives with); the user's whole-body choice on the platform otherwise. Returns
        whether the chair is the device (the arm then rides with it)."""
        if state.device is Device.WHEELCHAIR:
            v = DRIVE_SPEED[0] * float(u[0]) if len(u) > 0 else 0.0
            w = DRIVE_SPEED[1] * float(u[1]) if len(u) > 1 else 0.0
            if state.platform_motion is PlatformMotion.TRANSLATION:
                self.platform.command = np.array([v, 0.0])
            else:
                self.platform.command = np.array([0.0, w])
            self._user_drives = self._coasting = True
            return True
        self._release_chair()
        if self._coasting:  # the arm rides with the chair until it is at rest
            self._coasting = float(np.abs(self.platform.eta).max()) > CHAIR_AT_REST
        return self._coasting

    def _release_chair(self) -> None:
        """The user lets go of the chair: its admittance brings it to rest, the wheel loop's
        integral from zero (wound up while driving, it turned the chair on at 0.06 rad/s)."""
        if self._user_drives:
            self.platform.command, self._user_drives = None, False
            self.platform.pi.reset()

    def _direct(
        self, vi: VelocityIntegrator, u: Array, dt: float, f_v: Array | None = None
    ) -> tuple[Array, bool]:
        """One step of direct control (§2.3.4) with the coordinator's device and scheme:
        ``(X_d in the base frame, whether the chair is driven)``; ``f_v``: the workspace
        boundary force (base frame) that stops the translation into a wall, if any."""
        state = self.coordinator.state
        uu = np.zeros(3)
        if state.device is Device.ARM:
            uu[: len(u)] = u
        chair = self._chair_input(np.asarray(u, float), state)
        self.platform.enabled = state.whole_body  # [WB]: the chair follows the hand (§2.3.2)
        scale = state.speed_scale
        vi.k_trans, vi.k_rot = REACH_SPEED * scale, K_ROT * scale
        if state.scheme is Scheme.GRASP:  # u[0] is the hand's joint velocity
            self.hand_velocity = K_GRASP * scale * float(uu[0])
            self.direct_grasp()  # closing on an object welds it, opening lets it go
            return vi.pose, chair
        if self.hand_velocity is not None:
            self.hand_velocity = 0.0  # out of grasp control the hand holds where it is
        if not state.scheme.direct:  # a task was just started: it takes over at once
            return vi.pose, chair
        return vi.step(uu, str(state.scheme), f_v, dt).pose, chair

    def _person_scheme(self, wanted: Scheme, before: Scheme | None) -> Scheme:
        """The simulated person's own switch between translation and rotation while reaching
        (their tablet navigation not simulated), made when their wish changes from ``before``:
        a scheme chosen on the tablet meanwhile stays. Returns the wish."""
        state = self.coordinator.state
        if wanted is not before and state.scheme is not wanted and not state.task:
            self._process(SelectScheme(wanted, via_tablet=False))
        return wanted

    def _set_speed(self, params: Any) -> None:
        """The user's interpolator speed into the plant, when it changed."""
        scale = self.coordinator.state.speed_scale
        if scale != self.speed_scale:
            self.speed_scale = scale
            self._apply_interpolator(params)

    def _notify(self, status: Status) -> None:
        for observer in self.observers:
            observer(self, status)

    def _command(self, user: Source, intent: Intent, t: float) -> tuple[Array, Any]:
        """``user.command(intent, t)``, timed as the user's."""
        t0 = _time.perf_counter()
        try:
            return user.command(intent, t)
        finally:
            self.costs["user"] += _time.perf_counter() - t0

    def _infer(self, inference: Any, x: Array) -> Any:
        """A task inference cycle on ``x``, timed."""
        t0 = _time.perf_counter()
        out = inference.cycle(x)
        self.costs["inference"] += _time.perf_counter() - t0
        return out

    def components_ms_per_s(self) -> dict[str, float]:
        """Where the time of :attr:`wall` went, in ms per simulated second: ``physics``
        (``mj_step``), ``compiled_tick`` (the rest of the compiled 1 kHz ticks: interpolator,
        controller, platform), ``tick_python`` (the ticks' Python: Python ticks less their
        ``mj_step``, and around the compiled calls), then :data:`COSTS` (``perception`` only
        when on) and ``other`` (the loops' own Python, the rest). ``physics`` and
        ``compiled_tick`` need the control loop's ``timer[0]`` set from the start; without it
        the ticks are one ``ticks``."""
        per_s = 1e3 / self.time if self.time > 0 else 0.0
        timer = self.loop.timer
        parts: dict[str, float] = {}
        if timer[0]:
            parts["physics"] = float(timer[1] + timer[2])
            parts["compiled_tick"] = float(timer[3] - timer[1])
            parts["tick_python"] = self.ticks_s - float(timer[3] + timer[2])
        else:
            parts["ticks"] = self.ticks_s
        parts.update(self.costs)
        if self.perceived is None:
            del parts["perception"]
        parts["other"] = self.wall - sum(parts.values())
        return {k: round(v * per_s, 3) for k, v in parts.items()}

    def _sync_world(self, run: TaskRun) -> tuple[Array, Array, Array]:
        """The chair's and the free objects' poses into the world state and the task's frames.

        Returns:
            ``T_world_base``, its inverse, and the measured EE pose in the world: what the
            rest of the step needs, read once.
        """
        t0 = _time.perf_counter()
        world = self.world
        t_base = self.base_pose()
        perceived = self.perceived
        # the world's chair pose: the simulator's, or the odometry's under perception
        believed = t_base if perceived is None else perceived.base()
        # on floats: the chair moved by more than 1e-6 in any entry (three numpy calls cost more)
        now, known = believed.tolist(), world.T_world_base.tolist()
        if any(
            abs(a - b) > 1e-6
            for ra, rb in zip(now, known, strict=True)
            for a, b in zip(ra, rb, strict=True)
        ):
            world.move_base(believed)
        t_base_world = se3.inverse(t_base)  # the robot's own frame: commands, the arm's pose
        t_believed_world = t_base_world
        if perceived is not None:
            t_believed_world = se3.inverse(believed)
            t1 = _time.perf_counter()
            perceived.step(run.bindings, believed)
            spent = _time.perf_counter() - t1
            self.costs["perception"] += spent
            t0 += spent  # not the world sync's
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
                    ctx.objects[binding] = t_believed_world @ origin
                moving = self._moving.get(inst)
                if moving is not None and binding in ctx.frames:
                    frames = ctx.frames[binding] = dict(ctx.frames[binding])
                    handle = frames[MOVING_FRAME] = self.handle_in_object(inst)
                    # the world model sees the handle where it is (task inference measures
                    # the distance to it there); a change under 1 mm is not news
                    seen = world.object(inst).frames.get(MOVING_FRAME)
                    if seen is None or se3.norm(seen[:3, 3] - handle[:3, 3]) > 1e-3:
                        world.move_frame(inst, MOVING_FRAME, handle)
                continue
            if perceived is not None:  # where anchoring put it; a held one at its grasp
                anchored = world.object(inst).pose
                if binding not in ctx.held:
                    perceived.grasped.discard(inst)
                    if anchored is not None:
                        ctx.objects[binding] = t_believed_world @ anchored
                elif inst in perceived.grasped:  # as sightings in the hand correct it
                    grasp_now = world.object(inst).T_ee_obj
                    if grasp_now is not None:
                        ctx.held[binding] = grasp_now
                elif self.held == inst:
                    # the grasp as the hand closed on it: the measured EE against the object's
                    # last anchored pose (not the commanded pose the interpreter had)
                    perceived.grasped.add(inst)
                    if binding in ctx.objects:
                        grasp = se3.inverse(t_base_world @ ee) @ ctx.objects[binding]
                        ctx.held[binding] = grasp
                        hand = world.object(inst).held_by
                        if hand is not None:
                            world.attach(inst, hand, grasp)
                continue
            pose = t_base_world @ self.scene.object_pose(self.data, inst)
            if binding in ctx.held:
                if self.held == inst:  # the grasp as it is, not as the commanded pose implied
                    if ee_base is None:
                        ee_base = t_base_world @ ee
                    ctx.held[binding] = se3.inverse(ee_base) @ pose
                continue
            ctx.objects[binding] = pose
        if perceived is not None and perceived.seen is not None:
            self._truth_into(perceived.seen, run, t_base_world, ee)
        self.costs["world_sync"] += _time.perf_counter() - t0
        return t_base, t_base_world, ee

    def _person_view(self, run: TaskRun, t_base_world: Array, ee: Array) -> Any:
        """The task's frames as the simulated person sees them: the robot's own
        (``run.ctx``) on the simulator's truth; under perception the truth
        (:meth:`_truth_into`). The person drives and reaches to the door they see, not to
        where the robot's drifting world model has it."""
        if self.perceived is None:
            return run.ctx
        seen = copy.deepcopy(run.ctx)
        self._truth_into(seen, run, t_base_world, ee)
        return seen

    def _truth_into(self, seen: Any, run: TaskRun, t_base_world: Array, ee: Array) -> None:
        """The task's frames as the simulator has them, into ``seen``: what the simulated
        person sees when the robot's world state is perceived (its goals are judged there);
        held as the robot holds (``run.ctx.held``), at the grasp as it is."""
        for binding, inst in run.bindings.items():
            if inst not in self.scene.objects:
                continue
            pose = t_base_world @ self.scene.object_pose(self.data, inst)
            moving = self._moving.get(inst)
            if moving is not None and binding in seen.frames:
                frames = seen.frames[binding] = dict(seen.frames[binding])
                frames[MOVING_FRAME] = self.handle_in_object(inst)
            if binding in run.ctx.held:
                if self.held == inst:
                    seen.held[binding] = se3.inverse(t_base_world @ ee) @ pose
                elif binding not in seen.held:
                    seen.held[binding] = run.ctx.held[binding]
                continue
            seen.held.pop(binding, None)
            seen.objects[binding] = pose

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
        """Record one SCT step; returns the deepest boundary penetration since the last."""
        t0 = _time.perf_counter()
        penetration = self._penetration()
        self.worst_penetration = max(self.worst_penetration, penetration)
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
        self.costs["recording"] += _time.perf_counter() - t0
        return penetration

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
        planned = self._task_id(template, bindings)
        if self.coordinator.state.task is not None:
            return True, ""  # chosen on the tablet already
        by_hand = task is None or task.autostart is None or target_ref.get("object") != "object"
        if by_hand and not getattr(user, "selects_on_tablet", False):
            # started by hand from the task list: a task offered only by hand, or one whose
            # target is not on its object (place's surface.top, drink's mouth) and so gives
            # no pose to reach for
            self._start_by_hand(planned)
            return True, ""
        run = TaskRun(self.lib, self.world, template, bindings)
        if by_hand:  # a person who selects it on the tablet: no reach meanwhile
            return self._directed(
                lambda: self._await_selection(run, user=user, inference=inference, timeout=timeout)
            )
        return self._directed(
            lambda: self._reach(task, run, user=user, inference=inference, timeout=timeout)
        )

    def _directed(self, phase: Callable[[], tuple[bool, str]]) -> tuple[bool, str]:
        """A phase of direct control (reaching, or waiting for a selection): timed into
        :attr:`wall` and :attr:`cpu`, a divergence its ``why not``, the chair let go after."""
        wall0, cpu0 = _time.perf_counter(), _time.thread_time()
        try:
            return phase()
        except SimulationDiverged as exc:
            return False, str(exc)
        finally:
            self._let_go()
            self.wall += _time.perf_counter() - wall0
            self.cpu += _time.thread_time() - cpu0

    def _task_id(self, template: str, bindings: Mapping[str, str]) -> str:
        """The grounded task's id (task inference's), in the template's parameter order."""
        names = [name for name, _ in self.lib.templates[template].parameters]
        if set(names) != set(bindings):
            return task_id(template, bindings)
        return task_id(template, {name: bindings[name] for name in names})

    def _start_by_hand(self, planned: str) -> None:
        """The simulated person picks ``planned`` from the task list (their navigation not
        simulated)."""
        self._process(SelectTask(planned, via_tablet=False))

    def _process(self, event: CoordinationEvent) -> bool:
        """An event of this loop's to the coordinator; False when refused: only when the
        tablet's thread changed the state since this loop read it (its event came first)."""
        try:
            self.coordinator.handle(event)
        except IllegalEvent:
            return False
        return True

    def await_selection(
        self,
        template: str,
        bindings: Mapping[str, str],
        *,
        user: Source,
        inference: Any,
        timeout: float = 30.0,
    ) -> tuple[bool, str]:
        """Direct control with no target to reach for, until a task is started (on the
        tablet) or ``timeout`` simulated seconds pass: the user's input goes to the
        coordinator's device and scheme as it is (``template`` and ``bindings``: the objects
        whose poses the world state follows meanwhile). Returns ``(started, why not)``."""
        run = TaskRun(self.lib, self.world, template, bindings)
        return self._directed(
            lambda: self._await_selection(run, user=user, inference=inference, timeout=timeout)
        )

    def _let_go(self) -> None:
        """Direct control over: a chair the user drove comes to rest, the arm riding with it."""
        self._release_chair()
        if self._coasting:
            self.advance(self.time + DRIVE_SETTLE, ride=self._ride(), settled=CHAIR_AT_REST)
            self._coasting = False

    def _ride(self, x_base: Array | None = None) -> Ride:
        """The hand held at ``x_base`` (base frame; None: where it was last held so) while the
        chair moves."""
        if x_base is not None:
            self._ride_pose = x_base
        return Ride(self._base, self._ride_pose)

    def _await_selection(
        self, run: TaskRun, *, user: Source, inference: Any, timeout: float
    ) -> tuple[bool, str]:
        _, t_base_world, ee = self._sync_world(run)
        vi = VelocityIntegrator(t_base_world @ ee, k_trans=REACH_SPEED)
        index = len(self.results)
        self.events.append((self.time, index, "reach"))
        t0 = next_sct = next_inf = self.time
        n_inputs = run.interpreter.n_inputs
        r = None
        while self.coordinator.state.task is None:
            now = self.time
            t_base, t_base_world, ee = self._sync_world(run)
            if now >= next_inf - 1e-9:
                next_inf += 1.0 / INFERENCE_RATE_HZ
                r = self._infer(inference, vi.pose)
            try:
                u, trigger = self._command(user, Intent(np.zeros(n_inputs)), now - t0)
            except ReplayEnded:
                return False, "the replay ended while waiting for a selection"
            x_cmd, chair = self._direct(vi, u, 1.0 / SCT_RATE_HZ)
            self.interpolator.set_target(t_base @ x_cmd, now)
            self._sample(index, "reach", u, False, t_base @ x_cmd, ee, t_base)
            self._notify(
                Status(now, "reach", index, run.template, run.bindings, "reach",
                       str(self.coordinator.state.scheme), np.asarray(u, float), bool(trigger), r)
            )  # fmt: skip
            if now - t0 >= timeout:
                self._release_chair()
                return False, f"no task selected on the tablet within {timeout:g} s"
            next_sct += 1.0 / SCT_RATE_HZ
            self.advance(next_sct, ride=self._ride(x_cmd) if chair else None)
        self._release_chair()
        return True, ""

    def _reach(
        self, task: Any, run: TaskRun, *, user: Source, inference: Any, timeout: float
    ) -> tuple[bool, str]:
        model = _model_of(user)
        _, t_base_world, ee = self._sync_world(run)
        x = t_base_world @ ee
        view = self._person_view(run, t_base_world, ee)
        target = view.resolve(run.fsm["target"], x)
        on_line = "dock" in run.fsm  # the template says where the chair stands (a door's)
        if on_line:
            stops = self.stand(self.base_pose() @ view.resolve(run.fsm["dock"], x))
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
            target = self._person_view(run, t_base_world, ee).resolve(run.fsm["target"], x)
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
        chair = False
        wish: Scheme | None = None
        n_inputs = run.interpreter.n_inputs
        r = None
        aimed_since: float | None = None
        turning = True  # at the aim: until within TURNED[0], and again beyond TURNED[1]
        while True:
            now = self.time
            if now >= next_inf - 1e-9:
                next_inf += 1.0 / INFERENCE_RATE_HZ
                r = self._infer(inference, x_cmd)
                if self.coordinator.state.task is not None:  # chosen on the tablet (sctkit.gui)
                    self._release_chair()
                    return True, ""
                lined_up = len(waypoints) == 1  # on the last leg, behind the target
                if lined_up and r.autostart is not None and r.autostart.id == task.id:
                    self._release_chair()
                    self._process(TaskStartedByInference(task.id))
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
                    if (
                        now - aimed_since >= SELECT_AFTER
                        and r.status(task.id).applicable
                        and not getattr(user, "selects_on_tablet", False)
                    ):
                        self.events.append((now, index, "selected"))
                        self._release_chair()
                        self._start_by_hand(task.id)
                        return True, ""
                else:
                    aimed_since = None
                mode = "rotation" if at_aim and turning else "translation"
                wish = self._person_scheme(Scheme(mode), wish)
                if mode == "rotation":
                    ideal = turn
                elif dist > 2e-3:
                    speed = min(1.0, max(model.min_speed, dist / model.slow_down))
                    ideal = gap / dist * speed
                else:
                    ideal = np.zeros(3)
                towards = None
                if model.push == "always":  # straight for the nearest part of the body
                    towards = self.towards_body(x_cmd)[:n_inputs]
                try:
                    u, trigger = self._command(
                        user, Intent(ideal[:n_inputs], towards=towards), now - t0
                    )
                except ReplayEnded:
                    return False, "the replay ended while reaching"
                # §2.3.4's c(f_V, ẋ_d): the integration stops into a workspace boundary
                f_v = t_base[:3, :3].T @ self.controller.workspace.total_force
                # the coordinator's device and scheme: the arm, the chair, the hand, or rest
                x_cmd, chair = self._direct(vi, u, dt_sct, f_v)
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
                            str(self.coordinator.state.scheme),
                            np.asarray(u, float),
                            bool(trigger),
                            r,
                        )
                    )
                if now - t0 >= timeout:
                    self._release_chair()
                    st = self._infer(inference, x_cmd).status(task.id)
                    return False, (
                        f"not started by task inference after {timeout:g} s of reaching: "
                        + "; ".join(st.why_not)
                    )
            self.advance(min(next_inf, next_sct), ride=self._ride(x_cmd) if chair else None)

    def run_task(
        self,
        template: str,
        bindings: Mapping[str, str],
        *,
        user: Source,
        timeout: float = 60.0,
        spots: Mapping[str, Array] | None = None,
        progress: Callable[[float], None] | None = None,
        inference: Any = None,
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
            inference: Task inference, cycled at 10 Hz for the observers (the tablet's task
                list stays live during a task); None, or no observers: not cycled.

        The user's input reaches the template only while the arm is the device (the
        coordinator's); with the wheelchair it drives the chair, with the tablet or nothing
        the template sees no input. A task cancelled on the tablet ends here, failed.
        """
        index = len(self.results)
        run = TaskRun(self.lib, self.world, template, bindings)
        me = self._task_id(template, run.bindings)
        coordinator = self.coordinator
        if coordinator.state.task is None:  # run directly (a replay, a test): started by hand
            self._start_by_hand(me)
        elif coordinator.state.task != me:
            raise IllegalEvent(
                f"cannot run '{me}': the coordinator's active task is '{coordinator.state.task}'"
            )
        self.hand_velocity = None  # the template's hand commands
        t_base, t_base_world, ee = self._sync_world(run)
        run.start(t_base_world @ ee)
        t_base0 = t_base
        it = run.interpreter
        success = Success(run.fsm.get("success"), self.plant_view, run.bindings)
        spots_base = {b: (t_base_world @ np.append(p, 1.0))[:3] for b, p in (spots or {}).items()}
        model = _model_of(user)
        if self.perceived is not None:  # the person sees the world itself, not the robot's model
            self.perceived.seen = copy.deepcopy(run.ctx)
            self._truth_into(self.perceived.seen, run, t_base_world, ee)
        intent = IntentModel(
            it,
            seen=None if self.perceived is None else self.perceived.seen,
            joints=self._joint_frames(run, t_base_world),
            spots=spots_base,
            slow_down=model.slow_down,
            min_speed=model.min_speed,
            body=self.body_distance if model.push != "task" else None,
        )
        self._rest_platform()  # unless a state asks for whole-body motion, or the user
        whole_body = coordinator.state.whole_body
        if whole_body:
            self.platform.enabled = True
        self.speed_scale = coordinator.state.speed_scale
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
        chair = False
        next_inf = t0
        inferred = None
        no_input = np.zeros(it.n_inputs)
        costs = self.costs
        wall0, cpu0 = _time.perf_counter(), _time.thread_time()
        try:
            while True:
                now = self.time
                if now >= next_sct - 1e-9:
                    next_sct += dt_sct
                    state = coordinator.state
                    if state.task != me:  # cancelled on the tablet
                        reason = f"aborted on the tablet in state '{it.state}'"
                        break
                    if state.whole_body != whole_body:  # the user's [WB] choice
                        whole_body = self.platform.enabled = state.whole_body
                    self._set_speed(it.robot_parameters)
                    t_base, t_base_world, ee = self._sync_world(run)
                    t1 = _time.perf_counter()
                    readings = self.readings(run, ee)
                    x_meas = t_base_world @ ee
                    t2 = _time.perf_counter()
                    costs["world_sync"] += t2 - t1
                    intent.observe(x_meas, readings.joints, t_base_world @ t_base0)
                    try:
                        u, trigger = user.command(intent.intent(now - t0), now - t0)
                    except ReplayEnded:
                        reason = f"the replay ended in state '{it.state}'"
                        break
                    t1 = _time.perf_counter()
                    costs["user"] += t1 - t2
                    chair = self._chair_input(np.asarray(u, float), state)
                    arm = state.device is Device.ARM  # else the template sees no input
                    step = run.step(
                        u if arm else no_input,
                        replace(readings, trigger=bool(trigger) and arm, ee=x_meas),
                    )
                    t2 = _time.perf_counter()
                    costs["sct_step"] += t2 - t1
                    if step.entered is not None:
                        self._apply_robot(it.robot_parameters)
                        self.events.append((now, index, step.entered))
                        states.append((now - t0, step.entered))
                    target = t_base @ step.x
                    self.interpolator.set_target(target, now)
                    t1 = _time.perf_counter()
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
                    costs["recording"] += _time.perf_counter() - t1
                    pen = self._sample(index, it.state, u, trigger, target, ee, t_base, res)
                    max_pen = max(max_pen, pen)
                    success.update(dt_sct, it.state)
                    if self.observers:
                        if inference is not None and now >= next_inf - 1e-9:
                            next_inf += 1.0 / INFERENCE_RATE_HZ
                            inferred = self._infer(inference, x_meas)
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
                                inferred,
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
                self.advance(next_sct, ride=self._ride(step.x) if chair else None)
        except SimulationDiverged as exc:
            reason = str(exc)
        finally:
            self._let_go()
            if coordinator.state.task == me:
                # finished, or timed out, diverged, the replay ended: the task is stopped
                self._process(TaskFinished(me) if finished else Cancel())
        self.wall += _time.perf_counter() - wall0
        self.cpu += _time.thread_time() - cpu0
        outcome = "failed"
        if finished:
            outcome, reason = success.result()
        touched, deepest, where = self.take_person_contacts()
        if touched:  # a safety event: the task fails whatever the world shows
            outcome = "failed"
            reason = (
                f"the robot touched the person ({touched} contact{'s' if touched > 1 else ''}, "
                f"{deepest * 1000:.0f} mm deep: {where})" + (f"; {reason}" if reason else "")
            )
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
            person_contacts=touched,
            person_penetration=deepest,
            person_where=where,
            states=states,
        )
        self.results.append(result)
        return result
