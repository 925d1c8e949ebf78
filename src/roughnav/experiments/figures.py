"""The report's pictures: trajectories like Figures 2–5, learning curves, accumulated collisions
like Figure 6 (mean over seeds with a 95% bootstrap band). matplotlib's object API only (no
pyplot state), each file written atomically."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from roughnav.agents.methods import METHOD_LABELS
from roughnav.experiments.runs import RunResult
from roughnav.experiments.stats import mean_band

COLORS = {"qlearning": "tab:blue", "hybrid": "tab:red", "hybrid-learned": "tab:purple",
          "oracle": "tab:green", "random": "tab:gray"}
# PNG metadata without the software version, so the same data give the same bytes
_META = {"Software": None}
#: a curve of more cycles is drawn as the means of this many consecutive groups of cycles (a
#: figure is ~700 pixels wide: more points only cost time, and make matplotlib's legend slow)
MAX_POINTS = 1000


def downsample(curves: np.ndarray, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """The cycle numbers (from 1) and the curves (runs x cycles); beyond ``max_points`` cycles,
    each run's mean over consecutive, near-equal groups of cycles, at the groups' centres."""
    n = curves.shape[1]
    if n <= max_points:
        return np.arange(1, n + 1), curves
    edges = np.linspace(0, n, max_points + 1).round().astype(np.int64)
    means = np.add.reduceat(curves, edges[:-1], axis=1) / np.diff(edges)
    return (edges[:-1] + 1 + edges[1:]) / 2.0, means


def _save(fig: Figure, path: Path) -> None:
    """Drawn into memory with stop signals free to end it, then written atomically."""
    import io

    from roughnav.fileio import atomic_write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, dpi=110, metadata=_META, format=path.suffix.lstrip(".") or "png")
    atomic_write_bytes(path, buf.getbuffer())


def trajectory_figure(world: Any, result: RunResult, title: str, robot_radius: float,
                      path: Path) -> None:
    """The last recorded cycle solid, earlier recorded cycles fainter (the sim's plotter)."""
    from roughnav.sim.render import plot_trajectories

    paths = [result.trajectories[c] for c in sorted(result.trajectories)]
    fig = plot_trajectories(world, paths, title=title, robot_radius=robot_radius)
    _save(fig, path)


def curve_figure(runs: Mapping[str, Sequence[RunResult]], metric: str, ylabel: str, title: str,
                 path: Path) -> None:
    """Mean over seeds per cycle (per group of cycles beyond :data:`MAX_POINTS`) with a 95%
    bootstrap band, one line per method."""
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(111)
    grouped = 0
    for method, rs in runs.items():
        if metric == "accumulated_collisions":
            curves = np.array([r.metrics.accumulated_collisions for r in rs], dtype=float)
        else:
            curves = np.array([getattr(r.metrics, metric) for r in rs], dtype=float)
        x, curves = downsample(curves)
        grouped = max(grouped, round(rs[0].spec.cycles / len(x)))
        mean, lo, hi = mean_band(curves, seed=0)
        color = COLORS.get(method)
        ax.plot(x, mean, color=color, lw=1.5, label=f"{METHOD_LABELS.get(method, method)} (n={len(rs)})")
        ax.fill_between(x, lo, hi, color=color, alpha=0.2, lw=0)
    ax.set_xlabel("learning cycle" if grouped <= 1 else
                  f"learning cycle (means of about {grouped} cycles)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
