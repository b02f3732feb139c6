"""The drawer's bar and the open hand: ``close_drawer``'s approach passes the bar untouched, and
``open_drawer``'s hand, once open, leaves it without hooking it.

The fingers of the open hand reach 7.1 cm to either side of the palm's centre line, in the
EE's x-y plane, and the handle bar ends 6.6 cm from its centre along its own axis. Facing the
bar as for the grasp (EE y along the bar), the thumb's tip meets one end of it and the fingers'
the other: pushing, a tip slipped past an end, behind the bar, and the retreat pulled the drawer
open again (closed to 1.3-6 cm on four of ten drawer-only seeds). Here the EE is put on the
approach cone's axis with the orientation the approach state's constraints give it, from the
reach's 10 cm out until the fingertips meet the front, and no finger may touch the bar or its
standoffs on the way (geometry only: no controller, no user). The slow test opens and closes
the drawer from the kitchen start on two seeds that failed: 4 (the thumb hooked the bar, the
retreat pulled the drawer out to 6.0 cm) and 1 (the push stalled 1.9 cm short at the arm's
full stretch, before the chair followed the hand).

``open_drawer``: once the hand has opened at the grasp, its thumb lies in the bar's plane behind
the bar's end and the fingers above and below it. Backing straight away, the thumb hooked the bar
and dragged the drawer out to 28 cm (close_drawer then timed out on three of ten seeds). So the
grasp (the class's ``grasp_bar`` frame) lies 3 cm to the thumb's side of the bar's centre, and the
template's ``aside`` state slides the open hand further along the bar before it backs away. The
geometry test backs the open hand away from the bar at the grasp's orientation: from the bar's
centre (the hook), from the grasp, and from as far aside as ``aside`` takes it; the slow test
checks that the opened drawer stands where the pull let go of it (within 2 cm), not dragged on.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sctkit.dsl.library import bundled_root
from sctkit.run.person import USER_MODELS
from sctkit.run.scenario import TaskSpec, load_scenario, run_tasks
from sctkit.run.simulation import Simulation
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.sim.plant import FINGER_BODIES

BINDINGS = {"object": "kitchen_drawer", "hand": "edan_hand"}
BAR_PARTS = ("handle", "handle_post_0", "handle_post_1")


def _capsule(m: mujoco.MjModel, d: mujoco.MjData, g: int, t_from_world: np.ndarray) -> tuple:
    """A capsule geom's axis ends and radius, in the frame ``t_from_world`` maps into."""
    half = float(m.geom_size[g][1])
    axis = d.geom_xmat[g].reshape(3, 3)[:, 2]
    ends = [d.geom_xpos[g] - half * axis, d.geom_xpos[g] + half * axis]
    return [(t_from_world @ np.append(p, 1.0))[:3] for p in ends], float(m.geom_size[g][0])


def _segment_distance(a: tuple, b: tuple, n: int = 60) -> float:
    """The distance between two segments (sampled along ``a``, exact to ``b``)."""
    (a0, a1), (b0, b1) = a, b
    ab = b1 - b0
    best = np.inf
    for s in np.linspace(0.0, 1.0, n):
        p = a0 + s * (a1 - a0)
        t = min(1.0, max(0.0, float((p - b0) @ ab) / float(ab @ ab)))
        best = min(best, float(np.linalg.norm(p - (b0 + t * ab))))
    return best


def _open_fingers(sim: Simulation) -> list[tuple]:
    """The open fingers' capsules in the EE frame (rigid while the hand stays open)."""
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    t_ee_world = se3.inverse(sim.ee_pose())
    return [
        _capsule(m, d, g, t_ee_world)
        for g in range(m.ngeom)
        if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g])) in FINGER_BODIES
    ]


def _geom(sim: Simulation, name: str) -> int:
    return int(mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_GEOM, f"kitchen_drawer/{name}"))


