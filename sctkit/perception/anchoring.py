"""Anchoring (§2.4.4): which localized detection is which object of the world state.

The process keeps an internal *track* for every object it knows, in the **world frame**: a
detection's pose ``T_base_obj`` becomes ``T_world_base @ T_base_obj`` with the chair's pose
from odometry, so an object seen again after the chair moved is found where it was. A track is
*anchored* while the world state holds an instance for it. Each cycle (:meth:`Anchoring.update`):

1. **Drop** bad detections (a pose that is not a finite rigid 4x4, a non-finite quality
   number, a category the object database does not have): a ``dropped`` event, never an
   exception.
2. **Match**: detection-track pairs of the same category (the database object, ``red_mug``)
   nearer than ``match_distance`` are assigned one to one, nearest pair first. A match updates
   the track's pose (and the instance's pose and belief); the instance keeps its name and its
   facts (a filled bottle stays filled). A held object's track counts the detection but keeps
   following the hand.
3. **Minimal distance**: a detection left over within ``min_distance`` of a track of its
   category that took another detection this cycle is that object (``merged``); any other is
   a new track.
4. **Arbitration**: two tracks of different categories nearer than ``min_distance``, each
   anchored or detected within ``arbitration_window``, one of them detected within it, keep
   one. An anchor a task uses or the hand holds wins; otherwise the higher score (see
   :func:`arbitration_score`) wins, ties going to the anchored (older) track. The loser's
   instance is removed from the world state; the losing track stays, suppressed, so that it
   can win later if the detector keeps seeing it.
5. **New instances**: an unanchored, unsuppressed track detected this cycle, ``confirm``
   times within ``detection_window``, becomes a new instance of its database object (and so of
   its class) with a unique name
   (:meth:`WorldState.anchor <sctkit.runtime.world_state.WorldState.anchor>`: ``red_mug``,
   then ``red_mug_2``, ...).
6. **Forgetting**: an anchor accrues *unseen* time only while it should have been seen: not
   detected, not held, not named occluded by the caller, and in view (``in_view``). Unseen for
   ``forget_after`` and in no task (``in_task``): deleted from the world state. A detection
   resets it. A held object (``held_by`` in the world state) is never deleted nor re-created.

Distances are between positions (the objects' origins); orientation does not enter.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np

from sctkit.perception.parameters import AnchoringParameters
from sctkit.runtime import se3
from sctkit.runtime.se3 import Array
from sctkit.runtime.world_state import WorldState, WorldStateError

__all__ = [
    "Anchoring",
    "AnchoringEvent",
    "AnchoringEventKind",
    "Observation",
    "arbitration_score",
    "pose_quality",
]

InView = Callable[[Array], bool]
"""``in_view(xyz)``: whether a world-frame position is inside the camera's view."""


@dataclass(frozen=True)
class Observation:
    """One localized detection (§2.4.2–2.4.3)."""

    cls: str
    """The detected category: a database object's name (``red_mug``); the new instance's
    class is that object's (``_mug``)."""
    pose_base: Array
    """``T_base_obj``, the object's pose in the robot base frame (4x4)."""
    fitness: float
    """ICP fitness: the share of the target points with a correspondence, 0..1."""
    rmse: float
    """ICP inlier residual (m)."""
    score: float
    """The detector's confidence, 0..1."""


class AnchoringEventKind(StrEnum):
    """What an :class:`AnchoringEvent` reports."""

    CREATED = "created"
    """A new instance was anchored; ``name`` is it."""
    UPDATED = "updated"
    """A detection updated an anchor's pose; ``name`` is it."""
    MERGED = "merged"
    """A detection within ``min_distance`` of an object detected this cycle was taken as that
    object; ``name`` is it (or its category while it is not anchored)."""
    DELETED = "deleted"
    """An instance left the world state (forgotten, or lost an arbitration); ``name``."""
    ARBITRATED = "arbitrated"
    """Two categories at one pose: ``name`` won, ``other`` lost (instance or category)."""
    DROPPED = "dropped"
    """Bad input was ignored: ``name`` is the category (or ``base``), ``detail`` why."""


