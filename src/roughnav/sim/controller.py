"""The shielded controller: what happens at one decision of the robot, in one compiled place.

The paper's method (section 4.5) is more than the physics of a move. Per decision the controller
owns:

1. **the allowed set** of the current state: the rough-set shield's table (``forbidden[s, a]``),
   the oracle (exactly the actions whose one-step move touches nothing, from the simulator's
   swept-disk test), or no shield;
2. **the fallback when all five actions are forbidden** (``on_all_forbidden``):
   ``"back"`` -- the forced back move (the faithful default); ``"yield"`` -- the shield gives
   way and the policy chooses among all its actions; ``"retreat_yield"`` -- one back move, and
   if the robot is again in an all-forbidden state within ``retreat_window`` decisions, yield;
   ``"patient"`` -- the back move, but the :data:`PATIENCE`-th back-off of a cycle yields
   once (and the count starts again): a stall breaker;
3. **the collision reflex** (``on_collision="back"``): after a move of one of the five actions
   that hit something, the next move is the back move (whatever is chosen);
4. **the give-way**: everything forbidden and the back move itself just hit something -- the
   shield gives way for that decision instead of pushing backwards into whatever stopped it;
5. **the back move as a sixth choice** (``back_move="choice"``): the rules never forbid it; the
   oracle forbids it where it would collide.

A decision is: :func:`reset` or :func:`step` leaves in the robot record the decision of the new
state (``n_allowed``, ``forced``, ``reflex``, ``yielded``) and the allowed set in ``allowed``
(5 entries, 6 with the back move as a choice); the policy chooses among the allowed entries
(nothing to choose when ``forced``); :func:`step` makes the move and prepares the next decision.
The per-cycle memory (reflex pending, retreat window) is reset by :func:`reset`.

Both the Gymnasium env (:class:`roughnav.sim.env.NavEnv`) and the compiled Q-learner
(:func:`roughnav.agents.qlearning.learn`) call these two functions, so the env's robot is the
robot behind ``roughnav reproduce``'s numbers.

An action the shield forbids (or any action when the move is forced) is never executed: a forced
decision makes the back move, and a forbidden action is replaced by the allowed action nearest in
angle (:data:`SUBSTITUTES`), which uses no random number. A learner that chooses among the
allowed actions (as the paper's step 2(3) does) never meets a substitution.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal, NamedTuple

import numpy as np

from roughnav._numba import numba as nb
from roughnav.errors import ConfigError
from roughnav.sim import kernels as K
from roughnav.sim.borrow import scratch
from roughnav.sim.config import ACTION_BACK, FALLBACKS, N_ACTIONS, N_MOVES, TURN_ANGLES_DEG
from roughnav.sim.sonar_shield import RuleMatcher, empty_matcher
from roughnav.sim.state import GOAL_CODE, LAST_MOVE_START, N_SHIELD_ATTRIBUTES, N_STATES

SHIELD_NONE, SHIELD_TABLE, SHIELD_ORACLE, SHIELD_SONAR = 0, 1, 2, 3
FALLBACK_BACK, FALLBACK_YIELD, FALLBACK_RETREAT_YIELD, FALLBACK_PATIENT = 0, 1, 2, 3
#: for the ``patient`` fallback: back-offs in a cycle before the shield yields once (a stall
#: breaker: a cycle that keeps backing off is stuck where the rules may block wrongly)
PATIENCE = 200
#: for the loop breaker (``loop_breaker``, with online refinement): a (shield state, move) that
#: led into an all-forbidden state this often in a row is a dead end, remembered like a
#: collision. Without it a state whose one allowed move leads where everything is forbidden is
#: a two-step loop the policy cannot leave (the back move returns the robot to the same pose).
LOOP_REPEATS = 30

#: slots of a robot's online memory (a power of two): it holds at most 3/4 of them, 3,072
#: (shield state, move) pairs that collided; a fuller memory learns nothing more (never seen in
#: a 300-cycle run, which collides far less than that under a shield)
MEMORY_SLOTS = 4096
_ALL_FORBIDDEN = (1 << N_ACTIONS) - 1
#: the online memory's bits: the moves that collided, then (from this bit) the moves found free
_FREE_SHIFT = 8
#: the largest retreat window accepted (a larger one is a typo; it would mean "always yield after
#: the first retreat")
MAX_RETREAT_WINDOW = 1_000_000

OnCollision = Literal["continue", "back"]
BackMove = Literal["forced", "choice"]
OnAllForbidden = Literal["back", "yield", "retreat_yield", "patient"]


@dataclass(frozen=True)
class ControllerConfig:
    """The controller's options; the defaults are ``roughnav reproduce``'s (the paper's method as
    the report runs it).

    Attributes:
        on_collision: ``"back"``: after a collision of one of the five actions the next move is
            the back move (the collision reflex); ``"continue"``: the next decision is the
            policy's, from where the robot stopped.
        back_move: ``"forced"``: the back move is made only by the controller (reflex,
            fallback); ``"choice"``: it is also a sixth action the policy may choose.
        on_all_forbidden: what happens when the shield forbids all five actions: ``"back"``,
            ``"yield"``, ``"retreat_yield"`` or ``"patient"`` (module docstring).
        retreat_window: for ``"retreat_yield"``: an all-forbidden state met within this many
            decisions after a retreat makes the shield yield.
        online: online refinement of a rule shield: a (shield state, move) pair that collided
            is forbidden from then on, for the rest of the run (the robot's, or the env's,
            lifetime; the shield state is the flat state for a table, the rules' attributes
            for a sonar shield).
        dead_ends: with ``online``, a move that led into a state where the shield forbids all
            five actions is remembered like a collision, where two actions stay allowed: the
            shield learns to keep out of the dead ends it met (where only the back move
            remains).
        loop_breaker: with ``online``, a move that led into a state where the shield forbids
            all five :data:`LOOP_REPEATS` times in a row (the robot backs off to the same pose
            and the policy makes the same move again) is remembered like a collision.
    """

    on_collision: OnCollision = "back"
    back_move: BackMove = "forced"
    on_all_forbidden: OnAllForbidden = "back"
    retreat_window: int = 2
    online: bool = False
    dead_ends: bool = False
    loop_breaker: bool = False

    def __post_init__(self) -> None:
        choices = {"on_collision": ("continue", "back"), "back_move": ("forced", "choice"),
                   "on_all_forbidden": FALLBACKS}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ConfigError(f"must be one of {', '.join(repr(a) for a in allowed)} "
                                  f"(got {getattr(self, name)!r})", where=name)
        w = self.retreat_window
        if isinstance(w, bool) or not isinstance(w, int | np.integer) \
                or not 0 <= w <= MAX_RETREAT_WINDOW:
            raise ConfigError(f"must be an integer from 0 to {MAX_RETREAT_WINDOW:_} (got {w!r})",
                              where="retreat_window")
        for name in ("online", "dead_ends", "loop_breaker"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ConfigError(f"must be true or false (got {getattr(self, name)!r})",
                                  where=name)

    @property
    def n_choices(self) -> int:
        """How many actions the policy chooses from: 5, or 6 with the back move as a choice."""
        return N_MOVES if self.back_move == "choice" else N_ACTIONS

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def record(self, shield_mode: int, forbidden: np.ndarray | None = None,
               matcher: RuleMatcher | None = None, robots: int = 1) -> ControlParams:
        """The record the compiled functions read; ``forbidden`` (256, 5) bool for a table,
        ``matcher`` for a sonar shield; ``robots``: how many robots keep an online memory (rows
        indexed by the robot record's ``row``)."""
        if forbidden is None:
            forbidden = np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_)
        online = self.online and shield_mode in (SHIELD_TABLE, SHIELD_SONAR)
        rows, slots = (robots, MEMORY_SLOTS) if online else (0, 0)
        return ControlParams(
            shield=int(shield_mode),
            forbidden=np.ascontiguousarray(forbidden, dtype=np.bool_),
            reflex=self.on_collision == "back",
            back_choice=self.back_move == "choice",
            fallback=FALLBACKS.index(self.on_all_forbidden),
            retreat_window=int(self.retreat_window),
            rules=matcher if matcher is not None else empty_matcher(),
            online=online,
            dead_ends=online and bool(self.dead_ends),
            loop_breaker=online and bool(self.loop_breaker),
            memory_keys=np.zeros((rows, slots), dtype=np.int64),
            memory_bits=np.zeros((rows, slots), dtype=np.int64),
            memory_count=np.zeros(rows, dtype=np.int64),
        )


