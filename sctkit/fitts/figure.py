"""The figure of a Fitts' law test, as the spec's Fig. 2 shows it: ``fitts.png``.

- left: the measured EE paths in 3D (base frame), one colour per distance, and the targets as
  spheres of diameter ``W``;
- right: ``MT`` over ``ID`` per completed goal, the mean per distance, the regression line
  ``MT = a + b ID``, and the spec's table (P-C, hybrid interface) for comparison.

matplotlib (the ``sim`` extra) draws it off-screen (the Agg backend); the file is written
atomically (a temporary file renamed into place).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sctkit.files import write_atomic
from sctkit.fitts.analysis import FittsSummary, GoalResult
from sctkit.fitts.layout import SPEC_TABLE

__all__ = ["plot_fitts"]


def _write_atomic(path: Path, data: bytes) -> None:
    write_atomic(path, data)


def plot_fitts(
    results: Sequence[GoalResult], summary: FittsSummary, path: Path, *, title: str = ""
) -> Path:
    """Draw the figure of ``results`` into ``path`` (PNG); returns ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    distances = sorted({r.goal.distance for r in results})
    cmap = matplotlib.colormaps["viridis"]
    colour = {d: cmap(0.85 * i / max(1, len(distances) - 1)) for i, d in enumerate(distances)}
    fig = plt.figure(figsize=(12, 5.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    radius = summary.width / 2.0
    u, v = np.mgrid[0 : 2 * np.pi : 13j, 0 : np.pi : 7j]
    sphere = radius * np.array([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])
    for target in sorted({r.goal.target for r in results}):
        ax.plot_wireframe(
            target[0] + sphere[0],
            target[1] + sphere[1],
            target[2] + sphere[2],
            color="tab:blue",
            linewidth=0.4,
            alpha=0.5,
        )
    labelled: set[float] = set()
    for r in results:
        if not r.path:
            continue
        p = np.array([q[1:] for q in r.path])
        d = r.goal.distance
        ax.plot(
            p[:, 0],
            p[:, 1],
            p[:, 2],
            color=colour[d],
            linewidth=0.9,
            linestyle="-" if r.completed else ":",
            label=None if d in labelled else f"D = {d:g} m",
        )
        labelled.add(d)
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(3))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("EE paths and targets (base frame)")
    if labelled:
        ax.legend(loc="upper left", fontsize=8)
    with_box = getattr(ax, "set_box_aspect", None)
    if with_box is not None:
        pts = np.array([r.goal.target for r in results] or [(0.0, 0.0, 0.0)])
        span = np.maximum(np.ptp(pts, axis=0), 0.05) + 2 * radius
        with_box(tuple(span))

    ax2 = fig.add_subplot(1, 2, 2)
    done = [(r, r.motion_time) for r in results if r.motion_time is not None]
    ax2.scatter(
        [r.index_of_difficulty for r, _ in done],
        [mt for _, mt in done],
        s=14,
        color=[colour[r.goal.distance] for r, _ in done],
        alpha=0.7,
        label="goals",
    )
    rows = [(row, row.mean_mt) for row in summary.table if row.mean_mt is not None]
    ax2.errorbar(
        [row.index_of_difficulty for row, _ in rows],
        [mt for _, mt in rows],
        yerr=[row.sd_mt or 0.0 for row, _ in rows],
        fmt="o",
        color="black",
        capsize=3,
        label="mean MT per D (± sd)",
    )
    ax2.plot(
        [row[1] for row in SPEC_TABLE],
        [row[2] for row in SPEC_TABLE],
        "s--",
        color="grey",
        alpha=0.7,
        label="spec Fig. 2 (P-C, hybrid)",
    )
    reg = summary.regression
    if reg is not None:
        known = [row.index_of_difficulty for row in summary.table]
        ids = np.array([min(known) - 0.1, max(known) + 0.1])
        ax2.plot(
            ids,
            reg.intercept + reg.slope * ids,
            color="tab:red",
            label=f"MT = {reg.intercept:.2f} + {reg.slope:.2f} ID (r² {reg.r2:.2f})",
        )
    ip = "-" if summary.ip_overall is None else f"{summary.ip_overall:.2f}"
    ax2.set_xlabel("ID = log2(D/W + 1) (bits)")
    ax2.set_ylabel("MT (s)")
    ax2.set_title(f"motion time per ID; IP {ip} bits/s")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8, loc="upper left")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    _write_atomic(path, buf.getvalue())
    return path
