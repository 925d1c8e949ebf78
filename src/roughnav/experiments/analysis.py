"""From runs to numbers: per-condition statistics, the paper's three claims and the goals for each
rule method, and the measurements that explain them.

Measures (per run, then over seeds):
* ``collisions_total``: collisions summed over all cycles (the end of Figure 6's curve);
  ``collisions_mean`` the same per cycle.
* ``steps_last``: mean steps per cycle over the last ``last`` cycles (final performance).
* ``steps_mean``: mean steps per cycle over all cycles (area under the learning curve; lower
  means the method learned faster: the paper's "learning speed" claims use it).
* ``success``: fraction of the last ``last`` cycles that reached the goal.
* ``interventions``: shield interventions summed over all cycles.

Intervals: percentile bootstrap of the mean over seeds (10 000 resamples, fixed seed).
Claims: one-sided Mann–Whitney U of a rule method (``hybrid``: the paper's rules;
``hybrid-learned``: rules learned from experience) against plain Q-learning over seeds; ``effect``
is the rank-biserial correlation oriented so that +1 means every run of the method is better
than every Q-learning run; a claim holds when p < 0.05 and the effect is positive.

Explanations, computed from the runs for every rule method (none is text written for one rule
source): the shield's false alarms (its verdicts against the oracle's exact geometry), the
random walk under each shield, how "learns faster" depends on the price of a collision, the
stalled runs and the states they stall in, and where plain Q-learning's collisions fall under
each shield.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from roughnav.agents.methods import RULE_METHODS
from roughnav.agents.qlearning import AUDIT_FIELDS
from roughnav.experiments.navigation import navigation_summary
from roughnav.experiments.runs import WALK, RunResult
from roughnav.experiments.stats import bootstrap_ci, mann_whitney_u

ALPHA = 0.05

#: claim name -> (description, world/start of the comparison, measure)
CLAIMS: dict[str, tuple[str, str, str]] = {
    "simple_faster": ("(a) learns faster in the simple world", "simple/scratch", "steps_mean"),
    "complex_faster": ("(b) learns faster in the complex world", "complex/transfer",
                       "steps_mean"),
    "fewer_collisions": ("(c) has fewer accumulated collisions in the complex world",
                         "complex/transfer", "collisions_total"),
}

#: the goals of the faithful hybrid (the paper's rules, the back move) and of the hybrid with
#: rules learned from experience (retreat_yield), each against plain Q-learning in the complex
#: world from each start
FAITHFUL_GOALS = {"collision_ratio": 0.2, "success": 0.95}
LEARNED_GOALS = {"collision_ratio": 0.2, "success": 0.99, "oracle_margin": 0.10,
                 "last_ratio": 1.03}
GOAL_STARTS: tuple[str, ...] = ("scratch", "transfer")

#: extra decisions charged per collision in "the price of a collision"
COLLISION_PRICES: tuple[int, ...] = (0, 2, 5, 10)
#: a stalled run reaches the goal in fewer than this share of the last cycles
STALL_SUCCESS = 0.5


def run_measures(results: Sequence[RunResult], last: int) -> dict[str, np.ndarray]:
    """Per-seed measures of one condition (arrays in seed order)."""
    def each(f: Any) -> np.ndarray:
        return np.array([f(r.metrics) for r in results], dtype=float)

    return {
        "collisions_total": each(lambda m: m.collisions.sum()),
        "collisions_mean": each(lambda m: m.collisions.mean()),
        "steps_last": each(lambda m: m.steps[-last:].mean()),
        "steps_mean": each(lambda m: m.steps.mean()),
        "success": each(lambda m: m.reached[-last:].mean()),
        "interventions": each(lambda m: m.interventions.sum()),
        "back_moves": each(lambda m: m.back_moves.sum()),
    }


def _r(x: float) -> float:
    # rounded so that summary.json is stable text (and identical across platforms' last bits)
    return float(round(float(x), 6))


def _p(p: float) -> float:
    return float(f"{p:.6g}")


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


def claim(method: np.ndarray, baseline: np.ndarray) -> dict[str, Any]:
    """Is the method's measure smaller (better) than the baseline's? One-sided MWU."""
    res = mann_whitney_u(method, baseline, alternative="less")
    effect = -res.effect  # rank-biserial: +1 = every value of the method below every baseline's
    base = float(np.mean(baseline))
    return {
        "holds": bool(res.p_value < ALPHA and effect > 0),
        "p_value": _p(res.p_value),
        "effect": _r(effect),
        "method_mean": _r(np.mean(method)),
        "qlearning_mean": _r(base),
        "ratio": _r(np.mean(method) / base) if base != 0 else None,
        "test": f"Mann-Whitney U ({res.method}), one-sided, n={len(method)}+{len(baseline)}",
    }


def summarize(results: Mapping[str, Sequence[RunResult]], seeds: int, last: int,
              shields: Mapping[str, np.ndarray] | None = None,
              shortest: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, Any]:
    """summary.json: ``results`` maps ``world/start/method`` to its runs in seed order (random-walk
    runs have the start ``walk``); ``shields`` maps each rule method to its (256, 5) forbidden
    table; ``shortest`` each world to its shortest path
    (:func:`roughnav.experiments.navigation.shortest_decisions`), for the navigation metrics."""
    shields = dict(shields or {})
    learning = {c: rs for c, rs in results.items() if c.split("/")[1] != WALK}
    measures = {cond: run_measures(rs, last) for cond, rs in sorted(learning.items())}
    rule_methods = [m for m in RULE_METHODS
                    if any(c.endswith(f"/{m}") for c in learning)]
    summary: dict[str, Any] = {
        "seeds": seeds,
        "last_cycles": last,
        "conditions": {c: condition_stats(m) for c, m in measures.items()},
        "claims": {m: claims(measures, m) for m in rule_methods},
        "goals": {},
    }
    if shortest is not None:
        summary["navigation"] = navigation_summary(learning, last, shortest)
    for m in rule_methods:
        summary["goals"][m] = (learned_goals if m == "hybrid-learned" else faithful_goals)(
            summary["conditions"], measures, m)
    summary["false_alarms"] = {
        m: {cond.rsplit("/", 1)[0]: false_alarms(rs)
            for cond, rs in sorted(learning.items()) if cond.endswith(f"/{m}")}
        for m in rule_methods}
    summary["collision_price"] = {m: collision_price(measures, m) for m in rule_methods}
    walks = {c.rsplit("/", 1)[1]: random_walk(rs) for c, rs in sorted(results.items())
             if c.split("/")[1] == WALK}
    if walks:
        summary["random_walk"] = walks
    summary["diagnosis"] = {
        m: {cond.rsplit("/", 1)[0]: collision_coverage(rs, shields[m])
            for cond, rs in sorted(learning.items()) if cond.endswith("/qlearning")}
        for m in rule_methods if m in shields}
    summary["stalls"] = {}
    for cond, rs in sorted(learning.items()):
        method = cond.rsplit("/", 1)[1]
        if method == "qlearning":
            continue
        st = stalls(rs, last, shields.get(method))
        if st["seeds"]:
            summary["stalls"][cond] = st
    return summary


def claims(measures: Mapping[str, Any], method: str) -> dict[str, Any]:
    """The paper's three claims for one rule method against plain Q-learning."""
    out = {}
    for name, (text, where, measure) in CLAIMS.items():
        h, q = measures.get(f"{where}/{method}"), measures.get(f"{where}/qlearning")
        if h is None or q is None:
            out[name] = {"holds": False, "p_value": None, "effect": None, "claim": text,
                         "condition": where, "note": f"not run (needs {method} and qlearning)"}
            continue
        out[name] = {**claim(h[measure], q[measure]), "claim": text, "condition": where,
                     "measure": measure}
    return out