class ControlParams(NamedTuple):
    """:class:`ControllerConfig` and the shield as the compiled functions read them."""

    shield: int  # SHIELD_NONE, SHIELD_TABLE or SHIELD_ORACLE
    forbidden: np.ndarray  # bool (256, 5): the table shield, True = forbidden
    reflex: bool  # on_collision == "back"
    back_choice: bool  # back_move == "choice"
    fallback: int  # FALLBACK_BACK, FALLBACK_YIELD, FALLBACK_RETREAT_YIELD or FALLBACK_PATIENT
    retreat_window: int
    rules: RuleMatcher  # the sonar shield's rules (empty for the others)
    online: bool  # online refinement (a rule shield only)
    dead_ends: bool  # ... also of the moves that led into an all-forbidden state
    loop_breaker: bool  # ... also of a move that led into one LOOP_REPEATS times in a row
    memory_keys: np.ndarray  # int64 (robots, MEMORY_SLOTS): key + 1 of a remembered state, 0 free
    memory_bits: np.ndarray  # int64 (robots, MEMORY_SLOTS): the moves that collided there
    memory_count: np.ndarray  # int64 (robots,): states remembered


class ResolvedShield(NamedTuple):
    """A shield argument as the controller applies it."""

    mode: int  # SHIELD_NONE, SHIELD_TABLE, SHIELD_ORACLE or SHIELD_SONAR
    forbidden: np.ndarray  # bool (256, 5): the table (all False for the other modes)
    sonar: Any  # roughnav.sim.sonar_shield.SonarRules for a sonar shield, else None

    def matcher(self, d_r: float) -> RuleMatcher | None:
        return None if self.sonar is None else self.sonar.matcher(d_r)


