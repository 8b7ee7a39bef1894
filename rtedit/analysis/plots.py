"""Figures like the paper's Fig. 2 (per-component bars) and Fig. 3 (component curves)."""

from __future__ import annotations

import numpy as np


def plot_analysis(model, rows: list[dict], path, *, force: bool = False) -> None:
    """Bar charts of every per-component metric and the curves ``u_i(t)`` with clip ranges shaded."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rtedit.io.safe_write import write_atomic
    metrics = [k for k in rows[0] if k not in ("component", "style")]
    k = model.n_components_
    cols = min(3, len(metrics))
    bar_rows = int(np.ceil(len(metrics) / cols))
    fig = plt.figure(figsize=(4.2 * cols, 2.6 * bar_rows + 1.6 * k), dpi=100)
    grid = fig.add_gridspec(bar_rows + k, cols, height_ratios=[2.6] * bar_rows + [1.6] * k)
    comps = np.arange(1, k + 1)
    for m, key in enumerate(metrics):
        ax = fig.add_subplot(grid[m // cols, m % cols])
        values = [r[key] for r in rows]
        colours = ["#c0392b" if r.get("style") else "#34495e" for r in rows]
        ax.bar(comps, values, color=colours)
        ax.set_title(key, fontsize=9)
        ax.set_xticks(comps)
        ax.axhline(0, color="k", lw=0.5)
    t = np.arange(model.sources_.shape[0])
    for i in range(k):
        ax = fig.add_subplot(grid[bar_rows + i, :])
        for c, (a, b) in enumerate(model.data_.frame_ranges):
            ax.axvspan(a, b, color="#dddddd" if c % 2 == 0 else "#aaaaaa", lw=0)
        ax.plot(t, model.sources_[:, i], color="#c0392b" if rows[i].get("style") else "#2c3e50", lw=1)
        ax.set_ylabel(f"u{i + 1}", rotation=0, labelpad=12)
        ax.set_xlim(0, t[-1])
        if i < k - 1:
            ax.set_xticklabels([])
    ax.set_xlabel("frame (joined clips shaded alternately)")
    fig.tight_layout()
    write_atomic(path, lambda tmp: fig.savefig(tmp, format="png"), force=force, suffix=".png")
    plt.close(fig)
