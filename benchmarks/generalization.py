"""Do rules learned from experience hold on worlds their training never saw?

The rules of ``hybrid-learned`` are learned once, exactly as ``roughnav reproduce`` learns them
(plain Q-learning practising in random training worlds drawn from the training stream, then a
rough-set reduction). Then the four methods learn from scratch, ``--seeds`` runs each, in
``--worlds`` generator worlds that no training saw (``random_world(default_rng(N),
n_circles=18)`` for N = 1, 2, ...: the worlds of ``roughnav world random --seed N --circles 18``),
and in the built-in complex world. Per world the goals of issue 9 are printed as ratios to
plain Q-learning, for both rule methods, and their worst case over the worlds; ``--markdown``
writes the table for docs/experiments.md.

    python benchmarks/generalization.py [--worlds 12] [--seeds 10] [--cycles 300] [--workers 2]
        [--markdown table.md]

The goals (hybrid-learned against Q-learning): collisions <= 0.2x with disjoint 95% intervals,
success in the last 20 cycles >= 99%, steps per cycle over all cycles <= 0.85x with a one-sided
p < 0.01, steps per cycle over the last 20 cycles <= 1.03x.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from roughnav.agents.methods import DEFAULT_METHODS, RULE_METHODS
from roughnav.agents.rule_learning import RuleLearningConfig, learn_rules
from roughnav.experiments.analysis import LEARNED_GOALS, condition_stats, run_measures
from roughnav.experiments.backends import Task, make_backend, run_all
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.runs import RunContext, RunResult, RunSpec
from roughnav.experiments.stats import mann_whitney_u
from roughnav.sim.config import SimConfig
from roughnav.sim.shield import Shield
from roughnav.sim.world import load_world, random_world

CIRCLES = 18
LAST = 20


def evaluation_worlds(n: int, sim: SimConfig, validation: bool = False) -> dict[str, object]:
    """The complex world and ``n`` random worlds of the generator; with ``validation``, instead
    of the random worlds a user makes, more worlds of the training stream (indices beyond any
    training world's): a place to choose the rule learning's parameters without looking at the
    evaluation worlds."""
    from roughnav.agents.rule_learning import TRAINING_STREAM

    worlds: dict[str, object] = {"complex": load_world("complex", robot_radius=sim.robot_radius)}
    for seed in range(1, n + 1):
        rng = (np.random.default_rng([TRAINING_STREAM, 0, 1_000_000 + seed]) if validation
               else np.random.default_rng(seed))
        name = f"{'validation' if validation else 'random'}-{seed}"
        worlds[name] = random_world(rng, n_circles=CIRCLES, robot_radius=sim.robot_radius,
                                    goal_tol=sim.goal_tolerance, name=name)
    return worlds


def verdicts(runs: dict[str, list[RunResult]], world: str, method: str) -> dict[str, float]:
    """The goals' ratios of one rule method against Q-learning in one world."""
    q = run_measures(runs[f"{world}/scratch/qlearning"], LAST)
    h = run_measures(runs[f"{world}/scratch/{method}"], LAST)
    qs, hs = condition_stats(q), condition_stats(h)
    col = hs["collisions_total_mean"] / max(qs["collisions_total_mean"], 1e-9)
    return {
        "collisions": col,
        "disjoint": float(hs["collisions_total_ci"][1] < qs["collisions_total_ci"][0]),
        "steps_all": hs["steps_mean"] / qs["steps_mean"],
        "p_faster": mann_whitney_u(h["steps_mean"], q["steps_mean"], "less").p_value,
        "steps_last": hs["steps_last20_mean"] / qs["steps_last20_mean"],
        "success": hs["success_rate"],
        "q_success": qs["success_rate"],
        "q_collisions": qs["collisions_total_mean"],
        # how much a shield could take off Q-learning's steps at most: its steps over all cycles
        # over its own final (last 20 cycles) path; below 1 / 0.85 = 1.18 the steps goal asks a
        # method to average, from its first cycle, less than the path Q-learning converges to
        "q_all_over_last": qs["steps_mean"] / qs["steps_last20_mean"],
        "q_steps": qs["steps_mean"],
        **oracle(runs, world, qs),
    }


def oracle(runs: dict[str, list[RunResult]], world: str, qs: dict[str, Any]) -> dict[str, float]:
    """The perfect one-step shield (no collision at all) in the same world: its success and its
    steps over all cycles against Q-learning's."""
    key = f"{world}/scratch/oracle"
    if key not in runs:
        return {"oracle_success": float("nan"), "oracle_steps_all": float("nan")}
    o = condition_stats(run_measures(runs[key], LAST))
    return {"oracle_success": o["success_rate"], "oracle_steps_all": o["steps_mean"] / qs["steps_mean"]}


def straight_line(world: Any, sim: SimConfig) -> int:
    """The fewest decisions any method can take to the goal: every decision moves the robot by
    at most one step, and the goal is reached within ``goal_tol`` of its centre. Where this is
    above 0.85 of Q-learning's mean steps, no method can meet the steps goal there."""
    (gx, gy, _), (sx, sy, _) = world.goal, world.start
    return math.ceil(max(0.0, math.hypot(gx - sx, gy - sy) - sim.goal_tolerance) / sim.step_length)


def meets(v: dict[str, float]) -> dict[str, bool]:
    g = LEARNED_GOALS
    return {"collisions": v["collisions"] <= g["collision_ratio"] and bool(v["disjoint"]),
            "steps_all": v["steps_all"] <= g["steps_ratio"] and v["p_faster"] < g["steps_p"],
            "steps_last": v["steps_last"] <= g["last_ratio"],
            "success": v["success"] >= g["success"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worlds", type=int, default=12, help="random evaluation worlds (>= 10)")
    ap.add_argument("--seeds", type=int, default=10, help="runs per world and method (>= 10)")
    ap.add_argument("--cycles", type=int, default=300, help="learning cycles per run")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--markdown", type=Path, default=None, help="write the table here")
    ap.add_argument("--validation", action="store_true",
                    help="evaluate on held-out worlds of the training stream instead")
    ap.add_argument("--threshold", type=float, default=RuleLearningConfig().threshold)
    ap.add_argument("--min-visits", type=int, default=RuleLearningConfig().min_visits)
    args = ap.parse_args()

    cfg = ExperimentConfig()
    sim = cfg.sim_config()
    t0 = time.perf_counter()
    learned = learn_rules(RuleLearningConfig(threshold=args.threshold,
                                             min_visits=args.min_visits), cfg.learner, sim)
    t_rules = time.perf_counter() - t0
    shields = {"hybrid": Shield.from_source(cfg.rules, cfg.shield_domain),
               "hybrid-learned": Shield(learned.forbidden, "learned")}
    worlds = evaluation_worlds(args.worlds, sim, args.validation)
    ctx = RunContext(worlds, cfg.learner, sim, shields)
    tasks = [Task(RunSpec(w, "scratch", m, seed, args.cycles))
             for w in worlds for m in DEFAULT_METHODS for seed in range(args.seeds)]
    runs: dict[str, list[RunResult]] = {}
    t0 = time.perf_counter()
    backend = make_backend("local", ctx, args.workers)
    done = [0]

    def store(r: RunResult) -> None:
        runs.setdefault(r.spec.condition, []).append(r)
        done[0] += 1
        print(f"\r{done[0]}/{len(tasks)} runs", end="", file=sys.stderr, flush=True)

    try:
        run_all(backend, tasks, {}, store)
    finally:
        backend.close()
    print(file=sys.stderr)
    for rs in runs.values():
        rs.sort(key=lambda r: r.spec.seed)
    t_runs = time.perf_counter() - t0

    print(f"rules learned in {t_rules:.1f} s ({learned.summary()['restricted_states']} states "
          f"restricted, reduct {{{', '.join(learned.reduct)}}}); {len(tasks)} runs in "
          f"{t_runs:.0f} s on {args.workers} workers")
    lines = ["| world | Q-learning collisions | method | collisions / Q | steps all / Q (p) | "
             "steps last 20 / Q | success | Q success | oracle success | oracle steps all / Q | "
             "Q steps all / Q steps last 20 | straight line / Q steps all |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    worst: dict[str, dict[str, float]] = {m: {} for m in RULE_METHODS}
    held: dict[str, dict[str, int]] = {m: {} for m in RULE_METHODS}
    for w in worlds:
        for m in RULE_METHODS:
            v = verdicts(runs, w, m)
            ok = meets(v)
            for k, good in ok.items():
                held[m][k] = held[m].get(k, 0) + good
            for k in ("collisions", "steps_all", "steps_last"):
                worst[m][k] = max(worst[m].get(k, 0.0), v[k])
            worst[m]["success"] = min(worst[m].get("success", 1.0), v["success"])

            def mark(text: str, good: bool) -> str:
                return text if good else f"**{text}**"

            col = mark(f"{v['collisions']:.2f}", ok["collisions"])
            steps = mark(f"{v['steps_all']:.2f} ({v['p_faster']:.2g})", ok["steps_all"])
            last = mark(f"{v['steps_last']:.2f}", ok["steps_last"])
            succ = mark(f"{100 * v['success']:.0f}%", ok["success"])
            lines.append(f"| {w} | {v['q_collisions']:.0f} | {m} | {col} | {steps} | {last} | "
                         f"{succ} | {100 * v['q_success']:.0f}% | "
                         f"{100 * v['oracle_success']:.0f}% | {v['oracle_steps_all']:.2f} | "
                         f"{v['q_all_over_last']:.2f} | "
                         f"{straight_line(worlds[w], sim) / v['q_steps']:.2f} |")
    table = "\n".join(lines)
    print(table)
    n = len(worlds)
    for m in RULE_METHODS:
        wst = worst[m]
        print(f"{m}: worst over {n} worlds: collisions {wst['collisions']:.2f}x, steps all "
              f"{wst['steps_all']:.2f}x, steps last {wst['steps_last']:.2f}x, success "
              f"{100 * wst['success']:.0f}%; goals met in: "
              + ", ".join(f"{k} {held[m][k]}/{n}" for k in ("collisions", "steps_all",
                                                           "steps_last", "success")))
    if args.markdown is not None:
        args.markdown.write_text(table + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