def resolve_shield(shield: Any) -> ResolvedShield:
    """The mode and tables of a shield argument: ``None`` (no shield), ``"oracle"``, another
    string (a rule source: ``paper``, ``table3``, a rule JSON or a decision-table CSV,
    :meth:`roughnav.sim.shield.Shield.from_source`; a rule file over the individual sonars
    makes a sonar shield), a :class:`roughnav.sim.shield.Shield` (a table or sonar shield), or
    anything :func:`roughnav.sim.shield.forbidden_table` takes."""
    from roughnav.sim.shield import Shield, forbidden_table

    none = np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_)
    if shield is None:
        return ResolvedShield(SHIELD_NONE, none, None)
    if isinstance(shield, str):
        if shield == "oracle":
            return ResolvedShield(SHIELD_ORACLE, none, None)
        shield = Shield.from_source(shield)
    if isinstance(shield, dict) and set(shield) == {"sonar_rules"}:  # a recorded env spec
        from roughnav.roughsets import RuleSet
        from roughnav.sim.sonar_shield import SonarRules

        shield = Shield.from_sonar_rules(SonarRules.from_ruleset(
            RuleSet.from_dict(shield["sonar_rules"], source="shield")))
    if isinstance(shield, Shield) and shield.sonar is not None:
        return ResolvedShield(SHIELD_SONAR, none, shield.sonar)
    return ResolvedShield(SHIELD_TABLE, forbidden_table(shield), None)


