"""Tabular Q-learning (paper eqs. (2), (7)) with an optional shield (section 4.5), compiled.

Read top to bottom: the hyperparameters (:class:`QLearningConfig`), the numba building blocks
(Boltzmann choice, the bootstrap value, the Q update), the compiled learning loop :func:`learn`
that runs cycles of a run on the simulator's fast path, the per-cycle metrics, and
:class:`QLearner`, the small estimator object a user or the experiment runner calls. The same
algorithm in plain Python over the Gymnasium env, line for line, is
:mod:`roughnav.agents.gym_qlearning` (``roughnav train --engine python``); both give the same
numbers to the last bit.

Methods (they differ only in the shield the controller applies):

``qlearning``  plain tabular Q-learning, Boltzmann (or ε-greedy) over the five actions.
``hybrid``     the paper's method: in a state the rough-set rules describe, the forbidden actions
               are excluded from the Boltzmann choice. Step 2(3) re-draws a forbidden action that
               the policy picked ("goto (2)"); re-drawing until an allowed action comes up is
               exactly sampling the Boltzmann distribution renormalised over the allowed actions,
               which is what we do (one draw instead of a loop).
``hybrid-learned`` the same with rough-set rules learned from the robot's own experience
               (:mod:`roughnav.agents.rule_learning`) and the ``retreat_yield`` fallback.
``oracle``     the same with the forbidden set from the true geometry: exactly the actions whose
               one-step move would touch something (how much safety a perfect one-step shield
               buys; a reference point above the rules).
``random``     uniform random actions, no learning (a floor for tests and the report).

What a decision allows, the back move when everything is forbidden, the collision reflex, the
give-way and the fallbacks are the simulator's controller (:mod:`roughnav.sim.controller`), the
same code the Gymnasium env runs.

The Q-table has six columns: the five actions of the decision table, then the back move. The
back move gets a Q value like any move made, so that a state where it is forced is valued by
what really happens there (see ``state_value``).

Every random number (action choice and sensor noise) comes from the one
``numpy.random.Generator`` passed in, so a run is a pure function of its seed: serial,
multi-process and Ray runs agree to the last bit, and so do runs cut into chunks of cycles.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import Any, Literal, NamedTuple, cast

import numpy as np

from roughnav._numba import numba as nb
from roughnav.agents.methods import LEARNED_FALLBACK, METHODS, RULE_METHODS, Method
from roughnav.agents.metrics import AUDIT_FIELDS, CycleMetrics
from roughnav.errors import ConfigError, check_keys
from roughnav.sim import controller as C
from roughnav.sim import kernels as K
from roughnav.sim.config import ACTION_BACK, N_ACTIONS, N_MOVES
from roughnav.sim.generators import addresses, generator_at
from roughnav.sim.records import N_SONARS, N_ZONES, ROBOT, Noise, Sensing
from roughnav.sim.state import N_STATES, level_edges, shield_key_weights

ENGINES: tuple[str, ...] = ("compiled", "python")
Engine = Literal["compiled", "python"]

# policies as the compiled loop sees them
POLICY_BOLTZMANN, POLICY_EPSILON, POLICY_RANDOM = 0, 1, 2

#: decisions per compiled call at most (about 0.1-0.3 s): the loop runs in chunks of cycles, so
#: that Ctrl-C and progress are seen between chunks; the chunking never changes a number
CHUNK_DECISIONS = 100_000
_CONTROLLER = C.ControllerConfig()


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
        on_collision, back_move, on_all_forbidden, retreat_window: the controller's options
            (:class:`roughnav.sim.controller.ControllerConfig`, same defaults), recorded with
            the learner's. ``on_collision``: ``"back"`` the collision reflex (the paper's
            "moving is forward or back": in the goal frame every turn points within 45° of the
            goal, so a robot touching an obstacle that lies towards the goal can push into it
            for the rest of the cycle; backing off is what gets it free), ``"continue"`` none.
            ``back_move``: ``"forced"`` or also a sixth ``"choice"``. ``on_all_forbidden``:
            ``"back"``, ``"yield"`` or ``"retreat_yield"``. ``online``: online refinement of a
            rule shield (a pair that collided is forbidden for the rest of the run).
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
    on_collision: C.OnCollision = _CONTROLLER.on_collision
    back_move: C.BackMove = _CONTROLLER.back_move
    on_all_forbidden: C.OnAllForbidden = _CONTROLLER.on_all_forbidden
    retreat_window: int = _CONTROLLER.retreat_window
    online: bool = _CONTROLLER.online
    dead_ends: bool = _CONTROLLER.dead_ends
    loop_breaker: bool = _CONTROLLER.loop_breaker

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
        choices = {"exploration": ("boltzmann", "epsilon"), "bootstrap": ("all", "allowed")}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise bad(name, "must be one of " + ", ".join(repr(a) for a in allowed))
        try:
            self.controller()
        except ConfigError as err:
            raise ConfigError(err.message, where=f"learner.{err.where}") from None

    def controller(self) -> C.ControllerConfig:
        """The controller's options."""
        return C.ControllerConfig(self.on_collision, self.back_move, self.on_all_forbidden,
                                  self.retreat_window, self.online, self.dead_ends,
                                  self.loop_breaker)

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
def state_value(Q, s, allowed, forced, use_allowed) -> float:
    """max_a Q(s, a) of eq. (7): over the five actions (``use_allowed`` False; plus the back move
    when it is a choice) or the allowed ones; a state whose next move is forced to be the back
    move is worth Q(s, back)."""
    if forced:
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


