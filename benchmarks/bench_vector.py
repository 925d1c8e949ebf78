"""Transitions per second of the vector envs against one ``gym.make`` env, in one run, and where a
batched step's time goes.

The complex world, random actions sampled from the action space (as a user's loop does), episodes
of 500 decisions; every env runs the same loop style:

* one ``gym.make("roughnav:Nav-complex-v0")`` env: ``env.step(env.action_space.sample())``,
  reset on termination or truncation (``bench_sim.py``'s measurement (a)); its info is the full
  one (the single env has no other);
* the native vector env, ``gym.make_vec(id, num_envs=N)`` (roughnav.sim.vector), N = 8 and 64,
  ``envs.step(envs.action_space.sample())`` with NEXT_STEP autoreset and its lean default info;
  N = 64 also with ``full_info=True`` (the single env's info keys, for a like-for-like info);
* Gymnasium's own ``SyncVectorEnv`` and ``AsyncVectorEnv`` of 8 ``gym.make`` envs
  (``vectorization_mode="sync"`` / ``"async"``).

A transition is one sub-env's step that moved a robot: a NEXT_STEP autoreset step is not counted,
as the single env's resets are not. The machine is shared: each vector measurement sits between
two of the single env's, its ratio is to their geometric mean, and the figures are medians over
``--rounds``. Rates are by the wall clock (the issue's goal: the native env at N = 64 reaches
>= 10x the single env's transitions/s) and by this process's CPU time, which other processes do
not inflate (not for AsyncVectorEnv: its envs run in subprocesses).

``--breakdown`` adds the CPU time of one decision along the way from the bare kernels to the env,
each the least of 7 rounds in which they take turns: ``controller.step`` in a numba loop on
random actions, and ``kernels.step`` replaying the moves it made, each with the records
reference-counted (as the single env and the learner pass them) and borrowed
(roughnav.sim.borrow, as the batch passes them); the native batch's compiled step per robot;
the native ``env.step`` per robot; one ``gym.make`` step. One ``gym.make`` step over the
borrowed bare kernels bounds what any serial batch of these kernels can reach.

    python benchmarks/bench_vector.py [--seconds 1] [--rounds 3] [--noise] [--no-async]
                                      [--breakdown]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numba as nb
import numpy as np

import roughnav  # noqa: F401  (registers the env ids)
from bench_sim import env_rates  # one gym.make env, as benchmarks/bench_sim.py measures it
from roughnav.sim import controller as C
from roughnav.sim import kernels as K
from roughnav.sim import vector as V
from roughnav.sim.borrow import borrow
from roughnav.sim.env import NavEnv
from roughnav.sim.generators import N_FIELDS, addresses
from roughnav.sim.records import Noise, Sensing, new_robot

ENV_ID = "roughnav:Nav-complex-v0"
GOAL_RATIO = 10.0
EPISODE = 500


def vector_rates(envs: gym.vector.VectorEnv, seconds: float) -> tuple[float, float]:
    """Transitions per second of ``envs`` (wall clock, CPU time)."""
    envs.action_space.seed(0)
    envs.reset(seed=0)
    for _ in range(50):  # warm-up
        envs.step(envs.action_space.sample())
    n_envs = envs.num_envs
    ended = 0  # NEXT_STEP: the next step of an env whose episode ended is its reset
    n = 0
    t0, c0 = time.perf_counter(), time.process_time()
    deadline = t0 + seconds
    while time.perf_counter() < deadline:
        for _ in range(20):
            _, _, term, trunc, _ = envs.step(envs.action_space.sample())
            # the cheapest count numpy has: about 0.5 us of the loop's own per step
            n += n_envs - ended
            ended = np.count_nonzero(term | trunc)
    return n / (time.perf_counter() - t0), n / max(time.process_time() - c0, 1e-9)


class Row:
    """Median rates (wall, CPU) of one vector env and their ratios to the single env's."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.rates: list[tuple[float, float]] = []
        self.ratios: list[tuple[float, float]] = []

    def median(self, what: str, k: int) -> float:
        return statistics.median(x[k] for x in getattr(self, what))


def measure(name: str, make: Callable[[], gym.vector.VectorEnv], seconds: float, rounds: int,
            kwargs: dict, singles: list[tuple[float, float]]) -> Row:
    """``make()``'s env, each round between two measurements of the single env."""
    envs = make()
    row = Row(name)
    if not singles:
        singles.append(env_rates(seconds, kwargs))
    for _ in range(rounds):
        before = singles[-1]
        rates = vector_rates(envs, seconds)
        after = env_rates(seconds, kwargs)
        singles.append(after)
        row.rates.append(rates)
        row.ratios.append(tuple(r / math.sqrt(b * a)
                                for r, b, a in zip(rates, before, after, strict=True)))
    envs.close()
    return row


