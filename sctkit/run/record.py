"""Recordings of simulated runs: CSV time series, a replayable input file and a JSON summary.

``sct run --record DIR`` writes, each file atomically (a temporary file renamed into place):

- ``timeseries.csv``: one row per SCT step (30 Hz): ``t, task, state, u0..u{n-1}, trigger``,
  ``X_sct`` (``xsct_x, xsct_y, xsct_z, xsct_qw, xsct_qx, xsct_qy, xsct_qz``, world frame), the
  measured EE pose (``ee_*``, same layout), the arm torques ``tau_a1..tau_a7`` (N m), the chair
  ``base_x, base_y, base_yaw``, the constraint ``residual`` and the boundary ``penetration``.
  ``pandas.read_csv`` and ``numpy.genfromtxt(..., names=True)`` read it.
- ``events.csv``: ``t, task, state``: every state entered (``reach`` while reaching).
- ``inputs.csv``: the user's commands in the input-file format of ``sct step``
  (:mod:`sctkit.runtime.input_file`), headed by ``# key: value`` comment lines naming the
  template, object, world and seed: ``sct run TASK --object NAME --replay DIR/inputs.csv``
  feeds them back and reproduces the run. Floats are written with 17 significant digits.
- ``summary.json``: the command, the results table and, after Ctrl-C, ``"interrupted": true``.

Written at the end of a run and also when it is interrupted: a truncated run is still a valid
recording.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sctkit.compile.artefacts import write_artefacts
from sctkit.errors import UsageError
from sctkit.run.simulation import Sample, TaskResult
from sctkit.runtime import se3

__all__ = ["write_recording"]


def _pose(t: Any) -> list[float]:
    return [*map(float, t[:3, 3]), *map(float, se3.matrix_to_quat(t[:3, :3]))]


def _r(v: float) -> str:
    return repr(float(v))


def write_recording(
    folder: Path,
    samples: Sequence[Sample],
    events: Sequence[tuple[float, int, str]],
    results: Sequence[TaskResult],
    *,
    n_inputs: int,
    meta: Mapping[str, Any],
    interrupted: bool = False,
) -> None:
    """Write the recording files into ``folder`` (created if missing)."""
    pose_cols = ("x", "y", "z", "qw", "qx", "qy", "qz")
    u_cols = [f"u{i}" for i in range(n_inputs)]
    head = ["t", "task", "state", *u_cols, "trigger"]
    head += [f"xsct_{c}" for c in pose_cols] + [f"ee_{c}" for c in pose_cols]
    head += [f"tau_a{i}" for i in range(1, 8)] + ["base_x", "base_y", "base_yaw"]
    head += ["residual", "penetration"]
    lines = [",".join(head)]
    inputs = [f"# {k}: {v}" for k, v in meta.items()]
    inputs.append(",".join(["t", *u_cols, "trigger"]))
    for s in samples:
        u = [*map(_r, list(s.u)[:n_inputs])] + ["0.0"] * max(0, n_inputs - len(s.u))
        t, trigger = _r(s.t), "1" if s.trigger else "0"
        vals = [t, str(s.task), s.state, *u, trigger]
        vals += [_r(v) for v in (*_pose(s.x_sct), *_pose(s.ee), *s.tau, *s.base)]
        vals += [_r(s.residual), _r(s.penetration)]
        lines.append(",".join(vals))
        inputs.append(",".join([t, *u, trigger]))
    ev = ["t,task,state"] + [f"{_r(t)},{k},{name}" for t, k, name in events]
    summary = {
        **meta,
        "interrupted": interrupted,
        "results": [r.row() for r in results],
        "states": [[[round(t, 6), n] for t, n in r.states] for r in results],
    }
    files = {
        "timeseries.csv": "\n".join(lines) + "\n",
        "events.csv": "\n".join(ev) + "\n",
        "inputs.csv": "\n".join(inputs) + "\n",
        "summary.json": json.dumps(summary, indent=2) + "\n",
    }
    try:
        write_artefacts(files, folder)
    except OSError as exc:
        raise UsageError(f"--record {folder}: cannot write: {exc.strerror or exc}") from exc