# ------------------------------------------------------------------------------------------------
# the learning loop (paper section 4.5, step 2), cycles of a run in one compiled call
# ------------------------------------------------------------------------------------------------
class LearnerParams(NamedTuple):
    """The learner's hyperparameters as the compiled loop reads them."""

    policy: int  # POLICY_BOLTZMANN, POLICY_EPSILON or POLICY_RANDOM (no learning)
    alpha: float
    gamma: float
    use_allowed: bool  # bootstrap over the allowed actions
    max_steps: int  # decisions per cycle at most
    explore: np.ndarray  # float64 (cycles,): T or ε of each cycle
    log_levels: int  # the decision log's sonar levels K (0: no log)
    log_edges: np.ndarray  # float64 (K - 1,): the upper ends of the log's sonar levels
    log_weights: np.ndarray  # int64 (11,): the log's mixed-radix key of a whole shield state


class RunBuffers(NamedTuple):
    """What the compiled loop updates: the Q-table, per-cycle metrics, the collision and visit
    tables, the shield audit and the recorded paths. ``slots[c] >= 0`` keeps cycle c's path
    (x, y of the start and after every decision) in ``paths[slots[c]]``, its length in
    ``path_lengths[slots[c]]``."""

    q_table: np.ndarray  # float64 (256, 6)
    collision_table: np.ndarray  # int64 (256, 6): collisions per state and move made
    visit_table: np.ndarray  # int64 (256, 6): decisions per state and move made
    audit: np.ndarray  # int64 (4,): AUDIT_FIELDS
    metrics: CycleMetrics
    slots: np.ndarray  # int64 (cycles,)
    paths: np.ndarray  # float64 (kept, max_steps + 1, 2)
    path_lengths: np.ndarray  # int64 (kept,)
    log: DecisionLog
    trace: np.ndarray  # float64 (kept, max_steps + 1, len(TRACE_FIELDS)) or (kept, 0, 0): none


#: a traced cycle's columns (one row per decision, then one for the end state): the state the
#: decision is made in (pose, sonars, levels, the controller's verdict: rule bits before any
#: fallback, the allowed set after it, the Q-row the policy chose by), then what was done
#: (``choice`` is the policy's pick, -1 when forced; the last row's are -1 and 0). A replay
#: (roughnav.experiments.replay) draws frames and the viewer from these.
TRACE_FIELDS: tuple[str, ...] = (
    "x", "y", "theta", *(f"sonar{i}" for i in range(N_SONARS)), "F", "L", "R", "G", "s",
    "last_move", "forced", "reflex", "yielded", "n_allowed", "forbid",
    *(f"allowed{a}" for a in range(N_MOVES)), *(f"q{a}" for a in range(N_MOVES)), "clearance",
    "choice", "move", "reward", "collided", "reached", "moved", "intervention",
)
_T = {name: i for i, name in enumerate(TRACE_FIELDS)}
T_SONAR, T_LEVELS, T_ALLOWED, T_Q = _T["sonar0"], _T["F"], _T["allowed0"], _T["q0"]
T_X, T_Y, T_THETA, T_S, T_LAST, T_FORCED = _T["x"], _T["y"], _T["theta"], _T["s"], \
    _T["last_move"], _T["forced"]
