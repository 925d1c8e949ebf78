"""Which simulator ``action_frame`` learns: ``goal`` (turns relative to the goal bearing) or
``heading`` (turns relative to the current heading), measured with the experiments' learner.

For each frame and method, over seeds: the simple world from scratch (150 cycles) and the complex
world from scratch (300 cycles); success rate and steps per cycle over the last 20 cycles, total
collisions. Three variants:

* ``goal``   / zones ``goal``:    the experiments' default (turns and sonar zones both face the
  goal bearing);
* ``goal``   / zones ``heading``: the simulator's own zones (relative to the heading);
* ``heading``/ zones ``heading``: everything relative to the heading (the observation then carries
  no bearing to the goal, only its distance).

    python benchmarks/action_frame.py [--seeds 10] [--methods qlearning,hybrid]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from roughnav.agents.qlearning import QLearner
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.runs import RunSpec
from roughnav.sim.shield import Shield
from roughnav.sim.world import load_world

VARIANTS = (("goal", "action"), ("goal", "heading"), ("heading", "action"))
PROTOCOL = (("simple", 150), ("complex", 300))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--methods", default="qlearning,hybrid")
    args = ap.parse_args()
    base = ExperimentConfig()
    shield = Shield.from_source(base.rules, base.shield_domain)
    worlds = {name: load_world(name) for name, _ in PROTOCOL}
    print(f"{args.seeds} seeds; success and steps/cycle over the last 20 cycles, mean [min, max]"
          " over seeds; total collisions")
    print(f"{'action frame':>12} {'zones':>8} {'method':>10} {'world':>8} {'success':>18} "
          f"{'steps/cycle':>22} {'collisions':>11}")
    best: dict[str, tuple[float, str]] = {}
    for frame, zones in VARIANTS:
        sim = base.sim_config().replace(action_frame=frame, zone_frame=zones)
        learner = base.learner
        for method in args.methods.split(","):
            for world, cycles in PROTOCOL:
                succ, steps, coll = [], [], []
                for seed in range(args.seeds):
                    rng = RunSpec(world, "scratch", method, seed, cycles).rng()
                    m = QLearner(learner, method, shield, sim).fit(
                        worlds[world], cycles, rng).metrics_
                    succ.append(m.reached[-20:].mean())
                    steps.append(m.steps[-20:].mean())
                    coll.append(m.collisions.sum())
                s, t = np.array(succ), np.array(steps)
                print(f"{frame:>12} {zones:>8} {method:>10} {world:>8} "
                      f"{100 * s.mean():5.0f}% [{100 * s.min():3.0f}, {100 * s.max():3.0f}]  "
                      f"{t.mean():7.1f} [{t.min():5.0f}, {t.max():5.0f}] {np.mean(coll):11.0f}",
                      flush=True)
                key = f"{method}/{world}"
                score = s.mean() - t.mean() / 1e4  # success first, then fewer steps
                if key not in best or score > best[key][0]:
                    best[key] = (score, f"{frame}/{zones}")
    print("best (success, then steps):",
          ", ".join(f"{k}: {v[1]}" for k, v in sorted(best.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
