"""The named layout of the arrays that cross into the compiled loop (``sctkit/sim/layout.py``):
each layout's fields lie end to end, packing refuses what does not fit, and the platform's
parameters and state land in the fields named for them and come back unchanged."""

from __future__ import annotations

import itertools
from enum import IntEnum

import numpy as np
import pytest

from sctkit.runtime.library import RuntimeLibrary
from sctkit.runtime.world_state import WorldState
from sctkit.sim import layout
from sctkit.sim.layout import PParams, PState, pack, size, width

LAYOUTS: list[type[IntEnum]] = [
    layout.Ints,
    layout.Ctl,
    layout.Hand,
    layout.ParkFields,
    layout.PState,
    layout.PParams,
    layout.Guard,
]


@pytest.mark.parametrize("fields", LAYOUTS, ids=lambda f: f.__name__)
def test_fields_lie_end_to_end(fields: type[IntEnum]) -> None:
    ordered = sorted(fields, key=int)
    assert int(ordered[0]) == 0
    for a, b in itertools.pairwise(ordered):
        assert int(a) + width(a) == int(b), f"{a.name} ({width(a)} wide) does not end at {b.name}"


def test_every_wide_field_names_a_field() -> None:
    names = {f"{f.__name__}.{m.name}" for f in LAYOUTS for m in f}
    assert set(layout.WIDTHS) <= names


def test_pack_refuses_a_missing_an_unknown_or_a_mis_sized_field() -> None:
    out = np.zeros(size(layout.Hand))
    pack(layout.Hand, out, on=1.0, velocity=2.0, gain=3.0, effort=4.0)
    assert out.tolist() == [1.0, 2.0, 3.0, 4.0]
    with pytest.raises(ValueError, match="missing \\['effort'\\]"):
        pack(layout.Hand, out, on=1.0, velocity=2.0, gain=3.0)
    with pytest.raises(ValueError, match="unknown \\['torque'\\]"):
        pack(layout.Hand, out, on=1.0, velocity=2.0, gain=3.0, effort=4.0, torque=0.0)
    eta = np.zeros(size(PState))
    with pytest.raises(ValueError, match=r"PState\.ETA: 1 entries, not 2"):
        pack(PState, eta, eta=1.0, tau_b=[0, 0], integral=[0, 0], odo_x=0, odo_y=0, odo_theta=0,
             odo_v=0, odo_omega=0)  # fmt: skip


def test_the_platform_lands_in_its_named_fields_and_comes_back() -> None:
    pytest.importorskip("numba")
    from sctkit.run.simulation import Simulation
    from sctkit.sim.runner import _FastTicks

    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState.from_world(lib, "kitchen"))
    pc = sim.platform
    pc.set_boundaries(x_min=0.31, r_x=0.77, y_min=-0.12, y_max=0.34, elbow_margin=0.2)
    pc.command = np.array([0.11, -0.22])
    pc.eta, pc.tau_b = np.array([0.01, 0.02]), np.array([3.0, 4.0])
    pc.pi.integral = np.array([0.5, 0.6])
    fast = _FastTicks(sim.loop)
    fast.load_platform(pc)
    by_name = fast.platform_fields(pc)  # the one write in layout order, field by field
    assert fast.pparams.tolist() == by_name[0].tolist()
    assert fast.pstate.tolist() == by_name[1].tolist()
    p = fast.pparams
    assert p[PParams.COMMAND_ON] == 1.0
    assert (p[PParams.COMMAND], p[PParams.COMMAND + 1]) == (0.11, -0.22)
    assert p[PParams.X_MIN] == 0.31 and p[PParams.R_X] == 0.77
    assert (p[PParams.Y_MIN], p[PParams.Y_MAX]) == (-0.12, 0.34)
    assert p[PParams.ELBOW_MARGIN] == 0.2
    assert (p[PParams.ELBOW_LO], p[PParams.ELBOW_HI]) == tuple(fast.elbow_limits)
    assert p[PParams.WHEEL_RADIUS] == pc.drive.radius and p[PParams.TRACK] == pc.drive.track
    s = fast.pstate
    assert (s[PState.TAU_B], s[PState.TAU_B + 1]) == (3.0, 4.0)
    assert (s[PState.INTEGRAL], s[PState.INTEGRAL + 1]) == (0.5, 0.6)
    pc.eta, pc.tau_b, pc.pi.integral = np.zeros(2), np.zeros(2), np.zeros(2)
    fast.store_platform(pc)
    assert pc.eta.tolist() == [0.01, 0.02] and pc.tau_b.tolist() == [3.0, 4.0]
    assert pc.pi.integral.tolist() == [0.5, 0.6]