def _substitutes() -> np.ndarray:
    """For each move (the five actions, then the back move at 180°), the five actions in order of
    angular distance from it, ties to the lower index."""
    angles = [*TURN_ANGLES_DEG, 180.0]

    def dist(a: float, b: float) -> float:
        d = abs(a - b) % 360.0
        return min(d, 360.0 - d)

    return np.array([sorted(range(N_ACTIONS), key=lambda b: (dist(angles[m], angles[b]), b))
                     for m in range(N_MOVES)], dtype=np.int64)


#: SUBSTITUTES[m] lists the actions that replace a forbidden move m, nearest in angle first.
SUBSTITUTES = _substitutes()


# ------------------------------------------------------------------------------------------------
# compiled
# ------------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def sonar_values(sensing, edges, last_move, out):
    """The shield state over the individual sonars (:data:`roughnav.sim.state.SHIELD_ATTRIBUTES`)
    into ``out`` (11,): the nine sonar levels (upper ends ``edges``), the goal's table code, the
    last move."""
    for i in range(9):
        out[i] = K.sonar_level(sensing.sonar[i], edges)
    out[9] = GOAL_CODE[sensing.levels[3]]
    out[10] = last_move


@nb.njit(cache=True, inline="always")
def _sonar_rules(params, control, sensing, last_move):
    """(key, forbidden bits) of the sonar shield in the current state: the rules that match, by
    ANDing each attribute's bitmap of the rules its value does not contradict."""
    m = control.rules
    vals = scratch(1, N_SHIELD_ATTRIBUTES)[0]  # on the stack: a decision allocates nothing
    sonar_values(sensing, m.edges, last_move, vals)
    key = 0
    for j in range(N_SHIELD_ATTRIBUTES):
        key += int(vals[j]) * m.key_weights[j]
    bits = 0
    for w in range(m.masks.shape[2]):
        word = m.masks[0, int(vals[0]), w]
        for j in range(1, N_SHIELD_ATTRIBUTES):
            word &= m.masks[j, int(vals[j]), w]
        while word != 0:
            low = word & (~word + np.uint64(1))  # the lowest set bit
            bits |= m.actions[w * 64 + _bit_index(low)]
            word ^= low
    return key, bits


@nb.njit(cache=True, inline="always")
def _allowed_count(bits):
    n = 0
    for a in range(N_ACTIONS):
        n += (bits >> a) & 1 == 0
    return n


@nb.njit(cache=True, inline="always")
def _bit_index(low):
    i = 0
    while low > np.uint64(1):
        low >>= np.uint64(1)
        i += 1
    return i


