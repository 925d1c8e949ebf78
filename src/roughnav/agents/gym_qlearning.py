"""Tabular Q-learning over the Gymnasium env, in plain Python: the reference learner.

This is the paper's algorithm (section 4.5, eqs. (2) and (7)) as a person would write it against
``gym.make("roughnav:...")``, one function read top to bottom. ``roughnav train --engine python``
runs it; the default ``--engine compiled`` runs :func:`roughnav.agents.qlearning.learn`, the same
loop in numba. For the same seed both give identical ``metrics.csv`` and ``q_table.npz``,
because

* the env is the compiled learner's robot: its controller (shield, forced back move, collision
  reflex, give-way, fallbacks) is the same compiled code, and its ``info`` says what the next
  decision allows (``action_mask``), whether it is forced (``forced``) and what moved
  (``action_taken``);
* every random number comes from the run's one Generator, in the same order: the env's sensing
  noise at reset, then per decision the policy's draw (none when the move is forced) and the
  env's sensing noise inside ``env.step`` (``env.unwrapped.np_random = rng``);
* the arithmetic is the same, operation for operation: ``math.exp`` on floats, the maximum
  subtracted first, sums accumulated in action order (not ``sum()``, which may compensate).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

import roughnav  # noqa: F401  (registers the env ids)
from roughnav.agents.metrics import AUDIT_FIELDS, CycleMetrics
from roughnav.sim import kernels as K
from roughnav.sim.config import ACTION_BACK, N_ACTIONS, N_MOVES
from roughnav.sim.env import FlatObservation
from roughnav.sim.state import N_STATES


def pick(probs: list[float], rng: np.random.Generator) -> int:
    """One uniform draw; the first action whose cumulative probability exceeds it."""
    u = rng.random()
    acc = 0.0
    last = -1
    for a, p in enumerate(probs):
        if p > 0.0:
            acc += p
            last = a
            if u < acc:
                return a
    return last  # u within round-off of 1


def boltzmann(q: list[float], mask: Sequence[int], temperature: float,
              rng: np.random.Generator) -> int:
    """P(a) ∝ exp(Q(s,a)/T) over the allowed actions (the renormalised reading of step 2(3))."""
    m = max(q[a] for a in range(len(mask)) if mask[a])  # subtracted: exp cannot overflow
    weights = [math.exp((q[a] - m) / temperature) if mask[a] else 0.0 for a in range(len(mask))]
    total = 0.0
    for w in weights:
        total += w
    return pick([w / total for w in weights], rng)


def epsilon_greedy(q: list[float], mask: Sequence[int], epsilon: float,
                   rng: np.random.Generator) -> int:
    """With probability 1 - ε the first allowed maximiser, else uniform over the allowed."""
    allowed = [a for a in range(len(mask)) if mask[a]]
    if rng.random() >= epsilon:
        greedy = allowed[0]
        for a in allowed:
            if q[a] > q[greedy]:
                greedy = a
        return pick([1.0 if a == greedy else 0.0 for a in range(len(mask))], rng)
    return uniform(q, mask, epsilon, rng)


def uniform(q: list[float], mask: Sequence[int], _explore: float,
            rng: np.random.Generator) -> int:
    """Uniform over the allowed actions (the ``random`` method's policy)."""
    n = sum(1 for v in mask if v)
    return pick([1.0 / n if v else 0.0 for v in mask], rng)


class Learned(NamedTuple):
    """What a run of :func:`q_learning` gives (the compiled learner's ``RunBuffers``)."""

    q_table: np.ndarray  # (256, 6)
    metrics: Any  # CycleMetrics
    collision_table: np.ndarray  # (256, 6) collisions per state and move made
    visit_table: np.ndarray  # (256, 6) decisions per state and move made
    audit: np.ndarray  # (4,) the table shield against the geometry (qlearning.AUDIT_FIELDS)
    paths: dict[int, np.ndarray]  # recorded cycles' paths


def q_learning(world: Any, sim: Any, cfg: Any, shield: Any, random_policy: bool,
               explore: np.ndarray, rng: np.random.Generator, Q: np.ndarray,
               record: Sequence[int] = (), progress: Callable[[int], None] | None = None,
               ) -> Learned:
    """Learn for ``len(explore)`` cycles in ``world`` from the table ``Q`` (updated in place).

    ``sim``: the SimConfig; ``cfg``: the QLearningConfig; ``shield``: None, ``"oracle"`` or the
    hybrid's table (any ``shield=`` of the env); ``explore``: T (or ε) per cycle; ``record``:
    the cycles whose paths to keep."""
    # ---- the environment: the robot behind the report, the run's one random stream ----
    env = FlatObservation(gym.make(
        "roughnav:Nav-simple-v0", world=world, config=sim, shield=shield,
        on_collision=cfg.on_collision, back_move=cfg.back_move,
        on_all_forbidden=cfg.on_all_forbidden, retreat_window=cfg.retreat_window,
        online=cfg.online, dead_ends=cfg.dead_ends, loop_breaker=cfg.loop_breaker,
        max_episode_steps=sim.max_steps))
    env.unwrapped.np_random = rng

    # ---- hyperparameters ----
    alpha, gamma = cfg.alpha, cfg.gamma  # eq. (7)
    bootstrap_allowed = cfg.bootstrap == "allowed"  # max over the allowed actions of s'
    choose = (uniform if random_policy
              else boltzmann if cfg.exploration == "boltzmann" else epsilon_greedy)
    learning = not random_policy

    # ---- what a run records ----
    n_cycles = len(explore)
    metrics = CycleMetrics.zeros(n_cycles)
    collision_table = np.zeros((N_STATES, N_MOVES), dtype=np.int64)
    visit_table = np.zeros((N_STATES, N_MOVES), dtype=np.int64)
    audit = np.zeros(len(AUDIT_FIELDS), dtype=np.int64)
    nav: Any = env.unwrapped  # a NavEnv (the env ids are ours)
    audited = nav.shield_mode in ("table", "sonar")
    paths: dict[int, np.ndarray] = {}
    wrec = world.pack()

    def gap(pose: np.ndarray) -> float:  # the compiled learner's clearance, the same kernel
        return K.clearance(wrec, sim.robot_radius, pose[0], pose[1])

    for c in range(n_cycles):
        # step 1 / 2(1): the robot at the start; sense and discretise
        s, info = env.reset()
        path = [info["pose"][:2]]
        min_clearance = gap(info["pose"])
        t = collisions = interventions = back_moves = 0
        ret = dist = 0.0
        while True:
            # 2(2)-(3): choose among the allowed actions; a forced move needs no choice
            a = 0 if info["forced"] else choose(Q[s].tolist(), info["action_mask"], explore[c],
                                               rng)
            if audited:  # the shield's verdict here against the geometry (false alarms)
                n_forbidden, n_free = nav.shield_audit()
                audit += (n_forbidden == N_ACTIONS, n_forbidden == N_ACTIONS and n_free > 0,
                          n_forbidden, n_free)
            # 2(4): move, sense the new state, reward of eq. (6)
            s_next, r, terminated, truncated, info = env.step(a)
            taken = info["action_taken"]  # the back move when it was forced
            t += 1
            ret += float(r)
            dist += info["moved"]
            interventions += info["intervention"]
            back_moves += taken == ACTION_BACK
            visit_table[s, taken] += 1
            if info["collision"]:
                collisions += 1
                collision_table[s, taken] += 1
            path.append(info["pose"][:2])
            min_clearance = min(min_clearance, gap(info["pose"]))
            # 2(5): eq. (7), bootstrapping on the value of s' under the policy followed there;
            # 2(6): after a collision the update (with its -2) is kept and the cycle goes on
            if learning:
                if info["forced"]:  # s' is worth what its forced back move is worth
                    v = Q[s_next, ACTION_BACK]
                else:
                    mask = info["action_mask"]
                    v = max(Q[s_next, b] for b in range(len(mask))
                            if mask[b] or (not bootstrap_allowed and b < N_ACTIONS))
                target = r if terminated else r + gamma * v
                Q[s, taken] = (1.0 - alpha) * Q[s, taken] + alpha * target
            s = s_next
            if terminated or truncated:  # the goal, or max_steps decisions
                break
        metrics.steps[c] = t
        metrics.collisions[c] = collisions
        metrics.returns[c] = ret
        metrics.reached[c] = terminated
        metrics.path_length[c] = dist
        metrics.interventions[c] = interventions
        metrics.back_moves[c] = back_moves
        metrics.min_clearance[c] = min_clearance
        if c in record:
            paths[c] = np.array(path)
        if progress is not None:
            progress(c + 1)
    env.close()
    return Learned(Q, metrics, collision_table, visit_table, audit, paths)