T_REFLEX, T_YIELDED, T_NALLOWED, T_FORBID, T_CLEAR = _T["reflex"], _T["yielded"], \
    _T["n_allowed"], _T["forbid"], _T["clearance"]
T_CHOICE, T_MOVE, T_REWARD, T_COLLIDED, T_REACHED, T_MOVED, T_INTERVENTION = (
    _T[k] for k in ("choice", "move", "reward", "collided", "reached", "moved", "intervention"))


@nb.njit(cache=True)  # a call, not inlined: learn() compiles in less time
def _trace_state(row, robot, sensing, allowed, q_row, clear):
    """The state columns of a trace row (the action columns are set after the move)."""
    r = robot[0]
    row[T_X] = r.x
    row[T_Y] = r.y
    row[T_THETA] = r.theta
    for i in range(N_SONARS):
        row[T_SONAR + i] = sensing.sonar[i]
    for i in range(4):
        row[T_LEVELS + i] = sensing.levels[i]
    row[T_S] = r.s
    row[T_LAST] = r.last_move
    row[T_FORCED] = r.forced
    row[T_REFLEX] = r.reflex
    row[T_YIELDED] = r.yielded
    row[T_NALLOWED] = r.n_allowed
    row[T_FORBID] = r.forbid
    for a in range(N_MOVES):
        row[T_ALLOWED + a] = allowed[a] if a < allowed.shape[0] else 0.0
        row[T_Q + a] = q_row[a]
    row[T_CLEAR] = clear
    row[T_CHOICE] = -1.0
    row[T_MOVE] = -1.0


class DecisionLog(NamedTuple):
    """Every decision's shield state over the individual sonars (its whole key, all eleven
    attributes at ``log_levels`` levels), the move made and whether it collided: the experience
    a sonar shield is learned from. Decisions past the capacity are not logged (``count`` keeps
    counting)."""

    keys: np.ndarray  # int64 (capacity,)
    moves: np.ndarray  # int8 (capacity,)
    collided: np.ndarray  # bool (capacity,)
    # (a field named like tuple.count, which it hides; the kernels read it by this name)
    count: np.ndarray  # type: ignore[assignment]  # int64 (1,): decisions seen

    @classmethod
    def empty(cls, capacity: int = 0) -> DecisionLog:
        return cls(np.zeros(capacity, dtype=np.int64), np.zeros(capacity, dtype=np.int8),
                   np.zeros(capacity, dtype=np.bool_), np.zeros(1, dtype=np.int64))

    def used(self) -> DecisionLog:
        n = min(int(self.count[0]), self.keys.shape[0])
        return DecisionLog(self.keys[:n], self.moves[:n], self.collided[:n], self.count)


