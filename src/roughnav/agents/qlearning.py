"""Tabular Q-learning (paper eqs. (2), (7)) with an optional shield (section 4.5), in one place.

Read top to bottom: the hyperparameters (:class:`QLearningConfig`), the exploration schedule, the
numba building blocks (Boltzmann choice, the shield's allowed set, the Q update), the compiled
learning loop :func:`learn` that runs *all* cycles of a run on the simulator's fast path, and
:class:`QLearner`, the small estimator object a user or the experiment runner calls.

Methods (they differ only in which actions a step may choose from):

``qlearning``  plain tabular Q-learning, Boltzmann (or ε-greedy) over the five actions.
``hybrid``     the paper's method: in a state the rough-set rules describe, the forbidden actions
               are excluded from the Boltzmann choice. Step 2(3) re-draws a forbidden action that
               the policy picked ("goto (2)"); re-drawing until an allowed action comes up is
               exactly sampling the Boltzmann distribution renormalised over the allowed actions,
               which is what we do (one draw instead of a loop). When all five actions are
               forbidden the robot takes the back move (sim action 5).
``oracle``     the same with the forbidden set from the true geometry: exactly the actions whose
               one-step move would touch something (how much safety a perfect one-step shield
               buys; a reference point above the rules).
``random``     uniform random actions, no learning (a floor for tests and the report).

The Q-table has six columns: the five actions of the decision table, then the back move. The
policy never chooses the back move; it is taken when the shield forbids everything, or as the
collision reflex (``on_collision="back"``), and it gets a Q value like any action taken so that
a state where it is forced is valued by what really happens there (see ``state_value``).

Every random number (action choice and sensor noise) comes from the one
``numpy.random.Generator`` passed in, so a run is a pure function of its seed: serial,
multi-process and Ray runs agree to the last bit.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numba as nb
import numpy as np

from roughnav.errors import ConfigError, check_keys
from roughnav.sim import kernels as K
from roughnav.sim.config import ACTION_BACK, FRAME_GOAL, P_FRAME, P_RADIUS, P_STEP

N_STATES = 256
N_ACTIONS = 5  # the decision table's actions 0..4
N_COLUMNS = N_ACTIONS + 1  # Q-table columns: the five actions and the back move (index 5)

METHODS: tuple[str, ...] = ("qlearning", "hybrid", "oracle", "random")
Method = Literal["qlearning", "hybrid", "oracle", "random"]

# shield modes and policies as the compiled loop sees them
SHIELD_NONE, SHIELD_TABLE, SHIELD_ORACLE = 0, 1, 2
POLICY_BOLTZMANN, POLICY_EPSILON, POLICY_RANDOM = 0, 1, 2


# ------------------------------------------------------------------------------------------------
# hyperparameters
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class QLearningConfig:
    """Hyperparameters of the learner. Defaults: the paper's section 5 where it gives a value.

    Attributes:
        alpha: learning rate α of eq. (7) (paper: 0.5).
        gamma: discount factor γ (paper: 0.9).
        exploration: ``"boltzmann"`` (paper) or ``"epsilon"`` (ε-greedy).
        temperature: Boltzmann temperature T at the first cycle (paper: 5).
        temperature_decay: T is multiplied by this after every learning cycle:
            ``T_k = max(temperature_min, temperature * temperature_decay**k)``, k = 0, 1, ...
            The paper only says T "decreases over time"; a per-cycle exponential decay is the
            usual reading. 0.97 brings 5 down to about 0.05 by cycle 150.
        temperature_min: floor of T (a little exploration stays; exp(Q/T) cannot overflow).
        epsilon, epsilon_decay, epsilon_min: the same schedule for ε-greedy.
        q_init: initial value of every Q(s, a).
        bootstrap: ``"all"``: the target's max runs over all five actions (eq. (7) as printed);
            ``"allowed"``: over the actions the shield allows in s' (the value of s' under the
            policy that is actually followed; the same for plain Q-learning).
        on_collision: ``"continue"``: after a collision the next decision is the policy's, from
            where the robot stopped; ``"back"``: the robot first backs off one step (the paper's
            "moving is forward or back"). In the goal frame every turn points within 45° of the
            goal, so a robot touching an obstacle that lies towards the goal can push into it
            for the rest of the cycle; backing off is what gets it free.
        back_move: ``"forced"``: the back move is taken only when the shield forbids all five
            actions (and as the collision reflex); ``"choice"``: it is also a sixth action the
            policy may choose in every state (the paper's "the moving is forward or back"); the
            rules never forbid it, the oracle does where it would collide.
    """

    alpha: float = 0.5
    gamma: float = 0.9
    exploration: Literal["boltzmann", "epsilon"] = "boltzmann"
    temperature: float = 5.0
    temperature_decay: float = 0.97
    temperature_min: float = 0.05
    epsilon: float = 0.2
    epsilon_decay: float = 0.97
    epsilon_min: float = 0.01
    q_init: float = 0.0
    bootstrap: Literal["all", "allowed"] = "allowed"
    on_collision: Literal["continue", "back"] = "back"
    back_move: Literal["forced", "choice"] = "forced"

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> ConfigError:
            return ConfigError(f"{why} (got {getattr(self, name)!r})", where=f"learner.{name}")

        for name in ("alpha", "gamma", "temperature_decay", "epsilon", "epsilon_decay",
                     "epsilon_min"):
            v = getattr(self, name)
            if not _is_real(v) or not 0.0 <= v <= 1.0:
                raise bad(name, "must be a number in [0, 1]")
        for name in ("temperature", "temperature_min"):
            v = getattr(self, name)
            if not _is_real(v) or not 0.0 < v < math.inf:
                raise bad(name, "must be a positive finite number")
        if not _is_real(self.q_init) or not math.isfinite(self.q_init):
            raise bad("q_init", "must be a finite number")
        choices = {"exploration": ("boltzmann", "epsilon"), "bootstrap": ("all", "allowed"),
                   "on_collision": ("continue", "back"), "back_move": ("forced", "choice")}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise bad(name, "must be one of " + ", ".join(repr(a) for a in allowed))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, where: str = "learner") -> QLearningConfig:
        check_keys(cls, data, where)
        return cls(**data)

    def schedule(self, n_cycles: int, offset: int = 0) -> np.ndarray:
        """The exploration parameter (T or ε) of cycles offset .. offset + n_cycles - 1."""
        k = np.arange(offset, offset + n_cycles, dtype=np.float64)
        if self.exploration == "boltzmann":
            return np.maximum(self.temperature_min, self.temperature * self.temperature_decay**k)
        return np.maximum(self.epsilon_min, self.epsilon * self.epsilon_decay**k)


def _is_real(v: object) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)


# ------------------------------------------------------------------------------------------------
# compiled building blocks
# ------------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def boltzmann_probs(q_row, allowed, temperature, out) -> None:
    """P(a) ∝ exp(Q(s,a)/T) over the allowed actions (the five, and the back move when it is a
    choice: ``allowed`` has 6 entries), 0 for the others (the renormalised reading of step
    2(3)). Subtracts the max first: exp cannot overflow at small T."""
    m = -np.inf
    for a in range(allowed.shape[0]):
        if allowed[a] and q_row[a] > m:
            m = q_row[a]
    total = 0.0
    for a in range(allowed.shape[0]):
        if allowed[a]:
            out[a] = math.exp((q_row[a] - m) / temperature)
            total += out[a]
        else:
            out[a] = 0.0
    for a in range(allowed.shape[0]):
        out[a] /= total


@nb.njit(cache=True)
def select_action(q_row, allowed, policy, explore, rng, probs) -> int:
    """One of the allowed actions (at least one must be allowed). Boltzmann and random use one
    uniform draw; ε-greedy one or two."""
    if policy == POLICY_BOLTZMANN:
        boltzmann_probs(q_row, allowed, explore, probs)
    else:
        n_allowed = 0
        for a in range(allowed.shape[0]):
            if allowed[a]:
                n_allowed += 1
        greedy = -1
        if policy == POLICY_EPSILON and rng.random() >= explore:
            for a in range(allowed.shape[0]):  # first maximiser: a deterministic tie-break
                if allowed[a] and (greedy < 0 or q_row[a] > q_row[greedy]):
                    greedy = a
        for a in range(allowed.shape[0]):
            if not allowed[a]:
                probs[a] = 0.0
            elif greedy >= 0:
                probs[a] = 1.0 if a == greedy else 0.0
            else:
                probs[a] = 1.0 / n_allowed
    u = rng.random()
    acc = 0.0
    last = -1
    for a in range(allowed.shape[0]):
        if probs[a] > 0.0:
            acc += probs[a]
            last = a
            if u < acc:
                return a
    return last  # u within round-off of 1


@nb.njit(cache=True)
def state_value(Q, s, allowed, n_allowed, forced_back, use_allowed) -> float:
    """max_a Q(s, a) of eq. (7): over the five actions (``use_allowed`` False; plus the back move
    when it is a choice) or the allowed ones;
    a state whose next move is forced to be the back move is worth Q(s, back)."""
    if forced_back or n_allowed == 0:
        return Q[s, ACTION_BACK]
    best = -np.inf
    for b in range(allowed.shape[0]):
        if (allowed[b] or (not use_allowed and b < N_ACTIONS)) and Q[s, b] > best:
            best = Q[s, b]
    return best


@nb.njit(cache=True)
def q_update(Q, s, a, r, value_next, terminal, alpha, gamma) -> float:
    """Eq. (7): Q(s,a) ← (1-α) Q(s,a) + α [r + γ max_a' Q(s',a')]. No bootstrap at the goal,
    where the cycle ends. Returns the new value."""
    target = r if terminal else r + gamma * value_next
    Q[s, a] = (1.0 - alpha) * Q[s, a] + alpha * target
    return Q[s, a]


@nb.njit(cache=True)
def oracle_allowed(W, P, S, allowed) -> int:
    """Allowed = the actions whose one-step move touches nothing (the simulator's exact
    swept-disk test, with the turn convention of ``kernels.step_core``). Returns how many."""
    x = S[K.S_X]
    y = S[K.S_Y]
    goal = W[3]
    base = math.atan2(goal[1] - y, goal[0] - x) if P[P_FRAME] == FRAME_GOAL else S[K.S_THETA]
    n = 0
    for a in range(N_ACTIONS):
        th = base + K.TURNS[a]
        allowed[a] = K.sweep_time(W, P[P_RADIUS], x, y, P[P_STEP] * math.cos(th),
                                  P[P_STEP] * math.sin(th)) > 1.0
        if allowed[a]:
            n += 1
    return n


@nb.njit(cache=True)
def shield_allowed(mode, forbidden, s, W, P, S, allowed) -> int:
    """Fill ``allowed`` for the current state; returns the number of allowed actions."""
    if mode == SHIELD_ORACLE:
        return oracle_allowed(W, P, S, allowed)
    n = 0
    for a in range(N_ACTIONS):
        allowed[a] = mode != SHIELD_TABLE or not forbidden[s, a]
        if allowed[a]:
            n += 1
    return n


# ------------------------------------------------------------------------------------------------
# the learning loop (paper section 4.5, step 2), all cycles of a run in one compiled call
# ------------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def back_is_free(W, P, S) -> bool:
    """Does the back move (one step backwards along the heading) touch nothing?"""
    th = S[K.S_THETA]
    return K.sweep_time(W, P[P_RADIUS], S[K.S_X], S[K.S_Y], -P[P_STEP] * math.cos(th),
                        -P[P_STEP] * math.sin(th)) > 1.0


@nb.njit(cache=True)
def learn(W, P, start, Q, forbidden, shield_mode, policy, explore, alpha, gamma, use_allowed,
          back_on_collision, back_choice, max_steps, rng, record, traj, traj_len,
          steps, collisions, returns, reached, path_length, interventions, back_moves,
          collision_table):
    """Run ``len(explore)`` learning cycles from ``start``; a cycle ends at the goal or after
    ``max_steps`` decisions. Q (256, 6) is updated in place; per-cycle metrics go to the output
    arrays, and ``collision_table[s, a]`` counts the collisions of action a taken in state s.
    ``record[c] >= 0`` stores cycle c's path (x, y of the start and after every decision) in
    ``traj[record[c]]``, its length in ``traj_len[record[c]]``."""
    S = np.empty(K.STATE_LEN)
    noise = np.zeros(K.NOISE_LEN)
    sense = np.empty(K.SENSE_LEN)
    obs = np.empty(4, dtype=np.int64)
    # the policy chooses among the five actions, and the back move too when ``back_choice``
    n_choice = N_COLUMNS if back_choice else N_ACTIONS
    allowed = np.ones(n_choice, dtype=np.bool_)
    probs = np.empty(n_choice)
    learning = policy != POLICY_RANDOM
    for c in range(explore.shape[0]):
        # step 1 / 2(1): the robot at the start; sense and discretise
        K.reset(W, P, S, start, rng, noise, sense, obs)
        s = K.flat_index(obs)
        n_allowed = shield_allowed(shield_mode, forbidden, s, W, P, S, allowed)
        if back_choice:  # never in the table; the oracle forbids it where it would collide
            allowed[ACTION_BACK] = shield_mode != SHIELD_ORACLE or back_is_free(W, P, S)
        slot = record[c]
        if slot >= 0:
            traj[slot, 0, 0] = S[K.S_X]
            traj[slot, 0, 1] = S[K.S_Y]
        n_col = 0
        n_int = 0
        n_back = 0
        ret = 0.0
        dist = 0.0
        got = False
        reflex = False  # the previous move of one of the five actions hit something
        t = 0
        while t < max_steps and not got:
            # 2(2)-(3): choose among the allowed actions; none allowed (or the collision
            # reflex) -> the back move
            if n_allowed < N_ACTIONS:
                n_int += 1
            if n_allowed == 0 or reflex:
                a = ACTION_BACK
                n_back += 1
            else:
                a = select_action(Q[s], allowed, policy, explore[c], rng, probs)
                if a == ACTION_BACK:
                    n_back += 1
            # 2(4): move, sense the new state, reward of eq. (6)
            x0 = S[K.S_X]
            y0 = S[K.S_Y]
            r, col, got = K.step(W, P, S, a, rng, noise, sense, obs)
            s_next = K.flat_index(obs)
            t += 1
            dist += math.hypot(S[K.S_X] - x0, S[K.S_Y] - y0)
            ret += r
            if col:
                n_col += 1
                collision_table[s, a] += 1
            if slot >= 0:
                traj[slot, t, 0] = S[K.S_X]
                traj[slot, t, 1] = S[K.S_Y]
            # the allowed set of s' serves the bootstrap and the next choice; the reflex never
            # follows a back move (that would push on into whatever stopped it)
            n_allowed = shield_allowed(shield_mode, forbidden, s_next, W, P, S, allowed)
            if back_choice:
                allowed[ACTION_BACK] = shield_mode != SHIELD_ORACLE or back_is_free(W, P, S)
            reflex = back_on_collision and col and a != ACTION_BACK
            if n_allowed == 0 and col and a == ACTION_BACK:
                # everything forbidden and the back move is blocked too: rather than push
                # backwards for the rest of the cycle, the shield gives way for one decision
                allowed[:] = True
                n_allowed = N_ACTIONS
            # 2(5): eq. (7). 2(6): after a collision the update (with its -2) is kept and the
            # cycle goes on from where the robot stopped.
            if learning:
                v = state_value(Q, s_next, allowed, n_allowed, reflex, use_allowed)
                q_update(Q, s, a, r, v, got, alpha, gamma)
            s = s_next
        if slot >= 0:
            traj_len[slot] = t + 1
        steps[c] = t
        collisions[c] = n_col
        returns[c] = ret
        reached[c] = got
        path_length[c] = dist
        interventions[c] = n_int
        back_moves[c] = n_back


# ------------------------------------------------------------------------------------------------
# results and the estimator object
# ------------------------------------------------------------------------------------------------
METRIC_NAMES: tuple[str, ...] = (
    "steps", "collisions", "return", "reached", "path_length", "interventions", "back_moves",
)


@dataclass(frozen=True, eq=False)
class CycleMetrics:
    """Per-cycle metrics of one run, one array per field (length = number of cycles)."""

    steps: np.ndarray
    collisions: np.ndarray
    returns: np.ndarray
    reached: np.ndarray
    path_length: np.ndarray
    interventions: np.ndarray
    back_moves: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> CycleMetrics:
        def i() -> np.ndarray:
            return np.zeros(n, dtype=np.int64)

        return cls(i(), i(), np.zeros(n), np.zeros(n, dtype=np.bool_), np.zeros(n), i(), i())

    def as_dict(self) -> dict[str, np.ndarray]:
        """Columns by their CSV names (``return`` for ``returns``)."""
        cols = (self.steps, self.collisions, self.returns, self.reached, self.path_length,
                self.interventions, self.back_moves)
        return dict(zip(METRIC_NAMES, cols, strict=True))

    @classmethod
    def from_dict(cls, d: dict[str, np.ndarray]) -> CycleMetrics:
        return cls(*(np.asarray(d[k]) for k in METRIC_NAMES))

    @property
    def n_cycles(self) -> int:
        return int(self.steps.shape[0])

    @property
    def accumulated_collisions(self) -> np.ndarray:
        """Figure 6's curve: collisions summed over cycles 1..k."""
        return np.cumsum(self.collisions)

    def to_csv(self) -> str:
        """CSV text, one row per cycle (numbered from 1)."""
        lines = ["cycle," + ",".join(METRIC_NAMES) + ",accumulated_collisions"]
        acc = self.accumulated_collisions
        for c in range(self.n_cycles):
            lines.append(
                f"{c + 1},{self.steps[c]},{self.collisions[c]},{self.returns[c]:.6g},"
                f"{int(self.reached[c])},{self.path_length[c]:.6g},{self.interventions[c]},"
                f"{self.back_moves[c]},{acc[c]}"
            )
        return "\n".join(lines) + "\n"


class QLearner:
    """Tabular Q-learning with an optional shield; parameters in the constructor, results as
    attributes after :meth:`fit`.

    Args:
        config: learner hyperparameters (:class:`QLearningConfig`).
        method: ``qlearning``, ``hybrid`` (needs ``shield``), ``oracle`` or ``random``.
        shield: a :class:`roughnav.agents.shield.Shield`, for ``hybrid``.
        sim: the simulator's :class:`roughnav.sim.config.SimConfig` (default: its defaults).

    Attributes after fit: ``q_table_`` (256, 6: the five actions, then the back move),
    ``metrics_`` (:class:`CycleMetrics`), ``trajectories_`` {cycle index: (n, 2) path},
    ``collision_table_`` (256, 6) int: collisions per state and action taken.
    """

    def __init__(self, config: QLearningConfig | None = None, method: Method = "qlearning",
                 shield: Any = None, sim: Any = None) -> None:
        from roughnav.sim.config import SimConfig

        if method not in METHODS:
            raise ConfigError(f"unknown method {method!r} (choose from: {', '.join(METHODS)})")
        if method == "hybrid" and shield is None:
            raise ConfigError("method 'hybrid' needs a shield (a rule source)")
        self.config = config or QLearningConfig()
        self.method = method
        self.shield = shield
        self.sim = sim or SimConfig()

    def fit(self, world: Any, cycles: int, rng: np.random.Generator,
            q_init: np.ndarray | None = None, record: tuple[int, ...] = (),
            schedule_offset: int = 0) -> QLearner:
        """Learn for ``cycles`` cycles in ``world`` (a :class:`roughnav.sim.world.World`) from
        ``q_init`` (copied; e.g. a table learned in another world) or a table of
        ``config.q_init``. ``record``: the cycle indices whose paths to keep.
        ``schedule_offset``: the exploration schedule's first cycle index."""
        cfg = self.config
        Q = check_q_table(q_init) if q_init is not None else np.full(
            (N_STATES, N_COLUMNS), cfg.q_init, dtype=np.float64)
        world.check_robot(self.sim.robot_radius)
        mode = {"hybrid": SHIELD_TABLE, "oracle": SHIELD_ORACLE}.get(self.method, SHIELD_NONE)
        forbidden = (self.shield.forbidden if mode == SHIELD_TABLE
                     else np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_))
        if self.method == "random":
            policy = POLICY_RANDOM
        else:
            policy = POLICY_BOLTZMANN if cfg.exploration == "boltzmann" else POLICY_EPSILON
        slots = np.full(cycles, -1, dtype=np.int64)
        kept = sorted({int(c) for c in record if 0 <= c < cycles})
        slots[kept] = np.arange(len(kept))
        max_steps = int(self.sim.max_steps)
        traj = np.zeros((len(kept), max_steps + 1, 2))
        traj_len = np.zeros(len(kept), dtype=np.int64)
        m = CycleMetrics.zeros(cycles)
        table = np.zeros((N_STATES, N_COLUMNS), dtype=np.int64)
        learn(world.pack(), self.sim.pack(), world.start_array(), Q, forbidden, mode, policy,
              cfg.schedule(cycles, schedule_offset), cfg.alpha, cfg.gamma,
              cfg.bootstrap == "allowed", cfg.on_collision == "back", cfg.back_move == "choice",
              max_steps, rng, slots, traj, traj_len,
              m.steps, m.collisions, m.returns, m.reached, m.path_length, m.interventions,
              m.back_moves, table)
        self.q_table_ = Q
        self.collision_table_ = table
        self.metrics_ = m
        self.trajectories_ = {c: traj[i, : traj_len[i]].copy() for i, c in enumerate(kept)}
        return self


def check_q_table(q: Any, where: str = "Q-table") -> np.ndarray:
    """A float64 copy of ``q`` if it is a finite (256, 6) numeric table; ConfigError otherwise
    (one line: what is wrong, and what the environment needs)."""
    try:
        arr = np.asarray(q)
    except (TypeError, ValueError, OverflowError) as err:  # ragged nesting, odd objects
        raise ConfigError(f"is not a numeric table ({err.__class__.__name__})",
                          where=where) from None
    if arr.dtype.kind not in "fiu":
        raise ConfigError(f"must hold numbers (got dtype {arr.dtype})", where=where)
    if arr.shape != (N_STATES, N_COLUMNS):
        raise ConfigError(
            f"has shape {arr.shape}, but this environment's Q-table is ({N_STATES}, "
            f"{N_COLUMNS}): {N_STATES} states x ({N_ACTIONS} actions + the back move)",
            where=where)
    with np.errstate(over="ignore", invalid="ignore"):  # too large for float64: inf, refused
        out = np.array(arr, dtype=np.float64, copy=True)
    bad = np.count_nonzero(~np.isfinite(out))
    if bad:
        raise ConfigError(f"holds {bad} NaN or infinite value{'s' if bad > 1 else ''}",
                          where=where)
    return out
