"""The World State Representation, WSR (§2.4.5): anchored objects and symbolic facts.

The WSR is the information source of task inference and of the running templates. It holds

* the anchored objects (:class:`AnchoredObject`): each an instance (``mug_2``) of a database
  object (``red_mug``) with its class, its pose in the world frame, the robot's belief in that
  pose, and, while grasped, the hand holding it and the object's pose in the EE frame;
* the symbolic facts: ground atoms as tuples, ``("grasped", "red_mug", "edan_hand")``; every
  atom not held is false (closed world, as in PDDL);
* ``T_world_base``, the wheelchair's pose in the world frame (odometry).

Every change of a fact, an object or the base pose is published to the subscribers as a
:class:`Change`, after it took effect. Bad input (an unknown object, class or predicate, a
wrong number or class of arguments) raises a :class:`WorldStateError` whose one-line message
names the bad value and the valid ones.
"""

from __future__ import annotations

import builtins
import dataclasses
import re
import zlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import Any, NamedTuple, TypeAlias

import numpy as np

from sctkit.compile.pddl import Literal, ProblemSpec
from sctkit.dsl.diagnostics import did_you_mean
from sctkit.dsl.values import parse_literal, pose_si
from sctkit.errors import UsageError
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.se3 import Array

__all__ = [
    "AnchoredObject",
    "ArgumentError",
    "Change",
    "ChangeKind",
    "Fact",
    "LiteralLike",
    "UnknownClassError",
    "UnknownObjectError",
    "UnknownPredicateError",
    "WorldState",
    "WorldStateError",
    "format_fact",
]

Fact: TypeAlias = tuple[str, ...]
"""A ground atom: the predicate, then the object names, ``("free", "edan_hand")``."""

LiteralLike: TypeAlias = Literal | Mapping[str, Any] | str
"""A literal as a :class:`~sctkit.compile.pddl.Literal`, as compiled JSON
(``{"predicate", "args", "positive"}``) or as text (``"not free hand"``)."""

_NAME = re.compile(r"[a-z][a-z0-9_]*")


class WorldStateError(UsageError):
    """Input the world state cannot take (a duplicate name, a pose that is not rigid, ...)."""


class UnknownObjectError(WorldStateError):
    """An instance (or a database object) that does not exist."""


class UnknownClassError(WorldStateError):
    """A class the object database does not define."""


class UnknownPredicateError(WorldStateError):
    """A predicate the vocabulary does not define."""


class ArgumentError(WorldStateError):
    """A literal with the wrong number of arguments, or an argument of the wrong class."""


def format_fact(fact: Fact, positive: bool = True) -> str:
    """``("free", "edan_hand")`` -> ``"free edan_hand"`` (``"not free edan_hand"``)."""
    return ("" if positive else "not ") + " ".join(fact)


@dataclass(frozen=True, eq=False)
class AnchoredObject:
    """An object instance anchored in the world state (§2.4.4).

    Two objects are equal when every field is (poses compared element-wise); the hash is
    that of the name.
    """

    name: str
    """The instance name, unique in the world (``mug_2``); the name used in facts."""
    object: str
    """The database object it is an instance of (``red_mug``): its frames, grasps, templates."""
    cls: str
    """The object's class (``_mug``)."""
    lineage: tuple[str, ...]
    """The class and its ancestors, most specific first."""
    pose: Array | None
    """``T_world_obj``, the last known pose in the world frame; None when it has none (the
    hand, which is part of the robot)."""
    belief: float = 1.0
    """The robot's belief in the pose, 0 (lost) to 1 (certain)."""
    held_by: str | None = None
    """The hand holding it, while grasped; the object then moves with the EE."""
    T_ee_obj: Array | None = None
    """The object's pose in the EE frame, recorded when it was grasped (with ``held_by``)."""
    frames: Mapping[str, Array] = field(default_factory=lambda: MappingProxyType({}))
    """Frames of the object seen elsewhere than the database has them (``T_obj_frame``, the
    object's frame): an articulated object's handle, which moves with its joint. They stand
    in for the database's frames of the same name (:meth:`WorldState.move_frame`)."""

    def derives_from(self, cls: str) -> bool:
        """Whether the object's class is ``cls`` or derives from it."""
        return cls in self.lineage

    def __eq__(self, other: builtins.object) -> bool:
        if not isinstance(other, AnchoredObject):
            return NotImplemented
        fields = (self.name, self.object, self.cls, self.lineage, self.belief, self.held_by)
        return (
            fields
            == (other.name, other.object, other.cls, other.lineage, other.belief, other.held_by)
            and _same(self.pose, other.pose)
            and _same(self.T_ee_obj, other.T_ee_obj)
            and self.frames.keys() == other.frames.keys()
            and all(_same(f, other.frames[k]) for k, f in self.frames.items())
        )

    def __hash__(self) -> int:
        return hash(self.name)