@nb.njit(cache=True)
def learn(world, params, control, learner, generator, out):
    """Run ``len(learner.explore)`` learning cycles from the world's start; a cycle ends at the
    goal or after ``max_steps`` decisions. Every decision is the controller's
    (:func:`roughnav.sim.controller.step`): the policy chooses among the allowed actions unless
    the move is forced. ``generator`` is the run's Generator by address (a one-row table of
    :func:`roughnav.sim.generators.addresses`). Updates ``out`` (a :class:`RunBuffers`) in place."""
    # by address, not as a Generator argument: numba's unboxing of a Generator calls
    # ctypes.cast, and an exception raised there (a Ctrl-C) leaves a null function pointer that
    # the first draw jumps to
    rng = generator_at(generator, 0)
    Q = out.q_table
    m = out.metrics
    robot = np.zeros(1, dtype=ROBOT)  # read as robot[0]: a bare record does not own memory
    noise = Noise(np.zeros(N_SONARS), np.zeros(N_SONARS))
    sensing = Sensing(np.zeros(N_SONARS), np.zeros(N_ZONES), np.zeros(4, dtype=np.int64))
    # the policy chooses among the five actions, and the back move too when it is a choice
    allowed = np.ones(N_MOVES if control.back_choice else N_ACTIONS, dtype=np.bool_)
    probs = np.empty(allowed.shape[0])
    learning = learner.policy != POLICY_RANDOM
    log = out.log
    log_values = np.zeros(11, dtype=np.float64)
    for c in range(learner.explore.shape[0]):
        # step 1 / 2(1): the robot at the start; sense and discretise
        K.draw_noise(params, rng, noise)
        C.reset(world, params, control, robot, world.start_x, world.start_y,
                world.start_heading, noise, sensing, allowed)
        s = robot[0].s
        slot = out.slots[c]
        tracing = slot >= 0 and out.trace.shape[1] > 0
        clear = K.clearance(world, params.radius, robot[0].x, robot[0].y)
        min_clear = clear
        if slot >= 0:
            out.paths[slot, 0, 0] = robot[0].x
            out.paths[slot, 0, 1] = robot[0].y
        if tracing:
            _trace_state(out.trace[slot, 0], robot, sensing, allowed, Q[s], clear)
        n_col = 0
        n_int = 0
        n_back = 0
        ret = 0.0
        dist = 0.0
        got = False
        t = 0
        while t < learner.max_steps and not got:
            # 2(2)-(3): choose among the allowed actions (nothing to choose when forced)
            a = ACTION_BACK
            if not robot[0].forced:
                a = select_action(Q[s], allowed, learner.policy, learner.explore[c], rng, probs)
                if tracing:
                    out.trace[slot, t, T_CHOICE] = a
            if control.shield == C.SHIELD_TABLE or control.shield == C.SHIELD_SONAR:
                # the rule shield's verdict against the geometry
                n_forbidden, n_free = C.audit(world, params, control, robot)
                out.audit[2] += n_forbidden
                out.audit[3] += n_free
                if n_forbidden == N_ACTIONS:
                    out.audit[0] += 1
                    out.audit[1] += n_free > 0
            i = log.count[0]
            if learner.log_levels > 0:  # the state before the move, over the nine sonars
                C.sonar_values(sensing, learner.log_edges, robot[0].last_move, log_values)
                log.count[0] += 1
            # 2(4): move, sense the new state, reward of eq. (6)
            K.draw_noise(params, rng, noise)
            a, r, col, got, moved, intervention = C.step(world, params, control, robot, a,
                                                         noise, sensing, allowed)
            if learner.log_levels > 0 and i < log.keys.shape[0]:
                key = 0
                for j in range(11):
                    key += int(log_values[j]) * learner.log_weights[j]
                log.keys[i] = key
                log.moves[i] = a
                log.collided[i] = col
            out.visit_table[s, a] += 1
            t += 1
            dist += moved
            ret += r
            n_int += intervention
            n_back += a == ACTION_BACK
            if col:
                n_col += 1
                out.collision_table[s, a] += 1
            clear = K.clearance(world, params.radius, robot[0].x, robot[0].y)
            min_clear = min(min_clear, clear)
            if slot >= 0:
                out.paths[slot, t, 0] = robot[0].x
                out.paths[slot, t, 1] = robot[0].y
            if tracing:
                done = out.trace[slot, t - 1]
                done[T_MOVE] = a
                done[T_REWARD] = r
                done[T_COLLIDED] = col
                done[T_REACHED] = got
                done[T_MOVED] = moved
                done[T_INTERVENTION] = intervention
            # 2(5): eq. (7). 2(6): after a collision the update (with its -2) is kept and the
            # cycle goes on from where the robot stopped.
            if learning:
                v = state_value(Q, robot[0].s, allowed, robot[0].forced, learner.use_allowed)
                q_update(Q, s, a, r, v, got, learner.alpha, learner.gamma)
            s = robot[0].s
            if tracing:  # the new state, with the Q-row as updated
                _trace_state(out.trace[slot, t], robot, sensing, allowed, Q[s], clear)
        if slot >= 0:
            out.path_lengths[slot] = t + 1
        m.steps[c] = t
        m.collisions[c] = n_col
        m.returns[c] = ret
        m.reached[c] = got
        m.path_length[c] = dist
        m.interventions[c] = n_int
        m.back_moves[c] = n_back
        m.min_clearance[c] = min_clear


