"""How finely must the learned shield see the sonars? Offline recall and false alarms of the
sonar levels (issue 19), on validation worlds of the training stream only.

For each layout of the sonar levels (K equal widths, or K geometric levels, each half as wide as
the next), the rules are learned as ``roughnav reproduce`` learns them, but from plain
Q-learning's practice alone (no practice rounds under the shield, so that every layout is judged
on the same kind of decisions): a decision log in the training worlds, one table per action, its
greedy ε-reduct, its minimal certain rules for ``blocked``. Then plain Q-learning practises in
the validation worlds (``SeedSequence([TRAINING_STREAM, 0, 1_000_000 + i])``, the worlds
``benchmarks/generalization.py --validation`` uses), and every move it makes is checked against
the rules: of the moves that collided, the share the rules forbid (recall); of those that did
not, the share they forbid (false alarms: a move forbidden for nothing, a detour or a back-off
where the oracle would go on). The evaluation worlds are never looked at.

    python benchmarks/shield_levels.py [--validation-worlds 12]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from roughnav.agents.rule_learning import (
    TRAINING_STREAM,
    collect_experience,
    reduce_sonar_experience,
)
from roughnav.experiments.config import ExperimentConfig
from roughnav.sim.config import N_ACTIONS
from roughnav.sim.sonar_shield import level_cells, value_index
from roughnav.sim.state import (
    SHIELD_ATTRIBUTES,
    SONAR_ATTRIBUTES,
    decode_shield_keys,
    level_edges,
)
from roughnav.sim.world import random_world

LAYOUTS = [("uniform", k) for k in (5, 6, 8, 10, 16)] + [("geometric", k) for k in (4, 5, 6, 7)]
CIRCLES = (8, 26)  # as the generalisation benchmark's worlds


def validation_worlds(n: int, sim: object) -> list[object]:
    out = []
    for i in range(1, n + 1):
        rng = np.random.default_rng([TRAINING_STREAM, 0, 1_000_000 + i])
        out.append(random_world(rng, n_circles=int(rng.integers(CIRCLES[0], CIRCLES[1] + 1)),
                                robot_radius=sim.robot_radius,  # type: ignore[attr-defined]
                                goal_tol=sim.goal_tolerance,  # type: ignore[attr-defined]
                                name=f"validation-{i}"))
    return out


def forbidden_by(rules: object, values: np.ndarray, moves: np.ndarray, edges: np.ndarray,
                 d_r: float) -> np.ndarray:
    """bool per logged decision: do the rules forbid the move made?"""
    out = np.zeros(values.shape[0], dtype=np.bool_)
    for rule in rules.rules:  # type: ignore[attr-defined]
        hit = np.isin(moves, list(rule.decisions))
        for attr, label in rule.conditions:
            j = SHIELD_ATTRIBUTES.index(attr)
            if attr in SONAR_ATTRIBUTES:
                cells = level_cells(attr, label, edges, d_r)
                hit &= (values[:, j] >= cells.start) & (values[:, j] < cells.stop)
            else:
                hit &= values[:, j] == value_index(attr, label)
        out |= hit
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--validation-worlds", type=int, default=12)
    args = ap.parse_args()
    cfg = ExperimentConfig()
    sim = cfg.sim_config()
    worlds = validation_worlds(args.validation_worlds, sim)
    print(f"{'layout':<14} {'levels (m)':<58} {'rules':>6} {'recall':>7} {'false alarms':>13}"
          f" {'s':>5}")
    for spacing, k in LAYOUTS:
        t0 = time.perf_counter()
        rl = replace(cfg.learned_rules, spacing=spacing, levels=k, rounds=0)
        learned = reduce_sonar_experience(collect_experience(rl, cfg.learner, sim), rl, sim.d_r)
        val = collect_experience(rl, cfg.learner, sim, worlds=worlds)
        layout = level_edges(k, sim.d_r, spacing)
        # the shield reads its levels from the rules' labels, which may merge levels no rule
        # tells apart: the log is read at the layout, then each level mapped to the rules' cell
        edges = learned.sonar.edges_for(sim.d_r)
        values = decode_shield_keys(val.log_keys, k)
        ends = np.r_[0.0, layout]
        cell = np.searchsorted(edges, ends, side="right")
        values[:, :9] = cell[values[:, :9]]
        sel = val.log_moves < N_ACTIONS
        forbid = forbidden_by(learned.rules, values[sel], val.log_moves[sel], edges, sim.d_r)
        hit = val.log_collided[sel]
        recall = forbid[hit].mean()
        alarms = forbid[~hit].mean()
        labels = ", ".join(f"{e:g}" for e in layout)
        print(f"{spacing + ' ' + str(k):<14} {labels:<58} {len(learned.rules.rules):>6} "
              f"{recall:>7.3f} {alarms:>13.3f} {time.perf_counter() - t0:>5.1f}", flush=True)


if __name__ == "__main__":
    main()
