"""``sct plot SWEEP``: a sweep's success rates with their 95 % Wilson intervals (PNG)."""

from __future__ import annotations

from pathlib import Path


def plot_sweep(folder: Path) -> Path:
    """Draw ``rates.png`` into the sweep's folder: one bar per task × user × parameter values,
    its rate, the interval as the error bar and ``k/n`` beside it; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sctkit.errors import UsageError
    from sctkit.run.sweep import ResultsTable, rates

    rows = ResultsTable(folder).rows()
    if not rows:
        raise UsageError(f"{folder}: the sweep has no rows yet")
    groups = rates(rows)
    labels = []
    for g in groups:
        params = ", ".join(f"{k}={v}" for k, v in sorted(g["params"].items()))
        labels.append(f"{g['task']}  {g['user']}" + (f"  {params}" if params else ""))
    values = [100 * g["rate"] for g in groups]
    low = [100 * (g["rate"] - g["low"]) for g in groups]
    high = [100 * (g["high"] - g["rate"]) for g in groups]
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(groups) + 1.4))
    y = list(range(len(groups)))[::-1]
    ax.barh(y, values, xerr=[low, high], color="#4c78a8", ecolor="#333333", capsize=3)
    for yi, g in zip(y, groups, strict=True):
        ax.text(101, yi, f"{g['successes']}/{g['n']}", va="center", fontsize=8)
    ax.set_yticks(y, labels, fontsize=8)
    ax.set_xlim(0, 110)
    ax.set_xlabel("success rate (%), 95 % Wilson interval")
    ax.set_title(f"{folder.name}: {len({r['key'] for r in rows})} episodes", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    out = folder / "rates.png"
    tmp = folder / ".rates.png.tmp"
    fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
    tmp.replace(out)
    return out
