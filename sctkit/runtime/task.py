"""One task running: a template interpreted against the world state (no physics).

:class:`TaskRun` joins the pieces of a shared-control task: the compiled state machine of the
(template, object) pair, a :class:`FrameContext` built from the world state, and the world
state itself, which receives the states' effects and learns which object the hand holds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from sctkit.runtime import se3
from sctkit.runtime.events import Readings
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.interpreter import SCT_RATE_HZ, SctInterpreter, Step
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array
from sctkit.runtime.world_state import WorldState


class TaskRun:
    """A template started for one grounded task: bindings -> world instances."""

    def __init__(
        self,
        lib: RuntimeLibrary,
        world: WorldState,
        template: str,
        bindings: Mapping[str, str],
        *,
        dt: float = 1.0 / SCT_RATE_HZ,
    ) -> None:
        """Set up the task; call :meth:`start` with the current EE pose.

        Args:
            lib: The runtime library.
            world: The world state: bound instances must be anchored in it.
            template: The template's name.
            bindings: ``object`` and every argument of the template -> world instance.
            dt: The SCT step period.
        """
        self.lib, self.world, self.template = lib, world, template
        self.bindings = dict(bindings)
        instance = world.object(self.bindings["object"])
        self.fsm = lib.fsm(template, instance.object)
        self.ctx = self._context()
        self.interpreter = SctInterpreter(
            self.fsm, self.ctx, bindings=self.bindings, effects=self._effect, dt=dt
        )

    def _context(self) -> FrameContext:
        world = self.world
        objects_json = {}
        poses = {}
        for inst in self.bindings.values():
            obj = world.object(inst)
            objects_json[inst] = self.lib.objects[obj.object]
            if obj.pose is not None:
                poses[inst] = obj.pose
        ctx = FrameContext.for_task(
            self.bindings,
            objects_json,
            poses,
            se3.inverse(world.T_world_base),
            self.lib.robot_frames,
        )
        for binding, inst in self.bindings.items():
            obj = world.object(inst)
            if obj.held_by is not None and obj.T_ee_obj is not None:
                ctx.held[binding] = obj.T_ee_obj
            ctx.see_frames(binding, obj.frames)  # a pulled-out handle
        return ctx

    def _effect(self, literal: Mapping[str, Any], bindings: Mapping[str, str]) -> None:
        # the interpreter has already moved the object into (or out of) ctx.held
        if literal["predicate"] == "grasped" and len(literal["args"]) == 2:
            binding, hand = literal["args"]
            inst, hand_inst = bindings[binding], bindings[hand]
            x = self.interpreter.x
            if literal["positive"] and binding in self.ctx.held:
                self.world.attach(inst, hand_inst, self.ctx.held[binding])
            elif not literal["positive"]:
                pose_base = self.ctx.object_pose(binding, x)
                self.world.detach(inst, self.world.T_world_base @ pose_base)
        self.world.apply(literal, bindings)

    def start(self, x0: Array) -> Step:
        """Enter the start state with the EE at ``x0`` (base frame)."""
        return self.interpreter.start(x0)

    def step(self, u: Sequence[float] | Array | None, readings: Readings | None = None) -> Step:
        """One SCT step (see :class:`SctInterpreter`)."""
        return self.interpreter.step(u, readings)

    @property
    def finished(self) -> bool:
        return self.interpreter.finished