def _same(a: Array | None, b: Array | None) -> bool:
    return a is b or (a is not None and b is not None and bool(np.array_equal(a, b)))


class ChangeKind(StrEnum):
    """What a :class:`Change` reports."""

    FACT_ADDED = "fact_added"
    """A fact became true; the subject is the fact."""
    FACT_REMOVED = "fact_removed"
    """A fact became false; the subject is the fact."""
    ANCHORED = "anchored"
    """A new object; the subject is the object."""
    UPDATED = "updated"
    """An object's pose, belief or grasp changed; the subject is the object as it is now."""
    REMOVED = "removed"
    """An object left the world state (its facts are removed first); the subject is it."""
    BASE_MOVED = "base_moved"
    """The wheelchair moved; the subject is the new ``T_world_base``."""


class Change(NamedTuple):
    """One change of the world state, published to the subscribers after it took effect."""

    kind: ChangeKind
    """What changed."""
    subject: Fact | AnchoredObject | Array
    """The fact, the object (as it is now) or the new base pose."""
    previous: AnchoredObject | Array | None = None
    """The object (``UPDATED``) or base pose (``BASE_MOVED``) before the change."""


Subscriber: TypeAlias = Callable[[Change], None]


def _pose(value: Any, what: str) -> Array:
    """A 4x4 rigid transform as a read-only float array, or a WorldStateError."""
    try:
        t = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise WorldStateError(f"{what} must be a 4x4 rigid transform, got {value!r}") from None
    if t.shape != (4, 4):
        raise WorldStateError(f"{what} must be a 4x4 rigid transform, got shape {t.shape}")
    if not se3.is_rigid(t, tol=1e-6):
        raise WorldStateError(
            f"{what} must be a 4x4 rigid transform, got {np.round(t, 4).tolist()}"
        )
    t.flags.writeable = False
    return t


