"""The simulated person turning the hand at the end of a reach (``Simulation._direct``).

Their least input (``min_speed``) runs on for their reaction delay after they change it, so
the commanded orientation cannot settle closer to the target than ~0.045 rad: with a 0.02 rad
"turned" threshold it circled the target 0.03-0.04 rad off (its input lagging the way to the
target by about a quarter turn), and on kitchen seed 16 close_drawer's reach never got to
select the task (51 s in rotation). The tests run the same person and the same velocity
integration as the reach, without physics.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sctkit.control.velocity_integration import VelocityIntegrator
from sctkit.run import episode as session
from sctkit.run.episode import TURNED, turn_intent
from sctkit.run.person import USER_MODELS, Intent, SimulatedUser
from sctkit.run.simulation import SELECT_AFTER
from sctkit.runtime import se3
from sctkit.runtime.interpreter import SCT_RATE_HZ


def _turned_for(seed: int, start: float, seconds: float = 20.0) -> float:
    """Seconds until the person has held the hand turned (not turning) for SELECT_AFTER;
    inf if never. They arrive at the aim in translation (1 s, slowing down), the hand
    ``start`` rad off the target about a random axis: the input still running on from the
    arrival is what set the real reach circling."""
    rng = np.random.default_rng(seed)
    axis, arrival = rng.normal(size=3), rng.normal(size=3)
    target = np.eye(4)
    x = np.eye(4)
    x[:3, :3] = se3.axis_angle(axis / np.linalg.norm(axis), start)
    model = USER_MODELS["default"]
    dt = 1.0 / SCT_RATE_HZ
    user = SimulatedUser(model, 3, dt, seed=seed)
    lead = 30
    for k in range(lead):
        user.command(Intent(arrival / np.linalg.norm(arrival) * max(0.3, 1 - k / lead)), k * dt)
    vi = VelocityIntegrator(x, k_trans=0.08)
    turning, since = True, None
    for k in range(round(seconds / dt)):
        turn, turning = turn_intent(target, x, turning, model.min_speed)
        mode = "rotation" if turning else "translation"
        u, _ = user.command(Intent(turn if turning else np.zeros(3)), (lead + k) * dt)
        x = vi.step(u, mode, None, dt).pose
        since = None if turning else (k * dt if since is None else since)
        if since is not None and k * dt - since >= SELECT_AFTER:
            return k * dt
    return math.inf


@pytest.mark.parametrize("start", [0.05, 0.1, 0.3])
def test_the_person_gets_the_hand_turned_and_holds_it(start: float) -> None:
    """Turned and held for SELECT_AFTER within 4 s, on every seed (measured: 2.0-3.1 s)."""
    took = [_turned_for(seed, start) for seed in range(10)]
    assert max(took) < 4.0, took


def test_one_threshold_circles_the_target(monkeypatch: pytest.MonkeyPatch) -> None:
    """The reason for the hysteresis: at the old single 0.02 rad threshold the same person
    circles the target for good on some seed (seed 2, from 0.05 and 0.1 rad)."""
    assert TURNED[0] > 0.045  # the run-on of the least input over the reaction delay
    monkeypatch.setattr(session, "TURNED", (0.02, 0.02))
    took = [_turned_for(seed, start) for seed in range(10) for start in (0.05, 0.1)]
    assert math.inf in took, took