class AnchoringEvent(NamedTuple):
    """One thing the anchoring process did."""

    t: float
    """The cycle's time (s)."""
    kind: AnchoringEventKind
    """What happened."""
    name: str
    """The instance (or the category of a track not anchored)."""
    other: str = ""
    """The arbitration's loser; empty for the other kinds."""
    detail: str = ""
    """A human-readable note (scores, distances, why a detection was dropped)."""


def pose_quality(fitness: float, rmse: float, score: float, rmse_scale: float) -> float:
    """A detection's pose quality, 0..1: ``q = fitness · score · exp(−rmse / rmse_scale)``
    (fitness and score clipped to 0..1)."""
    return min(max(fitness, 0.0), 1.0) * min(max(score, 0.0), 1.0) * math.exp(-rmse / rmse_scale)


def arbitration_score(detections: Sequence[tuple[float, float]], t: float, window: float) -> float:
    """A track's arbitration score at ``t``: ``S = Σ q_i`` over its detections ``(t_i, q_i)``
    with ``t − window < t_i ≤ t``; the number of recent detections, each weighted by its
    pose quality (§2.4.4: "the quality of the pose as well as the number of detections in the
    last 5 seconds")."""
    return float(sum(q for ti, q in detections if t - window < ti <= t))


@dataclass(eq=False)
class _Track:
    """What the process knows of one object."""

    category: str
    pose: Array
    """``T_world_obj``."""
    name: str | None = None
    """The world state's instance while anchored."""
    detections: deque[tuple[float, float]] = field(default_factory=deque)
    """``(t, quality)`` of the detections of the last ``detection_window``."""
    last_seen: float = -math.inf
    unseen: float = 0.0
    """Time it should have been seen and was not (s), since its last detection."""
    suppressed: bool = False
    """It lost an arbitration: not anchored again until it wins one."""

    @property
    def label(self) -> str:
        return self.name or self.category

    @property
    def xyz(self) -> Array:
        return self.pose[:3, 3]


def _rigid(pose: object) -> Array | None:
    """``pose`` as a finite rigid 4x4 float array, or None."""
    try:
        t = np.array(pose, dtype=float)
    except (TypeError, ValueError):
        return None
    if t.shape != (4, 4) or not np.all(np.isfinite(t)) or not se3.is_rigid(t, tol=1e-6):
        return None
    return t


