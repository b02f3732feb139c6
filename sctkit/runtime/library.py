"""The compiled library, in memory, as the runtime reads it.

:class:`RuntimeLibrary` holds what ``sct compile`` would write (``fsm/<template>/<object>.json``,
``objects.json``, the PDDL domain) plus the class hierarchy, the vocabulary, the robot's fixed
frames and the library's worlds, built straight from a checked
:class:`~sctkit.dsl.semantics.ResolvedLibrary` without touching the disk. Everything is keyed
by name; the compiled JSON values are shared, so treat them as read-only.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cache
from types import MappingProxyType
from typing import Any

import numpy as np

from sctkit.compile.artefacts import compile_fsm, domain_spec, fsm_pairs, object_json
from sctkit.compile.pddl import ActionSpec, DomainSpec
from sctkit.dsl.diagnostics import did_you_mean
from sctkit.dsl.semantics import ResolvedLibrary
from sctkit.dsl.values import pose_si
from sctkit.errors import DslError, UsageError
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array

__all__ = ["RuntimeLibrary", "UnknownTaskError", "UnknownWorldError"]


class UnknownTaskError(UsageError):
    """A (template, object) pair the library has no state machine for."""


class UnknownWorldError(UsageError):
    """A world the library does not define."""


def _frozen(t: Array) -> Array:
    out = np.array(t, dtype=float)
    out.flags.writeable = False
    return out


class _CompiledFsms(Mapping[tuple[str, str], Mapping[str, Any]]):
    """``(template, object)`` -> its state machine, each compiled when first asked for: a run
    uses a few of a library's, and a scenario's order check none."""

    def __init__(self, rl: ResolvedLibrary) -> None:
        self._rl = rl
        self._pairs = fsm_pairs(rl)
        self._keys = frozenset(self._pairs)
        self._done: dict[tuple[str, str], Mapping[str, Any]] = {}
        self._lock = threading.Lock()

    def __getitem__(self, key: tuple[str, str]) -> Mapping[str, Any]:
        found = self._done.get(key)
        if found is None:
            if key not in self._keys:
                raise KeyError(key)
            with self._lock:  # the tablet view's threads ask too
                found = self._done.get(key)
                if found is None:
                    found = MappingProxyType(compile_fsm(self._rl, *key))
                    self._done[key] = found
        return found

    def __contains__(self, key: object) -> bool:
        return key in self._keys

    def __iter__(self) -> Iterator[tuple[str, str]]:
        return iter(self._pairs)

    def __len__(self) -> int:
        return len(self._pairs)


@dataclass(frozen=True)
class RuntimeLibrary:
    """Compiled state machines, objects, classes, templates' PDDL and robot frames."""

    vocabulary: str
    """The vocabulary's (and the PDDL domain's) name, e.g. ``"edan"``."""
    fsms: Mapping[tuple[str, str], Mapping[str, Any]]
    """``(template, object)`` -> the compiled state machine (``schemas/compiled_fsm``)."""
    objects: Mapping[str, Mapping[str, Any]]
    """Database object -> its resolved entry of ``objects.json`` (SI units)."""
    parents: Mapping[str, str | None]
    """Class -> parent class (None for the root)."""
    templates: Mapping[str, ActionSpec]
    """Template -> its PDDL action: parameters ``object`` and the arguments, with classes."""
    predicates: Mapping[str, tuple[tuple[str, str], ...]]
    """Predicate -> its ``(parameter, class)`` pairs."""
    robot_frames: Mapping[str, Array]
    """Fixed robot frames in the base frame (``base`` is the identity); moving ones (``ee``,
    ``elbow``) and ``world`` are not here."""
    worlds: Mapping[str, Mapping[str, Any]]
    """World -> its document as written (quantities still with units)."""
    domain: DomainSpec
    """The PDDL domain (:func:`sctkit.compile.artefacts.domain_spec`)."""
    robot_parts: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    """Robot part -> the robot model's bodies it is made of (each with those below it)."""
    robot_sensors: frozenset[str] = frozenset()
    """The sensors the robot file declares (``tof``, ``ee_force``, ...)."""
    controller: Mapping[str, Any] | None = None
    """The library's controller file as written (``robot/controller.yaml``), and where it is
    (``controller_source``): the controller a run uses. None: the bundled one."""
    controller_source: str = ""
    perception: Mapping[str, Any] | None = None
    """The library's perception file as written (``robot/perception.yaml``), and where it is
    (``perception_source``): anchoring and odometry parameters
    (:mod:`sctkit.perception.parameters`). None: the defaults."""
    perception_source: str = ""
    boundaries: Mapping[str, Any] | None = None
    """The library's workspace boundary file as written (``robot/boundaries.yaml``):
    :func:`sctkit.control.workspace.boundary_file` reads it. None: no boundaries."""

    @classmethod
    def from_resolved(cls, rl: ResolvedLibrary) -> RuntimeLibrary:
        """Compile a resolved library in memory; it must have checked without errors."""
        fsms = _CompiledFsms(rl)
        domain = domain_spec(rl)
        robot_frames: dict[str, Array] = {"base": _frozen(se3.identity())}
        robot = rl.library.robot
        for name, spec in sorted(((robot.data.get("frames") or {}) if robot else {}).items()):
            if isinstance(spec, dict) and ("xyz" in spec or "rpy" in spec):
                pose = pose_si(spec)
                if pose is not None:
                    robot_frames[name] = _frozen(se3.make(pose["xyz"], pose["quat"]))
        parts = ((robot.data.get("parts") or {}) if robot else {}).items()
        controllers = rl.library.definitions["controller"]
        ctl_doc = controllers[min(controllers)] if controllers else None
        perceptions = rl.library.definitions["perception"]
        per_doc = perceptions[min(perceptions)] if perceptions else None
        bounds = rl.library.definitions["boundaries"]
        bd_doc = bounds[min(bounds)] if bounds else None
        return cls(
            boundaries=None if bd_doc is None else MappingProxyType(dict(bd_doc.data)),
            perception=None if per_doc is None else MappingProxyType(dict(per_doc.data)),
            perception_source="" if per_doc is None else str(per_doc.path),
            controller=None if ctl_doc is None else MappingProxyType(dict(ctl_doc.data)),
            controller_source="" if ctl_doc is None else str(ctl_doc.path),
            robot_sensors=frozenset((robot.data.get("sensors") or {}) if robot else {}),
            robot_parts=MappingProxyType(
                {n: tuple(spec.get("bodies") or ()) for n, spec in sorted(parts)}
            ),
            vocabulary=rl.vocabulary_name,
            fsms=fsms,
            objects=MappingProxyType(
                {n: MappingProxyType(object_json(o)) for n, o in sorted(rl.objects.items())}
            ),
            parents=MappingProxyType(dict(rl.parents)),
            templates=MappingProxyType({a.name: a for a in domain.actions}),
            predicates=MappingProxyType({p.name: p.parameters for p in rl.predicates.values()}),
            robot_frames=MappingProxyType(robot_frames),
            worlds=MappingProxyType({n: MappingProxyType(d.data) for n, d in rl.worlds.items()}),
            domain=domain,
        )

    @staticmethod
    @cache
    def bundled() -> RuntimeLibrary:
        """The bundled library, checked and compiled once per process.

        Raises:
            DslError: If the bundled library does not check clean (a broken installation).
        """
        from sctkit.dsl.check import check

        result = check()
        if result.report.errors:
            raise DslError(result.report.errors)
        return RuntimeLibrary.from_resolved(result.resolved)

    def fsm(self, template: str, obj: str) -> Mapping[str, Any]:
        """The compiled state machine of ``template`` for database object ``obj``.

        Raises:
            UnknownTaskError: If the library has no such pair; names the valid ones.
        """
        found = self.fsms.get((template, obj))
        if found is None:
            pairs = [f"{t}/{o}" for t, o in sorted(self.fsms)]
            hint = did_you_mean(f"{template}/{obj}", pairs) or "the library has none"
            same = [o for t, o in sorted(self.fsms) if t == template]
            if same:
                hint += f"; '{template}' is compiled for: {', '.join(same)}"
            raise UnknownTaskError(
                f"no state machine for template '{template}' and object '{obj}'; {hint}"
            )
        return found

    def world(self, name: str) -> Mapping[str, Any]:
        """The document of world ``name``.

        Raises:
            UnknownWorldError: If the library has no such world.
        """
        found = self.worlds.get(name)
        if found is None:
            hint = did_you_mean(name, self.worlds) or "the library defines no worlds"
            raise UnknownWorldError(f"unknown world '{name}'; {hint}")
        return found

    def lineage(self, cls: str) -> tuple[str, ...]:
        """``cls`` and its ancestors, most specific first (empty for an unknown class)."""
        out: list[str] = []
        c: str | None = cls
        while c is not None and c in self.parents and c not in out:
            out.append(c)
            c = self.parents[c]
        return tuple(out)

    def is_subclass(self, cls: str, ancestor: str) -> bool:
        """Whether ``cls`` is ``ancestor`` or derives from it."""
        return ancestor in self.lineage(cls)
