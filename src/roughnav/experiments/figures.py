"""The report's pictures: trajectories like Figures 2–5, learning curves, accumulated collisions
like Figure 6 (mean over seeds with a 95% bootstrap band). matplotlib's object API only (no
pyplot state), each file written atomically."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from roughnav.experiments.runs import RunResult
from roughnav.experiments.stats import mean_band

COLORS = {"qlearning": "tab:blue", "hybrid": "tab:red", "oracle": "tab:green",
          "random": "tab:gray"}
LABELS = {"qlearning": "tabular Q-learning", "hybrid": "hybrid (rough-set shield)",
          "oracle": "oracle one-step shield", "random": "random policy"}
# PNG metadata without the software version, so the same data give the same bytes
_META = {"Software": None}


def _save(fig: Figure, path: Path) -> None:
    from roughnav.fileio import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, metadata=_META)


def trajectory_figure(world: Any, result: RunResult, title: str, robot_radius: float,
                      path: Path) -> None:
    """The last recorded cycle solid, earlier recorded cycles fainter (the sim's plotter)."""
    from roughnav.sim.render import plot_trajectories

    paths = [result.trajectories[c] for c in sorted(result.trajectories)]
    fig = plot_trajectories(world, paths, title=title, robot_radius=robot_radius)
    _save(fig, path)


def curve_figure(runs: Mapping[str, Sequence[RunResult]], metric: str, ylabel: str, title: str,
                 path: Path) -> None:
    """Mean over seeds per cycle with a 95% bootstrap band, one line per method."""
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(111)
    for method, rs in runs.items():
        if metric == "accumulated_collisions":
            curves = np.array([r.metrics.accumulated_collisions for r in rs], dtype=float)
        else:
            curves = np.array([getattr(r.metrics, metric) for r in rs], dtype=float)
        mean, lo, hi = mean_band(curves, seed=0)
        x = np.arange(1, curves.shape[1] + 1)
        color = COLORS.get(method)
        ax.plot(x, mean, color=color, lw=1.5, label=f"{LABELS.get(method, method)} (n={len(rs)})")
        ax.fill_between(x, lo, hi, color=color, alpha=0.2, lw=0)
    ax.set_xlabel("learning cycle")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