def _bar(sim: Simulation) -> list[tuple]:
    """The bar and its standoffs (:data:`BAR_PARTS`) as capsules in the world."""
    return [_capsule(sim.model, sim.data, _geom(sim, n), np.eye(4)) for n in BAR_PARTS]


@pytest.fixture(scope="module")
def setup() -> tuple:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)  # the home keyframe: the hand open, the drawer closed
    run = TaskRun(lib, world, "close_drawer", BINDINGS)
    return sim, run, world


def test_the_open_hand_approaching_the_handle_does_not_touch_the_bar(setup: tuple) -> None:
    sim, run, world = setup
    m, d = sim.model, sim.data
    fingers = _open_fingers(sim)
    assert len(fingers) == 3
    bar = _bar(sim)

    it = run.interpreter
    assert it.state == "approach"
    t_world_base = world.T_world_base
    handle = t_world_base @ run.ctx.resolve(run.fsm["target"], it.x)  # object.handle
    into = handle[:3, 0]  # EE x at the handle: into the drawer
    # the front face of the (closed) drawer, along the approach axis from the handle frame
    leaf = _geom(sim, "leaf")
    corners = [
        d.geom_xpos[leaf] + d.geom_xmat[leaf].reshape(3, 3) @ (m.geom_size[leaf] * np.array(s))
        for s in np.ndindex(2, 2, 2)
        for s in [np.array(s) * 2 - 1]
    ]
    face = min(float((c - handle[:3, 3]) @ into) for c in corners)
    assert 0.03 < face < 0.10

    checked = 0
    for back in np.arange(0.10, 0.0, -0.002):
        # where the reach leaves the hand (turned to the handle), projected as the state does
        x = handle.copy()
        x[:3, 3] -= back * into
        x_base = se3.inverse(t_world_base) @ x
        for c in it.states["approach"].constraints:
            x_base = c.apply(x_base, it.ctx)
        ee = t_world_base @ x_base
        tips = [(ee @ np.append(p, 1.0))[:3] for f in fingers for p in f[0]]
        if max(float((p - handle[:3, 3]) @ into) for p in tips) + fingers[0][1] > face:
            break  # the fingertips at the front: the hand pushes the drawer from here on
        checked += 1
        for ends, r in fingers:
            world_ends = tuple((ee @ np.append(p, 1.0))[:3] for p in ends)
            for part, (bar_ends, r_bar) in zip(BAR_PARTS, bar, strict=True):
                gap = _segment_distance(world_ends, tuple(bar_ends)) - r - r_bar
                assert gap > 0.01, (
                    f"{back * 100:.1f} cm out: an open finger {gap * 100:.1f} cm from the {part}"
                )
    assert checked > 10


def _closest_to_bar(sim: Simulation, handle: np.ndarray, side: float, start: float = 0.0) -> float:
    """The least gap (m) between an open finger and the bar or its standoffs as the open hand,
    turned as for the grasp (EE = the handle frame), backs away from the bar along EE -x, from
    ``start`` in front of it (0: the palm's face at the bar) to 15 cm out, ``side`` along EE y
    from the bar's centre."""
    fingers, bar = _open_fingers(sim), _bar(sim)
    least = np.inf
    for back in np.arange(start, 0.15, 0.005):
        ee = handle.copy()
        ee[:3, 3] += -back * handle[:3, 0] + side * handle[:3, 1]
        for ends, r in fingers:
            world_ends = tuple((ee @ np.append(p, 1.0))[:3] for p in ends)
            for bar_ends, r_bar in bar:
                least = min(least, _segment_distance(world_ends, tuple(bar_ends)) - r - r_bar)
    return least


