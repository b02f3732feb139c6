"""The body of ``sct fitts`` (kept out of ``main.py`` so that ``sct validate`` never imports
MuJoCo): the 3D Fitts' law test of §1.3 on the simulated robot, its table, JSON and figure."""

from __future__ import annotations

import csv
import io
import json
import math
import sys
from pathlib import Path
from typing import Any

import click

from sctkit.cli.run_command import writable_folder
from sctkit.errors import UsageError
from sctkit.fitts.analysis import FittsSummary, GoalResult, summarize
from sctkit.fitts.interface import INTERFACES, make_interface
from sctkit.fitts.layout import DISTANCES, SPEC_TABLE, fitts_layout

__all__ = ["fitts_command"]

DEFAULT_INTERFACE = "hybrid"
"""The interface of a plain ``sct fitts``: the one P-C used in the spec's test (Fig. 2)."""


def _fmt(v: float | None, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def _table(summary: FittsSummary) -> str:
    spec = {row[0]: row for row in SPEC_TABLE}
    head = ("D [m]", "ID", "MT [s]", "sd [s]", "n", "failed", "spec ID", "spec MT [s]")
    cells = [head]
    for r in summary.table:
        s = spec.get(r.distance)
        cells.append(
            (
                f"{r.distance:g}",
                f"{r.index_of_difficulty:.2f}",
                _fmt(r.mean_mt, ".2f"),
                _fmt(r.sd_mt, ".2f"),
                str(r.n),
                str(r.failed),
                "-" if s is None else f"{s[1]:.2f}",
                "-" if s is None else f"{s[2]:.2f}",
            )
        )
    widths = [max(len(c[i]) for c in cells) for i in range(len(head))]
    lines = ["  ".join(v.ljust(w) for v, w in zip(c, widths, strict=True)).rstrip() for c in cells]
    half = summary.goals - summary.goals // 2
    lines.append(
        f"IP overall {_fmt(summary.ip_overall, '.2f')} bits/s ({summary.completed} goals); "
        f"high z {_fmt(summary.ip_high_z, '.2f')} bits/s ({summary.n_high_z} of {half} goals); "
        f"low z {_fmt(summary.ip_low_z, '.2f')} bits/s ({summary.n_low_z} of "
        f"{summary.goals // 2}); split at the median z-motion {summary.z_median:.3f} m; "
        "spec (P-C): high z 0.69, low z 0.84"
    )
    reg = summary.regression
    if reg is not None:
        lines.append(
            f"MT = {reg.intercept:.2f} s + {reg.slope:.2f} s/bit x ID (r² {reg.r2:.2f}); "
            "IP is the mean of ID/MT per goal"
        )
    return "\n".join(lines) + "\n"


def _timeseries(steps: list[Any]) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(
        [
            *("t", "goal", "ee_x", "ee_y", "ee_z", "intended_x", "intended_y", "intended_z"),
            *("u_x", "u_y", "u_z", "trigger", "inside"),
        ]
    )
    for s in steps:
        w.writerow(
            [f"{s.t:.4f}", s.goal]
            + [f"{v:.5f}" for v in (*s.ee, *s.intended, *s.u)]
            + [int(s.trigger), int(s.inside)]
        )
    return out.getvalue()


def _goal_line(r: GoalResult, n: int) -> str:
    g = r.goal
    head = (
        f"goal {g.index + 1:>2}/{n} {g.leg:<4} D {g.distance:.2f} m  "
        f"ID {r.index_of_difficulty:.2f}  z {g.z_motion:.3f} m"
    )
    if r.completed and r.motion_time is not None:
        return f"{head}  MT {r.motion_time:.2f} s"
    return f"{head}  FAILED: {r.reason}"


def fitts_command(
    *,
    interface: str | None,
    user_model: str,
    seed: int,
    width: float,
    goals: int | None,
    timeout: float,
    record: Path | None,
    fmt: str,
) -> int:
    """Run the test, print the table (or JSON), write the recording; the exit code (0 all
    goals reached, 1 some failed)."""
    from sctkit.run.person import parse_user_model

    interface = interface or DEFAULT_INTERFACE
    if interface not in INTERFACES:
        raise UsageError(f"unknown interface '{interface}'; interfaces: {', '.join(INTERFACES)}")
    if not (math.isfinite(width) and width > 0):
        raise UsageError(f"--width must be a positive number of metres, got {width:g}")
    if width >= min(DISTANCES):
        raise UsageError(
            f"--width {width:g} m: the target would be as wide as the shortest distance "
            f"({min(DISTANCES):g} m); give a width below it (default 0.06 m)"
        )
    if not (math.isfinite(timeout) and timeout > 0):
        raise UsageError(f"--timeout must be a positive number of seconds, got {timeout:g}")
    if seed < 0:
        raise UsageError(f"--seed must be an integer >= 0, got {seed}")
    layout = fitts_layout()
    if goals is not None and not 1 <= goals <= len(layout):
        raise UsageError(f"--goals must be between 1 and {len(layout)}, got {goals}")
    model = parse_user_model(user_model)
    if record is not None:
        writable_folder(record)
    chosen = layout if goals is None else layout[:goals]
    if interface != "joystick":
        click.echo(f"sct fitts: preparing the {interface} interface ...", err=True)
    device = make_interface(interface, seed)
    for warning in getattr(device, "warnings", ()):
        click.echo(f"sct fitts: warning: {interface} interface: {warning}", err=True)

    from sctkit.fitts.trial import DWELL, K_TRANS, FittsTrial
    from sctkit.run.person import SimulatedUser
    from sctkit.run.simulation import Simulation
    from sctkit.runtime.interpreter import SCT_RATE_HZ
    from sctkit.runtime.library import RuntimeLibrary
    from sctkit.runtime.world_state import WorldState

    lib = RuntimeLibrary.bundled()
    sim = Simulation(lib, WorldState(lib, name="fitts"))
    user = SimulatedUser(model, 3, 1.0 / SCT_RATE_HZ, seed=seed)
    trial = FittsTrial(sim, user, device, width=width, timeout=timeout)

    def progress(result: GoalResult, n: int) -> None:
        click.echo(_goal_line(result, n), err=True)

    click.echo(
        f"sct fitts: {len(chosen)} goals, interface {interface}, user {user_model}, seed {seed}, "
        f"W {width:g} m, dwell {DWELL:g} s",
        err=True,
    )
    results = trial.run(chosen, progress=progress)
    summary = summarize(results, width)
    rtf = trial.simulated / trial.wall if trial.wall > 0 else float("nan")
    doc = {
        "interface": interface,
        "user": user_model,
        "seed": seed,
        "dwell_s": DWELL,
        "timeout_s": timeout,
        "k_trans_m_per_s": K_TRANS,
        "ip_definition": "mean of ID/MT over the completed goals; ID = log2(D/W + 1)",
        "mt_definition": "goal onset to the last entry into the target (dwell excluded)",
        **summary.row(),
        "results": [r.row() for r in results],
        "simulated_s": round(trial.simulated, 2),
        "wall_s": round(trial.wall, 2),
        "real_time_factor": round(rtf, 3),
    }
    text = json.dumps(doc, indent=2) + "\n"
    if record is not None:
        from sctkit.compile.artefacts import write_artefacts
        from sctkit.fitts.figure import plot_fitts

        try:
            write_artefacts(
                {"fitts.json": text, "timeseries.csv": _timeseries(trial.steps)}, record
            )
            plot_fitts(
                results,
                summary,
                record / "fitts.png",
                title=f"3D Fitts' law test: interface {interface}, user {user_model}, seed {seed}",
            )
        except OSError as exc:
            raise UsageError(f"--record {record}: cannot write: {exc.strerror or exc}") from exc
    if fmt == "json":
        click.echo(text, nl=False)
    else:
        click.echo(_table(summary), nl=False)
    click.echo(
        f"{summary.completed}/{summary.goals} goals reached; {trial.simulated:.1f} s simulated "
        f"in {trial.wall:.1f} s ({rtf:.2f}x real time)"
        + (f"; recorded in {record} (fitts.png, fitts.json, timeseries.csv)" if record else ""),
        err=True,
    )
    sys.stdout.flush()
    return 0 if summary.completed == summary.goals else 1
