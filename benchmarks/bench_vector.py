"""Transitions per second of the vector envs against one ``gym.make`` env, in one run.

The complex world, random actions (sampled from the action space, as a user's loop does),
episodes of 500 decisions with autoreset:

* one ``gym.make("roughnav:Nav-complex-v0")`` env, reset on termination or truncation
  (``bench_sim.py``'s measurement (a));
* the native vector env, ``gym.make_vec(id, num_envs=N)`` (roughnav.sim.vector), N = 8 and 64;
* Gymnasium's own ``SyncVectorEnv`` and ``AsyncVectorEnv`` of 8 ``gym.make`` envs
  (``vectorization_mode="sync"`` / ``"async"``).

A transition is one sub-env's step that moved a robot; a NEXT_STEP autoreset step is not
counted. Each measurement alternates with the single env's (``--rounds`` times) and the ratio is
taken to the single env's median, so that the load of a shared machine falls on both alike.
Issue 8's goal: the native env at N = 64 reaches >= 10x the single env's transitions/s.

    python benchmarks/bench_vector.py [--seconds 1] [--rounds 3] [--noise] [--no-async]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import roughnav  # noqa: F401  (registers the env ids)
from bench_sim import bench_env  # one gym.make env, as benchmarks/bench_sim.py measures it

ENV_ID = "roughnav:Nav-complex-v0"
GOAL_RATIO = 10.0


def vector_rate(envs: gym.vector.VectorEnv, seconds: float) -> float:
    envs.action_space.seed(0)
    envs.reset(seed=0)
    for _ in range(50):  # warm-up
        envs.step(envs.action_space.sample())
    ended = np.zeros(envs.num_envs, dtype=np.bool_)  # NEXT_STEP: their next step is a reset
    n = 0
    t0 = time.perf_counter()
    deadline = t0 + seconds
    while time.perf_counter() < deadline:
        for _ in range(20):
            _, _, term, trunc, _ = envs.step(envs.action_space.sample())
            n += envs.num_envs - int(ended.sum())
            ended = term | trunc
    return n / (time.perf_counter() - t0)


def measure(make: Callable[[], gym.vector.VectorEnv], seconds: float, rounds: int,
            kwargs: dict, singles: list[float]) -> float:
    """Median transitions/s of ``make()``'s env, each round next to one of the single env."""
    envs = make()
    rates = []
    for _ in range(rounds):
        singles.append(bench_env(seconds, kwargs))  # bench_sim's (a)
        rates.append(vector_rate(envs, seconds))
    envs.close()
    return statistics.median(rates)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=1.0, help="timed seconds per measurement")
    ap.add_argument("--rounds", type=int, default=3, help="alternations with the single env")
    ap.add_argument("--noise", action="store_true", help="sonar noise 0.05 m and 5%% drop-outs on")
    ap.add_argument("--no-async", action="store_true", help="skip AsyncVectorEnv (subprocesses)")
    args = ap.parse_args()
    kwargs = {"noise_std": 0.05, "dropout": 0.05} if args.noise else {}
    print(f"roughnav vector env benchmark: complex world, {platform.machine()}, "
          f"{os.cpu_count()} cores, noise {'on' if args.noise else 'off'}, random actions")
    singles: list[float] = []
    rows: list[tuple[str, float]] = []
    for n in (8, 64):
        rows.append((f"native gym.make_vec, N = {n}", measure(
            lambda n=n: gym.make_vec(ENV_ID, num_envs=n, **kwargs), args.seconds, args.rounds,
            kwargs, singles)))
    modes = ("sync",) if args.no_async else ("sync", "async")
    for mode in modes:
        rows.append((f"gymnasium {mode.capitalize()}VectorEnv x 8", measure(
            lambda mode=mode: gym.make_vec(ENV_ID, num_envs=8, vectorization_mode=mode,
                                           **kwargs), args.seconds, args.rounds, kwargs, singles)))
    single = statistics.median(singles)
    print(f"{'one gym.make env':34s} {single:12,.0f} transitions/s   (median of {len(singles)}: "
          f"{min(singles):,.0f}..{max(singles):,.0f})")
    for name, rate in rows:
        print(f"{name:34s} {rate:12,.0f} transitions/s   {rate / single:6.2f}x")
    ratio = rows[1][1] / single
    print(f"goal: native N = 64 >= {GOAL_RATIO:g}x one env: {ratio:.1f}x "
          f"{'PASS' if ratio >= GOAL_RATIO else 'FAIL'}")


if __name__ == "__main__":
    main()
