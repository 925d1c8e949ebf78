"""Does the learned shield hold on worlds its training never saw?

The rules of ``hybrid-learned`` are learned once, exactly as ``roughnav reproduce`` learns them
(plain Q-learning practising in random training worlds of the training stream, then the rough-set
reduction), and the ablations from the same experience. Then every method learns, ``--seeds``
runs each, in ``--worlds`` generator worlds drawn from an evaluation stream of their own
(:data:`EVALUATION_STREAM`: disjoint by construction from the training worlds and from the
validation worlds, which are further indices of the training stream), ``n_circles`` drawn from
8..26 so that sparse and dense worlds both occur, and in the built-in complex world; from
scratch, and continued from the method's own simple-world Q-table (``transfer``, as
``roughnav reproduce``). ``--validation`` evaluates on validation worlds instead: the place to
choose the rule learning's parameters (levels K, ε, the fallback) without looking at the
evaluation worlds.

Per world and start: the share of the oracle's collision reduction each method captures,
(Q - M) / (Q - oracle) on the mean total collisions; steps per cycle over all cycles and the last
20 against Q-learning and the oracle; success in the last 20 cycles; stalled runs (success below
50% in the last 20 cycles); steps per cycle priced with collisions (each collision k = 5 extra
decisions); the exact shortest path over the robot's moves (:mod:`roughnav.sim.planning`) and
the straight-line bound; then the worst case and the median over worlds, and which goals hold.

    python benchmarks/generalization.py [--worlds 30] [--seeds 10] [--workers 2]
        [--validation] [--markdown table.md] [--levels K] [--epsilon E] [--variants ...]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time
import zlib
from dataclasses import replace
from typing import Any

import numpy as np

from roughnav.agents.qlearning import QLearner
from roughnav.agents.rule_learning import TRAINING_STREAM, learn_rules
from roughnav.experiments.config import ExperimentConfig
from roughnav.sim.planning import shortest_path
from roughnav.sim.world import load_world, random_world

#: the evaluation worlds' stream: SeedSequence([EVALUATION_STREAM, i]) draws world i
EVALUATION_STREAM = zlib.crc32(b"roughnav evaluation worlds")
LAST = 20
PRICE = 5
CIRCLES = (8, 26)
#: the learned shield's variants: name -> changes to the default RuleLearningConfig
VARIANTS: dict[str, dict[str, Any]] = {
    "learned": {},
    "zones": {"conditions": "zones"},
    "uniform": {"spacing": "uniform", "levels": 8},  # the sonar levels before geometric ones
    "no-online": {"online": False},
    "dead-ends": {"dead_ends": True},
    "loop-breaker": {"loop_breaker": True},
    "no-rounds": {"rounds": 0},
    "mirror": {"mirror": True},
    "back": {"fallback": "back"},
    "retreat_yield": {"fallback": "retreat_yield"},
    "yield": {"fallback": "yield"},
    # the learned shield before issue 19: the paper's zones, retreat_yield, nothing online
    "previous": {"conditions": "zones", "fallback": "retreat_yield", "online": False,
                 "rounds": 0},
}
GOALS = {"capture": 0.90, "success": 0.99, "last": 1.03, "oracle_margin": 0.10}


def worlds_of(n: int, sim: Any, validation: bool) -> dict[str, Any]:
    worlds: dict[str, Any] = {} if validation else {
        "complex": load_world("complex", robot_radius=sim.robot_radius)}
    for i in range(1, n + 1):
        rng = (np.random.default_rng([TRAINING_STREAM, 0, 1_000_000 + i]) if validation
               else np.random.default_rng([EVALUATION_STREAM, i]))
        name = f"{'validation' if validation else 'eval'}-{i}"
        worlds[name] = random_world(rng, n_circles=int(rng.integers(CIRCLES[0], CIRCLES[1] + 1)),
                                    robot_radius=sim.robot_radius,
                                    goal_tol=sim.goal_tolerance, name=name)
    return worlds


_STATE: dict[str, Any] = {}


def _init(state: dict[str, Any]) -> None:
    _STATE.update(state)


def _run(job: tuple[str, str, str, int, int]) -> tuple[tuple[str, str, str, int], Any]:
    """One run: (world, start, variant, seed, cycles) -> its per-cycle metrics."""
    world, start, variant, seed, cycles = job
    cfg = _STATE["cfg"]
    method = variant if variant in ("qlearning", "oracle") else "hybrid-learned"
    shield = _STATE["shields"].get(variant)
    q_init = None
    rng = np.random.default_rng([seed, zlib.crc32(f"{world}/{start}/{variant}".encode())])
    if start == "transfer":
        simple = QLearner(cfg.learner, method, shield, _STATE["sim"]).fit(
            _STATE["simple"], cfg.simple_cycles,
            np.random.default_rng([seed, zlib.crc32(f"simple/{variant}".encode())]))
        q_init = simple.q_table_
    fit = QLearner(cfg.learner, method, shield, _STATE["sim"]).fit(
        _STATE["worlds"][world], cycles, rng, q_init=q_init)
    return (world, start, variant, seed), fit.metrics_


def measures(ms: list[Any]) -> dict[str, np.ndarray]:
    return {
        "collisions": np.array([m.collisions.sum() for m in ms], dtype=float),
        "steps_all": np.array([m.steps.mean() for m in ms]),
        "steps_last": np.array([m.steps[-LAST:].mean() for m in ms]),
        "success": np.array([m.reached[-LAST:].mean() for m in ms]),
        "priced": np.array([(m.steps + PRICE * m.collisions).mean() for m in ms]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worlds", type=int, default=30, help="random evaluation worlds (>= 30)")
    ap.add_argument("--seeds", type=int, default=10, help="runs per world, start and method")
    ap.add_argument("--cycles", type=int, default=300, help="learning cycles per run")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--validation", action="store_true",
                    help="validation worlds of the training stream instead")
    ap.add_argument("--starts", nargs="+", default=["scratch", "transfer"])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS))
    ap.add_argument("--levels", type=int, default=None, help="sonar levels K (default: the "
                    "configuration's)")
    ap.add_argument("--epsilon", type=float, default=None)
    ap.add_argument("--threshold", type=float, default=None)
    ap.add_argument("--rounds", type=int, default=None)
    ap.add_argument("--markdown", default=None, help="write the per-world table here")
    args = ap.parse_args()

    cfg = ExperimentConfig()
    sim = cfg.sim_config()
    changes = {k: v for k, v in (("levels", args.levels), ("epsilon", args.epsilon),
                                 ("threshold", args.threshold), ("rounds", args.rounds))
               if v is not None}
    base = replace(cfg.learned_rules, **changes)
    t0 = time.perf_counter()
    shields = {name: learn_rules(replace(base, **VARIANTS[name]), cfg.learner, sim).shield()
               for name in args.variants}
    t_rules = time.perf_counter() - t0
    worlds = worlds_of(args.worlds, sim, args.validation)
    t0 = time.perf_counter()
    paths = {w: shortest_path(world, sim) for w, world in worlds.items()}
    t_paths = time.perf_counter() - t0
    methods = ["qlearning", "oracle", *args.variants]
    jobs = [(w, s, m, seed, args.cycles) for w in worlds for s in args.starts for m in methods
            for seed in range(args.seeds)]
    state = {"cfg": cfg, "sim": sim, "shields": shields, "worlds": worlds,
             "simple": load_world(cfg.simple_world, robot_radius=sim.robot_radius)}
    results: dict[tuple[str, str, str], list[Any]] = {}
    t0 = time.perf_counter()
    with mp.get_context("fork").Pool(args.workers, _init, (state,)) as pool:
        for i, (key, metrics) in enumerate(pool.imap_unordered(_run, jobs, chunksize=4)):
            results.setdefault(key[:3], []).append((key[3], metrics))
            print(f"\r{i + 1}/{len(jobs)} runs", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    t_runs = time.perf_counter() - t0
    print(f"rules learned in {t_rules:.1f} s; shortest paths in {t_paths:.1f} s; {len(jobs)} "
          f"runs in {t_runs:.0f} s on {args.workers} workers; "
          f"{'validation' if args.validation else 'evaluation'} worlds; shield "
          f"{base.conditions}, K = {base.levels}, ε = {base.epsilon}, threshold "
          f"{base.threshold}, rounds {base.rounds}, dead ends {base.dead_ends}, mirror {base.mirror}")

    head = ("| world | start | Q collisions | method | capture | steps all / Q | oracle's | "
            "steps last 20 / Q | success | oracle success | stalled | priced (k=5) / Q | "
            "shortest path | Q last 20 |" + NAV_HEAD)
    lines = [head, "|---" * (14 + NAV_HEAD.count("|")) + "|"]
    summary: dict[str, dict[str, list[float]]] = {m: {} for m in args.variants}
    fails: dict[str, dict[str, int]] = {m: {} for m in args.variants}
    for w in worlds:
        for s in args.starts:
            ms = {m: measures([x for _, x in sorted(results[(w, s, m)], key=lambda t: t[0])])
                  for m in methods}
            q, o = ms["qlearning"], ms["oracle"]
            qc, oc = q["collisions"].mean(), o["collisions"].mean()
            o_ratio = o["steps_all"].mean() / q["steps_all"].mean()
            o_success = o["success"].mean()
            for m in args.variants:
                h = ms[m]
                capture = (qc - h["collisions"].mean()) / (qc - oc) if qc > oc else 1.0
                steps = h["steps_all"].mean() / q["steps_all"].mean()
                last = h["steps_last"].mean() / q["steps_last"].mean()
                success = h["success"].mean()
                stalled = int((h["success"] < 0.5).sum())
                priced = h["priced"].mean() / q["priced"].mean()
                ok = {"capture": capture >= GOALS["capture"],
                      "steps_all": steps <= o_ratio + GOALS["oracle_margin"]}
                if o_success >= 0.95:
                    ok["success"] = success >= GOALS["success"]
                    ok["last"] = last <= GOALS["last"]
                    ok["stalls"] = stalled == 0
                for k, good in ok.items():
                    fails[m][k] = fails[m].get(k, 0) + (not good)
                for k, v in (("capture", capture), ("steps_all", steps),
                             ("steps_all_minus_oracle", steps - o_ratio), ("last", last),
                             ("success", success), ("stalled", stalled), ("priced", priced)):
                    summary[m].setdefault(k, []).append(v)
                sp = paths[w]
                lines.append(
                    f"| {w} | {s} | {qc:.0f} | {m} | {_mark(f'{100 * capture:.0f}%', ok['capture'])}"
                    f" | {_mark(f'{steps:.2f}', ok['steps_all'])} | {o_ratio:.2f} | "
                    f"{_mark(f'{last:.2f}', ok.get('last', True))} | "
                    f"{_mark(f'{100 * success:.0f}%', ok.get('success', True))} | "
                    f"{100 * o_success:.0f}% | {_mark(str(stalled), ok.get('stalls', True))} | "
                    f"{priced:.2f} | {sp.decisions} (bound {sp.lower_bound}) | "
                    f"{q['steps_last'].mean():.1f} |"
                    + nav_cells([x for _, x in sorted(results[(w, s, m)], key=lambda t: t[0])],
                                sp.decisions))
    table = "\n".join(lines)
    print(table)
    n = len(worlds) * len(args.starts)
    print(f"\nover {len(worlds)} worlds x {len(args.starts)} starts ({n} cases), {args.seeds} "
          "seeds each:")
    for m in args.variants:
        sm = summary[m]
        print(f"- {m}: capture worst {100 * min(sm['capture']):.0f}%, median "
              f"{100 * np.median(sm['capture']):.0f}%; steps all / Q worst "
              f"{max(sm['steps_all']):.2f}, median {np.median(sm['steps_all']):.2f} (minus the "
              f"oracle's: worst {max(sm['steps_all_minus_oracle']):+.2f}, median "
              f"{np.median(sm['steps_all_minus_oracle']):+.2f}); last 20 / Q worst "
              f"{max(sm['last']):.2f}; success worst {100 * min(sm['success']):.0f}%; stalled "
              f"runs {int(sum(sm['stalled']))}; priced (k={PRICE}) / Q median "
              f"{np.median(sm['priced']):.2f}; goals missed in: "
              + (", ".join(f"{k} {v}/{n}" for k, v in fails[m].items() if v) or "none"))
    if args.markdown:
        from pathlib import Path

        Path(args.markdown).write_text(table + "\n", encoding="utf-8")


#: the navigation metrics' columns (issue 24), added to each method's row by nav_cells
NAV_HEAD = " SPL last 20 | min clearance (m) |"


def nav_cells(ms: list[Any], shortest: int) -> str:
    """SPL over the last cycles against the world's shortest path (in decisions) and the
    smallest clearance of any cycle, over a method's runs (roughnav.experiments.navigation)."""
    from roughnav.experiments.navigation import cycle_metrics

    per = [cycle_metrics(m, shortest) for m in ms]
    spl = np.mean([p["spl"][-LAST:].mean() for p in per])
    gap = min(float(p["min_clearance"].min()) for p in per)
    return f" {spl:.3f} | {gap:.3f} |"


def _mark(text: str, good: bool) -> str:
    return text if good else f"**{text}**"


if __name__ == "__main__":
    main()