# ------------------------------------------------------------------------------------------------
# results and the estimator object
# ------------------------------------------------------------------------------------------------
class QLearner:
    """Tabular Q-learning with an optional shield; parameters in the constructor, results as
    attributes after :meth:`fit`.

    Args:
        config: learner hyperparameters and the controller's options (:class:`QLearningConfig`).
        method: ``qlearning``, ``hybrid`` or ``hybrid-learned`` (both need ``shield``;
            ``hybrid-learned`` always uses the ``retreat_yield`` fallback), ``oracle`` or
            ``random`` (uniform actions, no learning, no shield).
        shield: for the rule methods: a :class:`roughnav.sim.shield.Shield` (or anything
            :func:`roughnav.sim.controller.resolve_shield` takes).
        sim: the simulator's :class:`roughnav.sim.config.SimConfig` (default: its defaults).
        engine: ``"compiled"`` (the numba loop :func:`learn`) or ``"python"`` (the plain-Python
            loop over the Gymnasium env, :mod:`roughnav.agents.gym_qlearning`); the same numbers.
        random_policy: uniform actions among the allowed ones and no learning, under the
            method's shield (the random-walk baseline of a shield); ``random`` is this with
            no shield.

    Attributes after fit: ``q_table_`` (256, 6: the five actions, then the back move),
    ``metrics_`` (:class:`CycleMetrics`), ``trajectories_`` {cycle index: (n, 2) path},
    ``collision_table_`` and ``visit_table_`` (256, 6) int: collisions and decisions per state
    and move made, ``audit_`` (4,) int: the table shield against the geometry
    (:data:`AUDIT_FIELDS`; zeros without a table shield).
    """

    def __init__(self, config: QLearningConfig | None = None, method: Method = "qlearning",
                 shield: Any = None, sim: Any = None, engine: Engine = "compiled", *,
                 random_policy: bool = False) -> None:
        from roughnav.sim.config import SimConfig

        if method not in METHODS:
            raise ConfigError(f"unknown method {method!r} (choose from: {', '.join(METHODS)})")
        if method in RULE_METHODS and shield is None:
            raise ConfigError(f"method {method!r} needs a shield (a rule source)")
        if engine not in ENGINES:
            raise ConfigError(f"unknown engine {engine!r} (choose from: {', '.join(ENGINES)})")
        self.config = config or QLearningConfig()
        if method == "hybrid-learned":  # run as the learned shield says (fallback, online)
            self.config = replace(self.config,
                                  on_all_forbidden=cast(C.OnAllForbidden, getattr(shield, "fallback", None)
                                                        or LEARNED_FALLBACK),
                                  online=bool(getattr(shield, "online", False)),
                                  dead_ends=bool(getattr(shield, "dead_ends", False)),
                                  loop_breaker=bool(getattr(shield, "loop_breaker", False)))
        self.random_policy = random_policy or method == "random"
        self.method = method
        self.shield = shield
        self.sim = sim or SimConfig()
        self.engine = engine

    @property
    def shield_argument(self) -> Any:
        """The shield the controller applies: None, ``"oracle"`` or the rules' table."""
        if self.method in RULE_METHODS:
            return self.shield
        return "oracle" if self.method == "oracle" else None

    def fit(self, world: Any, cycles: int, rng: np.random.Generator,
            q_init: np.ndarray | None = None, record: tuple[int, ...] = (),
            schedule_offset: int = 0, *, chunk_cycles: int | None = None,
            progress: Callable[[int], None] | None = None, log_levels: int = 0,
            log_capacity: int = 0, log_spacing: str = "uniform",
            trace: bool = False) -> QLearner:
        """Learn for ``cycles`` cycles in ``world`` (a :class:`roughnav.sim.world.World`) from
        ``q_init`` (copied; e.g. a table learned in another world) or a table of
        ``config.q_init``. ``record``: the cycle indices whose paths to keep.
        ``schedule_offset``: the exploration schedule's first cycle index. The compiled loop
        runs ``chunk_cycles`` cycles per call (default: about CHUNK_DECISIONS decisions), and
        ``progress(cycles done)`` is called after each chunk; neither changes a number.
        ``log_levels`` K > 0 keeps a :class:`DecisionLog` of up to ``log_capacity`` decisions
        (their shield states over the nine sonars at K levels, cut by ``log_spacing``:
        :data:`roughnav.sim.state.SPACINGS`) in ``decision_log_`` (compiled engine only; it
        draws no random number and changes no number). ``trace``: keep every decision of the
        recorded cycles in ``traces_`` {cycle: (n + 1, len(TRACE_FIELDS))} (compiled engine
        only; changes no number either)."""
        cfg = self.config
        Q = check_q_table(q_init) if q_init is not None else np.full(
            (N_STATES, N_MOVES), cfg.q_init, dtype=np.float64)
        world.check_robot(self.sim.robot_radius)
        explore = cfg.schedule(cycles, schedule_offset)
        kept = sorted({int(c) for c in record if 0 <= c < cycles})
        if self.engine == "python":
            from roughnav.agents import gym_qlearning

            if trace:
                raise ConfigError("a traced run needs the compiled engine", where="engine")
            res = gym_qlearning.q_learning(
                world, self.sim, cfg, self.shield_argument, self.random_policy, explore,
                rng, Q, kept, progress)
            self.q_table_, self.metrics_ = res.q_table, res.metrics
            self.collision_table_, self.visit_table_ = res.collision_table, res.visit_table
            self.audit_, self.trajectories_ = res.audit, res.paths
            return self
        shield = C.resolve_shield(self.shield_argument)
        policy = (POLICY_RANDOM if self.random_policy
                  else POLICY_BOLTZMANN if cfg.exploration == "boltzmann" else POLICY_EPSILON)
        max_steps = int(self.sim.max_steps)
        learner = LearnerParams(policy, cfg.alpha, cfg.gamma, cfg.bootstrap == "allowed",
                                max_steps, explore, int(log_levels),
                                level_edges(max(int(log_levels), 1), self.sim.d_r, log_spacing),
                                shield_key_weights(max(int(log_levels), 1)))
        slots = np.full(cycles, -1, dtype=np.int64)
        slots[kept] = np.arange(len(kept))
        m = CycleMetrics.zeros(cycles)
        out = RunBuffers(Q, np.zeros((N_STATES, N_MOVES), dtype=np.int64),
                         np.zeros((N_STATES, N_MOVES), dtype=np.int64),
                         np.zeros(len(AUDIT_FIELDS), dtype=np.int64), m, slots,
                         np.zeros((len(kept), max_steps + 1, 2)),
                         np.zeros(len(kept), dtype=np.int64),
                         DecisionLog.empty(log_capacity if log_levels > 0 else 0),
                         np.zeros((len(kept), max_steps + 1, len(TRACE_FIELDS)) if trace
                                  else (len(kept), 0, 0)))
        wrec, params = world.pack(), self.sim.params()
        control = cfg.controller().record(shield.mode, shield.forbidden,
                                          shield.matcher(self.sim.d_r))
        generator = addresses(rng)[None]  # rng stays alive (and referenced) for every call
        step = chunk_cycles or max(1, CHUNK_DECISIONS // max_steps)
        for c0 in range(0, cycles, step):  # Ctrl-C is seen between chunks
            c1 = min(cycles, c0 + step)
            learn(wrec, params, control, learner._replace(explore=explore[c0:c1]), generator,
                  out._replace(metrics=m.chunk(c0, c1), slots=slots[c0:c1]))
            if progress is not None:
                progress(c1)
        self.q_table_ = Q
        self.collision_table_ = out.collision_table
        self.visit_table_ = out.visit_table
        self.audit_ = out.audit
        self.metrics_ = m
        self.trajectories_ = {c: out.paths[i, : out.path_lengths[i]].copy()
                              for i, c in enumerate(kept)}
        self.decision_log_ = out.log.used()
        # a recorded cycle's trace: one row per decision and one for the end state
        self.traces_ = {c: out.trace[i, : out.path_lengths[i]].copy()
                        for i, c in enumerate(kept)} if trace else {}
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
    if arr.shape != (N_STATES, N_MOVES):
        raise ConfigError(
            f"has shape {arr.shape}, but this environment's Q-table is ({N_STATES}, "
            f"{N_MOVES}): {N_STATES} states x ({N_ACTIONS} actions + the back move)",
            where=where)
    with np.errstate(over="ignore", invalid="ignore"):  # too large for float64: inf, refused
        out = np.array(arr, dtype=np.float64, copy=True)
    bad = np.count_nonzero(~np.isfinite(out))
    if bad:
        raise ConfigError(f"holds {bad} NaN or infinite value{'s' if bad > 1 else ''}",
                          where=where)
    return out
