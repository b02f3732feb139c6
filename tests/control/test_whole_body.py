"""Whole-body behaviour of the closed loop on robot/edan.xml at 1 kHz (issue 4's checks).

- A target beyond the arm's reach moves the wheelchair (h1/h2 → τ_b → admittance → wheel PI)
  until the EE reaches it; a target inside the boundaries leaves the base still.
- Direct control (§2.3.4) driving the EE into a virtual plane (§2.3.3): the boundary force
  ``f_V`` fed back into the velocity integration stops both the EE and the integrated desired
  pose at the plane.

Each test prints its measured figures (``pytest -s`` shows them).
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from sctkit.control.gains import load_controller_config
from sctkit.control.impedance import ImpedanceController
from sctkit.control.interpolator import FrameInterpolator
from sctkit.control.platform import PlatformController
from sctkit.control.velocity_integration import Mode, VelocityIntegrator
from sctkit.control.workspace import Plane, WorkspaceBoundaries
from sctkit.sim.model import load_robot_model
from sctkit.sim.runner import ControlLoop

Array = NDArray[np.float64]


def _home(m: Any) -> Any:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    return d


def _site_pose(d: Any, site: int) -> Array:
    pose = np.eye(4)
    pose[:3, :3] = d.site_xmat[site].reshape(3, 3)
    pose[:3, 3] = d.site_xpos[site]
    return pose


def _horizontal_reach(m: Any, height_in_w: float) -> float:
    """How far in front of W (x, level ``height_in_w``) the EE can get with the arm stretched.

    The arm stretched straight (all joints 0) gives the length from the shoulder (the a2 axis,
    body ``link2``) to the EE site; the shoulder is above W, so the reach at a height is the
    leg of the right triangle.
    """
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    shoulder = d.xpos[m.body("link2").id]
    w = d.xpos[m.body("arm_base").id]
    length = float(np.linalg.norm(d.site_xpos[m.site("ee").id] - shoulder))
    dz = height_in_w - float(shoulder[2] - w[2])
    return math.sqrt(length**2 - dz**2)


def _whole_body_loop(m: Any, d: Any, target: Array) -> ControlLoop:
    cfg = load_controller_config()
    ee = m.site("ee").id
    interp = FrameInterpolator(_site_pose(d, ee), t0=float(d.time), max_velocity=0.2)
    interp.set_target(target, float(d.time))
    return ControlLoop(
        m,
        d,
        ImpedanceController(m, config=cfg),
        platform=PlatformController.from_model(m, cfg.platform),
        interpolator=interp,
    )


def test_a_target_beyond_reach_drives_the_chair_until_the_ee_gets_there() -> None:
    m = load_robot_model()
    d = _home(m)
    ee, base = m.site("ee").id, m.body("base").id
    home = _site_pose(d, ee)
    start = d.xpos[base].copy()
    w0 = d.xpos[m.body("arm_base").id].copy()
    ee_in_w = home[:3, 3] - w0  # the chair starts at the identity: W is axis-aligned
    reach = _horizontal_reach(m, float(ee_in_w[2]))
    target = home.copy()
    target[0, 3] = w0[0] + reach + 0.8  # 0.8 m beyond what the arm alone can reach
    loop = _whole_body_loop(m, d, target)
    assert loop.platform is not None
    reached_at: float | None = None
    max_tau_b = 0.0
    for _ in range(20):  # at most 20 s simulated
        for _ in range(1000):
            loop.step()
            max_tau_b = max(max_tau_b, float(loop.platform.tau_b[0]))
        err = float(np.linalg.norm(d.site_xpos[ee] - target[:3, 3]))
        if reached_at is None and err < 0.03:
            reached_at = float(d.time)
        if reached_at is not None and d.time >= reached_at + 2.0:
            break  # settled: two more seconds at the target
    err = float(np.linalg.norm(d.site_xpos[ee] - target[:3, 3]))
    driven = float(np.linalg.norm(d.xpos[base][:2] - start[:2]))
    lateral = float(abs(d.xpos[base][1] - start[1]))
    when = "never" if reached_at is None else f"{reached_at:.0f}"
    print(
        f"\nbeyond reach: arm reach {reach:.3f} m in front of W,"
        f" target {target[0, 3] - w0[0]:.3f} m;"
        f" chair driven {driven:.3f} m (lateral {lateral * 1e3:.1f} mm),"
        f" EE error {err * 1e3:.2f} mm, within 3 cm by t = {when} s,"
        f" max τ_b {max_tau_b:.1f} N, final EE in W {loop.ee_in_w().round(4)}"
    )
    assert reached_at is not None, f"EE still {err:.3f} m off after {d.time:.1f} s"
    assert err < 0.03
    assert max_tau_b > 0.0  # it was h1 that moved the chair
    # The chair went (about) as far as the target lies beyond the arc r_x.
    assert driven > 0.8
    assert lateral < 0.02


def test_a_target_inside_the_boundaries_leaves_the_base_still() -> None:
    m = load_robot_model()
    d = _home(m)
    ee, base = m.site("ee").id, m.body("base").id
    target = _site_pose(d, ee)
    target[:3, 3] += [-0.10, 0.10, 0.05]
    start = d.xpos[base].copy()
    loop = _whole_body_loop(m, d, target)
    assert loop.platform is not None
    moved = 0.0
    for _ in range(3000):
        loop.step()
        assert not loop.platform.tau_b.any()
        moved = max(moved, float(np.linalg.norm(d.xpos[base] - start)))
    err = float(np.linalg.norm(d.site_xpos[ee] - target[:3, 3]))
    print(
        f"\ninside: base displacement max {moved * 1e3:.3f} mm over 3 s,"
        f" EE error {err * 1e3:.2f} mm"
    )
    assert moved < 5e-3
    assert err < 0.01


def test_direct_control_into_a_plane_stops_at_the_plane() -> None:
    m = load_robot_model()
    d = _home(m)
    cfg = load_controller_config()
    ee = m.site("ee").id
    home = _site_pose(d, ee)
    wall_x = float(home[0, 3]) + 0.05  # a wall 5 cm in front of the EE, forbidden beyond
    wall = Plane(name="wall", point=np.array([wall_x, 0.0, 0.0]), normal=np.array([-1.0, 0, 0]))
    workspace = WorkspaceBoundaries(cfg.workspace, [wall])
    loop = ControlLoop(m, d, ImpedanceController(m, config=cfg), workspace=workspace)
    vi = VelocityIntegrator(home, k_trans=0.1)  # the chair is at the identity: C = world
    u = np.array([1.0, 0.0, 0.0])  # full speed into the wall, 2 s: 0.2 m unopposed
    penetration = 0.0
    desired_beyond = 0.0
    late_desired: list[float] = []
    for k in range(2000):
        step = vi.step(u, Mode.TRANSLATION, workspace.total_force, loop.dt)
        loop.set_target(step.pose)
        loop.step()
        penetration = max(penetration, float(d.site_xpos[ee][0]) - wall_x)
        desired_beyond = max(desired_beyond, float(step.pose[0, 3]) - wall_x)
        if k >= 1000:
            late_desired.append(float(step.pose[0, 3]))
    creep = max(late_desired) - min(late_desired)
    print(
        f"\nplane, direct control: EE penetration max {penetration * 1e3:.2f} mm"
        f" (final {(float(d.site_xpos[ee][0]) - wall_x) * 1e3:.2f} mm),"
        f" desired pose beyond the plane max {desired_beyond * 1e3:.2f} mm,"
        f" its drift over the last 1 s {creep * 1e3:.3f} mm (unopposed it would go 100 mm)"
    )
    assert penetration < 0.01
    # The integration stops once the EE touches the plane; the desired pose is then ahead of
    # the EE by the impedance's tracking lag at k_trans (≈ D_x v / K_x, some 2 cm) and stays
    # there: the EE rests at K_x δ / (K_x + K_V) ≈ 1 mm inside.
    assert desired_beyond < 0.03
    assert creep < 2e-3
    # The tangential directions are untouched: the EE stays where it was in y and z.
    assert np.allclose(d.site_xpos[ee][1:], home[1:3, 3], atol=0.01)
