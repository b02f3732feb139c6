"""Templates: structural checks, and instantiation for one object (polymorphism, §2.4.1).

:func:`instantiate` is the single path from a template document and an object to the compiled
state machine: validation runs it for every object a template applies to and keeps only the
diagnostics, compilation keeps the result. So what is checked is exactly what is compiled.

References are resolved against the object: ``object.grasp_side`` becomes that object's frame
pose, ``object.radius`` its attribute, ``$approach`` the template parameter. Frames of the
other arguments (``target.opening``) are checked for every object the argument could be bound
to and stay symbolic: they are looked up when the task starts.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sctkit.dsl.diagnostics import Diagnostic, Mark, Report, did_you_mean
from sctkit.dsl.inheritance import ResolvedObject
from sctkit.dsl.semantics import ResolvedLibrary, check_literal, iter_literals
from sctkit.dsl.units import parse_quantity
from sctkit.dsl.values import (
    IDENTITY_POSE,
    ValueReader,
    check_parameters,
    format_literal,
    get_path,
    parse_literal,
    pose_si,
)
from sctkit.dsl.yaml_loader import Document, Path_

FSM_FORMAT = "sctkit.fsm/1"
"""Format tag of compiled state machines (``schemas/compiled_fsm.schema.json``)."""
DOFS = ("tx", "ty", "tz", "rx", "ry", "rz")
"""Rows of an input-mapping matrix A."""
INPUT_NAMES = ("x", "y", "z")
"""Names of the first input DoFs (columns of A)."""
DEFAULT_GAIN = {"translation": 0.10, "rotation": 0.50}
"""Velocities at full input when a mapping gives none: 10 cm/s and 0.5 rad/s."""
DEFAULT_AUTOSTART = {"distance": 0.15, "residual": 0.05}
"""Task inference starts a task within 15 cm of its target and residual 0.05 (§2.5)."""
AT_REST_DEFAULTS = {"within": 0.01, "upright": math.radians(10.0), "speed": 0.05}
"""An ``at_rest`` check's defaults: 1 cm from the surface's height, 10° from upright, 5 cm/s."""
GOAL_HOLD = 0.5
"""Seconds a simulated person holds still at a goal before pressing the trigger."""


def _lit_json(text: str) -> dict[str, Any]:
    lit = parse_literal(text)
    return {"predicate": lit.predicate, "args": list(lit.args), "positive": lit.positive}


class _Instance:
    """One (template, object) instantiation; ``obj`` None checks the template alone."""

    def __init__(
        self, rl: ResolvedLibrary, doc: Document, obj: ResolvedObject | None, report: Report
    ) -> None:
        self.rl, self.doc, self.obj, self.report = rl, doc, obj, report
        data = doc.data
        self.inputs: int = data.get("inputs", 3)
        self.bindings: dict[str, str] = {"object": obj.cls if obj else data["applies_to"]}
        self.bindings.update(data.get("arguments") or {})
        self.read = ValueReader(doc, report, data.get("parameters") or {}, self._attribute)

    # -- references --------------------------------------------------------------------
    def _who(self, obj: ResolvedObject) -> str:
        return f"object '{obj.name}' (class {obj.cls})"

    def _candidates(self, binding: str) -> list[ResolvedObject]:
        if binding == "object":
            return [self.obj] if self.obj else []
        return self.rl.objects_of(self.bindings[binding])

    def _attribute(self, binding: str, name: str, mark: Mark) -> float | None:
        if binding not in self.bindings:
            self.report.error(
                "E-reference",
                f"unknown name '{binding}' in '{binding}.{name}'",
                mark,
                did_you_mean(binding, self.bindings),
            )
            return None
        if binding != "object":
            self.report.error(
                "E-reference",
                f"'{binding}.{name}': only attributes of 'object' are known when compiling",
                mark,
                "use a template parameter, or an attribute of the object",
            )
            return None
        if self.obj is None:
            return 0.0
        attr = self.obj.attributes.get(name)
        if attr is None:
            self.report.error(
                "E-attribute",
                f"attribute '{name}' is not defined for {self._who(self.obj)}",
                mark,
                did_you_mean(name, self.obj.attributes),
            )
            return None
        if isinstance(attr.value, bool) or not isinstance(attr.value, int | float):
            self.report.error(
                "E-attribute",
                f"attribute '{name}' of {self._who(self.obj)} is not a number",
                mark,
                f"it is set at {attr.mark}",
            )
            return None
        q = parse_quantity(attr.value, "ratio")
        if q.value is None:
            self.report.error(
                "E-attribute",
                f"attribute '{name}' of {self._who(self.obj)}: {q.error}",
                mark,
                f"it is set at {attr.mark}",
            )
        return q.value

    def frame(self, path: Path_) -> dict[str, Any] | None:
        """A frame reference, resolved: robot frame, object frame (with pose), argument frame."""
        ref = get_path(self.doc.data, path)
        mark = self.doc.mark(path)
        binding, _, name = str(ref).partition(".")
        if not name:
            if binding in self.bindings:
                if binding == "object":
                    return {"object": "object", "frame": None, "pose": IDENTITY_POSE}
                return {"object": binding, "frame": None}
            if binding in self.rl.robot.frames:
                return {"robot": binding}
            self.report.error(
                "E-reference",
                f"unknown frame '{ref}'",
                mark,
                did_you_mean(binding, [*self.rl.robot.frames, *self.bindings]),
            )
            return None
        if binding not in self.bindings:
            self.report.error(
                "E-reference",
                f"unknown name '{binding}' in frame '{ref}'",
                mark,
                did_you_mean(binding, self.bindings),
            )
            return None
        missing = [o for o in self._candidates(binding) if name not in o.frames]
        for o in missing:
            self.report.error(
                "E-frame",
                f"frame '{name}' is not defined for {self._who(o)}",
                mark,
                did_you_mean(name, o.frames),
            )
        if missing:
            return None
        if binding == "object" and self.obj is not None:
            return {"object": "object", "frame": name, "pose": pose_si(self.obj.frames[name].value)}
        return {"object": binding, "frame": name}

    def dock(self) -> dict[str, Any] | None:
        """The ``dock``: a frame of a bound object (the chair stands there, in the world)."""
        ref = self.frame(("dock",))
        if ref is not None and "robot" in ref:
            self.report.error(
                "E-reference",
                f"the dock '{ref['robot']}' is a robot frame: it moves with the wheelchair",
                self.doc.mark(("dock",)),
                "name a frame of a bound object, e.g. 'object.dock'",
            )
            return None
        return ref

    def grasp(self, path: Path_) -> dict[str, Any] | None:
        ref = str(get_path(self.doc.data, path))
        mark = self.doc.mark(path)
        binding, _, name = ref.partition(".")
        if binding != "object" or not name:
            self.report.error(
                "E-reference",
                f"'{ref}' is not a grasp of the bound object",
                mark,
                "write 'object.<grasp>'",
            )
            return None
        if self.obj is None:
            return {"grasp": name}
        g = self.obj.grasps.get(name)
        if g is None:
            self.report.error(
                "E-grasp",
                f"grasp '{name}' is not defined for {self._who(self.obj)}",
                mark,
                did_you_mean(name, self.obj.grasps),
            )
            return None
        frame = self.obj.frames.get(str(g.value.get("frame")))
        quiet = ValueReader(self.doc, Report())
        return {
            "grasp": name,
            "frame": g.value.get("frame"),
            "pose": pose_si(frame.value) if frame else None,
            # the object's own check reports a bad closure or force; here they are only read
            "closure": quiet.quantity((), "ratio", g.value.get("closure", 1.0)),
            "force": quiet.quantity((), "force", g.value.get("force", 0)),
        }

    def feature(self, path: Path_) -> dict[str, Any] | None:
        value = get_path(self.doc.data, path)
        if value is None:
            return {"robot": "ee"}
        if isinstance(value, str):
            return self.frame(path)
        return {
            "dynamic": True,
            "frame": self.frame((*path, "frame")),
            "point_at": self.frame((*path, "point_at")),
            "axis": value.get("axis", "z"),
        }

    # -- robot parameters ---------------------------------------------------------------
    def robot(self, path: Path_) -> dict[str, Any]:
        data = get_path(self.doc.data, path) or {}
        out: dict[str, Any] = {}
        r = self.read
        if "stiffness" in data:
            st = data["stiffness"]
            out["stiffness"] = {
                k: r.positive((*path, "stiffness", k), kind, allow_zero=True)
                for k, kind in (("translation", "stiffness"), ("rotation", "rotational_stiffness"))
                if k in st
            }
        if "damping" in data:
            out["damping"] = r.positive((*path, "damping"), "ratio")
        if "elbow" in data:
            elbow = data["elbow"]
            if elbow not in self.rl.robot.elbow_targets:
                self.report.error(
                    "E-reference",
                    f"unknown elbow target '{elbow}'",
                    self.doc.mark((*path, "elbow")),
                    did_you_mean(elbow, self.rl.robot.elbow_targets),
                )
            out["elbow"] = elbow
        if "hand" in data:
            hand = data["hand"]
            cmd = hand if isinstance(hand, str) else hand.get("command")
            known = self.rl.robot.hand_commands
            if known and cmd not in known:
                self.report.error(
                    "E-enum",
                    f"the robot has no hand command '{cmd}'",
                    self.doc.mark((*path, "hand")),
                    did_you_mean(str(cmd), known),
                )
            out["hand"] = {"command": cmd}
            if isinstance(hand, dict) and "grasp" in hand:
                out["hand"]["grasp"] = self.grasp((*path, "hand", "grasp"))
        if "whole_body" in data:
            wb = data["whole_body"]
            out["whole_body"] = {"enabled": bool(wb.get("enabled", True))}
            if "yields" in wb:
                out["whole_body"]["yields"] = bool(wb["yields"])
            for k in ("x_min", "r_x", "y_min", "y_max"):
                if k in wb:
                    at = (*path, "whole_body", k)
                    # r_x is a radius (the controller file's rule); the others are coordinates
                    value = r.positive(at, "length") if k == "r_x" else r.quantity(at, "length")
                    out["whole_body"][k] = value
            if "elbow_margin" in wb:
                out["whole_body"]["elbow_margin"] = r.positive(
                    (*path, "whole_body", "elbow_margin"), "angle"
                )
            lo, hi = out["whole_body"].get("y_min"), out["whole_body"].get("y_max")
            if lo is not None and hi is not None and lo >= hi:
                self.report.error(
                    "E-value",
                    "whole_body: y_min must be below y_max",
                    self.doc.mark((*path, "whole_body")),
                )
        if "gates" in data:
            known = self.rl.robot.gates
            for i, gate in enumerate(data["gates"]):
                if gate not in known:
                    self.report.error(
                        "E-reference",
                        f"no workspace boundary file declares a gate '{gate}'",
                        self.doc.mark((*path, "gates", i)),
                        did_you_mean(str(gate), known)
                        or "gates are declared under 'gates:' in robot/boundaries.yaml",
                    )
            out["gates"] = [str(g) for g in data["gates"]]
        if "interpolator" in data:
            ip = data["interpolator"]
            out["interpolator"] = {
                k: r.positive((*path, "interpolator", k), kind)
                for k, kind in (
                    ("max_velocity", "velocity"),
                    ("max_angular_velocity", "angular_velocity"),
                )
                if k in ip
            }
        return out

    # -- input mappings -----------------------------------------------------------------
    def _gain(self, path: Path_) -> dict[str, float | None]:
        data = get_path(self.doc.data, path) or {}
        out: dict[str, float | None] = dict(DEFAULT_GAIN)
        for k, kind in (("translation", "velocity"), ("rotation", "angular_velocity")):
            if k in data:
                out[k] = self.read.positive((*path, k), kind, allow_zero=True)
        return out

    def _dead_zone(self, path: Path_) -> float | None:
        if get_path(self.doc.data, path) is None:
            return 0.0
        dz = self.read.positive(path, "ratio", allow_zero=True)
        if dz is not None and dz >= 1:
            self.report.error(
                "E-value", f"dead_zone must be below 1, got {dz:g}", self.doc.mark(path)
            )
        return dz

    def _input_index(self, name: str, mark: Mark) -> int | None:
        i = INPUT_NAMES.index(name)
        if i >= self.inputs:
            self.report.error(
                "E-matrix",
                f"input '{name}' does not exist: the template has inputs: {self.inputs}",
                mark,
                f"use {', '.join(INPUT_NAMES[: self.inputs])}",
            )
            return None
        return i

    def _matrix(self, path: Path_) -> list[list[float]] | None:
        data = get_path(self.doc.data, path)
        mark = self.doc.mark(path)
        n = self.inputs
        if ("axes" in data) == ("matrix" in data):
            self.report.error("E-matrix", "give exactly one of 'axes' or 'matrix'", mark)
            return None
        if "axes" in data:
            a = [[0.0] * n for _ in DOFS]
            rows: dict[str, str] = {}
            ok = True
            for inp, target in data["axes"].items():
                kmark = self.doc.mark((*path, "axes", inp), key=True)
                col = self._input_index(inp, kmark)
                sign = -1.0 if target.startswith("-") else 1.0
                dof = target.lstrip("+-")
                if dof in rows:
                    self.report.error(
                        "E-matrix",
                        f"inputs '{rows[dof]}' and '{inp}' both drive {dof}",
                        kmark,
                        "each task DoF is driven by at most one input (a 1-to-1 mapping)",
                    )
                    ok = False
                rows[dof] = inp
                if col is None:
                    ok = False
                    continue
                a[DOFS.index(dof)][col] = sign
            return a if ok else None
        m = data["matrix"]
        if len(m) != 6:
            self.report.error(
                "E-matrix",
                f"the matrix A needs 6 rows ({', '.join(DOFS)}), got {len(m)}",
                self.doc.mark((*path, "matrix")),
            )
            return None
        ok = True
        for i, row in enumerate(m):
            if len(row) != n:
                self.report.error(
                    "E-matrix",
                    f"row {i + 1} ({DOFS[i]}) has {len(row)} columns; the template has inputs: {n}",
                    self.doc.mark((*path, "matrix", i)),
                )
                ok = False
            elif sum(1 for v in row if v != 0) > 1:
                self.report.error(
                    "E-matrix",
                    f"row {i + 1} ({DOFS[i]}) has more than one non-zero element",
                    self.doc.mark((*path, "matrix", i)),
                    "A maps each input DoF to at most one task DoF (§2.6.1)",
                )
                ok = False
        if not ok:
            return None
        for j in range(n):
            if sum(1 for row in m if row[j] != 0) > 1:
                self.report.error(
                    "E-matrix",
                    f"column {j + 1} (input "
                    f"{INPUT_NAMES[j] if j < len(INPUT_NAMES) else j + 1}) has more than one "
                    "non-zero element",
                    self.doc.mark((*path, "matrix")),
                    "A maps each input DoF to at most one task DoF (§2.6.1)",
                )
                ok = False
        return [[float(v) for v in row] for row in m] if ok else None

    def input_mapping(self, path: Path_) -> dict[str, Any]:
        data = get_path(self.doc.data, path)
        out: dict[str, Any] = {
            "type": data["type"],
            "frame": data["frame"],
            "feature": self.feature((*path, "feature")),
            "dead_zone": self._dead_zone((*path, "dead_zone")),
            "gain": self._gain((*path, "gain")),
        }
        if data["type"] == "linear":
            out["matrix"] = self._matrix(path)
        else:  # tilt
            mark = self.doc.mark(path)
            out["inputs"] = [
                self._input_index(i, self.doc.mark((*path, "inputs", k)))
                for k, i in enumerate(data.get("inputs", ["x", "y"]))
            ]
            out["axis"] = data.get("axis", "y")
            if ("toward" in data) == ("direction" in data):
                self.report.error("E-required", "give exactly one of 'toward' or 'direction'", mark)
            elif "toward" in data:
                out["toward"] = self.frame((*path, "toward"))
            else:
                d = [float(v) for v in data["direction"]]
                if math.hypot(*d) == 0:
                    self.report.error(
                        "E-value", "direction must not be zero", self.doc.mark((*path, "direction"))
                    )
                out["direction"] = d
        return out

    # -- active constraints -------------------------------------------------------------
    def _range(self, path: Path_, kind: str) -> list[float] | None:
        if get_path(self.doc.data, path) is None:
            return None
        vals = self.read.quantities(path, kind)
        if vals is not None and vals[0] >= vals[1]:
            self.report.error(
                "E-value", "a range is [lower, upper] with lower < upper", self.doc.mark(path)
            )
        return vals

    def active_constraint(self, path: Path_) -> dict[str, Any]:
        data = get_path(self.doc.data, path)
        t = data["type"]
        r = self.read
        out: dict[str, Any] = {
            "type": t,
            "frame": self.frame((*path, "frame")),
            "feature": self.feature((*path, "feature")),
        }
        if t == "plane":
            out["normal"] = data.get("normal", "z")
            out["offset"] = r.quantity((*path, "offset"), "length") if "offset" in data else 0.0
        elif t == "line":
            out["axis"] = data.get("axis", "z")
            out["range"] = self._range((*path, "range"), "length")
        elif t == "cone":
            out["axis"] = data.get("axis", "z")
            out["orient"] = bool(data.get("orient", False))
            if "half_angle" not in data:
                self.report.error("E-required", "missing key 'half_angle'", self.doc.mark(path))
            else:
                ha = r.quantity((*path, "half_angle"), "angle")
                if ha is not None and not 0 < ha < math.pi / 2:
                    self.report.error(
                        "E-value",
                        f"half_angle must be between 0 and 90deg, got {math.degrees(ha):g}deg",
                        self.doc.mark((*path, "half_angle")),
                    )
                out["half_angle"] = ha
        elif t == "cylinder":
            out["axis"] = data.get("axis", "z")
            out["radius"] = r.positive((*path, "radius"), "length") if "radius" in data else None
            out["range"] = self._range((*path, "range"), "length")
        elif t == "arc":
            out["axis"] = data.get("axis", "z")
            if "radius" not in data:
                self.report.error("E-required", "missing key 'radius'", self.doc.mark(path))
            else:
                out["radius"] = r.positive((*path, "radius"), "length")
            out["range"] = self._range((*path, "range"), "angle")
        elif t == "box":
            lo = r.quantities((*path, "min"), "length") if "min" in data else None
            hi = r.quantities((*path, "max"), "length") if "max" in data else None
            if lo is None or hi is None:
                if "min" not in data or "max" not in data:
                    self.report.error(
                        "E-required", "a box needs 'min' and 'max'", self.doc.mark(path)
                    )
            elif any(a >= b for a, b in zip(lo, hi, strict=True)):
                self.report.error(
                    "E-value",
                    "box: every 'min' must be below its 'max'",
                    self.doc.mark((*path, "min")),
                )
            out["min"], out["max"] = lo, hi
        elif t == "sphere":
            if "radius" not in data:
                self.report.error("E-required", "missing key 'radius'", self.doc.mark(path))
            else:
                out["radius"] = r.positive((*path, "radius"), "length")
            out["inside"] = bool(data.get("inside", True))
        elif t == "orientation":
            out["lock"] = list(data.get("lock", ["rx", "ry", "rz"]))
            out["tolerance"] = (
                r.positive((*path, "tolerance"), "angle", allow_zero=True)
                if "tolerance" in data
                else 0.0
            )
        return out

    # -- events -------------------------------------------------------------------------
    def _threshold(self, path: Path_, kind: str, *, signed: bool = False) -> dict[str, Any]:
        """``below`` or ``above`` of ``kind``. Unless ``signed`` (a joint position, an offset
        or a force along an axis), the value measured is a magnitude: ``below`` must be
        positive and ``above`` not negative, or the event could never fire."""
        data = get_path(self.doc.data, path)
        keys = [k for k in ("below", "above") if k in data]
        if len(keys) != 1:
            self.report.error(
                "E-required", "give exactly one of 'below' or 'above'", self.doc.mark(path)
            )
            return {}
        k = keys[0]
        if signed:
            return {k: self.read.quantity((*path, k), kind)}
        value = self.read.positive((*path, k), kind, allow_zero=k == "above")
        return {k: value}

    def event(self, path: Path_) -> dict[str, Any]:
        data = get_path(self.doc.data, path)
        ((kind, value),) = data.items()
        p = (*path, kind)
        if kind == "distance":
            measure = value.get("measure", "position")
            along: dict[str, Any] = {}
            if "axis" in value:
                if measure == "angle":
                    self.report.error(
                        "E-value",
                        "'axis' measures a position along an axis, not an angle",
                        self.doc.mark((*p, "axis")),
                        "drop 'axis', or 'measure: angle'",
                    )
                else:
                    along = {"axis": value["axis"]}
            return {
                "distance": {
                    "from": self.frame((*p, "from")),
                    "to": self.frame((*p, "to")),
                    "measure": measure,
                    **along,
                    **self._threshold(
                        p, "length" if measure == "position" else "angle", signed=bool(along)
                    ),
                }
            }
        if kind == "force":
            signed = value.get("axis") is not None  # a component may be negative
            return {
                "force": {"axis": value.get("axis"), **self._threshold(p, "force", signed=signed)}
            }
        if kind == "sensor":
            name = value["name"]
            skind = self.rl.robot.sensors.get(name)
            if skind is None:
                self.report.error(
                    "E-sensor",
                    f"the robot has no sensor '{name}'",
                    self.doc.mark((*p, "name")),
                    did_you_mean(name, self.rl.robot.sensors),
                )
                return {"sensor": {"name": name}}
            if not skind:  # the robot file gives it no valid kind: reported there
                return {"sensor": {"name": name}}
            return {"sensor": {"name": name, **self._threshold(p, skind)}}
        if kind == "joint":
            jkind = self._joint_kind((*p, "of"))
            if jkind is None:
                return {"joint": {"of": value["of"]}}
            unit = "length" if jkind == "prismatic" else "angle"
            return {"joint": {"of": value["of"], **self._threshold(p, unit, signed=True)}}
        if kind == "timer":
            return {"timer": self.read.positive(p, "duration")}
        if kind in {"all", "any"}:
            return {kind: [self.event((*p, i)) for i in range(len(value))]}
        return {kind: value}  # hand, trigger

    # -- success checks and the simulated person's goals ---------------------------------
    def _binding(self, path: Path_) -> str | None:
        """A bound object's name (``object`` or an argument), or None after reporting it."""
        name = str(get_path(self.doc.data, path))
        if name not in self.bindings:
            self.report.error(
                "E-reference",
                f"unknown name '{name}'",
                self.doc.mark(path),
                did_you_mean(name, self.bindings),
            )
            return None
        return name

    def _joint_kind(self, path: Path_) -> str | None:
        """The joint type (``prismatic`` or ``revolute``) of the articulated binding at
        ``path``, reporting a binding whose objects have no joint (None then)."""
        of = self._binding(path)
        if of is None:
            return None
        cands = self._candidates(of)
        if not cands:  # no objects yet: what the class itself says
            cls = self.rl.classes.get(self.bindings[of])
            cands = [cls] if cls is not None else []
        jointless = [o for o in cands if o.joint is None]
        for o in jointless:
            self.report.error("E-reference", f"{self._who(o)} has no joint", self.doc.mark(path))
        if jointless:
            return None
        types = {o.joint.value.get("type") for o in cands if o.joint is not None}
        return "prismatic" if types == {"prismatic"} else "revolute"

    def _object_frame(self, path: Path_) -> dict[str, Any] | None:
        """A frame of a bound object (not a robot frame), or None after reporting."""
        ref = self.frame(path)
        if ref is not None and "robot" in ref:
            self.report.error(
                "E-reference",
                f"'{ref['robot']}' is a robot frame; this needs a frame of a bound object",
                self.doc.mark(path),
                "write 'object.<frame>' or '<argument>.<frame>'",
            )
            return None
        return ref

    def _robot_frame(self, path: Path_) -> dict[str, Any] | None:
        ref = self.frame(path)
        if ref is not None and "robot" not in ref:
            self.report.error(
                "E-reference",
                f"'{get_path(self.doc.data, path)}' is not a robot frame",
                self.doc.mark(path),
                did_you_mean(str(get_path(self.doc.data, path)), self.rl.robot.frames)
                or "name a frame of the robot file, e.g. 'base'",
            )
            return None
        return ref

    def _part(self, path: Path_) -> str | None:
        name = str(get_path(self.doc.data, path))
        if name not in self.rl.robot.parts:
            self.report.error(
                "E-reference",
                f"the robot has no part '{name}'",
                self.doc.mark(path),
                did_you_mean(name, self.rl.robot.parts)
                or f"parts: {', '.join(sorted(self.rl.robot.parts))}",
            )
            return None
        return name

    def _optional(self, path: Path_, kind: str, default: float) -> float | None:
        if get_path(self.doc.data, path) is None:
            return default
        return self.read.positive(path, kind)

    def _radius_of(self, ref: Mapping[str, Any] | None, mark: Mark) -> None:
        """Every object the stream's opening can belong to has a ``radius`` attribute."""
        if ref is None:
            return
        for o in self._candidates(str(ref["object"])):
            attr = o.attributes.get("radius")
            if (
                attr is None
                or isinstance(attr.value, bool)
                or not isinstance(attr.value, int | float)
            ):
                self.report.error(
                    "E-attribute",
                    f"{self._who(o)} has no numeric 'radius' for the stream to land within",
                    mark,
                    "give the check 'within: <length>'",
                )

    def success_check(self, path: Path_) -> dict[str, Any]:
        data = get_path(self.doc.data, path)
        ((kind, value),) = data.items()
        p = (*path, kind)
        r = self.read
        if kind == "held":
            return {"held": self._binding(p)}
        if kind == "lifted":
            return {
                "lifted": {
                    "object": self._binding((*p, "object")),
                    "by": r.positive((*p, "by"), "length"),
                }
            }
        if kind == "at_rest":
            return {
                "at_rest": {
                    "object": self._binding((*p, "object")),
                    "on": self.frame((*p, "on")),
                    "within": self._optional((*p, "within"), "length", AT_REST_DEFAULTS["within"]),
                    "upright": self._optional(
                        (*p, "upright"), "angle", AT_REST_DEFAULTS["upright"]
                    ),
                    "speed": self._optional((*p, "speed"), "velocity", AT_REST_DEFAULTS["speed"]),
                }
            }
        if kind == "joint":
            jkind = self._joint_kind((*p, "of"))
            out: dict[str, Any] = {"of": value["of"], "type": jkind}
            if jkind is not None:
                unit = "length" if jkind == "prismatic" else "angle"
                out.update(self._threshold(p, unit, signed=True))
            out["for"] = r.positive((*p, "for"), "duration") if "for" in value else None
            return {"joint": out}
        if kind == "near":
            return {
                "near": {
                    "from": self.frame((*p, "from")),
                    "to": self.frame((*p, "to")),
                    "within": r.positive((*p, "within"), "length"),
                    "for": r.positive((*p, "for"), "duration"),
                }
            }
        if kind == "stream":
            into = self._object_frame((*p, "into"))
            if "within" not in value:
                self._radius_of(into, self.doc.mark((*p, "into")))
            return {
                "stream": {
                    "from": self._object_frame((*p, "from")),
                    "into": into,
                    "within": r.positive((*p, "within"), "length") if "within" in value else None,
                    "tilt": self._optional((*p, "tilt"), "angle", math.pi / 2),
                    "for": r.positive((*p, "for"), "duration"),
                }
            }
        if kind == "passed":
            return {
                "passed": {
                    "frame": self._robot_frame((*p, "frame")),
                    "plane": self._object_frame((*p, "plane")),
                    "past": r.positive((*p, "past"), "length"),
                    "width": r.positive((*p, "width"), "length"),
                }
            }
        # no_contact
        allow = []
        for i, a in enumerate(value.get("allow") or []):
            allow.append(
                {
                    "robot": self._part((*p, "allow", i, "robot")),
                    "on": a.get("on", "any"),
                    "until": a.get("until"),
                }
            )
        return {
            "no_contact": {
                "with": self._binding((*p, "with")),
                "robot": self._part((*p, "robot")) if "robot" in value else "robot",
                "allow": allow,
            }
        }

    def measure(self, path: Path_) -> tuple[dict[str, Any], str]:
        """A compiled measure, and the kind of quantity it gives (``length`` or ``angle``)."""
        data = get_path(self.doc.data, path)
        ((kind, value),) = ((k, v) for k, v in data.items() if k != "weight")
        p = (*path, kind)
        if kind == "height":
            return {"height": self.frame(p)}, "length"
        if kind == "distance":
            return {
                "distance": {"from": self.frame((*p, "from")), "to": self.frame((*p, "to"))}
            }, "length"
        if kind == "lean":
            return {
                "lean": {
                    "of": self._binding((*p, "of")),
                    "toward": self.frame((*p, "toward")),
                    "from": self.frame((*p, "from")) if "from" in value else None,
                }
            }, "angle"
        if kind == "stream_miss":
            return {
                "stream_miss": {
                    "from": self._object_frame((*p, "from")),
                    "into": self._object_frame((*p, "into")),
                }
            }, "length"
        if kind == "ring":
            return {
                "ring": {
                    "of": self.frame((*p, "of")),
                    "around": self.frame((*p, "around")),
                    "radius": self.read.positive((*p, "radius"), "length", allow_zero=True),
                    "above": self.read.quantity((*p, "above"), "length"),
                }
            }, "length"
        return {"spot": self._binding(p)}, "length"  # spot

    def cost(self, path: Path_) -> list[dict[str, Any]]:
        terms = []
        for i, term in enumerate(get_path(self.doc.data, path) or []):
            # a number (the schema), finite (the loader refuses NaN and infinities)
            weight = float(term.get("weight", 1.0))
            terms.append({"measure": self.measure((*path, i))[0], "weight": weight})
        return terms

    def user(self, path: Path_, data: Mapping[str, Any]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        goal = data.get("goal")
        if goal is not None:
            g = (*path, "goal")
            measure, unit = self.measure((*g, "measure"))
            keys = [k for k in ("by", "to") if k in goal]
            compiled: dict[str, Any] = {"measure": measure}
            if len(keys) != 1:
                self.report.error(
                    "E-required", "give exactly one of 'by' or 'to'", self.doc.mark(g)
                )
            else:
                compiled[keys[0]] = self.read.quantity((*g, keys[0]), unit)
            compiled["hold"] = self._optional((*g, "hold"), "duration", GOAL_HOLD)
            compiled["steer"] = self.cost((*g, "steer")) if "steer" in goal else None
            out["goal"] = compiled
        if "aim" in data:
            out["aim"] = self.cost((*path, "aim"))
        return out

    # -- the whole template -------------------------------------------------------------
    def state(self, name: str) -> dict[str, Any]:
        path: Path_ = ("states", name)
        data = get_path(self.doc.data, path) or {}
        out: dict[str, Any] = {
            "doc": data.get("doc", ""),
            "robot": self.robot((*path, "robot")),
            "input_mappings": [
                self.input_mapping((*path, "input_mappings", i))
                for i in range(len(data.get("input_mappings") or []))
            ],
            "active_constraints": [
                self.active_constraint((*path, "active_constraints", i))
                for i in range(len(data.get("active_constraints") or []))
            ],
            "transitions": [
                {"to": t["to"], "when": self.event((*path, "transitions", i, "when"))}
                for i, t in enumerate(data.get("transitions") or [])
            ],
            "effects": [_lit_json(e) for e in data.get("effects") or []],
        }
        if "max_lead" in data:
            lead = self.read.positive((*path, "max_lead"), "length")
            if lead is not None:
                out["max_lead"] = lead
        if "user" in data:
            out["user"] = self.user((*path, "user"), data["user"])
        return out

    def compile(self) -> dict[str, Any]:
        data = self.doc.data
        auto = data.get("autostart", {})
        autostart = (
            None
            if auto is False
            else {
                k: (
                    self.read.positive(("autostart", k), kind)
                    if k in auto
                    else DEFAULT_AUTOSTART[k]
                )
                for k, kind in (("distance", "length"), ("residual", "ratio"))
            }
        )
        obj = self.obj
        pddl = data.get("pddl") or {}
        return {
            "format": FSM_FORMAT,
            "template": data["template"],
            "object": obj.name if obj else None,
            "class": obj.cls if obj else data["applies_to"],
            "lineage": list(obj.lineage) if obj else [],
            "doc": data.get("doc", ""),
            "inputs": self.inputs,
            "bindings": dict(self.bindings),
            "pddl": {
                "parameters": [[k, v] for k, v in self.bindings.items()],
                "precondition": [_lit_json(x) for x in pddl.get("precondition") or []],
                "effect": [_lit_json(x) for x in pddl.get("effect") or []],
            },
            "target": self.frame(("target",))
            if "target" in data
            else {"object": "object", "frame": None, "pose": IDENTITY_POSE},
            **({"dock": self.dock()} if "dock" in data else {}),
            "autostart": autostart,
            "success": (
                [self.success_check(("success", i)) for i in range(len(data["success"]))]
                if "success" in data
                else None
            ),
            "park_after": bool(data.get("park_after", False)),
            "start": data["start"],
            "end": data["end"],
            "states": {name: self.state(name) for name in data["states"]},
        }


def instantiate(
    rl: ResolvedLibrary, doc: Document, obj: ResolvedObject | None, report: Report
) -> dict[str, Any]:
    """Compile template ``doc`` for ``obj`` (None: the template alone, object checks skipped).

    Every problem goes to ``report``; the result is meaningful only if none was an error.
    """
    return _Instance(rl, doc, obj, report).compile()


def _structure(rl: ResolvedLibrary, doc: Document, report: Report) -> None:
    """Checks that do not depend on the object: classes, states, graph, PDDL, parameters."""
    data = doc.data
    check_parameters(doc, report)
    states: dict[str, Any] = data["states"]
    applies = data["applies_to"]
    bindings = {"object": applies, **(data.get("arguments") or {})}
    for name, cls in bindings.items():
        if cls not in rl.parents:
            path = ("applies_to",) if name == "object" else ("arguments", name)
            report.error(
                "E-class", f"unknown class '{cls}'", doc.mark(path), did_you_mean(cls, rl.parents)
            )
        if name != "object" and name in rl.robot.frames:
            report.error(
                "E-reference",
                f"argument '{name}' hides the robot frame '{name}'",
                doc.mark(("arguments", name), key=True),
                "rename the argument",
            )
    if "object" in (data.get("arguments") or {}):
        report.error(
            "E-reference",
            "'object' is the bound object; name the argument otherwise",
            doc.mark(("arguments", "object"), key=True),
        )
    for key in ("start", "end"):
        if data[key] not in states:
            report.error(
                "E-state",
                f"{key} state '{data[key]}' is not defined",
                doc.mark((key,)),
                did_you_mean(data[key], states),
            )
    edges: dict[str, list[str]] = {s: [] for s in states}
    for s, sdata in states.items():
        for i, t in enumerate((sdata or {}).get("transitions") or []):
            if t["to"] not in states:
                report.error(
                    "E-state",
                    f"transition to unknown state '{t['to']}'",
                    doc.mark(("states", s, "transitions", i, "to")),
                    did_you_mean(t["to"], states),
                )
            else:
                edges[s].append(t["to"])
    end, start = data["end"], data["start"]
    if end in states and edges[end]:
        report.error(
            "E-end",
            f"the end state '{end}' has transitions",
            doc.mark(("states", end, "transitions")),
            "reaching the end state finishes the task; remove its transitions",
        )
    if start in states:
        seen = _reach(start, edges)
        for s in states:
            if s not in seen:
                report.warning(
                    "W-unreachable",
                    f"state '{s}' cannot be reached from '{start}'",
                    doc.mark(("states", s), key=True),
                )
    if end in states:
        reverse: dict[str, list[str]] = {s: [] for s in states}
        for a, bs in edges.items():
            for b in bs:
                reverse[b].append(a)
        can_end = _reach(end, reverse)
        for s in states:
            if s not in can_end:
                report.error(
                    "E-dead-end",
                    f"state '{s}' has no path to the end state '{end}'",
                    doc.mark(("states", s), key=True),
                    "add a transition that leads towards the end state",
                )
    for s, sdata in states.items():
        transitions = (sdata or {}).get("transitions") or []
        if "goal" in ((sdata or {}).get("user") or {}) and not any(
            has_event(t.get("when"), "trigger") for t in transitions
        ):
            report.error(
                "E-goal",
                f"state '{s}' has a goal but no transition on the trigger",
                doc.mark(("states", s, "user", "goal"), key=True),
                "a goal ends by pressing the trigger: add a transition 'when: {trigger: true}'",
            )
    if "success" not in data:
        report.warning(
            "W-success",
            f"template '{data['template']}' declares no success",
            doc.mark(("template",), key=True),
            "sct run reports its tasks 'done (no success criterion declared)', never 'ok'; "
            "add a 'success:' list of physical checks (docs/dsl.md)",
        )
    # PDDL: precondition, effect, and state effects
    declared = set()
    for key in ("precondition", "effect"):
        for lit, mark, _ in iter_literals(doc, ("pddl", key)):
            check_literal(rl, lit, mark, bindings, report)
            if key == "effect":
                declared.add(lit)
    applied = set()
    for s in states:
        for lit, mark, _ in iter_literals(doc, ("states", s, "effects")):
            if check_literal(rl, lit, mark, bindings, report) and lit not in declared:
                report.error(
                    "E-effect",
                    f"state effect '{format_literal(lit)}' is not in the template's pddl.effect",
                    mark,
                    "add it to pddl.effect, so that planning knows the task does it",
                )
            applied.add(lit)
    for lit, mark, _ in iter_literals(doc, ("pddl", "effect")):
        if lit not in applied and lit in declared:
            report.warning(
                "W-effect",
                "no state applies this effect",
                mark,
                "add it to the 'effects' of the state where it becomes true",
            )


def has_event(event: Any, kind: str) -> bool:
    """Whether an event (as written, or compiled: the same shape) is, or contains in its
    ``any``/``all``, one of ``kind``."""
    if not isinstance(event, dict):
        return False
    return any(
        k == kind or (k in ("any", "all") and any(has_event(e, kind) for e in v or []))
        for k, v in event.items()
    )


def _reach(start: str, edges: dict[str, list[str]]) -> set[str]:
    seen = {start}
    todo = deque([start])
    while todo:
        for nxt in edges[todo.popleft()]:
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


_Found = tuple[Document, list[Diagnostic]]
"""A template document, and the diagnostics checking it gave."""


@dataclass
class TemplateMemo:
    """The diagnostics of each template's checks in an earlier :func:`check_templates`, for a
    long-lived caller (the editor) that re-checks a library where one template changed.

    What checking a template finds depends only on its document and on the library's other
    definitions that are not templates (classes, objects, vocabulary, robot); the documents
    are never modified once loaded, and unchanged files load as the same document objects. So
    a template whose document is the same object, in a library whose other definitions are the
    same objects, gives the same diagnostics: they are replayed instead of re-computed. Any
    other change of the library forgets everything.
    """

    _last: tuple[tuple[Any, ...], list[Document], dict[int, _Found]] = ((), [], {})
    """The last check: its context, the documents the context names by ``id`` (kept alive, so
    that no id is reused), and the diagnostics of each template document by ``id``. One
    attribute, replaced at once: a check never sees a context with another's diagnostics."""

    def _context(self, rl: ResolvedLibrary) -> tuple[tuple[Any, ...], list[Document]]:
        lib = rl.library
        docs = [
            doc
            for kind, table in sorted(lib.definitions.items())
            if kind != "template"
            for _, doc in sorted(table.items())
        ]
        key = (
            lib.root,
            tuple(sorted(lib.definitions)),
            tuple((id(d), d.path, d.path in lib.invalid) for d in docs),
        )
        return key, docs

    def check(self, rl: ResolvedLibrary, report: Report) -> None:
        """:func:`check_templates`, reusing what the last check found if still valid."""
        key, docs = self._context(rl)
        last_key, _, last = self._last
        before = last if key == last_key else {}
        found: dict[int, _Found] = {}
        for _name, doc in rl.templates.items():
            seen = before.get(id(doc))
            if seen is None or seen[0] is not doc:
                own = Report()
                _check_template(rl, doc, own)
                seen = (doc, list(own))
            found[id(doc)] = seen
            report.extend(seen[1])
        self._last = (key, docs, found)  # only this check's documents: older edits go


def _check_template(rl: ResolvedLibrary, doc: Document, report: Report) -> None:
    _structure(rl, doc, report)
    if doc.data["applies_to"] not in rl.parents or doc.data["applies_to"] in rl.broken:
        return  # an unknown class is reported above; a broken one where it is broken
    # a template no class lists yet (E-applies) is still checked against the objects of
    # the class it applies to, so its other mistakes show up at once
    objs: list[ResolvedObject | None] = [
        *(rl.template_objects(doc.data["template"]) or rl.objects_of(doc.data["applies_to"]))
    ]
    for obj in objs or [None]:
        instantiate(rl, doc, obj, report)


def check_templates(rl: ResolvedLibrary, report: Report, memo: TemplateMemo | None = None) -> None:
    """Check every template alone, then instantiated for every object it applies to.

    With ``memo``, the diagnostics of templates checked before in the same context are reused
    (the report is the same: it keeps the first of identical diagnostics, in sorted order).
    """
    if memo is not None:
        memo.check(rl, report)
        return
    for _name, doc in rl.templates.items():
        _check_template(rl, doc, report)
