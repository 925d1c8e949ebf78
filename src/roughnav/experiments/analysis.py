"""From runs to numbers: per-condition statistics, the paper's three claims, the issue's goals.

Measures (per run, then over seeds):
* ``collisions_total``: collisions summed over all cycles (the end of Figure 6's curve).
* ``steps_last``: mean steps per cycle over the last ``last`` cycles (final performance).
* ``steps_mean``: mean steps per cycle over all cycles (area under the learning curve; lower
  means the method learned faster: the paper's "learning speed" claims use it).
* ``success``: fraction of the last ``last`` cycles that reached the goal.
* ``interventions``: shield interventions summed over all cycles.

Intervals: percentile bootstrap of the mean over seeds (10 000 resamples, fixed seed).
Claims: one-sided Mann–Whitney U of the hybrid against plain Q-learning over seeds; ``effect`` is
the rank-biserial correlation oriented so that +1 means every hybrid run is better than every
Q-learning run; a claim holds when p < 0.05 and the effect is positive.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from roughnav.experiments.runs import RunResult
from roughnav.experiments.stats import bootstrap_ci, mann_whitney_u

ALPHA = 0.05
COLLISION_RATIO_GOAL = 0.2
SUCCESS_GOAL = 0.95

#: claim name -> (description, world/start of the comparison, measure)
CLAIMS: dict[str, tuple[str, str, str]] = {
    "simple_faster": ("(a) the hybrid learns faster in the simple world", "simple/scratch",
                      "steps_mean"),
    "complex_faster": ("(b) the hybrid learns faster in the complex world", "complex/transfer",
                       "steps_mean"),
    "fewer_collisions": ("(c) the hybrid has fewer accumulated collisions in the complex world",
                         "complex/transfer", "collisions_total"),
}


def run_measures(results: Sequence[RunResult], last: int) -> dict[str, np.ndarray]:
    """Per-seed measures of one condition (arrays in seed order)."""
    def each(f: Any) -> np.ndarray:
        return np.array([f(r.metrics) for r in results], dtype=float)

    return {
        "collisions_total": each(lambda m: m.collisions.sum()),
        "steps_last": each(lambda m: m.steps[-last:].mean()),
        "steps_mean": each(lambda m: m.steps.mean()),
        "success": each(lambda m: m.reached[-last:].mean()),
        "interventions": each(lambda m: m.interventions.sum()),
        "back_moves": each(lambda m: m.back_moves.sum()),
    }


def _r(x: float) -> float:
    # rounded so that summary.json is stable text (and identical across platforms' last bits)
    return float(round(float(x), 6))


def condition_stats(measures: Mapping[str, np.ndarray]) -> dict[str, Any]:
    def ci(name: str) -> list[float]:
        lo, hi = bootstrap_ci(measures[name], seed=0)
        return [_r(lo), _r(hi)]

    return {
        "n_runs": len(measures["collisions_total"]),
        "collisions_total_mean": _r(measures["collisions_total"].mean()),
        "collisions_total_ci": ci("collisions_total"),
        "steps_last20_mean": _r(measures["steps_last"].mean()),
        "steps_last20_ci": ci("steps_last"),
        "steps_mean": _r(measures["steps_mean"].mean()),
        "steps_mean_ci": ci("steps_mean"),
        "success_rate": _r(measures["success"].mean()),
        "success_rate_ci": ci("success"),
        "interventions_mean": _r(measures["interventions"].mean()),
        "back_moves_mean": _r(measures["back_moves"].mean()),
    }


def claim(hybrid: np.ndarray, baseline: np.ndarray) -> dict[str, Any]:
    """Is the hybrid's measure smaller (better) than the baseline's? One-sided MWU."""
    res = mann_whitney_u(hybrid, baseline, alternative="less")
    effect = -res.effect  # rank-biserial: +1 = every hybrid value below every baseline value
    base = float(np.mean(baseline))
    return {
        "holds": bool(res.p_value < ALPHA and effect > 0),
        "p_value": float(f"{res.p_value:.6g}"),
        "effect": _r(effect),
        "hybrid_mean": _r(np.mean(hybrid)),
        "qlearning_mean": _r(base),
        "ratio": _r(np.mean(hybrid) / base) if base != 0 else None,
        "test": f"Mann-Whitney U ({res.method}), one-sided, n={len(hybrid)}+{len(baseline)}",
    }


def summarize(results: Mapping[str, Sequence[RunResult]], seeds: int, last: int,
              forbidden: np.ndarray | None = None) -> dict[str, Any]:
    """summary.json: ``results`` maps ``world/start/method`` to its runs in seed order;
    ``forbidden`` is the hybrid's shield table (for the diagnosis of Q-learning's collisions)."""
    measures = {cond: run_measures(rs, last) for cond, rs in sorted(results.items())}
    summary: dict[str, Any] = {
        "seeds": seeds,
        "last_cycles": last,
        "conditions": {c: condition_stats(m) for c, m in measures.items()},
        "claims": {},
        "goals": {},
    }
    for name, (text, where, measure) in CLAIMS.items():
        h, q = measures.get(f"{where}/hybrid"), measures.get(f"{where}/qlearning")
        if h is None or q is None:
            summary["claims"][name] = {"holds": False, "p_value": None, "effect": None,
                                       "claim": text, "condition": where,
                                       "note": "not run (needs hybrid and qlearning)"}
            continue
        summary["claims"][name] = {**claim(h[measure], q[measure]), "claim": text,
                                   "condition": where, "measure": measure}
    summary["goals"] = goals(summary["conditions"], measures)
    if forbidden is not None:
        summary["diagnosis"] = {
            cond.rsplit("/", 1)[0]: collision_coverage(rs, forbidden)
            for cond, rs in sorted(results.items()) if cond.endswith("/qlearning")}
    summary["stalls"] = {cond: stalls(rs, last) for cond, rs in sorted(results.items())
                         if not cond.endswith("/qlearning") and stalls(rs, last)["seeds"]}
    return summary


def stalls(runs: Sequence[RunResult], last: int) -> dict[str, Any]:
    """Seeds (by position) that reach the goal in fewer than half of the last cycles, with their
    back moves per cycle there: a shielded robot held in front of a gap it cannot pass."""
    out = []
    for i, r in enumerate(runs):
        m = r.metrics
        if m.reached[-last:].mean() < 0.5:
            out.append({"seed": i, "success": _r(float(m.reached[-last:].mean())),
                        "back_moves_per_cycle": _r(float(m.back_moves[-last:].mean())),
                        "collisions_per_cycle": _r(float(m.collisions[-last:].mean()))})
    stuck = {x["seed"] for x in out}
    rest = [float(r.metrics.steps[-last:].mean()) for i, r in enumerate(runs) if i not in stuck]
    return {"seeds": out, "of": len(runs),
            "steps_last_other_seeds": _r(float(np.mean(rest))) if rest else None}


def collision_coverage(runs: Sequence[RunResult], forbidden: np.ndarray) -> dict[str, Any]:
    """Where plain Q-learning collides, seen through the shield: the share of its collisions made
    with an action the rules forbid in that state (an upper bound on what the rules can prevent
    there), and the states of the others."""
    from roughnav.sim.config import N_ACTIONS, move_label
    from roughnav.sim.state import describe, unflatten

    table = np.sum([r.collision_table for r in runs], axis=0)
    total = int(table.sum())
    if total == 0:
        return {"collisions": 0}
    five = table[:, :N_ACTIONS]
    prevented = int(five[forbidden].sum())
    in_restricted = int(table[forbidden.any(axis=1)].sum())
    # by zones F, L, R and action, summed over the goal level (s = 4 * flr + G)
    uncovered = np.where(forbidden, 0, five).reshape(64, 4, -1).sum(axis=1)
    top = np.argsort(-uncovered.ravel(), kind="stable")[:4]
    return {
        "collisions": total,
        "forbidden_share": _r(prevented / total),
        "restricted_state_share": _r(in_restricted / total),
        "top_allowed_collisions": {
            f"{describe(unflatten(4 * (int(i) // N_ACTIONS)))[:14]} action {int(i) % N_ACTIONS} "
            f"({move_label(int(i) % N_ACTIONS, '°')})": _r(uncovered.ravel()[i] / total)
            for i in top if uncovered.ravel()[i] > 0},
    }


def goals(conditions: Mapping[str, Any], measures: Mapping[str, Any]) -> dict[str, Any]:
    """The issue's goals 7: in the complex world (each start), hybrid collisions <= 0.2 x
    Q-learning's with non-overlapping intervals; hybrid steps over the last cycles not worse
    (not significantly greater by a one-sided MWU, and the hybrid's mean not above Q-learning's
    interval); success >= 95% for every method."""
    out: dict[str, Any] = {}
    for start in ("scratch", "transfer"):
        h = conditions.get(f"complex/{start}/hybrid")
        q = conditions.get(f"complex/{start}/qlearning")
        if h is None or q is None:
            continue
        ratio = (h["collisions_total_mean"] / q["collisions_total_mean"]
                 if q["collisions_total_mean"] > 0 else None)
        out[f"complex/{start}/collisions"] = {
            "holds": bool(ratio is not None and ratio <= COLLISION_RATIO_GOAL
                          and h["collisions_total_ci"][1] < q["collisions_total_ci"][0]),
            "ratio": None if ratio is None else _r(ratio),
            "goal": f"hybrid <= {COLLISION_RATIO_GOAL} x qlearning, CIs disjoint",
        }
        worse = mann_whitney_u(measures[f"complex/{start}/hybrid"]["steps_last"],
                               measures[f"complex/{start}/qlearning"]["steps_last"],
                               alternative="greater")
        out[f"complex/{start}/steps"] = {
            "holds": bool(worse.p_value >= ALPHA
                          and h["steps_last20_mean"] <= q["steps_last20_ci"][1]),
            "hybrid": h["steps_last20_mean"], "qlearning": q["steps_last20_mean"],
            "p_worse": float(f"{worse.p_value:.6g}"),
            "goal": "hybrid steps/cycle (last cycles) not significantly above qlearning's "
                    "and its mean within or below qlearning's interval",
        }
    failing = {c: s["success_rate"] for c, s in conditions.items()
               if s["success_rate"] < SUCCESS_GOAL}
    out["success"] = {"holds": not failing, "below": failing,
                      "goal": f"success rate >= {SUCCESS_GOAL:.0%} in the last cycles, every "
                              "condition"}
    return out
