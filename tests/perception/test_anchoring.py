"""Anchoring (§2.4.4): one test per rule, observations made from ground-truth poses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sctkit.control.platform import DiffDrive, Odometry
from sctkit.perception.anchoring import (
    Anchoring,
    AnchoringEventKind,
    Observation,
    arbitration_score,
    pose_quality,
)
from sctkit.perception.odometry import WheelOdometry
from sctkit.perception.parameters import AnchoringParameters, OdometryParameters
from sctkit.runtime import se3
from sctkit.runtime.world_state import WorldState

K = AnchoringEventKind
DT = 0.1
"""The anchoring cycle (s)."""
BASE = np.eye(4)


def _seen(
    cls: str, T_world_obj: np.ndarray, T_world_base: np.ndarray = BASE, fitness: float = 0.9
) -> Observation:
    """A detection of ``cls`` at a true world pose, seen from a truly placed chair."""
    return Observation(cls, se3.inverse(T_world_base) @ T_world_obj, fitness, 0.002, 0.9)


def _at(T: np.ndarray, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> np.ndarray:
    out = np.array(T)
    out[:3, 3] += (dx, dy, dz)
    return out


def _names(ws: WorldState, cls: str) -> list[str]:
    return [o.name for o in ws.objects_of(cls)]


def _kinds(anch: Anchoring, kind: AnchoringEventKind) -> list[tuple[str, str]]:
    return [(e.name, e.other) for e in anch.events if e.kind == kind]


def test_the_same_mug_keeps_its_name_after_driving_2m_and_turning_90deg(ws: WorldState) -> None:
    drive = DiffDrive(radius=0.17, track=0.58)
    mug = np.array(ws.object("red_mug").pose)
    truth = Odometry(drive)
    odo = WheelOdometry(drive, np.eye(4), OdometryParameters(seed=1))
    anch = Anchoring(ws)
    phi = np.zeros(2)
    # 2 m straight in 10 s, then 90 deg on the spot in 5 s; 10 Hz cycles
    legs = [(np.full(2, 2.0 / drive.radius / 100), 100)]
    turn = (math.pi / 2) * drive.track / (2 * drive.radius) / 50
    legs.append((np.array([-turn, turn]), 50))
    t = 0.0
    for step, n in legs:
        for _ in range(n):
            truth.update(*(step / DT), DT)
            phi += step
            odo.update(*phi)
            t += DT
            T_true = se3.make([truth.x, truth.y, 0.0]) @ np.block(
                [[se3.rpy_matrix(0, 0, truth.theta), np.zeros((3, 1))], [np.zeros((1, 3)), 1]]
            )
            anch.update(t, odo.pose, [_seen("red_mug", mug, T_true)])
    assert truth.theta == pytest.approx(math.pi / 2)
    assert _names(ws, "_mug") == ["red_mug"]
    assert anch.counts[K.CREATED] == 0 and anch.counts[K.UPDATED] == 150
    drift = np.linalg.norm(ws.object("red_mug").pose[:3, 3] - mug[:3, 3])
    assert 1e-4 < drift < anch.params.match_distance  # odometry drifted; the mug was kept
    np.testing.assert_array_equal(ws.T_world_base, odo.pose)


def test_two_mugs_3cm_apart_are_one_anchor(ws: WorldState) -> None:
    anch = Anchoring(ws)
    mug = ws.object("red_mug").pose
    for k in range(5):
        anch.update(k * DT, BASE, [_seen("red_mug", mug), _seen("red_mug", _at(mug, dy=0.03))])
    assert _names(ws, "_mug") == ["red_mug"]
    assert anch.counts[K.MERGED] == 5 and anch.counts[K.CREATED] == 0


def test_two_mugs_10cm_apart_are_two_instances_with_unique_names(ws: WorldState) -> None:
    anch = Anchoring(ws)
    mug = ws.object("red_mug").pose
    other = _at(mug, dy=0.10)
    for k in range(5):  # the second one seen first and better: names must not swap
        obs = [_seen("red_mug", other, fitness=0.95), _seen("red_mug", mug, fitness=0.8)]
        anch.update(k * DT, BASE, obs)
    assert _names(ws, "_mug") == ["red_mug", "red_mug_2"]
    np.testing.assert_allclose(ws.object("red_mug").pose, mug)
    np.testing.assert_allclose(ws.object("red_mug_2").pose, other)
    assert _kinds(anch, K.CREATED) == [("red_mug_2", "")]


def test_a_new_object_is_a_new_instance_of_its_class(ws: WorldState) -> None:
    anch = Anchoring(ws)
    events = anch.update(0.0, BASE, [_seen("red_mug", se3.make([2.0, 1.0, 0.8]))])
    assert [(e.kind, e.name) for e in events] == [(K.CREATED, "red_mug_2")]
    new = ws.object("red_mug_2")
    assert (new.object, new.cls) == ("red_mug", "_mug")
    assert ws.holds("filled", "red_mug_2") == ws.holds("filled", "red_mug")  # its object's state


def test_a_mug_hidden_by_the_arm_for_3s_keeps_its_name_and_pose(ws: WorldState) -> None:
    params = AnchoringParameters(forget_after=2.0)  # shorter than the 3 s it is hidden
    anch, control = Anchoring(ws, params), Anchoring(ws.copy(), params)
    mug = _at(ws.object("red_mug").pose, dx=0.02)
    for a in (anch, control):
        a.update(0.0, BASE, [_seen("red_mug", mug)])
    t = 0.0
    while t < 3.0:
        t += DT
        anch.update(t, BASE, [], occluded={"red_mug"})
        control.update(t, BASE, [])
    assert "red_mug" in ws.objects
    np.testing.assert_allclose(ws.object("red_mug").pose, mug)
    assert "red_mug" not in control.ws.objects  # not occluded, not seen: forgotten
    anch.update(t + DT, BASE, [_seen("red_mug", mug)])
    assert _names(ws, "_mug") == ["red_mug"]


def _unseen_for(anch: Anchoring, seconds: float, **kwargs: object) -> None:
    t = anch._t or 0.0
    for _ in range(round(seconds / DT)):
        t += DT
        anch.update(t, BASE, [], **kwargs)  # type: ignore[arg-type]


def test_a_bottle_unseen_for_6s_is_deleted(ws: WorldState) -> None:
    anch = Anchoring(ws)
    anch.update(0.0, BASE, [_seen("lab_bottle", ws.object("lab_bottle").pose)])
    _unseen_for(anch, 4.9)
    assert "lab_bottle" in ws.objects
    _unseen_for(anch, 1.1)
    assert "lab_bottle" not in ws.objects
    assert not any("lab_bottle" in f for f in ws.facts)  # filled, on: gone with it
    assert ("lab_bottle", "") in _kinds(anch, K.DELETED)


def test_a_bottle_unseen_for_6s_is_kept_while_a_task_uses_it(ws: WorldState) -> None:
    anch = Anchoring(ws)
    anch.update(0.0, BASE, [_seen("lab_bottle", ws.object("lab_bottle").pose)])
    _unseen_for(anch, 6.0, in_task={"lab_bottle", "edan_hand"})
    assert "lab_bottle" in ws.objects
    _unseen_for(anch, 0.1)  # the task is over: it was not perceived for over 5 s
    assert "lab_bottle" not in ws.objects


def test_mapped_furniture_is_left_alone_and_only_detectable_objects_are_forgotten(
    ws: WorldState,
) -> None:
    """The table and the fridge are no category the detector reports: never seen, they stay
    where the world file maps them; the mug, which it reports, is forgotten unseen."""
    anch = Anchoring(ws, categories={"red_mug", "lab_bottle"})
    table = ws.object("table").pose.copy()
    _unseen_for(anch, 6.0)
    assert "table" in ws.objects and "fridge" in ws.objects
    assert np.array_equal(ws.object("table").pose, table)
    assert "red_mug" not in ws.objects


def test_an_object_out_of_view_does_not_age(ws: WorldState) -> None:
    anch = Anchoring(ws)
    bottle = ws.object("lab_bottle").pose

    def in_view(xyz: np.ndarray) -> bool:
        return bool(np.linalg.norm(xyz - bottle[:3, 3]) > 0.01)  # all but the bottle

    _unseen_for(anch, 10.0, in_view=in_view)
    assert "lab_bottle" in ws.objects
    assert "red_mug" not in ws.objects  # in view and never seen


def test_a_redetection_keeps_the_symbolic_state(ws: WorldState) -> None:
    assert ws.holds("filled", "lab_bottle")
    anch = Anchoring(ws)
    moved = _at(ws.object("lab_bottle").pose, dx=0.05)
    events = anch.update(0.0, BASE, [_seen("lab_bottle", moved)])
    assert [(e.kind, e.name) for e in events] == [(K.UPDATED, "lab_bottle")]
    np.testing.assert_allclose(ws.object("lab_bottle").pose, moved)
    assert ws.holds("filled", "lab_bottle") and ws.holds("on", "lab_bottle", "table")
    assert ws.object("lab_bottle").belief == pytest.approx(pose_quality(0.9, 0.002, 0.9, 0.01))


def test_arbitration_picks_the_better_pose_quality() -> None:
    assert pose_quality(0.9, 0.002, 0.9, 0.01) > pose_quality(0.5, 0.002, 0.9, 0.01)
    assert pose_quality(0.9, 0.02, 0.9, 0.01) < pose_quality(0.9, 0.002, 0.9, 0.01)


@pytest.mark.parametrize(
    ("mug_fit", "bottle_fit", "kept"), [(0.5, 0.9, "lab_bottle_2"), (0.9, 0.5, "red_mug_2")]
)
def test_two_categories_at_one_pose_keep_the_better_pose(
    ws: WorldState, mug_fit: float, bottle_fit: float, kept: str
) -> None:
    anch = Anchoring(ws)
    there = se3.make([2.0, 1.0, 0.8])
    obs = [
        _seen("red_mug", there, fitness=mug_fit),
        _seen("lab_bottle", _at(there, dx=0.02), fitness=bottle_fit),
    ]
    anch.update(0.0, BASE, obs)
    new = {"red_mug_2", "lab_bottle_2"} & set(ws.objects)
    assert new == {kept}
    assert anch.counts[K.ARBITRATED] == 1


def test_arbitration_counts_the_detections_of_the_last_5s(ws: WorldState) -> None:
    anch = Anchoring(ws)
    mug = ws.object("red_mug").pose
    t = 0.0
    for _ in range(10):  # the mug, seen well for 1 s
        anch.update(t, BASE, [_seen("red_mug", mug)])
        t += DT
    for _ in range(5):  # then the detector calls it a bottle: fewer detections so far
        anch.update(t, BASE, [_seen("lab_bottle", _at(mug, dx=0.02))])
        t += DT
    assert "red_mug" in ws.objects and "lab_bottle_2" not in ws.objects
    assert _kinds(anch, K.ARBITRATED) == [("red_mug", "lab_bottle")]
    for _ in range(20):  # more bottles than mugs in the last 5 s: the bottle wins
        anch.update(t, BASE, [_seen("lab_bottle", _at(mug, dx=0.02))])
        t += DT
    assert "red_mug" not in ws.objects and "lab_bottle_2" in ws.objects
    assert _kinds(anch, K.ARBITRATED)[-1] == ("lab_bottle", "red_mug")
    q = pose_quality(0.9, 0.002, 0.9, anch.params.rmse_scale)
    assert anch.score("lab_bottle_2") == pytest.approx(25 * q)  # every bottle detection so far


def test_the_arbitration_score_sums_the_qualities_of_the_window() -> None:
    detections = [(0.0, 0.5), (1.0, 0.25), (4.0, 1.0), (6.0, 0.5)]
    assert arbitration_score(detections, 6.0, 5.0) == pytest.approx(1.5)  # 0.0, 1.0 too old
    assert arbitration_score(detections, 4.0, 5.0) == pytest.approx(1.75)  # 6.0 not yet


def test_an_anchor_a_task_uses_wins_arbitration(ws: WorldState) -> None:
    anch = Anchoring(ws)
    mug = ws.object("red_mug").pose
    for k in range(40):
        anch.update(k * DT, BASE, [_seen("lab_bottle", _at(mug, dx=0.02))], in_task={"red_mug"})
    assert "red_mug" in ws.objects and "lab_bottle_2" not in ws.objects


def test_a_held_object_follows_the_hand_and_is_not_deleted(ws: WorldState) -> None:
    anch = Anchoring(ws)
    T_ee_obj = se3.make([0.0, 0.0, 0.05])
    ws.attach("red_mug", "edan_hand", T_ee_obj)
    t = 0.0
    for k in range(100):  # 10 s, never detected, the hand moving
        t = k * DT
        x_ee = se3.make([0.6 + 0.002 * k, -0.3, 0.9])
        anch.update(t, BASE, [], T_base_ee=x_ee)
    assert "red_mug" in ws.objects
    np.testing.assert_allclose(ws.object("red_mug").pose, x_ee @ T_ee_obj)
    # seen in the hand: the same mug, not a new one
    anch.update(t + DT, BASE, [_seen("red_mug", _at(x_ee @ T_ee_obj, dz=0.01))], T_base_ee=x_ee)
    assert _names(ws, "_mug") == ["red_mug"]
    np.testing.assert_allclose(ws.object("red_mug").pose, x_ee @ T_ee_obj)


def test_bad_detections_are_dropped_and_reported(ws: WorldState) -> None:
    anch = Anchoring(ws)
    nan_pose = np.full((4, 4), np.nan)
    skew = se3.make([1, 0, 0]) * 2.0
    bad = [
        Observation("red_mug", nan_pose, 0.9, 0.002, 0.9),
        Observation("red_mug", skew, 0.9, 0.002, 0.9),
        Observation("red_mug", se3.make([2, 1, 0.8]), math.nan, 0.002, 0.9),
        Observation("no_such_thing", se3.make([2, 1, 0.8]), 0.9, 0.002, 0.9),
    ]
    before = dict(ws.objects)
    events = anch.update(0.0, BASE, bad)
    assert [e.kind for e in events] == [K.DROPPED] * 4
    assert anch.counts[K.DROPPED] == 4
    assert dict(ws.objects) == before


def test_an_empty_cycle_is_fine_and_a_bad_base_pose_is_dropped(ws: WorldState) -> None:
    anch = Anchoring(ws)
    assert anch.update(0.0, BASE, []) == ()
    events = anch.update(0.1, np.full((4, 4), np.nan), [])
    assert [(e.kind, e.name) for e in events] == [(K.DROPPED, "base")]
    np.testing.assert_array_equal(ws.T_world_base, BASE)


def test_events_are_counted_per_kind(ws: WorldState) -> None:
    anch = Anchoring(ws)
    mug = ws.object("red_mug").pose
    anch.update(0.0, BASE, [_seen("red_mug", mug), _seen("red_mug", se3.make([2.0, 1.0, 0.8]))])
    assert anch.counts == {K.UPDATED: 1, K.CREATED: 1}
    assert [e.kind for e in anch.events] == [K.UPDATED, K.CREATED]