def _collision_goal(h: Mapping[str, Any], q: Mapping[str, Any], ratio_goal: float,
                    method: str) -> dict[str, Any]:
    ratio = (h["collisions_total_mean"] / q["collisions_total_mean"]
             if q["collisions_total_mean"] > 0 else None)
    return {
        "holds": bool(ratio is not None and ratio <= ratio_goal
                      and h["collisions_total_ci"][1] < q["collisions_total_ci"][0]),
        "ratio": None if ratio is None else _r(ratio),
        "goal": f"{method} <= {ratio_goal} x qlearning, CIs disjoint",
    }


def _success_goal(conditions: Mapping[str, Any], method: str | None,
                  goal: float) -> dict[str, Any]:
    """Success in the last cycles >= goal in every condition of ``method`` (None: of every
    method, as the faithful hybrid's goal was set)."""
    failing = {c: s["success_rate"] for c, s in conditions.items()
               if (method is None or c.endswith(f"/{method}")) and s["success_rate"] < goal}
    who = "every method" if method is None else method
    return {"holds": not failing, "below": failing,
            "goal": f"{who}: success rate >= {goal:.0%} in the last cycles, every condition"}


def faithful_goals(conditions: Mapping[str, Any], measures: Mapping[str, Any],
                   method: str) -> dict[str, Any]:
    """The faithful hybrid's goals: in the complex world (each start), collisions <= 0.2 x
    Q-learning's with disjoint intervals; steps over the last cycles not worse (not
    significantly greater by a one-sided MWU, and the mean not above Q-learning's interval);
    success >= 95% in every condition of every method."""
    out: dict[str, Any] = {}
    for start in GOAL_STARTS:
        h = conditions.get(f"complex/{start}/{method}")
        q = conditions.get(f"complex/{start}/qlearning")
        if h is None or q is None:
            continue
        out[f"complex/{start}/collisions"] = _collision_goal(
            h, q, FAITHFUL_GOALS["collision_ratio"], method)
        worse = mann_whitney_u(measures[f"complex/{start}/{method}"]["steps_last"],
                               measures[f"complex/{start}/qlearning"]["steps_last"],
                               alternative="greater")
        out[f"complex/{start}/steps"] = {
            "holds": bool(worse.p_value >= ALPHA
                          and h["steps_last20_mean"] <= q["steps_last20_ci"][1]),
            "method": h["steps_last20_mean"], "qlearning": q["steps_last20_mean"],
            "p_worse": _p(worse.p_value),
            "goal": f"{method} steps/cycle (last cycles) not significantly above qlearning's "
                    "and its mean within or below qlearning's interval",
        }
    out["success"] = _success_goal(conditions, None, FAITHFUL_GOALS["success"])
    return out