class WorldState:
    """Anchored objects, symbolic facts and the base pose, with change events (§2.4.5)."""

    def __init__(
        self, lib: RuntimeLibrary, *, name: str = "world", T_world_base: Array | None = None
    ) -> None:
        """An empty world state.

        Args:
            lib: The library whose objects, classes and vocabulary the world uses.
            name: The world's name (the name of its PDDL problem).
            T_world_base: The wheelchair's pose in the world frame (default: the identity).
            vary: A seed: each instance's pose moved by offsets drawn from its ``vary`` ranges
                (uniform, the draws a function of the seed alone); None: as written.
        """
        self.lib = lib
        self.name = name
        self.goal: tuple[Literal, ...] = ()
        """The world's goal (from its document), for :meth:`to_problem`."""
        self._objects: dict[str, AnchoredObject] = {}
        self._facts: set[Fact] = set()
        self._T_world_base = _pose(np.eye(4) if T_world_base is None else T_world_base, "base")
        self._subscribers: list[Subscriber] = []
        self._version = 0

    # --- construction -----------------------------------------------------------------

    @classmethod
    def from_world(
        cls,
        lib: RuntimeLibrary,
        world: str | Mapping[str, Any],
        *,
        T_world_base: Array | None = None,
        vary: int | None = None,
    ) -> WorldState:
        """The world state of a world: its instances, their state and its facts.

        An instance's facts are its object's ``state`` (unary predicates that are true),
        overridden by the instance's ``state``; then the world's ``facts`` are added.

        Args:
            lib: The library.
            world: The name of one of the library's worlds, or a world document (the mapping
                a ``world:`` file holds, quantities with or without units).
            T_world_base: The wheelchair's pose in the world frame (default: the identity).
            vary: A seed: each instance's pose moved by offsets drawn from its ``vary`` ranges
                (uniform, the draws a function of the seed alone); None: as written.

        Raises:
            UnknownWorldError: If ``world`` names no world of the library.
            WorldStateError: If the document names unknown objects or predicates, gives
                facts of the wrong arity or class, or has a bad pose.
        """
        data = lib.world(world) if isinstance(world, str) else world
        ws = cls(lib, name=str(data.get("world", "world")), T_world_base=T_world_base)
        for iname, inst in sorted((data.get("instances") or {}).items()):
            inst = inst or {}
            pose = None
            if "pose" in inst:
                spec = pose_si(inst["pose"])
                if spec is None:
                    raise WorldStateError(f"instance '{iname}': bad pose {inst['pose']!r}")
                pose = se3.make(spec["xyz"], spec["quat"])
                if vary is not None and inst.get("vary"):
                    pose = _varied(
                        pose, inst["vary"], np.random.default_rng([vary, _VARY, _n(iname)])
                    )
            ws.anchor(
                str(inst.get("object", iname)),
                name=iname,
                pose=pose,
                state=inst.get("state") or {},
            )
        for text in data.get("facts") or []:
            positive, fact = ws._ground(text, None)
            if not positive:
                raise WorldStateError(f"fact '{text}' is negative; a world lists true facts only")
            ws.add_fact(fact)
        ws.goal = tuple(ws._literal(g) for g in data.get("goal") or [])
        return ws

    def copy(self) -> WorldState:
        """An independent copy (objects, facts, base pose and goal; no subscribers)."""
        out = WorldState(self.lib, name=self.name, T_world_base=self._T_world_base)
        out.goal = self.goal
        out._objects = dict(self._objects)
        out._facts = set(self._facts)
        return out

    # --- queries ----------------------------------------------------------------------

    @property
    def objects(self) -> Mapping[str, AnchoredObject]:
        """Instance name -> anchored object (a read-only view)."""
        return MappingProxyType(self._objects)

    @property
    def facts(self) -> frozenset[Fact]:
        """Every fact that holds."""
        return frozenset(self._facts)

    @property
    def T_world_base(self) -> Array:
        """The wheelchair's pose in the world frame."""
        return self._T_world_base

    @property
    def version(self) -> int:
        """Counts the changes so far: equal versions mean an unchanged world state."""
        return self._version

    def object(self, name: str) -> AnchoredObject:
        """The anchored object ``name``.

        Raises:
            UnknownObjectError: If there is none; names the anchored ones.
        """
        found = self._objects.get(name)
        if found is None:
            hint = did_you_mean(name, self._objects) or "the world state is empty"
            raise UnknownObjectError(f"unknown object '{name}'; {hint}")
        return found

    def holds(self, predicate: str, *args: str) -> bool:
        """Whether the fact ``predicate args...`` holds.

        Raises:
            UnknownPredicateError, ArgumentError, UnknownObjectError: For a fact that cannot
                be stated in this world.
        """
        fact = (predicate, *args)
        self._check(fact)
        return fact in self._facts

    def objects_of(self, cls: str) -> list[AnchoredObject]:
        """The objects whose class is ``cls`` or derives from it, by name.

        Raises:
            UnknownClassError: If the library has no class ``cls``.
        """
        if cls not in self.lib.parents:
            raise UnknownClassError(f"unknown class '{cls}'; {did_you_mean(cls, self.lib.parents)}")
        return [o for _, o in sorted(self._objects.items()) if o.derives_from(cls)]

    def facts_about(self, name: str) -> tuple[Fact, ...]:
        """The facts that name the object ``name``, sorted.

        Raises:
            UnknownObjectError: If there is no object ``name``.
        """
        self.object(name)
        return tuple(sorted(f for f in self._facts if name in f[1:]))

    def pose_in_base(self, name: str, x_ee: Array | None = None) -> Array | None:
        """``T_base_obj``: the object's pose in the base frame (None if it has no pose).

        A held object moves with the EE: with ``x_ee`` (the EE pose in the base frame) its
        pose is ``x_ee @ T_ee_obj``; without, its last known pose.
        """
        obj = self.object(name)
        if obj.held_by is not None and obj.T_ee_obj is not None and x_ee is not None:
            return np.asarray(x_ee @ obj.T_ee_obj)
        if obj.pose is None:
            return None
        return np.asarray(se3.inverse(self._T_world_base) @ obj.pose)

    # --- facts ------------------------------------------------------------------------

    def add_fact(self, fact: Fact) -> bool:
        """Make ``fact`` true; returns whether it was false (and a change was published)."""
        self._check(fact)
        if fact in self._facts:
            return False
        self._facts.add(fact)
        self._publish(Change(ChangeKind.FACT_ADDED, fact))
        return True

    def remove_fact(self, fact: Fact) -> bool:
        """Make ``fact`` false; returns whether it was true (and a change was published)."""
        self._check(fact)
        if fact not in self._facts:
            return False
        self._facts.discard(fact)
        self._publish(Change(ChangeKind.FACT_REMOVED, fact))
        return True

    def apply(self, literal: LiteralLike, bindings: Mapping[str, str] | None = None) -> None:
        """Apply one effect: a positive literal adds its fact, a negative one removes it.

        Fits :data:`sctkit.runtime.interpreter.EffectSink`, so a running template's state
        effects can go straight to the world state.

        Args:
            literal: The literal, over parameter names (with ``bindings``) or instances.
            bindings: Parameter name -> instance (``{"object": "red_mug", "hand":
                "edan_hand"}``); every argument of the literal must be one. None: the
                arguments are instance names.

        Raises:
            WorldStateError: If an argument is no binding, or the fact cannot be stated.
        """
        positive, fact = self._ground(literal, bindings)
        if positive:
            self.add_fact(fact)
        else:
            self.remove_fact(fact)

    # --- objects ----------------------------------------------------------------------

    def anchor(
        self,
        object: str,
        *,
        name: str | None = None,
        pose: Array | None = None,
        belief: float = 1.0,
        state: Mapping[str, bool] | None = None,
    ) -> AnchoredObject:
        """Anchor a new instance of a database object, with its object's symbolic state.

        Args:
            object: The database object (``red_mug``).
            name: The instance name (default: the object's name if free, else the first free
                ``<object>_<n>``, n = 2, 3, ...).
            pose: ``T_world_obj`` (None: no pose, e.g. the hand).
            belief: Belief in the pose, 0..1.
            state: Unary predicates overriding the object's ``state`` (true ones become facts).

        Returns:
            The new object (published as ``ANCHORED``, then its facts as ``FACT_ADDED``).

        Raises:
            UnknownObjectError: If the database has no such object.
            WorldStateError: If ``name`` is taken or not a valid name, or the pose or belief
                is bad.
        """
        entry = self.lib.objects.get(object)
        if entry is None:
            raise UnknownObjectError(
                f"unknown database object '{object}'; {did_you_mean(object, self.lib.objects)}"
            )
        if name is None:
            name, n = object, 2
            while name in self._objects:
                name, n = f"{object}_{n}", n + 1
        elif name in self._objects:
            raise WorldStateError(f"an object named '{name}' is anchored already")
        if not _NAME.fullmatch(name) or name in self.lib.predicates or name in self.lib.templates:
            raise WorldStateError(
                f"'{name}' cannot name an object: use [a-z][a-z0-9_]*, and no predicate or "
                "template name"
            )
        merged = dict(entry["state"]) | dict(state or {})
        for predicate in merged:
            signature = self.lib.predicates.get(predicate)
            if signature is None:
                raise UnknownPredicateError(
                    f"unknown predicate '{predicate}' in the state of '{name}'; "
                    f"{did_you_mean(predicate, self.lib.predicates)}"
                )
            if len(signature) != 1:
                raise ArgumentError(
                    f"predicate '{predicate}' takes {len(signature)} arguments; a state "
                    "lists unary predicates only"
                )
        obj = AnchoredObject(
            name=name,
            object=object,
            cls=str(entry["class"]),
            lineage=tuple(entry["lineage"]),
            pose=None if pose is None else _pose(pose, f"pose of '{name}'"),
            belief=self._belief(belief),
        )
        self._objects[name] = obj
        self._publish(Change(ChangeKind.ANCHORED, obj))
        for predicate, value in sorted(merged.items()):
            if value:
                self.add_fact((predicate, name))
        return obj

    def move(self, name: str, pose: Array, *, belief: float | None = None) -> AnchoredObject:
        """Set an object's pose in the world frame (a new detection), and its belief."""
        obj = self.object(name)
        return self._update(
            obj,
            pose=_pose(pose, f"pose of '{name}'"),
            belief=obj.belief if belief is None else self._belief(belief),
        )

    def set_belief(self, name: str, belief: float) -> AnchoredObject:
        """Set the belief in an object's pose."""
        return self._update(self.object(name), belief=self._belief(belief))

    def attach(self, name: str, hand: str, T_ee_obj: Array) -> AnchoredObject:
        """Record that ``hand`` holds ``name`` at ``T_ee_obj`` (geometry only: the
        ``grasped`` fact comes with the template's effects)."""
        self.object(hand)
        return self._update(
            self.object(name), held_by=hand, T_ee_obj=_pose(T_ee_obj, f"T_ee_obj of '{name}'")
        )

    def detach(self, name: str, pose: Array) -> AnchoredObject:
        """Record that ``name`` was let go at ``pose`` (world frame)."""
        return self._update(
            self.object(name), held_by=None, T_ee_obj=None, pose=_pose(pose, f"pose of '{name}'")
        )

    def move_frame(self, name: str, frame: str, T_obj_frame: Array) -> AnchoredObject:
        """Set where one of an object's frames is now, in the object's frame (a drawer's
        handle, pulled out with the drawer): task inference measures targets and residuals
        there instead of at the database's pose.

        Raises:
            UnknownObjectError: No object ``name``.
            WorldStateError: The object has no frame ``frame``, or the pose is not rigid.
        """
        obj = self.object(name)
        known = self.lib.objects[obj.object].get("frames") or {}
        if frame not in known:
            hint = did_you_mean(frame, known) or f"'{obj.object}' has no frames"
            raise WorldStateError(f"unknown frame '{frame}' of '{name}'; {hint}")
        pose = _pose(T_obj_frame, f"pose of frame '{frame}' of '{name}'")
        return self._update(obj, frames=MappingProxyType({**obj.frames, frame: pose}))

    def move_base(self, T_world_base: Array) -> None:
        """Set the wheelchair's pose in the world frame (odometry)."""
        previous = self._T_world_base
        self._T_world_base = _pose(T_world_base, "T_world_base")
        self._publish(Change(ChangeKind.BASE_MOVED, self._T_world_base, previous))

    def remove(self, name: str) -> AnchoredObject:
        """Remove an object and every fact that names it (each published, then the object)."""
        obj = self.object(name)
        for fact in self.facts_about(name):
            self.remove_fact(fact)
        del self._objects[name]
        self._publish(Change(ChangeKind.REMOVED, obj))
        return obj

    # --- events -----------------------------------------------------------------------

    def subscribe(self, callback: Subscriber) -> Callable[[], None]:
        """Call ``callback(change)`` after every change; returns the call that unsubscribes."""
        self._subscribers.append(callback)

        def unsubscribe() -> None:
            if callback in self._subscribers:
                self._subscribers.remove(callback)

        return unsubscribe

    # --- PDDL -------------------------------------------------------------------------

    def to_problem(
        self, lib: RuntimeLibrary | None = None, goal: Iterable[LiteralLike] = ()
    ) -> ProblemSpec:
        """The PDDL problem of this state (build it with :func:`sctkit.compile.pddl.build_problem`).

        Args:
            lib: The library of the domain (default: the world's own).
            goal: Ground literals over instance names (e.g. ``self.goal``).

        Raises:
            WorldStateError: If a goal literal cannot be stated in this world.
        """
        if lib is not None and lib is not self.lib:
            missing = sorted({o.object for o in self._objects.values()} - set(lib.objects))
            if missing:
                raise UnknownObjectError(
                    f"the library has no objects {', '.join(missing)} of this world state"
                )
        return ProblemSpec(
            name=self.name,
            objects=tuple((n, o.cls) for n, o in sorted(self._objects.items())),
            init=tuple(Literal(f[0], f[1:]) for f in sorted(self._facts)),
            goal=tuple(self._literal(g) for g in goal),
        )

    # --- internals --------------------------------------------------------------------

    def _publish(self, change: Change) -> None:
        self._version += 1
        for callback in tuple(self._subscribers):
            callback(change)

    def _update(self, obj: AnchoredObject, **fields: Any) -> AnchoredObject:
        new = dataclasses.replace(obj, **fields)
        self._objects[obj.name] = new
        self._publish(Change(ChangeKind.UPDATED, new, obj))
        return new

    @staticmethod
    def _belief(belief: float) -> float:
        if not 0.0 <= belief <= 1.0:
            raise WorldStateError(f"belief must be between 0 and 1, got {belief!r}")
        return float(belief)

    def _literal(self, literal: LiteralLike) -> Literal:
        positive, fact = self._ground(literal, None)
        return Literal(fact[0], fact[1:], positive)

    def _ground(
        self, literal: LiteralLike, bindings: Mapping[str, str] | None
    ) -> tuple[bool, Fact]:
        """A literal's sign and ground fact, checked."""
        if isinstance(literal, Literal):
            positive, predicate, args = literal.positive, literal.predicate, literal.args
        elif isinstance(literal, str):
            positive, predicate, args = parse_literal(literal)
        else:
            positive = bool(literal.get("positive", True))
            predicate = str(literal.get("predicate", ""))
            args = tuple(str(a) for a in literal.get("args", ()))
        if bindings is not None:
            unbound = [a for a in args if a not in bindings]
            if unbound:
                raise ArgumentError(
                    f"'{format_fact((predicate, *args), positive)}': '{unbound[0]}' is not "
                    f"bound; bindings: {', '.join(sorted(bindings)) or 'none'}"
                )
            args = tuple(bindings[a] for a in args)
        fact = (predicate, *args)
        self._check(fact)
        return positive, fact

    def _check(self, fact: Fact) -> None:
        """Raise unless ``fact`` can be stated: known predicate, arity, objects, classes."""
        predicate, args = fact[0], fact[1:]
        text = format_fact(fact)
        signature = self.lib.predicates.get(predicate)
        if signature is None:
            raise UnknownPredicateError(
                f"unknown predicate '{predicate}' in '{text}'; "
                f"{did_you_mean(predicate, self.lib.predicates)}"
            )
        if len(args) != len(signature):
            params = " ".join(f"{p}:{c}" for p, c in signature)
            raise ArgumentError(
                f"'{text}': predicate '{predicate}' takes {len(signature)} arguments "
                f"({predicate} {params}), got {len(args)}"
            )
        for arg, (param, cls) in zip(args, signature, strict=True):
            obj = self._objects.get(arg)
            if obj is None:
                hint = did_you_mean(arg, self._objects) or "the world state is empty"
                raise UnknownObjectError(f"'{text}': unknown object '{arg}'; {hint}")
            if not obj.derives_from(cls):
                fits = [o.name for o in self._objects.values() if o.derives_from(cls)]
                raise ArgumentError(
                    f"'{text}': '{arg}' is a {obj.cls}, but parameter '{param}' of "
                    f"'{predicate}' takes a {cls} ({', '.join(sorted(fits)) or 'none here'})"
                )


_VARY = 0x5EED
"""Keeps the variations' random stream apart from the user's, which the same seed drives."""


def _n(name: str) -> int:
    """A stable number of an instance name (the variations of one do not move with another's)."""
    return zlib.crc32(name.encode())


def _varied(pose: Array, vary: Mapping[str, Any], rng: np.random.Generator) -> Array:
    """``pose`` moved by ``x``, ``y`` (world frame) and turned by ``yaw`` about the vertical
    through its origin, each drawn uniformly from its range (as written, with units)."""
    from sctkit.dsl.units import parse_quantity

    def draw(key: str, kind: str) -> float:
        lo, hi = (parse_quantity(v, kind).value for v in vary.get(key) or (0, 0))
        if lo is None or hi is None or not lo <= hi:
            raise WorldStateError(f"vary.{key}: {vary.get(key)!r} is not a range of {kind}s")
        return float(rng.uniform(lo, hi)) if hi > lo else lo

    dx, dy, yaw = draw("x", "length"), draw("y", "length"), draw("yaw", "angle")
    out = pose.copy()
    c, s = np.cos(yaw), np.sin(yaw)
    out[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ pose[:3, :3]
    out[:2, 3] += (dx, dy)
    return out