def test_the_open_hand_slid_aside_leaves_the_bar_without_hooking_it(setup: tuple) -> None:
    sim, _, world = setup
    run = TaskRun(sim.lib, world, "open_drawer", BINDINGS)
    aside = run.fsm["states"]["aside"]
    (when,) = [t["when"] for t in aside["transitions"] if "any" in t["when"]]
    (along,) = [e["distance"] for e in when["any"] if e["distance"].get("axis")]
    assert along["axis"] == "y" and run.fsm["states"]["release_handle"]["robot"]["hand"]
    x = run.interpreter.x
    handle = world.T_world_base @ run.ctx.resolve({"object": "object", "frame": "handle"}, x)
    grasp = world.T_world_base @ run.ctx.resolve(run.fsm["target"], x)  # object.grasp_bar
    beside = se3.inverse(handle) @ grasp
    assert abs(beside[1, 3]) > 0.02 and np.allclose(beside[:3, :3], np.eye(3))
    # straight back from a grasp at the bar's centre, the thumb runs into the bar's end: the
    # hook; from the grasp beside it, the thumb passes outside the end and its standoff, from
    # where the open fingertips meet the drawer's front (6 cm behind the bar: 2.5 cm out) on
    assert _closest_to_bar(sim, handle, 0.0, start=0.025) < -0.01
    assert _closest_to_bar(sim, handle, float(beside[1, 3]), start=0.03) > 0.0
    # from where the aside state ends, every finger passes the bar with room
    assert _closest_to_bar(sim, handle, along["above"]) > 0.005


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 4])
def test_the_drawer_opened_and_closed_stays_shut(seed: int) -> None:
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    specs = [TaskSpec("open_drawer", "kitchen_drawer"), TaskSpec("close_drawer", "kitchen_drawer")]
    sim, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=seed)
    assert [r.success for r in results] == [True, True], [r.reason for r in results]
    # the hand left the bar without dragging the drawer on: at the end of open_drawer (its
    # criterion reads the joint then) the drawer stands about where the pull let go of it
    # (the opening fingers may lever it back a little)
    (pull_out,) = lib.fsms["open_drawer", "kitchen_drawer"]["states"]["pull"]["transitions"]
    let_go = pull_out["when"]["joint"]["above"]
    opened = float(results[0].reason.removeprefix("open ").removesuffix(" cm")) / 100
    assert 0.15 <= opened <= let_go + 0.02
    assert results[1].reason.startswith("closed to ")
    assert abs(sim.scene.joint_position(sim.data, "kitchen_drawer")) < 0.01
    assert not world.holds("open", "kitchen_drawer")
    # if close_drawer's chair has to stand further back, the person backs up to it (turning a
    # full circle to it in front of the open drawer knocked the drawer in); task inference,
    # which sees the pulled-out handle, starts the task (no pick from the tablet)
    yaws = np.unwrap([s.base[2] for s in sim.samples if s.task == 1 and s.state == "drive"])
    assert not yaws.size or float(np.ptp(yaws)) < np.pi / 2
    assert not [e for e in sim.events if e[1] == 1 and e[2] == "selected"], sim.events


@pytest.mark.slow
def test_close_drawer_reaches_a_handle_at_the_arms_full_stretch() -> None:
    """Kitchen seed 19 (on the machine of 2026-12-21), through close_drawer: the drive left the
    chair 1.2 m from the open drawer's handle. The fingertips touched the front below the
    force event's 5 N, the drawer slid in ahead of the hand from 18 to 8 cm, and the arm, at
    full stretch (elbow 1 degree from straight), never reached it again: timed out. The
    approach now lets the chair follow the hand beyond r_x, as the push does."""
    lib = RuntimeLibrary.bundled()
    _, world_name, specs = load_scenario(bundled_root() / "scenarios" / "kitchen.yaml")
    (last,) = [k for k, s in enumerate(specs) if s.template == "close_drawer"]
    world = WorldState.from_world(lib, world_name)
    sim, results = run_tasks(lib, world, specs[: last + 1], model=USER_MODELS["default"], seed=19)
    assert all(r.success for r in results), [(r.task, r.reason) for r in results]
    assert abs(sim.scene.joint_position(sim.data, "kitchen_drawer")) < 0.01