@nb.njit(cache=True, inline="always")
def _slot(control, row, key):
    """The memory slot of ``key`` in robot ``row``'s table, or the free slot where it would go
    (open addressing, linear probing, Fibonacci hashing)."""
    keys = control.memory_keys[row]
    mask = keys.shape[0] - 1
    h = np.int64((np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(40)) & mask
    while keys[h] != 0 and keys[h] != key + 1:
        h = (h + 1) & mask
    return h


@nb.njit(cache=True, inline="always")
def remembered(control, row, key):
    """The moves that collided in shield state ``key`` of robot ``row`` (bits; 0 if none)."""
    h = _slot(control, row, key)
    return control.memory_bits[row, h] if control.memory_keys[row, h] != 0 else 0


@nb.njit(cache=True, inline="always")
def _patience_over(r):
    """Count one more back-off of this cycle; True (and the count cleared) at the PATIENCE-th."""
    r.backoffs += 1
    if r.backoffs >= PATIENCE:
        r.backoffs = 0
        return True
    return False


@nb.njit(cache=True, inline="always")
def _count_loop(control, r, key, move):
    """The move ``move`` from shield state ``key`` led into an all-forbidden state: the
    ``LOOP_REPEATS``-th time in a row, it is remembered as if it had collided."""
    if r.loop_count > 0 and r.loop_key == key and r.loop_move == move:
        r.loop_count += 1
    else:
        r.loop_key = key
        r.loop_move = move
        r.loop_count = 1
    if r.loop_count >= LOOP_REPEATS:
        remember(control, r.row, key, move)
        r.loop_count = 0


@nb.njit(cache=True, inline="always")
def remember(control, row, key, bit):
    """Online refinement: set ``bit`` of shield state ``key``'s memory: a move (0..4) that
    collided there, or _FREE_SHIFT + a move made there without a collision while forbidden."""
    h = _slot(control, row, key)
    if control.memory_keys[row, h] == 0:
        if 4 * control.memory_count[row] >= 3 * control.memory_keys.shape[1]:
            return  # full: learns nothing more
        control.memory_keys[row, h] = key + 1
        control.memory_count[row] += 1
    control.memory_bits[row, h] |= 1 << bit


@nb.njit(cache=True, inline="always")
def shield_allowed(world, params, control, robot, sensing, last_move, allowed) -> int:
    """allowed[0..4]: what the shield allows in the robot's current state; returns how many.
    Leaves the shield state's key and the forbidden actions (bits, before any fallback) in the
    robot record."""
    r = robot[0]
    n = 0
    if control.shield == SHIELD_ORACLE:
        base = K.turn_base(params, robot)
        for a in range(N_ACTIONS):
            allowed[a] = K.is_free(world, params, r.x, r.y, r.theta, a, base)
            n += allowed[a]
        r.key = 0
        r.forbid = 0
        return n
    key = 0
    bits = 0
    if control.shield == SHIELD_TABLE:
        key = r.s
        for a in range(N_ACTIONS):
            if control.forbidden[r.s, a]:
                bits |= 1 << a
    elif control.shield == SHIELD_SONAR:
        key, bits = _sonar_rules(params, control, sensing, last_move)
    if control.online:  # moves found free override the rules; moves that collided, everything
        mem = remembered(control, r.row, key)
        bits = (bits & ~(mem >> _FREE_SHIFT)) | (mem & _ALL_FORBIDDEN)
    r.key = key
    r.forbid = bits
    for a in range(N_ACTIONS):
        allowed[a] = (bits >> a) & 1 == 0
        n += allowed[a]
    return n


@nb.njit(cache=True)
def audit(world, params, control, robot):
    """How the rule shield's verdict in the robot's current state (a table or sonar rules, with
    what online refinement added) compares with the geometry (the oracle's exact swept-disk
    test): (actions forbidden, of them physically free). Counted before any fallback; (0, 0)
    without a rule shield. The report's false alarms."""
    r = robot[0]
    if control.shield != SHIELD_TABLE and control.shield != SHIELD_SONAR:
        return 0, 0
    base = K.turn_base(params, robot)
    n = 0
    free = 0
    for a in range(N_ACTIONS):
        if (r.forbid >> a) & 1:
            n += 1
            free += K.is_free(world, params, r.x, r.y, r.theta, a, base)
    return n, free


@nb.njit(cache=True, inline="always")
def _decide(world, params, control, robot, sensing, allowed, collided, last_move):
    """The decision in the robot's new state, after ``last_move`` (``collided`` False at reset,
    where ``last_move`` is LAST_MOVE_START)."""
    r = robot[0]
    r.last_move = last_move
    n = shield_allowed(world, params, control, robot, sensing, last_move, allowed)
    if control.back_choice:  # never in the table; the oracle forbids it where it would collide
        allowed[ACTION_BACK] = control.shield != SHIELD_ORACLE or K.is_free(
            world, params, r.x, r.y, r.theta, ACTION_BACK, r.theta)
    # the reflex never follows a back move (that would push on into whatever stopped it)
    reflex = control.reflex and collided and last_move != ACTION_BACK
    yielded = False
    if n == 0 and (
        (collided and last_move == ACTION_BACK)  # the give-way
        or control.fallback == FALLBACK_YIELD
        or (control.fallback == FALLBACK_RETREAT_YIELD
            and r.since_retreat <= control.retreat_window)
        or (control.fallback == FALLBACK_PATIENT and _patience_over(r))
    ):
        allowed[:] = True
        n = N_ACTIONS
        yielded = True
    r.n_allowed = n
    r.reflex = reflex
    r.yielded = yielded
    r.forced = reflex or n == 0


@nb.njit(cache=True)
def reset(world, params, control, robot, x, y, heading, noise, sensing, allowed):
    """Start a cycle: the robot at (x, y) facing ``heading`` (radians), sensed with ``noise``;
    the controller's memory cleared; the first decision prepared."""
    K.reset(world, params, robot, x, y, heading, noise, sensing)
    robot[0].since_retreat = control.retreat_window + 1
    robot[0].backoffs = 0
    robot[0].loop_count = 0
    _decide(world, params, control, robot, sensing, allowed, False, LAST_MOVE_START)


@nb.njit(cache=True)
def step(world, params, control, robot, action, noise, sensing, allowed):
    """Carry out the current decision with ``action`` (0..4, or 5 with the back move as a
    choice), sensing with ``noise``, and prepare the next decision.

    The move made: the back move if the decision is forced; ``action`` if allowed; else its
    nearest allowed substitute. Returns (move made 0..5, reward, collided, reached, distance
    moved, intervention: the shield restricted this decision)."""
    if action < 0 or action >= N_MOVES:
        raise ValueError("action must be 0..5")
    rb = robot[0]
    intervention = rb.n_allowed < N_ACTIONS
    retreat = rb.n_allowed == 0  # everything forbidden, no yield: the fallback's back move
    if rb.forced:
        move = ACTION_BACK
    elif action < allowed.shape[0] and allowed[action]:
        move = action
    else:
        order = SUBSTITUTES[action]
        move = order[0]
        for i in range(N_ACTIONS):
            if allowed[order[i]]:
                move = order[i]
                break
    x0 = rb.x
    y0 = rb.y
    key = rb.key
    forbid = rb.forbid
    r, collided, reached = K.step(world, params, robot, move, noise, sensing)
    moved = math.hypot(rb.x - x0, rb.y - y0)
    if control.online and move < N_ACTIONS:
        if collided:
            remember(control, rb.row, key, move)
        elif (forbid >> move) & 1:  # made where the shield forbade it (it yielded): free
            remember(control, rb.row, key, _FREE_SHIFT + move)
    if retreat:
        rb.since_retreat = 1
    elif rb.since_retreat <= control.retreat_window:  # saturates just past the window
        rb.since_retreat += 1
    _decide(world, params, control, robot, sensing, allowed, collided, move)
    if (control.dead_ends or control.loop_breaker) and move < N_ACTIONS and not collided \
            and rb.forbid == _ALL_FORBIDDEN:  # the move led where everything is forbidden
        # a dead end is remembered only where two actions stay allowed: the memory never makes
        # a state a dead end itself (that would spread back along the path and stall the robot),
        # nor leaves the robot one move, which may be one the rules miss
        if control.dead_ends and _allowed_count(forbid | (1 << move)) >= 2:
            remember(control, rb.row, key, move)
        if control.loop_breaker:
            _count_loop(control, rb, key, move)
    return move, r, collided, reached, moved, intervention


def bind(dispatcher: Any, *args: Any) -> Any:
    """The compiled specialisation of ``dispatcher`` for the types of ``args`` (compiled, or loaded
    from numba's disk cache, once). Calling it skips numba's per-call type dispatch, which costs
    about 2 us for NamedTuple and record arguments: the Gymnasium env steps from Python and
    binds its calls once per env. The arguments of every call must have the types of ``args``."""
    return dispatcher.compile(tuple(nb.typeof(a) for a in args))