class Anchoring:
    """The anchoring process of §2.4.4 over one world state (see the module docstring)."""

    def __init__(
        self,
        ws: WorldState,
        params: AnchoringParameters | None = None,
        *,
        history: int = 1000,
        categories: Collection[str] | None = None,
    ) -> None:
        """Anchor into ``ws``; the objects it holds with a pose become tracks (not yet seen).

        Args:
            ws: The world state the anchors live in (its base pose is set every cycle).
            params: Distances and times (default: :class:`AnchoringParameters`'s defaults).
            history: How many of the latest events :attr:`events` keeps.
            categories: The database objects the detector can report: only their instances
                are tracked (and can be forgotten); the others (furniture the world file maps)
                are left alone. None: every instance with a pose.
        """
        self.categories = None if categories is None else frozenset(categories)
        self.ws = ws
        self.params = params or AnchoringParameters()
        self.events: deque[AnchoringEvent] = deque(maxlen=history)
        """The latest events, oldest first."""
        self.counts: Counter[AnchoringEventKind] = Counter()
        """How many events of each kind so far."""
        self._tracks: list[_Track] = []
        self._t: float | None = None
        self._sync()

    # --- queries ----------------------------------------------------------------------

    def score(self, name: str, t: float | None = None) -> float:
        """The arbitration score of the anchor ``name`` at ``t`` (default: the last cycle's);
        0 for an unknown name."""
        now = self._t if t is None else t
        for track in self._tracks:
            if track.name == name and now is not None:
                return arbitration_score(track.detections, now, self.params.detection_window)
        return 0.0

    def unseen(self, name: str) -> float:
        """How long the anchor ``name`` should have been seen and was not (s); 0 if unknown."""
        return next((tr.unseen for tr in self._tracks if tr.name == name), 0.0)

    # --- the cycle --------------------------------------------------------------------

    def update(
        self,
        t: float,
        T_world_base: Array,
        observations: Sequence[Observation],
        *,
        in_task: Collection[str] = (),
        occluded: Collection[str] = (),
        in_view: InView | None = None,
        T_base_ee: Array | None = None,
    ) -> tuple[AnchoringEvent, ...]:
        """One anchoring cycle; returns its events (also appended to :attr:`events`).

        Args:
            t: The time of the detections (s), non-decreasing.
            T_world_base: The chair's pose from odometry (set on the world state).
            observations: This cycle's localized detections (may be empty).
            in_task: Instances a task uses (the running task's bindings): never forgotten,
                never lose an arbitration.
            occluded: Anchors the caller knows are hidden this cycle (behind the arm): they
                keep their pose and do not age.
            in_view: Whether a world position is in the camera's view; anchors out of view do
                not age. None: everything is in view.
            T_base_ee: The EE pose in the base frame: held objects follow it
                (``T_world_base @ T_base_ee @ T_ee_obj``). None: they keep their pose.
        """
        out: list[AnchoringEvent] = []
        if not math.isfinite(t):
            self._emit(out, self._event(AnchoringEventKind.DROPPED, "time", detail=f"t={t!r}"))
            return tuple(out)
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t if self._t is None else max(self._t, t)
        base = _rigid(T_world_base)
        if base is None:
            self._emit(out, self._event(AnchoringEventKind.DROPPED, "base", detail="bad pose"))
        else:
            self.ws.move_base(base)
        base = self.ws.T_world_base
        self._sync()
        self._follow_hand(base, T_base_ee)
        detected = self._match(self._valid(observations, base, out), out)
        self._age(detected, occluded, in_view, dt)
        self._arbitrate(detected, frozenset(in_task), out)
        self._anchor_new(detected, out)
        self._forget(frozenset(in_task), out)
        return tuple(out)

    # --- steps ------------------------------------------------------------------------

    def _event(
        self, kind: AnchoringEventKind, name: str, other: str = "", detail: str = ""
    ) -> AnchoringEvent:
        return AnchoringEvent(self._t or 0.0, kind, name, other, detail)

    def _emit(self, out: list[AnchoringEvent], event: AnchoringEvent) -> None:
        out.append(event)
        self.events.append(event)
        self.counts[event.kind] += 1

    def _held(self, track: _Track) -> bool:
        return track.name is not None and self.ws.objects[track.name].held_by is not None

    def _sync(self) -> None:
        """Follow changes others made: removed instances lose their track, new ones get one."""
        objects = self.ws.objects
        self._tracks = [tr for tr in self._tracks if tr.name is None or tr.name in objects]
        for track in self._tracks:
            pose = None if track.name is None else objects[track.name].pose
            if pose is not None:
                track.pose = np.array(pose)  # others may have moved it (let go, pushed)
        tracked = {tr.name for tr in self._tracks}
        for name, obj in sorted(objects.items()):
            if self.categories is not None and obj.object not in self.categories:
                continue  # mapped, not perceived
            if name not in tracked and obj.pose is not None:
                self._tracks.append(_Track(obj.object, np.array(obj.pose), name))

    def _follow_hand(self, base: Array, T_base_ee: Array | None) -> None:
        ee = None if T_base_ee is None else _rigid(T_base_ee)
        for track in self._tracks:
            if not self._held(track):
                continue
            track.unseen = 0.0
            obj = self.ws.objects[str(track.name)]
            if ee is not None and obj.T_ee_obj is not None:
                track.pose = base @ ee @ obj.T_ee_obj
                self.ws.move(obj.name, track.pose)

    def _valid(
        self, observations: Sequence[Observation], base: Array, out: list[AnchoringEvent]
    ) -> list[tuple[str, Array, float]]:
        """``(category, T_world_obj, quality)`` of the usable detections; the others dropped."""
        valid = []
        for obs in observations:
            category = str(getattr(obs, "cls", "?"))
            why = None
            pose = _rigid(getattr(obs, "pose_base", None))
            numbers = [getattr(obs, k, math.nan) for k in ("fitness", "rmse", "score")]
            if category not in self.ws.lib.objects:
                why = "not an object of the database"
            elif pose is None:
                why = "pose is not a finite rigid transform"
            elif not all(isinstance(v, int | float) and math.isfinite(v) for v in numbers):
                why = f"fitness, rmse, score not finite: {numbers}"
            elif numbers[1] < 0:
                why = f"negative rmse {numbers[1]!r}"
            if why is not None or pose is None:
                self._emit(out, self._event(AnchoringEventKind.DROPPED, category, detail=str(why)))
                continue
            q = pose_quality(numbers[0], numbers[1], numbers[2], self.params.rmse_scale)
            valid.append((category, base @ pose, q))
        return valid

    def _match(
        self, valid: list[tuple[str, Array, float]], out: list[AnchoringEvent]
    ) -> dict[int, tuple[_Track, float]]:
        """Assign detections to tracks; returns ``id(track) -> (track, quality)`` of the
        tracks detected this cycle (new tracks included)."""
        p = self.params
        pairs = []
        for i, (category, pose, _) in enumerate(valid):
            for track in self._tracks:
                if track.category == category:
                    d = float(np.linalg.norm(pose[:3, 3] - track.xyz))
                    if d <= p.match_distance:
                        pairs.append((d, i, track))
        pairs.sort(key=lambda x: (x[0], x[1]))
        detected: dict[int, tuple[_Track, float]] = {}
        used: set[int] = set()
        for d, i, track in pairs:
            if i in used or id(track) in detected:
                continue
            used.add(i)
            _, pose, q = valid[i]
            self._detect(track, pose, q, out, detail=f"moved {d:.3f} m")
            detected[id(track)] = (track, q)
        leftovers = sorted(
            (i for i in range(len(valid)) if i not in used), key=lambda i: -valid[i][2]
        )
        for i in leftovers:
            category, pose, q = valid[i]
            near = [
                (float(np.linalg.norm(pose[:3, 3] - tr.xyz)), tr)
                for tr, _ in detected.values()
                if tr.category == category
            ]
            near = [(d, tr) for d, tr in near if d < p.min_distance]
            if near:
                d, tr = min(near, key=lambda x: x[0])
                self._emit(
                    out, self._event(AnchoringEventKind.MERGED, tr.label, detail=f"{d:.3f} m apart")
                )
                continue
            track = _Track(category, pose)
            track.detections.append((self._t or 0.0, q))
            track.last_seen = self._t or 0.0
            self._tracks.append(track)
            detected[id(track)] = (track, q)
        return detected

    def _detect(
        self, track: _Track, pose: Array, q: float, out: list[AnchoringEvent], detail: str
    ) -> None:
        t = self._t or 0.0
        track.detections.append((t, q))
        track.last_seen = t
        track.unseen = 0.0
        if self._held(track):
            return  # the hand says where it is
        track.pose = pose
        if track.name is not None:
            self.ws.move(track.name, pose, belief=q)
            self._emit(out, self._event(AnchoringEventKind.UPDATED, track.name, detail=detail))

    def _age(
        self,
        detected: dict[int, tuple[_Track, float]],
        occluded: Collection[str],
        in_view: InView | None,
        dt: float,
    ) -> None:
        for track in self._tracks:
            if track.name is None or id(track) in detected or self._held(track):
                continue
            if track.name in occluded or (in_view is not None and not in_view(track.xyz.copy())):
                continue
            track.unseen += dt

    def _arbitrate(
        self,
        detected: dict[int, tuple[_Track, float]],
        in_task: frozenset[str],
        out: list[AnchoringEvent],
    ) -> None:
        p, t = self.params, self._t or 0.0
        was_suppressed = {id(tr) for tr in self._tracks if tr.suppressed}
        for track, _ in detected.values():
            track.suppressed = False  # seen again: it may compete

        def recent(tr: _Track) -> bool:
            return tr.last_seen > t - p.arbitration_window

        def protected(tr: _Track) -> bool:
            return tr.name is not None and (tr.name in in_task or self._held(tr))

        live = [
            tr for tr in self._tracks if not tr.suppressed and (tr.name is not None or recent(tr))
        ]
        pairs = []
        for i, a in enumerate(live):
            for b in live[i + 1 :]:
                d = float(np.linalg.norm(a.xyz - b.xyz))
                if a.category != b.category and d < p.min_distance and (recent(a) or recent(b)):
                    pairs.append((d, a, b))
        order = {id(tr): k for k, tr in enumerate(self._tracks)}
        for d, a, b in sorted(pairs, key=lambda x: (x[0], order[id(x[1])], order[id(x[2])])):
            if a.suppressed or b.suppressed or (protected(a) and protected(b)):
                continue
            sa = arbitration_score(a.detections, t, p.detection_window)
            sb = arbitration_score(b.detections, t, p.detection_window)
            if protected(a) != protected(b):
                winner, loser = (a, b) if protected(a) else (b, a)
            elif sa != sb:
                winner, loser = (a, b) if sa > sb else (b, a)
            else:  # a tie: the incumbent (anchored, else older) stays
                a_first = (a.name is not None, -order[id(a)]) >= (b.name is not None, -order[id(b)])
                winner, loser = (a, b) if a_first else (b, a)
            loser.suppressed = True
            if id(loser) in was_suppressed:
                continue  # it lost before: nothing changed
            sw, sl = (sa, sb) if winner is a else (sb, sa)
            why = "in a task or held" if protected(winner) else f"score {sw:.3f} vs {sl:.3f}"
            self._emit(
                out,
                self._event(
                    AnchoringEventKind.ARBITRATED,
                    winner.label,
                    loser.label,
                    f"{why}, {d:.3f} m apart",
                ),
            )
            if loser.name is not None:
                name, loser.name = loser.name, None
                self.ws.remove(name)
                self._emit(
                    out, self._event(AnchoringEventKind.DELETED, name, detail="lost arbitration")
                )

    def _anchor_new(
        self, detected: dict[int, tuple[_Track, float]], out: list[AnchoringEvent]
    ) -> None:
        window = self._t - self.params.detection_window if self._t is not None else 0.0
        for track, q in detected.values():
            if track.name is not None or track.suppressed:
                continue
            if sum(1 for t, _ in track.detections if t > window) < self.params.confirm:
                continue  # not yet confirmed: a lone false positive creates nothing
            try:
                obj = self.ws.anchor(track.category, pose=track.pose, belief=min(max(q, 0.0), 1.0))
            except WorldStateError as e:
                self._tracks.remove(track)
                self._emit(
                    out, self._event(AnchoringEventKind.DROPPED, track.category, detail=str(e))
                )
                continue
            track.name = obj.name
            self._emit(out, self._event(AnchoringEventKind.CREATED, obj.name, detail=obj.cls))

    def _forget(self, in_task: frozenset[str], out: list[AnchoringEvent]) -> None:
        p, t = self.params, self._t or 0.0
        keep = []
        for track in self._tracks:
            while track.detections and track.detections[0][0] <= t - p.detection_window:
                track.detections.popleft()
            if track.name is None:
                if track.last_seen > t - p.forget_after:
                    keep.append(track)
                continue
            if (
                track.unseen >= p.forget_after
                and track.name not in in_task
                and not self._held(track)
            ):
                self.ws.remove(track.name)
                self._emit(
                    out,
                    self._event(
                        AnchoringEventKind.DELETED,
                        track.name,
                        detail=f"not perceived for {track.unseen:.1f} s",
                    ),
                )
                continue
            keep.append(track)
        self._tracks = keep
