"""Navigation metrics of learning cycles: success, collisions, decisions, path length, SPL,
minimum clearance and time-outs (per cycle, then per condition).

**SPL** (success weighted by path length, Anderson et al. 2018, "On evaluation of embodied
navigation agents"): SPL = (1/N) Σ Sᵢ · lᵢ / max(pᵢ, lᵢ), with Sᵢ = 1 if cycle i reached the
goal, lᵢ the shortest path's length and pᵢ the path the robot took. Both lengths are counted in
**decisions** (moves): lᵢ is the number of moves of the exact shortest collision-free path over
the robot's own six moves (:func:`roughnav.sim.planning.shortest_path`, the same for every
cycle of a world), pᵢ the decisions of the cycle. Every move of the shortest path is a whole
step (``step_length`` metres); a move of the robot that hits something stops short and still
counts one decision, so a collision costs SPL as a wasted move would. ``path_length`` (metres
actually moved) is reported beside it.

**Minimum clearance**: the smallest gap (m) between the robot's body and any circle, wall or
arena side over the cycle's poses (0 at a contact), measured by the compiled learner
(:func:`roughnav.sim.kernels.clearance`). Run files written before it was measured hold NaN
there, and the summary gives ``None``.

**Time-out**: a cycle that did not reach the goal within ``max_steps`` decisions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

#: the per-cycle metrics, in the order tables show them
CYCLE_METRICS: tuple[str, ...] = ("success", "collisions", "decisions", "path_length", "spl",
                                  "min_clearance", "timeout")


def cycle_metrics(metrics: Any, shortest: int) -> dict[str, np.ndarray]:
    """The per-cycle navigation metrics of a run's :class:`CycleMetrics` in a world whose
    shortest path takes ``shortest`` decisions (< 0: none known, SPL is NaN)."""
    reached = np.asarray(metrics.reached, dtype=bool)
    steps = np.asarray(metrics.steps, dtype=np.int64)
    if shortest >= 0:
        spl = np.where(reached, shortest / np.maximum(np.maximum(steps, shortest), 1), 0.0)
    else:
        spl = np.full(steps.shape, np.nan)
    return {
        "success": reached.astype(float),
        "collisions": np.asarray(metrics.collisions, dtype=float),
        "decisions": steps.astype(float),
        "path_length": np.asarray(metrics.path_length, dtype=float),
        "spl": spl,
        "min_clearance": np.asarray(metrics.min_clearance, dtype=float),
        "timeout": (~reached).astype(float),
    }


def _mean(x: np.ndarray) -> float | None:
    """Mean over the finite values, rounded for stable JSON; None if there are none."""
    x = x[np.isfinite(x)]
    return float(round(float(x.mean()), 6)) if x.size else None


def condition_navigation(runs: Sequence[Any], last: int, shortest: int) -> dict[str, Any]:
    """One condition's navigation metrics: the mean over seeds of each run's mean over its last
    ``last`` cycles (``*_last``) and over all cycles (``spl_all``, ``timeouts_all``: a
    learning-speed view); ``min_clearance_min`` is the smallest gap of any cycle of any run."""
    per_run = [cycle_metrics(r.metrics, shortest) for r in runs]
    out: dict[str, Any] = {}
    for name in CYCLE_METRICS:
        out[f"{name}_last"] = _mean(np.array([np.nanmean(m[name][-last:])
                                              if np.isfinite(m[name][-last:]).any() else np.nan
                                              for m in per_run]))
    out["spl_all"] = _mean(np.array([np.mean(m["spl"]) for m in per_run]))
    out["timeouts_all"] = _mean(np.array([np.sum(m["timeout"]) for m in per_run]))
    gaps = np.concatenate([m["min_clearance"] for m in per_run]) if per_run else np.zeros(0)
    gaps = gaps[np.isfinite(gaps)]
    out["min_clearance_min"] = float(round(float(gaps.min()), 6)) if gaps.size else None
    return out


def shortest_decisions(worlds: Mapping[str, Any], sim: Any) -> dict[str, dict[str, Any]]:
    """Per world: the shortest path's decisions (``l`` of SPL; -1 if none was found) and the
    straight-line bound, with what the search said."""
    from roughnav.sim.planning import shortest_path

    out = {}
    for name, world in worlds.items():
        sp = shortest_path(world, sim)
        out[name] = {"decisions": int(sp.decisions), "lower_bound": int(sp.lower_bound),
                     "metres": float(sp.decisions * sim.step_length) if sp.decisions >= 0
                     else None, "search": sp.describe()}
    return out


def navigation_summary(results: Mapping[str, Sequence[Any]], last: int,
                       shortest: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """summary.json's ``navigation``: the shortest paths and each condition's metrics."""
    return {
        "spl_lengths": "decisions (moves); shortest path over the robot's six moves",
        "shortest_path": {w: dict(v) for w, v in shortest.items()},
        "conditions": {c: condition_navigation(rs, last, int(shortest[c.split("/")[0]]
                                                                ["decisions"]))
                       for c, rs in sorted(results.items())},
    }
