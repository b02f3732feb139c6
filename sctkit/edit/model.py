"""The editor's state without any GUI: the file, its check, the chosen object and the preview.

:class:`EditorModel` is what the viser page drives and what ``sct bench editor_update``
measures: :meth:`EditorModel.set_value` changes one value of the document, re-checks it as
``sct validate`` would (:mod:`sctkit.edit.validation`), re-compiles the template for the chosen
object and recomputes the preview of the selected state (:mod:`sctkit.edit.preview`). A document
that does not validate still gives what can be compiled and drawn.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sctkit.dsl.diagnostics import Report
from sctkit.dsl.values import pose_si
from sctkit.edit.document import EditedFile, PathKey
from sctkit.edit.preview import Shape, constrained_pose, state_preview
from sctkit.edit.validation import Checker, Validation
from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.frames import FrameContext
from sctkit.runtime.se3 import Array

__all__ = ["EditorModel", "Parameter", "Update"]

SKIPPED_KEYS = {"doc"}
"""Keys not shown as parameters (free text)."""


@dataclass(frozen=True)
class Parameter:
    """One editable scalar of the document."""

    path: PathKey
    """Where it is in the document."""
    label: str
    """How it is named in the GUI (``active_constraints[0].half_angle``)."""
    value: Any
    """The value as written (``20deg``, ``0.7``, ``true``)."""


@dataclass(frozen=True)
class Update:
    """What changed after an edit: the check, and the preview of the selected state."""

    validation: Validation
    shapes: tuple[Shape, ...]
    problems: tuple[str, ...]
    """Parts that could not be compiled or drawn."""


def _scalars(node: Any, path: PathKey, label: str) -> list[Parameter]:
    out: list[Parameter] = []
    if isinstance(node, Mapping):
        for key, value in node.items():
            if key in SKIPPED_KEYS:
                continue
            out += _scalars(value, (*path, key), f"{label}.{key}" if label else str(key))
    elif isinstance(node, list):
        if all(not isinstance(v, Mapping | list) for v in node):  # a short list: one value
            out.append(Parameter(path, label, node))
        else:
            for i, value in enumerate(node):
                out += _scalars(value, (*path, i), f"{label}[{i}]")
    else:
        out.append(Parameter(path, label, node))
    return out


class EditorModel:
    """A template file opened for editing, checked and compiled for one object.

    Args:
        path: The template file.
        folder: The folder the user opened (writes stay in it); default: the file's folder.
        library: The library it is checked against (``sct validate --library``); None: bundled.
        obj: The object to instantiate the template for (default: the first it applies to).
        world: The world its frames are placed in (default: the first world that has it).
        extra: More files checked with it (a world file not in the library).

    Raises:
        UsageError: The file cannot be read, or the object is unknown.
    """

    def __init__(
        self,
        path: Path,
        *,
        folder: Path | None = None,
        library: Path | None = None,
        obj: str | None = None,
        world: str | None = None,
        extra: Sequence[Path] = (),
    ) -> None:
        self.file = EditedFile(path, folder)
        self.checker = Checker(path, library, extra)
        try:
            self._open(obj, world)
        except BaseException:
            self.checker.close()  # its scratch folder
            raise

    def _open(self, obj: str | None, world: str | None) -> None:
        self.requested_object, self.requested_world = obj, world
        self.object: str | None = None
        self.world: str | None = None
        self.fsm: Mapping[str, Any] | None = None
        self.ctx: FrameContext | None = None
        self.x_command: Array | None = None
        self.state: str | None = None
        self.compile_problems: list[str] = []
        self.validation = self.checker.check(self.file.text)
        self.file.disk_valid = self.validation.ok
        self._choose_object()
        self._compile()
        self.state = self._first_state()

    def close(self) -> None:
        self.checker.close()

    def _first_state(self) -> str | None:
        """The compiled start state, else the first state written."""
        if self.fsm is not None:
            return str(self.fsm.get("start") or next(iter(self.fsm["states"]), ""))
        states = self.states()
        return states[0] if states else None

    # --- what the document holds --------------------------------------------------------

    @property
    def template(self) -> str | None:
        tree = self.file.tree
        name = tree.get("template") if isinstance(tree, Mapping) else None
        return name if isinstance(name, str) else None

    def states(self) -> list[str]:
        """The template's states as written (empty when the document has none)."""
        tree = self.file.tree
        states = tree.get("states") if isinstance(tree, Mapping) else None
        return [str(s) for s in states] if isinstance(states, Mapping) else []

    def transitions(self, state: str) -> list[tuple[str, str]]:
        """``(to, condition as written)`` of each transition of a state."""
        tree = self.file.tree
        spec = tree["states"].get(state) if state in self.states() else None
        out = []
        for tr in (spec or {}).get("transitions") or []:
            if isinstance(tr, Mapping):
                out.append((str(tr.get("to")), _plain(tr.get("when"))))
        return out

    def parameters(self, state: str | None = None) -> list[Parameter]:
        """Every scalar of a state (default: the selected one), then the template's
        ``parameters``."""
        state = state or self.state
        tree = self.file.tree
        out: list[Parameter] = []
        if state is not None and state in self.states():
            out += _scalars(tree["states"][state], ("states", state), "")
        if isinstance(tree, Mapping) and isinstance(tree.get("parameters"), Mapping):
            out += _scalars(tree["parameters"], ("parameters",), "parameters")
        return out

    # --- compiling and drawing ----------------------------------------------------------

    def _choose_object(self) -> None:
        rl = self.validation.resolved
        name = self.template
        if self.requested_object is not None:
            if self.requested_object not in rl.objects:
                from sctkit.dsl.diagnostics import did_you_mean

                hint = did_you_mean(self.requested_object, rl.objects) or "no objects"
                raise UsageError(f"--object {self.requested_object}: unknown object; {hint}")
            self.object = self.requested_object
        elif name is not None:
            objs = rl.template_objects(name)
            self.object = objs[0].name if objs else None
        worlds = sorted(rl.worlds)
        if self.requested_world is not None:
            if self.requested_world not in rl.worlds:
                from sctkit.dsl.diagnostics import did_you_mean

                hint = did_you_mean(self.requested_world, worlds) or "no worlds"
                raise UsageError(f"--world {self.requested_world}: unknown world; {hint}")
            self.world = self.requested_world
        else:
            having = [w for w in worlds if self._instance(w) is not None]
            self.world = having[0] if having else (worlds[0] if worlds else None)

    def _instance(self, world: str, obj: str | None = None) -> str | None:
        obj = obj or self.object
        doc = self.validation.resolved.worlds.get(world)
        instances = (doc.data.get("instances") or {}) if doc is not None else {}
        for iname, inst in sorted(instances.items()):
            if str((inst or {}).get("object", iname)) == obj:
                return str(iname)
        return None

    def _context(self, fsm: Mapping[str, Any]) -> FrameContext:
        """The frames of the task: bound objects placed as in the world, robot frames."""
        from sctkit.compile.artefacts import object_json

        rl = self.validation.resolved
        doc = rl.worlds.get(self.world) if self.world else None
        instances = (doc.data.get("instances") or {}) if doc is not None else {}
        bindings: dict[str, str] = {"object": self.object or ""}
        for binding, cls in (fsm.get("bindings") or {}).items():
            if binding == "object":
                continue
            for o in rl.objects_of(str(cls)):
                if o.name != self.object:
                    bindings[binding] = o.name
                    break
        objects_json = {o: object_json(rl.objects[o]) for o in bindings.values() if o in rl.objects}
        poses: dict[str, Array] = {}
        for obj in bindings.values():
            iname = self._instance(self.world, obj) if self.world else None
            spec = pose_si((instances.get(iname) or {}).get("pose")) if iname else None
            if spec is not None:
                poses[obj] = se3.make(spec["xyz"], spec["quat"])
        robot_frames: dict[str, Array] = {}
        robot = rl.library.robot
        for name, spec in ((robot.data.get("frames") or {}) if robot else {}).items():
            if isinstance(spec, Mapping) and ("xyz" in spec or "rpy" in spec):
                pose = pose_si(spec)
                if pose is not None:
                    robot_frames[name] = se3.make(pose["xyz"], pose["quat"])
        ctx = FrameContext.for_task(bindings, objects_json, poses, np.eye(4), robot_frames)
        if "object" not in ctx.objects and self.object in objects_json:  # held: in the hand
            grasps = objects_json[self.object].get("grasps") or {}
            frames = objects_json[self.object].get("frames") or {}
            grasp = next(iter(grasps.values()), None)
            if grasp is not None and grasp.get("frame") in frames:
                ctx.held["object"] = se3.inverse(se3.from_json(frames[grasp["frame"]]))
        return ctx

    def _compile(self) -> None:
        """Instantiate the template for the object; keep what could be compiled."""
        from sctkit.dsl.templates import instantiate

        self.compile_problems = []
        rl, doc = self.validation.resolved, self.validation.document
        if doc is None or self.object is None or self.object not in rl.objects:
            self.fsm = None
            self.compile_problems.append(
                "nothing to draw: " + ("no object to instantiate for" if doc else "no document")
            )
            return
        try:
            fsm = instantiate(rl, doc, rl.objects[self.object], Report())
        except Exception as exc:  # an invalid document may not compile: draw the last one
            self.compile_problems.append(f"not compiled ({type(exc).__name__}: {exc})")
            return
        self.fsm = fsm
        with contextlib.suppress(Exception):
            if self.ctx is None:
                self.ctx = self._context(fsm)
        if self.ctx is not None and self.x_command is None:
            self.x_command = self._start_pose(fsm)

    def _start_pose(self, fsm: Mapping[str, Any]) -> Array:
        """15 cm back from the task's target along its x axis (or holding the object)."""
        assert self.ctx is not None
        if "object" in self.ctx.held:
            return np.array(se3.make([0.6, -0.2, 0.9]))
        try:
            target = self.ctx.resolve(fsm["target"], np.eye(4))
        except Exception:
            return np.array(se3.make([0.6, -0.2, 0.9]))
        x0 = np.array(target, dtype=float)
        x0[:3, 3] -= 0.15 * target[:3, 0]
        return x0

    def preview(self) -> tuple[list[Shape], list[str]]:
        """The shapes of the selected state, and what could not be drawn."""
        problems = list(self.compile_problems)
        if self.fsm is None or self.ctx is None or self.x_command is None:
            return [], problems or ["nothing to draw"]
        spec = (self.fsm.get("states") or {}).get(self.state)
        if spec is None:
            return [], [*problems, f"state '{self.state}' is not compiled"]
        shapes, drawn = state_preview(
            spec, self.ctx, self.x_command, n_inputs=int(self.fsm.get("inputs", 3))
        )
        return shapes, problems + drawn

    def constrained(self, x: Array | None = None) -> Array | None:
        """The commanded pose (default: the gizmo's) after the state's constraints."""
        x = self.x_command if x is None else x
        if self.fsm is None or self.ctx is None or x is None:
            return None
        spec = (self.fsm.get("states") or {}).get(self.state)
        if spec is None:
            return x
        try:
            return constrained_pose(spec, self.ctx, x)
        except Exception:
            return None

    def step_input(self, u: Array, dt: float) -> Array | None:
        """Move the commanded pose by the state's input mappings at ``u`` for ``dt`` seconds,
        then through its constraints (one SCT step); the new commanded pose."""
        from sctkit.runtime.mappings import mapping_from_json

        if self.fsm is None or self.ctx is None or self.x_command is None:
            return None
        spec = (self.fsm.get("states") or {}).get(self.state) or {}
        x = self.x_command
        try:
            for d in spec.get("input_mappings") or ():
                x = mapping_from_json(d).apply(u, x, self.ctx, dt)
            x = constrained_pose(spec, self.ctx, x)
        except Exception:
            return None
        self.x_command = np.array(x, dtype=float)
        return self.x_command

    # --- editing ------------------------------------------------------------------------

    def select(self, state: str) -> Update:
        """Select a state; its preview."""
        self.state = state
        return self._update()

    def set_value(self, path: PathKey, value: Any) -> Update:
        """Change one value, re-check and re-draw (what ``sct bench editor_update`` times)."""
        self.file.set(path, value)
        return self.revalidate()

    def revalidate(self) -> Update:
        """Check the edited text again, re-compile and re-draw."""
        self.validation = self.checker.check(self.file.text)
        if self.object is None:
            with contextlib.suppress(UsageError):
                self._choose_object()
        self._compile()
        return self._update()

    def _update(self) -> Update:
        shapes, problems = self.preview()
        return Update(self.validation, tuple(shapes), tuple(problems))


def _plain(value: Any) -> str:
    """A condition as short flow-style text."""
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {_plain(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_plain(v) for v in value) + "]"
    return str(value)