# ------------------------------------------------------------------------------------------------
# per decision: compiled loops around the kernels and the controller (the same functions the
# envs call; nothing of the dynamics is written here)
# ------------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _replay(world, params, moves, robot, noise, sensing, rng):
    """The bare kernels: ``moves`` (0..5) from the start, reset at the goal or after EPISODE."""
    K.draw_noise(params, rng, noise)
    K.reset(world, params, robot, world.start_x, world.start_y, world.start_heading, noise,
            sensing)
    t = 0
    for i in range(moves.shape[0]):
        K.draw_noise(params, rng, noise)
        _, _, reached = K.step(world, params, robot, moves[i], noise, sensing)
        t += 1
        if reached or t >= EPISODE:
            t = 0
            K.draw_noise(params, rng, noise)
            K.reset(world, params, robot, world.start_x, world.start_y, world.start_heading,
                    noise, sensing)


@nb.njit(cache=True)
def replay_counted(world, params, moves, robot, noise, sensing, rng):
    _replay(world, params, moves, robot, noise, sensing, rng)


@nb.njit(cache=True)
def replay_borrowed(world, params, moves, robot, noise, sensing, rng):
    world, params, moves, robot, noise, sensing = borrow(
        (world, params, moves, robot, noise, sensing))
    _replay(world, params, moves, robot, noise, sensing, rng)


@nb.njit(cache=True, inline="always")
def _control(world, params, control, actions, robot, noise, sensing, allowed, rng, made):
    """The controller: ``actions`` from the start, reset at the goal or after EPISODE; the moves
    made into ``made``."""
    K.draw_noise(params, rng, noise)
    C.reset(world, params, control, robot, world.start_x, world.start_y, world.start_heading,
            noise, sensing, allowed)
    t = 0
    for i in range(actions.shape[0]):
        K.draw_noise(params, rng, noise)
        made[i], _, _, reached, _, _ = C.step(world, params, control, robot, actions[i], noise,
                                              sensing, allowed)
        t += 1
        if reached or t >= EPISODE:
            t = 0
            K.draw_noise(params, rng, noise)
            C.reset(world, params, control, robot, world.start_x, world.start_y,
                    world.start_heading, noise, sensing, allowed)


@nb.njit(cache=True)
def control_counted(world, params, control, actions, robot, noise, sensing, allowed, rng, made):
    _control(world, params, control, actions, robot, noise, sensing, allowed, rng, made)


@nb.njit(cache=True)
def control_borrowed(world, params, control, actions, robot, noise, sensing, allowed, rng, made):
    world, params, control, actions, robot, noise, sensing, allowed, made = borrow(
        (world, params, control, actions, robot, noise, sensing, allowed, made))
    _control(world, params, control, actions, robot, noise, sensing, allowed, rng, made)


def least_cpu_us(runs: dict[str, tuple[Callable[[], object], int]],
                 repeats: int) -> dict[str, float]:
    """CPU microseconds per decision of each ``run()`` (``name: (run, decisions)``), compiled
    and warmed by a first call: the least of ``repeats`` rounds in which the runs take turns, so
    that the shared machine's load falls on all alike."""
    for run, _ in runs.values():
        run()
    best = dict.fromkeys(runs, math.inf)
    for _ in range(repeats):
        for name, (run, decisions) in runs.items():
            c0 = time.process_time()
            run()
            best[name] = min(best[name], (time.process_time() - c0) / decisions * 1e6)
    return best


