"""``drink_from_mug``: the rim is at the mouth while the user sips, and the mug tips towards it.

At the 8 cm the sip was offered from (the edge of the success check's mouth region, its
``near.within``) the compliant sip let the held mug sag 1-1.6 cm below the command, and the rim
stayed 8.1-8.8 cm from the mouth for the whole sip on all ten kitchen seeds. What the criterion
counted came from the ``lower`` state swinging the rim past the mouth as it set the mug upright,
which it did only when the simulated user had tilted the mug *away* from the face (the unsigned
tilt goal followed whichever way the mug already leant): seeds 7 and 8, tilted towards the
mouth, failed with 0.4 s. The fast tests check the two causes without physics: where the sip
holds the rim, and which way the user tips the mug; the slow one the kitchen up to drinking on
seed 7.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sctkit.run.person import USER_MODELS, IntentModel
from sctkit.run.scenario import TaskSpec, run_tasks
from sctkit.runtime import se3
from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.task import TaskRun
from sctkit.runtime.world_state import WorldState
from sctkit.testing import start_scripted

SAG = 0.02
"""How far (m) the held mug may end up from the commanded pose in the compliant sip: measured
1.0-1.6 cm below it at the sip's 300 N/m."""


def _lean(run: TaskRun, x: np.ndarray) -> float:
    """The angle (rad) the mug's top leans towards the mouth (negative: away from the face)."""
    z = run.ctx.object_pose("object", x)[:3, 2]
    rim = run.ctx.resolve({"object": "object", "frame": "opening"}, x)[:3, 3]
    d = run.ctx.resolve({"robot": "mouth"}, x)[:2, 3] - rim[:2]
    d /= np.linalg.norm(d)
    return math.atan2(float(z[:2] @ d), float(z[2]))


def _at_sip(lib: RuntimeLibrary, lean_deg: float) -> TaskRun:
    """A drink_from_mug run in ``sip``: the mug upright but for ``lean_deg`` towards the mouth,
    turned to mouth_facing, its rim 1 cm inside where the sip is offered, on the mouth's axis."""
    run = start_scripted(lib, "drink_from_mug", "red_mug", WorldState.from_world(lib, "kitchen"))
    sip = float(run.fsm["states"]["sip"]["active_constraints"][0]["radius"])
    mouth = lib.robot_frames["mouth_facing"]
    opening = se3.from_json(lib.objects["red_mug"]["frames"]["opening"])
    obj = mouth.copy()
    obj[:3, 3] = mouth[:3, 3] - (sip - 0.01) * mouth[:3, 0]  # mouth_facing x points into the face
    obj[:3, 3] -= obj[:3, :3] @ opening[:3, 3]
    toward = mouth[:3, 0]  # horizontal, from the rim to the mouth
    tip = se3.axis_angle(np.cross([0.0, 0.0, 1.0], toward), math.radians(lean_deg))
    rim = obj @ opening
    obj[:3, :3] = tip[:3, :3] @ obj[:3, :3]
    obj[:3, 3] = rim[:3, 3] - obj[:3, :3] @ opening[:3, 3]  # tipped about the rim
    run.start(obj @ se3.inverse(run.ctx.held["object"]))
    run.step(np.zeros(run.interpreter.n_inputs))  # bring: within reach of the mouth -> sip
    assert run.interpreter.state == "sip"
    return run


@pytest.mark.parametrize(
    ("template", "obj"), [("drink_from_mug", "red_mug"), ("drink_from_bottle", "lab_bottle")]
)
def test_the_sip_holds_the_rim_inside_the_mouth_region_with_room_for_the_sag(
    template: str, obj: str
) -> None:
    """Tilting is offered, and the sip keeps the drinking edge (the mug's rim, the bottle's
    tip), where the compliant arm's sag cannot carry it out of the mouth region the criterion
    judges. The bottle's sip was at 8 cm until the grasp weld stopped creeping
    (``GRASP_SOLREF``): the bottle then sagged out of it on every seed."""
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    fsm = lib.fsm(template, world.object(obj).object)
    (to_sip,) = fsm["states"]["bring"]["transitions"]
    offered = float(to_sip["when"]["distance"]["below"])
    (sphere,) = fsm["states"]["sip"]["active_constraints"]
    assert sphere["type"] == "sphere" and sphere["inside"]
    (near,) = (c["near"] for c in fsm["success"] if "near" in c)
    assert max(offered, float(sphere["radius"])) + SAG <= near["within"]


