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
from roughnav.sim.config import ACTION_BACK, N_ACTIONS, N_MOVES, TURN_ANGLES_DEG
from roughnav.sim.state import N_STATES

SHIELD_NONE, SHIELD_TABLE, SHIELD_ORACLE = 0, 1, 2
FALLBACKS: tuple[str, ...] = ("back", "yield", "retreat_yield")
FALLBACK_BACK, FALLBACK_YIELD, FALLBACK_RETREAT_YIELD = 0, 1, 2
#: the largest retreat window accepted (a larger one is a typo; it would mean "always yield after
#: the first retreat")
MAX_RETREAT_WINDOW = 1_000_000

OnCollision = Literal["continue", "back"]
BackMove = Literal["forced", "choice"]
OnAllForbidden = Literal["back", "yield", "retreat_yield"]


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
            ``"yield"`` or ``"retreat_yield"`` (module docstring).
        retreat_window: for ``"retreat_yield"``: an all-forbidden state met within this many
            decisions after a retreat makes the shield yield.
    """

    on_collision: OnCollision = "back"
    back_move: BackMove = "forced"
    on_all_forbidden: OnAllForbidden = "back"
    retreat_window: int = 2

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

    @property
    def n_choices(self) -> int:
        """How many actions the policy chooses from: 5, or 6 with the back move as a choice."""
        return N_MOVES if self.back_move == "choice" else N_ACTIONS

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def record(self, shield_mode: int, forbidden: np.ndarray | None = None) -> ControlParams:
        """The record the compiled functions read; ``forbidden`` (256, 5) bool for a table."""
        if forbidden is None:
            forbidden = np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_)
        return ControlParams(
            shield=int(shield_mode),
            forbidden=np.ascontiguousarray(forbidden, dtype=np.bool_),
            reflex=self.on_collision == "back",
            back_choice=self.back_move == "choice",
            fallback=FALLBACKS.index(self.on_all_forbidden),
            retreat_window=int(self.retreat_window),
        )


class ControlParams(NamedTuple):
    """:class:`ControllerConfig` and the shield as the compiled functions read them."""

    shield: int  # SHIELD_NONE, SHIELD_TABLE or SHIELD_ORACLE
    forbidden: np.ndarray  # bool (256, 5): the table shield, True = forbidden
    reflex: bool  # on_collision == "back"
    back_choice: bool  # back_move == "choice"
    fallback: int  # FALLBACK_BACK, FALLBACK_YIELD or FALLBACK_RETREAT_YIELD
    retreat_window: int


def resolve_shield(shield: Any) -> tuple[int, np.ndarray]:
    """(mode, (256, 5) forbidden table) of a shield argument: ``None`` (no shield), ``"oracle"``,
    another string (a rule source: ``paper``, ``table3``, a rule JSON or a decision-table CSV,
    :meth:`roughnav.sim.shield.Shield.from_source`), or anything
    :func:`roughnav.sim.shield.forbidden_table` takes."""
    from roughnav.sim.shield import Shield, forbidden_table

    if shield is None:
        return SHIELD_NONE, np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_)
    if isinstance(shield, str):
        if shield == "oracle":
            return SHIELD_ORACLE, np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_)
        return SHIELD_TABLE, Shield.from_source(shield).forbidden.copy()
    return SHIELD_TABLE, forbidden_table(shield)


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
def shield_allowed(world, params, control, robot, allowed) -> int:
    """allowed[0..4]: what the shield allows in the robot's current state; returns how many."""
    r = robot[0]
    n = 0
    if control.shield == SHIELD_ORACLE:
        base = K.turn_base(params, robot)
        for a in range(N_ACTIONS):
            allowed[a] = K.is_free(world, params, r.x, r.y, r.theta, a, base)
            n += allowed[a]
        return n
    for a in range(N_ACTIONS):
        allowed[a] = control.shield != SHIELD_TABLE or not control.forbidden[r.s, a]
        n += allowed[a]
    return n


@nb.njit(cache=True)
def audit(world, params, control, robot):
    """How the table shield's verdict in the robot's current state compares with the geometry
    (the oracle's exact swept-disk test): (actions forbidden, of them physically free). Counted
    before any fallback; (0, 0) without a table shield. The report's false alarms."""
    r = robot[0]
    if control.shield != SHIELD_TABLE:
        return 0, 0
    base = K.turn_base(params, robot)
    n = 0
    free = 0
    for a in range(N_ACTIONS):
        if control.forbidden[r.s, a]:
            n += 1
            free += K.is_free(world, params, r.x, r.y, r.theta, a, base)
    return n, free


@nb.njit(cache=True, inline="always")
def _decide(world, params, control, robot, allowed, collided, last_move):
    """The decision in the robot's new state, after ``last_move`` (``collided`` False at reset)."""
    r = robot[0]
    n = shield_allowed(world, params, control, robot, allowed)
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
    _decide(world, params, control, robot, allowed, False, ACTION_BACK)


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
    r, collided, reached = K.step(world, params, robot, move, noise, sensing)
    moved = math.hypot(rb.x - x0, rb.y - y0)
    if retreat:
        rb.since_retreat = 1
    elif rb.since_retreat <= control.retreat_window:  # saturates just past the window
        rb.since_retreat += 1
    _decide(world, params, control, robot, allowed, collided, move)
    return move, r, collided, reached, moved, intervention


def bind(dispatcher: Any, *args: Any) -> Any:
    """The compiled specialisation of ``dispatcher`` for the types of ``args`` (compiled, or loaded
    from numba's disk cache, once). Calling it skips numba's per-call type dispatch, which costs
    about 2 us for NamedTuple and record arguments: the Gymnasium env steps from Python and
    binds its calls once per env. The arguments of every call must have the types of ``args``."""
    return dispatcher.compile(tuple(nb.typeof(a) for a in args))