def breakdown(kwargs: dict, decisions: int = 128_000, repeats: int = 7,
              n_envs: int = 64) -> dict[str, float]:
    """CPU microseconds per decision along the way from the bare kernels to ``env.step``."""
    env = NavEnv("complex", **kwargs)
    sim, control = env.sim, env._control
    world, params = sim.record, sim.params
    n_actions = int(env.action_space.n)
    actions = np.random.default_rng(0).integers(0, n_actions, decisions)
    made = np.zeros(decisions, dtype=np.int64)  # the controller's moves, replayed by the kernels

    def controller(loop: Callable) -> Callable[[], object]:
        return lambda: loop(world, params, control, actions, new_robot(), Noise.zeros(),
                            Sensing.zeros(), np.ones(n_actions, dtype=np.bool_),
                            np.random.default_rng(1), made)

    def kernels(loop: Callable) -> Callable[[], object]:
        return lambda: loop(world, params, made, new_robot(), Noise.zeros(), Sensing.zeros(),
                            np.random.default_rng(1))

    steps = decisions // n_envs
    batch, moves = V.Batch.zeros(n_envs, n_actions), V.Moves.zeros(n_envs)
    generators = np.zeros((n_envs, N_FIELDS), dtype=np.uintp)
    rngs = [np.random.default_rng(2 + i) for i in range(n_envs)]  # kept alive while used
    for i, rng in enumerate(rngs):
        generators[i] = addresses(rng)
    per_step = actions[:steps * n_envs].reshape(steps, n_envs)
    records = V.records(world, params, control, batch, generators, moves)
    V.reset_batch(records, np.ones(n_envs, dtype=np.bool_), world.start_x, world.start_y,
                  world.start_heading)
    step = C.bind(V.step_batch, records, per_step[0], EPISODE, True)

    def compiled_batch() -> None:
        for a in per_step:
            step(records, a, EPISODE, True)

    envs = gym.make_vec(ENV_ID, num_envs=n_envs, **kwargs)
    envs.action_space.seed(0)
    envs.reset(seed=0)

    def vector_env() -> None:
        for _ in range(steps):
            envs.step(envs.action_space.sample())

    single = gym.make(ENV_ID, **kwargs)
    single.action_space.seed(0)
    single.reset(seed=0)
    n_single = decisions // 8

    def single_env() -> None:
        for _ in range(n_single):
            _, _, term, trunc, _ = single.step(single.action_space.sample())
            if term or trunc:
                single.reset()

    return least_cpu_us({  # the controller first: its moves are the kernels' to replay
        "controller.step in a numba loop, counted": (controller(control_counted), decisions),
        "controller.step in a numba loop, borrowed": (controller(control_borrowed), decisions),
        "bare kernels: kernels.step replaying its moves, counted": (kernels(replay_counted),
                                                                    decisions),
        "bare kernels: kernels.step replaying its moves, borrowed": (kernels(replay_borrowed),
                                                                     decisions),
        f"native batch: compiled step per robot (N = {n_envs})": (compiled_batch,
                                                                  steps * n_envs),
        f"native env.step per robot (N = {n_envs}), Python included": (vector_env,
                                                                       steps * n_envs),
        "one gym.make env.step": (single_env, n_single),
    }, repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=1.0, help="timed seconds per measurement")
    ap.add_argument("--rounds", type=int, default=3, help="alternations with the single env")
    ap.add_argument("--noise", action="store_true", help="sonar noise 0.05 m and 5%% drop-outs on")
    ap.add_argument("--no-async", action="store_true", help="skip AsyncVectorEnv (subprocesses)")
    ap.add_argument("--breakdown", action="store_true", help="cost of one decision, kernels to env")
    args = ap.parse_args()
    kwargs = {"noise_std": 0.05, "dropout": 0.05} if args.noise else {}
    load = f", load {os.getloadavg()[0]:.1f}" if hasattr(os, "getloadavg") else ""
    print(f"roughnav vector env benchmark: complex world, {platform.machine()}, "
          f"{os.cpu_count()} cores{load}, noise {'on' if args.noise else 'off'}, random actions")
    singles: list[tuple[float, float]] = []
    configs: list[tuple[str, Callable[[], gym.vector.VectorEnv]]] = [
        (f"native gym.make_vec, N = {n}", lambda n=n: gym.make_vec(ENV_ID, num_envs=n, **kwargs))
        for n in (8, 64)]
    configs.append(("native N = 64, full_info=True",
                    lambda: gym.make_vec(ENV_ID, num_envs=64, full_info=True, **kwargs)))
    for mode in ("sync",) if args.no_async else ("sync", "async"):
        configs.append((f"gymnasium {mode.capitalize()}VectorEnv x 8", lambda mode=mode: gym.make_vec(
            ENV_ID, num_envs=8, vectorization_mode=mode, **kwargs)))
    rows = [measure(name, make, args.seconds, args.rounds, kwargs, singles)
            for name, make in configs]
    wall = statistics.median(s[0] for s in singles)
    cpu = statistics.median(s[1] for s in singles)
    print(f"{'':34s} {'transitions/s':>13s} {'ratio':>7s} {'CPU-time rate':>14s} {'ratio':>7s}")
    print(f"{'one gym.make env':34s} {wall:13,.0f} {1:6.2f}x {cpu:14,.0f} {1:6.2f}x   (median of "
          f"{len(singles)}: {min(s[0] for s in singles):,.0f}..{max(s[0] for s in singles):,.0f})")
    for row in rows:
        cpu_cols = ("n/a", "") if "Async" in row.name else (
            f"{row.median('rates', 1):,.0f}", f"{row.median('ratios', 1):.2f}x")
        print(f"{row.name:34s} {row.median('rates', 0):13,.0f} {row.median('ratios', 0):6.2f}x "
              f"{cpu_cols[0]:>14s} {cpu_cols[1]:>7s}")
    ratio = rows[1].median("ratios", 0)
    print(f"goal: native N = 64 >= {GOAL_RATIO:g}x one env: {ratio:.1f}x "
          f"{'PASS' if ratio >= GOAL_RATIO else 'FAIL'} (CPU time: {rows[1].median('ratios', 1):.1f}x)")
    if args.breakdown:
        print("\nper decision, CPU time (least of 7 rounds taking turns), us")
        costs = breakdown(kwargs)
        for what, us in costs.items():
            print(f"  {what:60s} {us:6.3f}")
        bare = costs["bare kernels: kernels.step replaying its moves, borrowed"]
        print(f"bound of a serial batch of these kernels (one gym.make step / borrowed bare "
              f"kernels): {costs['one gym.make env.step'] / bare:.1f}x")


if __name__ == "__main__":
    main()