def learned_goals(conditions: Mapping[str, Any], measures: Mapping[str, Any],
                  method: str) -> dict[str, Any]:
    """The goals of the hybrid with learned rules, against plain Q-learning in the complex world
    (each start): collisions <= 0.2 x with disjoint intervals; steps per cycle over all cycles
    no more above Q-learning's than the oracle's are, plus 0.10 (a shield that never collides
    costs steps too; issue 19); steps per cycle over the last cycles <= 1.03 x; success >= 99%
    in every condition. Whether it learns faster than Q-learning is the paper's claim (b)."""
    g = LEARNED_GOALS
    out: dict[str, Any] = {}
    for start in GOAL_STARTS:
        h = conditions.get(f"complex/{start}/{method}")
        q = conditions.get(f"complex/{start}/qlearning")
        if h is None or q is None:
            continue
        out[f"complex/{start}/collisions"] = _collision_goal(h, q, g["collision_ratio"], method)
        ratio = h["steps_mean"] / q["steps_mean"]
        o = conditions.get(f"complex/{start}/oracle")
        oracle = None if o is None else o["steps_mean"] / q["steps_mean"]
        out[f"complex/{start}/steps_all"] = {
            "holds": None if oracle is None else bool(ratio <= oracle + g["oracle_margin"]),
            "ratio": _r(ratio), "oracle_ratio": None if oracle is None else _r(oracle),
            "goal": f"{method} steps/cycle over all cycles / qlearning's <= the oracle's + "
                    f"{g['oracle_margin']}",
        }
        last_ratio = h["steps_last20_mean"] / q["steps_last20_mean"]
        out[f"complex/{start}/steps_last"] = {
            "holds": bool(last_ratio <= g["last_ratio"]), "ratio": _r(last_ratio),
            "goal": f"{method} steps/cycle over the last cycles <= {g['last_ratio']} x "
                    "qlearning",
        }
    out["success"] = _success_goal(conditions, method, g["success"])
    return out


def false_alarms(runs: Sequence[RunResult]) -> dict[str, Any]:
    """The shield's verdicts against the geometry, summed over the runs: how many decisions the
    rules forbade all five actions at, and the share of them where some action was physically
    free; how many actions they forbade, and the share of those that were physically free
    (the oracle's exact swept-disk test, at the robot's pose of the decision)."""
    a = dict(zip(AUDIT_FIELDS, np.sum([r.audit for r in runs], axis=0).tolist(), strict=True))
    decisions = int(sum(int(r.metrics.steps.sum()) for r in runs))
    return {
        "decisions": decisions,
        "all_forbidden_decisions": a["all_forbidden"],
        "all_forbidden_share": _r(a["all_forbidden"] / decisions) if decisions else 0.0,
        "all_forbidden_with_free_share":
            _r(a["all_forbidden_free"] / a["all_forbidden"]) if a["all_forbidden"] else None,
        "forbidden_actions": a["forbidden"],
        "forbidden_free_share": _r(a["forbidden_free"] / a["forbidden"]) if a["forbidden"]
        else None,
    }