@pytest.mark.parametrize("lean_deg", [-1.0, -0.3, 0.3, 1.0])
def test_the_user_tips_the_mug_towards_the_mouth(lean_deg: float) -> None:
    """Whichever way the upright mug leans a little when the sip begins, the simulated user
    tips its top towards the mouth."""
    lib = RuntimeLibrary.bundled()
    run = _at_sip(lib, lean_deg)
    it = run.interpreter
    assert _lean(run, it.x) == pytest.approx(math.radians(lean_deg), abs=1e-6)
    intent = IntentModel(it)
    for _ in range(30):  # 1 s of the ideal user's intent
        it.step(intent.intent(it.time).u)
    assert it.state == "sip"
    assert _lean(run, it.x) > math.radians(lean_deg) + math.radians(5)


@pytest.mark.slow
def test_the_kitchen_drinks_on_seed_7(monkeypatch: pytest.MonkeyPatch) -> None:
    """The kitchen up to drinking on seed 7 (0.4 s at the mouth before): the rim at the mouth,
    as the criterion measures it, for most of the sip itself."""
    from sctkit.run.success import Near

    steps: list[tuple[str, float]] = []  # (state, time at the mouth) of every SCT step
    update = Near.update

    def recording(self: Near, dt: float, state: str) -> None:
        before = self.near_for
        update(self, dt, state)
        steps.append((state, self.near_for - before))

    monkeypatch.setattr(Near, "update", recording)
    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    specs = [
        TaskSpec("pick", "lab_bottle"),
        TaskSpec("pour", "lab_bottle", {"target": "red_mug"}),
        TaskSpec("place", "lab_bottle", {"surface": "table"}),
        TaskSpec("pick", "red_mug"),
        TaskSpec("drink_from_mug", "red_mug"),
    ]
    _, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=7)
    assert [r.success for r in results] == [True] * 5, [r.reason for r in results]
    sip = [counted > 0 for state, counted in steps if state == "sip"]
    assert sip and sum(sip) / len(sip) > 0.9, f"at the mouth {sum(sip)} of {len(sip)} sip steps"


@pytest.mark.slow
def test_the_bottle_keeps_its_grasp_from_drinking_to_setting_it_down() -> None:
    """pick, drink_from_bottle, release on seed 0. The grasp weld at MuJoCo's default
    stiffness let the fingers' friction ratchet the bottle round in the hand while it was
    drunk from and carried home (12 degrees); set down leaning, it fell over as the hand
    opened, on 9 of 10 seeds. Now the bottle turns less than 2 degrees in the hand from the
    pick's lift to the release, and stands on the table."""
    from sctkit.run.simulation import Simulation, Status

    lib = RuntimeLibrary.bundled()
    world = WorldState.from_world(lib, "kitchen")
    sim = Simulation(lib, world)
    grasp: list[np.ndarray] = []  # the bottle's rotation in the EE frame while it is held

    def watch(s: Simulation, status: Status) -> None:
        if s.held == "lab_bottle":
            rel = se3.inverse(s.ee_pose()) @ s.scene.object_pose(s.data, "lab_bottle")
            grasp.append(rel[:3, :3])

    sim.observers.append(watch)
    specs = [
        TaskSpec("pick", "lab_bottle"),
        TaskSpec("drink_from_bottle", "lab_bottle"),
        TaskSpec("release", "lab_bottle", {"surface": "table"}),
    ]
    _, results = run_tasks(lib, world, specs, model=USER_MODELS["default"], seed=0, sim=sim)
    assert [r.success for r in results] == [True] * 3, [r.reason for r in results]
    turned = max(se3.rotation_angle(grasp[0].T @ r) for r in grasp)
    assert len(grasp) > 300 and math.degrees(turned) < 2.0, math.degrees(turned)
