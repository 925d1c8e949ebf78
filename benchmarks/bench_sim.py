"""Decisions per second of the simulator on the built-in complex world, on one core.

(a) ``env.step`` through ``gymnasium.make("roughnav:Nav-complex-v0")`` with random actions,
    resetting on termination or truncation;
(b) the compiled fast path, ``roughnav.sim.fast.run_random`` (same kernels, loop in numba).

The JIT is warmed up first (and cached on disk), so compile time is not counted.
Issue 3's goals: (a) >= 20,000/s, (b) >= 300,000/s.

    python benchmarks/bench_sim.py [--seconds 3] [--noise]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium as gym
import numpy as np

import roughnav  # noqa: F401  (registers the env ids)
from roughnav.sim.config import SimConfig
from roughnav.sim.fast import run_random
from roughnav.sim.world import load_world

GOAL_ENV = 20_000
GOAL_FAST = 300_000


def env_rates(seconds: float, kwargs: dict) -> tuple[float, float]:
    """Decisions per second of one ``gym.make`` env with random actions, by the wall clock and
    by this process's CPU time (which other processes on a shared machine do not inflate)."""
    env = gym.make("roughnav:Nav-complex-v0", **kwargs)
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(2000):  # warm-up (JIT, caches)
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    n = 0
    t0, c0 = time.perf_counter(), time.process_time()
    deadline = t0 + seconds
    while True:
        for _ in range(1000):
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                env.reset()
        n += 1000
        if time.perf_counter() >= deadline:
            break
    return n / (time.perf_counter() - t0), n / max(time.process_time() - c0, 1e-9)


def bench_env(seconds: float, kwargs: dict) -> float:
    return env_rates(seconds, kwargs)[0]


def bench_fast(seconds: float, kwargs: dict) -> float:
    world = load_world("complex")
    cfg = SimConfig(**kwargs)
    rec, params = world.pack(), cfg.params()
    rng = np.random.default_rng(0)
    run_random(rec, params, 10_000, cfg.max_steps, rng)  # warm-up / compile
    n = 200_000
    t0 = time.perf_counter()
    run_random(rec, params, n, cfg.max_steps, rng)
    dt = time.perf_counter() - t0
    n = max(int(n * seconds / max(dt, 1e-9)), n)  # size the timed run to about `seconds`
    t0 = time.perf_counter()
    run_random(rec, params, n, cfg.max_steps, rng)
    return n / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="timed seconds per measurement")
    ap.add_argument("--noise", action="store_true", help="sonar noise 0.05 m and 5%% drop-outs on")
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):  # one core, as the goals are stated
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    kwargs = {"noise_std": 0.05, "dropout": 0.05} if args.noise else {}
    print(
        f"roughnav simulator benchmark: complex world, 1 core, {platform.machine()}, "
        f"noise {'on' if args.noise else 'off'}"
    )
    a = bench_env(args.seconds, kwargs)
    b = bench_fast(args.seconds, kwargs)
    print(
        f"(a) env.step via gymnasium.make: {a:12,.0f} decisions/s   goal >= {GOAL_ENV:,}: "
        f"{'PASS' if a >= GOAL_ENV else 'FAIL'}"
    )
    print(
        f"(b) fast path (run_random):      {b:12,.0f} decisions/s   goal >= {GOAL_FAST:,}: "
        f"{'PASS' if b >= GOAL_FAST else 'FAIL'}"
    )
    print(f"ratio (b)/(a): {b / a:.1f}")


if __name__ == "__main__":
    main()
