"""Soak: 10^6 environment steps of learning in one process, resident memory steady
(issue 5, "Long runs": < 5% growth after warm-up).

The learner is run as ``roughnav train``/``reproduce`` run it: repeated ``QLearner.fit`` calls
on the built-in complex world, each continuing from the previous Q-table (a long learning run
cut into pieces), cycling through Q-learning, the rough-set hybrid and the oracle shield, with
paths recorded, so that every per-call allocation (the compiled loop's arguments, metrics,
trajectories, the collision table) is made again and again. ``--gym`` runs the same number of
steps through the Gymnasium environment instead (``gym.make``, ``reset``, ``step``, a tabular
Q-learning update in Python, the shield's mask), the way an outside library drives it.

Resident memory (VmRSS of /proc/self/status) is sampled after a warm-up of ``--warmup`` steps
(compiled code loaded, caches filled) and then every 10% of the run; growth = (end - warm-up) /
warm-up.

    python benchmarks/bench_soak.py [--steps 1000000] [--warmup 100000] [--gym]
"""

from __future__ import annotations

import argparse
import gc
import resource
import sys
import time
from collections.abc import Callable

import numpy as np

GOAL_GROWTH = 0.05


def rss_bytes() -> int:
    """Resident set size now (VmRSS), in bytes."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # peak, not current


def learner_chunks(cycles: int) -> Callable[[], int]:
    """One call = one fit of ``cycles`` cycles, continuing the Q-table; returns its steps."""
    from roughnav.agents.qlearning import QLearner
    from roughnav.experiments.config import ExperimentConfig
    from roughnav.sim.shield import Shield
    from roughnav.sim.world import load_world

    cfg = ExperimentConfig()
    sim = cfg.sim_config()
    world = load_world(cfg.complex_world, robot_radius=sim.robot_radius)
    shield = Shield.from_source(cfg.rules, cfg.shield_domain)
    rng = np.random.default_rng(0)
    methods = ("qlearning", "hybrid", "oracle")
    state = {"call": 0, "q": {m: None for m in methods}}

    def one() -> int:
        k = state["call"]
        state["call"] = k + 1
        method = methods[k % len(methods)]
        learner = QLearner(cfg.learner, method, shield if method == "hybrid" else None, sim)
        learner.fit(world, cycles, rng, q_init=state["q"][method], record=(0, cycles - 1),
                    schedule_offset=(k // len(methods)) * cycles)
        state["q"][method] = learner.q_table_
        return int(learner.metrics_.steps.sum())

    return one


def gym_chunks(episodes: int) -> Callable[[], int]:
    """One call = ``episodes`` episodes through the Gymnasium API with the shield's mask and a
    tabular Q-learning update in Python; returns its steps."""
    import gymnasium as gym

    import roughnav  # noqa: F401  (registers the environments)
    from roughnav.roughsets.paper import paper_rules

    env = gym.make("roughnav:Nav-complex-v0", shield=paper_rules())
    rng = np.random.default_rng(0)
    q = np.zeros((4, 4, 4, 4, 5))
    state = {"episode": 0}

    def one() -> int:
        steps = 0
        for _ in range(episodes):
            obs, info = env.reset(seed=state["episode"])
            state["episode"] += 1
            temperature = max(0.05, 5.0 * 0.97 ** (state["episode"] // 10))
            done = False
            while not done:
                s = tuple(obs)
                mask = info["action_mask"].astype(bool)
                if not mask.any():
                    mask[:] = True  # the env backs off by itself; any action is ignored
                z = np.where(mask, q[s] / temperature, -np.inf)
                p = np.exp(z - z.max())
                a = int(rng.choice(5, p=p / p.sum()))
                obs, reward, terminated, truncated, info = env.step(a)
                target = reward if terminated else reward + 0.9 * q[tuple(obs)].max()
                q[s][a] += 0.5 * (target - q[s][a])
                done = terminated or truncated
                steps += 1
        return steps

    return one


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--warmup", type=int, default=100_000)
    ap.add_argument("--cycles", type=int, default=20, help="cycles per fit call (learner)")
    ap.add_argument("--gym", action="store_true", help="drive the Gymnasium environment")
    args = ap.parse_args()

    one = gym_chunks(5) if args.gym else learner_chunks(args.cycles)
    what = "Gymnasium env, Python Q-learning" if args.gym else \
        f"QLearner.fit x {args.cycles} cycles, complex world, qlearning/hybrid/oracle"
    print(f"soak: {what}; {args.steps:_} steps, warm-up {args.warmup:_}")
    rss0 = rss_bytes()
    t0 = time.perf_counter()
    steps = calls = 0
    while steps < args.warmup:
        steps += one()
        calls += 1
    gc.collect()
    warm_steps, warm_rss, warm_t = steps, rss_bytes(), time.perf_counter()
    samples = [(steps, warm_rss)]
    next_sample = steps + (args.steps - args.warmup) // 10
    while steps < args.steps:
        steps += one()
        calls += 1
        if steps >= next_sample:
            gc.collect()
            samples.append((steps, rss_bytes()))
            next_sample += (args.steps - args.warmup) // 10
    gc.collect()
    end_rss, end_t = rss_bytes(), time.perf_counter()
    if samples[-1][0] != steps:
        samples.append((steps, end_rss))
    growth = (end_rss - warm_rss) / warm_rss

    mib = 1 << 20
    print(f"RSS at start {rss0 / mib:.1f} MiB; samples (steps: MiB): "
          + ", ".join(f"{s:_}: {r / mib:.1f}" for s, r in samples))
    print(f"steps             {steps:_} ({calls} calls)")
    print(f"wall time         {end_t - t0:.1f} s ({warm_t - t0:.1f} s warm-up, "
          f"{(steps - warm_steps) / (end_t - warm_t):,.0f} steps/s after it)")
    print(f"RSS after warm-up {warm_rss / mib:.1f} MiB (at {warm_steps:_} steps)")
    print(f"RSS at end        {end_rss / mib:.1f} MiB")
    print(f"growth            {100 * growth:+.2f}%")
    ok = growth < GOAL_GROWTH
    print(f"{'PASS' if ok else 'FAIL'}: growth after warm-up < {100 * GOAL_GROWTH:.0f}%")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
