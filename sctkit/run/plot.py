"""``sct plot DIR``: the figures of a recorded run (``sct run --record DIR``), as PNG.

- ``trajectory.png``: the measured EE path in 3D, one panel per task, coloured by template
  state (the spec's Fig. 9), with the start marked;
- ``timeseries.png``: the user input ``u`` and the trigger, the template state, and the
  largest active-constraint residual and boundary penetration over time.

matplotlib (the ``sim`` extra) draws them off-screen (the Agg backend): no display is needed.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sctkit.errors import UsageError

PANELS_PER_ROW = 5
"""The trajectory figure's 3D panels (one per task) to a row."""

__all__ = ["plot_run"]


def _read(folder: Path) -> tuple[list[str], dict[str, Any]]:
    path = folder / "timeseries.csv"
    try:
        with path.open(encoding="utf-8", newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as exc:
        raise UsageError(
            f"{path}: cannot read it ({exc.strerror or exc}); record a run with "
            "sct run ... --record DIR first"
        ) from exc
    need = {"t", "task", "state", "ee_x", "ee_y", "ee_z", "residual"}
    if not rows or not need <= set(rows[0]):
        missing = sorted(need - set(rows[0])) if rows else ["every row"]
        raise UsageError(f"{path}: not a recording of sct run (missing {', '.join(missing)})")
    cols: dict[str, Any] = {}
    try:
        for key in rows[0]:
            if key == "state":
                cols[key] = [r[key] for r in rows]
            else:
                cols[key] = np.array([float(r[key]) for r in rows])
    except (TypeError, ValueError) as exc:
        raise UsageError(f"{path}: a row is not numeric where it should be: {exc}") from None
    inputs = sorted((k for k in rows[0] if k.startswith("u") and k[1:].isdigit()), key=str)
    return inputs, cols


def _state_colours(states: Sequence[str]) -> dict[str, Any]:
    import matplotlib

    order = list(dict.fromkeys(states))
    n = 10 if len(order) <= 10 else 20
    cmap = matplotlib.colormaps[f"tab{n}"]
    return {s: cmap(i % n) for i, s in enumerate(order)}


def plot_run(folder: Path) -> list[Path]:
    """Draw the figures of the recording in ``folder``; returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    inputs, c = _read(folder)
    written: list[Path] = []
    tasks = sorted(set(c["task"].astype(int).tolist()))
    titles = {}
    summary = folder / "summary.json"
    if summary.is_file():
        try:
            results = json.loads(summary.read_text(encoding="utf-8")).get("results", [])
            titles = {
                i: f"{r['task']}: {r.get('outcome', 'ok' if r['success'] else 'failed')}"
                for i, r in enumerate(results)
            }
        except (ValueError, KeyError, TypeError):
            titles = {}
    colours = _state_colours(c["state"])
    # --- trajectory: one 3D panel per task, at most PANELS_PER_ROW to a row (the kitchen's
    # ten in one row made a picture 12 times wider than high)
    n = len(tasks)
    cols = min(n, PANELS_PER_ROW)
    rows = -(-n // cols)
    fig = plt.figure(figsize=(5.0 * cols, 4.6 * rows))
    for k, task in enumerate(tasks):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        idx = np.flatnonzero(c["task"].astype(int) == task)
        states = [c["state"][i] for i in idx]
        # colours of this task's states (the kitchen's 30 names cycled through the palette
        # across the tasks, and two states of one panel shared a colour)
        panel = _state_colours(states)
        xyz = np.stack([c["ee_x"][idx], c["ee_y"][idx], c["ee_z"][idx]], axis=1)
        for s in dict.fromkeys(states):
            sel = np.array([st == s for st in states])
            ax.scatter(*xyz[sel].T, s=4, color=panel[s], label=s)
        ax.plot(*xyz.T, color="0.6", linewidth=0.5)
        ax.scatter(*xyz[0], marker="o", s=40, color="k")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        ax.set_title(titles.get(task, f"task {task}"), fontsize=10)
        ax.legend(fontsize=7, loc="upper left", markerscale=3)
    fig.suptitle("EE path coloured by template state (start: black dot)")
    fig.tight_layout()
    out = folder / "trajectory.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    written.append(out)
    # --- time series
    t = c["t"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for name in inputs:
        axes[0].plot(t, c[name], linewidth=0.8, label=name)
    if "trigger" in c:
        axes[0].fill_between(
            t, -1, 1, where=c["trigger"] > 0, color="k", alpha=0.15, label="trigger"
        )
    axes[0].set_ylabel("user input u")
    axes[0].set_ylim(-1.05, 1.05)
    axes[0].legend(fontsize=7, ncol=4, loc="upper right")
    order = list(dict.fromkeys(c["state"]))
    level = np.array([order.index(s) for s in c["state"]])
    axes[1].step(t, level, where="post", color="0.3", linewidth=0.8)
    for s in order:
        sel = np.array([st == s for st in c["state"]])
        axes[1].scatter(t[sel], level[sel], s=3, color=colours[s])
    axes[1].set_yticks(range(len(order)), order, fontsize=7)
    axes[1].set_ylabel("state")
    axes[2].plot(t, c["residual"], linewidth=0.8, label="constraint residual")
    if "penetration" in c:
        axes[2].plot(t, c["penetration"], linewidth=0.8, label="boundary penetration (m)")
    axes[2].set_ylabel("residual")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(fontsize=7)
    fig.tight_layout()
    out = folder / "timeseries.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    written.append(out)
    return written