def collision_price(measures: Mapping[str, Any], method: str) -> dict[str, Any]:
    """Does the method "learn faster" once a collision costs something? Per run, the mean steps
    per cycle over all cycles plus ``k`` decisions per collision (k in COLLISION_PRICES), the
    method against Q-learning (ratio of means, one-sided MWU), in each world/start."""
    out: dict[str, Any] = {}
    for key in sorted({c.rsplit("/", 1)[0] for c in measures}):
        h, q = measures.get(f"{key}/{method}"), measures.get(f"{key}/qlearning")
        if h is None or q is None:
            continue
        per: dict[str, Any] = {}
        for k in COLLISION_PRICES:  # per cycle: decisions, plus k per collision
            ch = h["steps_mean"] + k * h["collisions_mean"]
            cq = q["steps_mean"] + k * q["collisions_mean"]
            res = mann_whitney_u(ch, cq, alternative="less")
            per[str(k)] = {"ratio": _r(ch.mean() / cq.mean()), "p_value": _p(res.p_value),
                           "faster": bool(res.p_value < ALPHA and ch.mean() < cq.mean())}
        out[key] = per
    return out


def random_walk(runs: Sequence[RunResult]) -> dict[str, Any]:
    """Uniform actions among those the shield allows, no learning: what the shield does to
    exploration. Per decision: collisions, back moves, interventions; per cycle: the share
    that reached the goal and the steps."""
    steps = np.concatenate([r.metrics.steps for r in runs])
    decisions = int(steps.sum())
    col = int(sum(int(r.metrics.collisions.sum()) for r in runs))
    back = int(sum(int(r.metrics.back_moves.sum()) for r in runs))
    inter = int(sum(int(r.metrics.interventions.sum()) for r in runs))
    reached = np.concatenate([r.metrics.reached for r in runs])
    return {
        "cycles": int(steps.size),
        "decisions": decisions,
        "collisions_per_100_decisions": _r(100 * col / decisions) if decisions else 0.0,
        "back_moves_per_100_decisions": _r(100 * back / decisions) if decisions else 0.0,
        "restricted_share": _r(inter / decisions) if decisions else 0.0,
        "reached_share": _r(float(reached.mean())) if reached.size else 0.0,
        "steps_per_cycle": _r(float(steps.mean())) if steps.size else 0.0,
    }


def stalls(runs: Sequence[RunResult], last: int,
           forbidden: np.ndarray | None = None) -> dict[str, Any]:
    """Seeds (by position) that reach the goal in fewer than half of the last cycles, with their
    back moves per cycle there and the states they spend most decisions in (over the whole run:
    a stalled cycle takes the step limit, so its states dominate), with what the shield forbids
    in each."""
    from roughnav.sim.config import N_ACTIONS
    from roughnav.sim.state import describe, unflatten

    out = []
    for i, r in enumerate(runs):
        m = r.metrics
        if m.reached[-last:].mean() < STALL_SUCCESS:
            visits = r.visit_table.sum(axis=1)
            top = np.argsort(-visits, kind="stable")[:3]
            states = []
            for s in top:
                if visits[s] == 0:
                    continue
                f = [] if forbidden is None else [int(a) for a in np.flatnonzero(forbidden[s])]
                states.append({"state": describe(unflatten(int(s))),
                               "share": _r(visits[s] / visits.sum()),
                               "forbidden": f, "all_forbidden": len(f) == N_ACTIONS})
            out.append({"seed": i, "success": _r(float(m.reached[-last:].mean())),
                        "back_moves_per_cycle": _r(float(m.back_moves[-last:].mean())),
                        "collisions_per_cycle": _r(float(m.collisions[-last:].mean())),
                        "states": states})
    stuck = {x["seed"] for x in out}
    rest = [float(r.metrics.steps[-last:].mean()) for i, r in enumerate(runs) if i not in stuck]
    return {"seeds": out, "of": len(runs),
            "steps_last_other_seeds": _r(float(np.mean(rest))) if rest else None}


def collision_coverage(runs: Sequence[RunResult], forbidden: np.ndarray) -> dict[str, Any]:
    """Where plain Q-learning collides, seen through a shield: the share of its collisions made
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
