"""Rough-set rules learned from experience: the paper's knowledge acquisition carried through.

The paper's introduction says the robot "obtains required rules through practical collision
avoidance learning"; its Table 1 is written by hand instead. Here the robot writes it:

1. **Experience.** Plain tabular Q-learning (the same robot, the same learner as the report's)
   practises in ``worlds`` random training worlds of the generator, drawn from a stream of their
   own (:data:`TRAINING_STREAM`), so that no training world is ever an evaluation world: those
   (``roughnav world random --seed N``, ``Nav-random-v0``, the benchmarks) come from the plain
   integer seed N. Every decision counts a visit of (state, action); every move that hits
   something a collision.
2. **A decision table in the paper's Table 1 form.** Conditions Disgoal, Disleft, Disright,
   Disahead (the decision table's codes of the state); decision D: a forbidden action, one row
   per (state, forbidden action), or ``none`` for a state where nothing is forbidden. An action
   is forbidden in a state when it was tried there at least ``min_visits`` times and collided in
   more than ``threshold`` of them. ``support`` counts the decisions behind each row. States
   the robot met too rarely are not described.
3. **Rough-set reduction.** The table is inconsistent (a state with two forbidden actions is two
   objects with equal conditions), so the generalised-decision matrix (``method="gd"``,
   Kryszkiewicz 2001) or the positive-region one (``"pos"``) reduces it; the core and every
   reduct show which attributes the experience needs (does Disahead survive?).
4. **Minimal rules** (``possible`` rules, the set-valued "in every matching state these actions
   are forbidden" reading) on the first reduct, and the shield they make.

That is ``conditions: zones``, the paper's four attributes. ``conditions: sonars`` (the
default) gives the shield a finer view (the Q-learner keeps its 256 states): the experience
logs every decision's nine sonar readings at ``levels`` levels, the goal level and the last move
(:data:`roughnav.sim.state.SHIELD_ATTRIBUTES`); one decision table per action, an object per
distinct state the action was tried in, ``D`` = ``blocked`` where more than ``threshold`` of the
tries collided, else ``free``; a greedy ε-reduct (``epsilon``) of each table says which sonars
matter for that action; the table projected on it (classes merged, their tries summed and
labelled again by the threshold) gives minimal certain rules for ``blocked``, which apply
wherever they match (open world): the shield forbids an action where one of its rules matches.
The method ``hybrid-learned`` runs the shield with the learned ``fallback`` (when all five are
forbidden) and ``online`` refinement (a (shield state, move) pair that collided in the run is
forbidden from then on).

Everything is a pure function of the configuration: the same seed gives the same worlds, the same
experience, the same table and the same rules, in any process.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from roughnav.agents.methods import LEARNED_FALLBACK  # noqa: F401  (defined there now; named here too)
from roughnav.errors import ConfigError, check_keys
from roughnav.sim.config import N_ACTIONS
from roughnav.sim.state import (
    N_STATES,
    SHIELD_ATTRIBUTES,
    SONAR_ATTRIBUTES,
    TABLE_ATTRIBUTES,
    table_codes,
    unflatten,
)

#: the decision of a state in which the experience forbids nothing
NOTHING_FORBIDDEN = "none"
#: the decision column and the support column of the learned table
DECISION = "D"
SUPPORT = "support"
#: the generator stream of the training worlds: SeedSequence([TRAINING_STREAM, seed, i]) draws
#: training world i, never equal to the plain-integer streams of the evaluation worlds
TRAINING_STREAM = zlib.crc32(b"roughnav training worlds")
CONDITIONS: tuple[str, ...] = ("zones", "sonars")
#: the labels of a sonar table's decision
BLOCKED, FREE = "blocked", "free"
#: decisions a training run's decision log keeps at most (a 150-cycle run makes at most 75,000)
LOG_CAPACITY = 1_000_000


@dataclass(frozen=True)
class RuleLearningConfig:
    """How the rules are learned (see the module docstring).

    Attributes:
        worlds: random training worlds the robot practises in.
        seed: the seed of the training worlds and of the practice.
        cycles: learning cycles of plain Q-learning in each training world.
        circles: the training worlds' number of circles is drawn uniformly from this range, so
            that the experience covers sparse and dense worlds alike.
        threshold: an action is forbidden in a state where more than this share of its tries
            collided.
        min_visits: ... and only where it was tried at least this often (rarer evidence is not
            trusted; such a state is not described at all).
        method: the discernibility matrix of the reduction, ``gd`` or ``pos``.
        conditions: ``sonars`` (the nine sonars at ``levels`` levels, the goal level and the
            last move; one table per action) or ``zones`` (the paper's four attributes).
        levels: sonar levels K of ``sonars``.
        spacing: how the K levels cut the sonar range [0, d_r]: ``geometric`` (each level half
            as wide as the next: [0, d_r / 2^(K-1)), ..., [d_r / 2, d_r]) or ``uniform`` (equal
            widths).
        epsilon: the ε of the greedy ε-approximate reduct of each action's table (``sonars``).
        fallback: the controller's ``on_all_forbidden`` when the shield forbids all five.
        online: online refinement: a (shield state, move) pair that collided in a run is
            forbidden for the rest of it.
        dead_ends: with ``online``, a move that led into a state where the shield forbids all
            five is remembered too (the controller's ``dead_ends``).
        loop_breaker: with ``online``, a move that led into a state where the shield forbids
            all five 30 times in a row is remembered like a collision (the controller's
            ``loop_breaker``).
        rounds: practice rounds under the shield learned so far (``sonars``), each followed by
            learning the rules anew from all the experience.
        mirror: learn also from the left-right mirror image of every decision (``sonars``; the
            robot must be symmetric, :func:`mirror_symmetric`).

    ``min_visits`` applies to ``zones``; a sonar state is rarely met twice, and its tables keep
    every state that was tried (``support`` counts the tries).
    """

    worlds: int = 30
    seed: int = 0
    cycles: int = 150
    circles: tuple[int, int] = field(default=(8, 24))
    threshold: float = 0.1
    min_visits: int = 10
    method: str = "gd"
    conditions: str = "sonars"
    levels: int = 6
    spacing: str = "geometric"
    epsilon: float = 0.01
    fallback: str = "patient"
    online: bool = True
    dead_ends: bool = False
    loop_breaker: bool = False
    rounds: int = 5
    mirror: bool = False

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> ConfigError:
            return ConfigError(f"{why} (got {getattr(self, name)!r})",
                               where=f"learned_rules.{name}")

        for name, lo, hi in (("worlds", 1, 10_000), ("cycles", 1, 1_000_000),
                             ("min_visits", 1, 10**9), ("seed", 0, 2**63 - 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not lo <= v <= hi:
                raise bad(name, f"must be an integer from {lo} to {hi:_}")
        c = self.circles
        if (not isinstance(c, list | tuple) or len(c) != 2
                or any(isinstance(v, bool) or not isinstance(v, int | np.integer) for v in c)
                or not 0 <= c[0] <= c[1] <= 200):
            raise bad("circles", "must be [low, high], integers with 0 <= low <= high <= 200")
        object.__setattr__(self, "circles", (int(c[0]), int(c[1])))
        t = self.threshold
        if isinstance(t, bool) or not isinstance(t, int | float) or not 0.0 <= t < 1.0:
            raise bad("threshold", "must be a number in [0, 1)")
        if self.method not in ("gd", "pos"):
            raise bad("method", "must be 'gd' or 'pos'")
        if self.conditions not in CONDITIONS:
            raise bad("conditions", "must be 'zones' or 'sonars'")
        k = self.levels
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 2 <= k <= 32:
            raise bad("levels", "must be an integer from 2 to 32")
        from roughnav.sim.state import SPACINGS

        if self.spacing not in SPACINGS:
            raise bad("spacing", "must be one of " + ", ".join(map(repr, SPACINGS)))
        e = self.epsilon
        if isinstance(e, bool) or not isinstance(e, int | float) or not 0.0 <= e < 1.0:
            raise bad("epsilon", "must be a number in [0, 1)")
        from roughnav.sim.config import FALLBACKS

        if self.fallback not in FALLBACKS:
            raise bad("fallback", "must be one of " + ", ".join(map(repr, FALLBACKS)))
        for name in ("online", "dead_ends", "loop_breaker", "mirror"):
            if not isinstance(getattr(self, name), bool):
                raise bad(name, "must be true or false")
        r = self.rounds
        if isinstance(r, bool) or not isinstance(r, int | np.integer) or not 0 <= r <= 100:
            raise bad("rounds", "must be an integer from 0 to 100")

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["circles"] = list(self.circles)
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any], *,
                  where: str = "learned_rules") -> RuleLearningConfig:
        if not isinstance(data, dict):
            raise ConfigError("must be a mapping", where=where)
        check_keys(cls, data, where)
        return cls(**data)


# ------------------------------------------------------------------------------------------------
# 1. experience
# ------------------------------------------------------------------------------------------------
def training_worlds(cfg: RuleLearningConfig, robot_radius: float, goal_tol: float) -> list[Any]:
    """The ``cfg.worlds`` training worlds (solvable random worlds of the generator)."""
    from roughnav.sim.world import random_world

    worlds = []
    for i in range(cfg.worlds):
        rng = np.random.default_rng([TRAINING_STREAM, cfg.seed, i])
        n = int(rng.integers(cfg.circles[0], cfg.circles[1] + 1))
        worlds.append(random_world(rng, n_circles=n, robot_radius=robot_radius,
                                   goal_tol=goal_tol, name=f"training-{cfg.seed}-{i}"))
    return worlds


@dataclass(frozen=True, eq=False)
class Experience:
    """Decisions and collisions per (flat state, move made), summed over the training worlds;
    with ``conditions: sonars`` also every decision's shield state over the nine sonars (its
    whole key at ``levels`` levels), move and collision."""

    visits: np.ndarray  # int64 (256, 6)
    collisions: np.ndarray  # int64 (256, 6)
    log_keys: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    log_moves: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int8))
    log_collided: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.bool_))

    def forbidden(self, threshold: float, min_visits: int) -> tuple[np.ndarray, np.ndarray]:
        """(forbidden, known): bool (256, 5) each. ``known``: tried at least ``min_visits``
        times; ``forbidden``: known, and collided in more than ``threshold`` of the tries."""
        v = self.visits[:, :N_ACTIONS]
        known = v >= min_visits
        rate = self.collisions[:, :N_ACTIONS] / np.maximum(v, 1)
        return known & (rate > threshold), known


def collect_experience(cfg: RuleLearningConfig, learner: Any = None, sim: Any = None,
                       progress: Any = None, shield: Any = None, practice: int = 0,
                       worlds: list[Any] | None = None) -> Experience:
    """Plain Q-learning (or, with ``shield``, ``hybrid-learned`` under that shield: practice
    round ``practice`` >= 1) practises ``cfg.cycles`` cycles in every training world; its
    decisions and collisions are counted. ``learner``: a QLearningConfig (the report's by
    default); ``progress()`` after each world; ``worlds``: the training worlds, if made
    already."""
    from roughnav.agents.qlearning import QLearner, QLearningConfig
    from roughnav.sim.config import SimConfig

    learner = learner or QLearningConfig()
    sim = sim or SimConfig()
    visits = np.zeros((N_STATES, N_ACTIONS + 1), dtype=np.int64)
    collisions = np.zeros_like(visits)
    levels = cfg.levels if cfg.conditions == "sonars" else 0
    method = "qlearning" if shield is None else "hybrid-learned"
    logs = []
    if worlds is None:
        worlds = training_worlds(cfg, sim.robot_radius, sim.goal_tolerance)
    for i, world in enumerate(worlds):
        fit = QLearner(learner, method, shield, sim=sim).fit(  # type: ignore[arg-type]
            world, cfg.cycles,
            np.random.default_rng([TRAINING_STREAM, cfg.seed, i, 1 + practice]),
            log_levels=levels, log_capacity=LOG_CAPACITY, log_spacing=cfg.spacing)
        visits += fit.visit_table_
        collisions += fit.collision_table_
        logs.append(fit.decision_log_)
        if progress is not None:
            progress()
    if not levels:
        return Experience(visits, collisions)
    return Experience(visits, collisions, np.concatenate([g.keys for g in logs]),
                      np.concatenate([g.moves for g in logs]),
                      np.concatenate([g.collided for g in logs]))


def joined(a: Experience, b: Experience) -> Experience:
    """Both experiences: the counts summed, the decision logs one after the other."""
    return Experience(a.visits + b.visits, a.collisions + b.collisions,
                      np.concatenate([a.log_keys, b.log_keys]),
                      np.concatenate([a.log_moves, b.log_moves]),
                      np.concatenate([a.log_collided, b.log_collided]))


#: the mirror image of each sonar (F1 -10° <-> F3 +10°, L <-> R) and of each move (+20° <->
#: -20°, +45° <-> -45°; straight, back and the start are their own images)
MIRROR_SONARS = (2, 1, 0, 6, 7, 8, 3, 4, 5)
MIRROR_MOVES = (0, 3, 4, 1, 2, 5, 6)


def mirror_symmetric(sim: Any) -> bool:
    """Are the sonars laid out as their own mirror image (so that the world's left-right mirror
    image of an experience is an experience of the same robot)?"""
    a = np.asarray(sim.sonar_angles_deg)
    return bool(np.allclose(a[list(MIRROR_SONARS)], -a))


def mirrored(experience: Experience, levels: int) -> Experience:
    """The decision log with its left-right mirror image appended: the robot is symmetric
    (:func:`mirror_symmetric`), so what collided on one side collides on the other."""
    from roughnav.sim.state import decode_shield_keys, shield_key_weights

    v = decode_shield_keys(experience.log_keys, levels)
    m = v.copy()
    m[:, :9] = v[:, list(MIRROR_SONARS)]
    m[:, 10] = np.asarray(MIRROR_MOVES)[v[:, 10]]
    keys = m @ shield_key_weights(levels)
    moves = np.asarray(MIRROR_MOVES, dtype=np.int8)[experience.log_moves]
    return Experience(experience.visits, experience.collisions,
                      np.concatenate([experience.log_keys, keys]),
                      np.concatenate([experience.log_moves, moves]),
                      np.concatenate([experience.log_collided, experience.log_collided]))


# ------------------------------------------------------------------------------------------------
# 2. the decision table
# ------------------------------------------------------------------------------------------------
def experience_rows(experience: Experience, threshold: float,
                    min_visits: int) -> list[dict[str, Any]]:
    """The learned table in the paper's Table 1 form, one dict per row: the four condition codes,
    ``D`` (an action 0..4, or ``none``) and ``support`` (the decisions behind the row)."""
    forbidden, known = experience.forbidden(threshold, min_visits)
    rows = []
    for s in range(N_STATES):
        if not known[s].any():
            continue
        codes = table_codes(unflatten(s))
        acts = np.flatnonzero(forbidden[s])
        if acts.size == 0:
            support = int(experience.visits[s, :N_ACTIONS][known[s]].sum())
            rows.append({**codes, DECISION: NOTHING_FORBIDDEN, SUPPORT: support})
        for a in acts:
            rows.append({**codes, DECISION: int(a), SUPPORT: int(experience.visits[s, a])})
    return rows


def decision_table(rows: list[dict[str, Any]]) -> Any:
    """The rows as a :class:`roughnav.roughsets.DecisionTable` (conditions: the four codes)."""
    from roughnav.roughsets import DecisionTable

    return DecisionTable.from_rows(rows, columns=[*TABLE_ATTRIBUTES, DECISION],
                                   decision=DECISION, source="learned table")


def write_table_csv(rows: list[dict[str, Any]], path: Path) -> None:
    """table.csv: the header ``Disgoal,Disleft,Disright,Disahead,D,support``, one line a row."""
    from roughnav.fileio import atomic_write_text

    cols = [*TABLE_ATTRIBUTES, DECISION, SUPPORT]
    lines = [",".join(cols)] + [",".join(str(r[c]) for c in cols) for r in rows]
    atomic_write_text(path, "\n".join(lines) + "\n")


# ------------------------------------------------------------------------------------------------
# 3-4. reduction, rules, shield
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class LearnedRules:
    """The outcome of :func:`learn_rules`."""

    config: RuleLearningConfig
    experience: Experience
    rows: list[dict[str, Any]]  # the table, Table 1 form, with supports
    core: list[str]
    reducts: list[list[str]]
    rules: Any  # RuleSet: the forbidding rules (a rule stating only "none" is dropped)
    forbidden: np.ndarray  # bool (256, 5): the shield the rules make (all False for sonars)
    sonar: Any = None  # SonarRules of ``conditions: sonars``
    # sonars: per action, its table (values (n, 11), blocked, tries) and its reduct
    action_tables: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(
        default_factory=dict)
    action_reducts: dict[int, list[str]] = field(default_factory=dict)
    d_r: float = 0.0  # sonars: the sonar range the levels cut

    @property
    def reduct(self) -> list[str]:
        """The reduct the rules are induced on (the first: shortest, then alphabetical); for
        sonars, the attributes of any action's reduct."""
        return self.reducts[0]

    def action_rows(self, action: int) -> list[list[Any]]:
        """A sonar table's rows as ``table_A.csv`` holds them: the attributes' labels, D
        (``blocked`` or ``free``) and support (the tries)."""
        from roughnav.sim.sonar_shield import values_to_labels
        from roughnav.sim.state import level_edges

        values, blocked, tries = self.action_tables[action]
        edges = level_edges(self.config.levels, self.d_r, self.config.spacing)
        return [[*row, BLOCKED if b else FREE, t] for row, b, t in zip(
            values_to_labels(values, edges, self.d_r), blocked.tolist(),
            tries.tolist(), strict=True)]

    def shield(self) -> Any:
        """The shield the rules make, with the learned fallback and online refinement."""
        from roughnav.sim.shield import Shield

        how: dict[str, Any] = {"fallback": self.config.fallback, "online": self.config.online,
                               "dead_ends": self.config.dead_ends,
                               "loop_breaker": self.config.loop_breaker}
        if self.sonar is not None:
            return Shield.from_sonar_rules(self.sonar, "learned", **how)
        return Shield(self.forbidden, "learned", **how)

    def summary(self) -> dict[str, Any]:
        """What a person reads first: the size of the experience and of the table, the
        reduction, the rules and the shield."""
        if self.sonar is not None:
            return self._sonar_summary()
        decisions = [r[DECISION] for r in self.rows]
        return {
            "config": self.config.to_dict(),
            "decisions": int(self.experience.visits.sum()),
            "collisions": int(self.experience.collisions.sum()),
            "states_described": len({tuple(r[a] for a in TABLE_ATTRIBUTES) for r in self.rows}),
            "table_rows": len(self.rows),
            "rows_nothing_forbidden": decisions.count(NOTHING_FORBIDDEN),
            "core": self.core,
            "reducts": self.reducts,
            "rules_reduct": self.reduct,
            "rules": len(self.rules.rules),
            "restricted_states": int(self.forbidden.any(axis=1).sum()),
            "blocked_states": int(self.forbidden.all(axis=1).sum()),
        }

    def _sonar_summary(self) -> dict[str, Any]:
        from roughnav.sim.config import move_label

        per_action = {}
        for a in range(N_ACTIONS):
            _, blocked, _ = self.action_tables[a]
            per_action[move_label(a, "°")] = {
                "states": int(blocked.size),
                "blocked_states": int(blocked.sum()),
                "reduct": self.action_reducts[a],
                "rules": sum(a in r.decisions for r in self.rules.rules),
            }
        return {
            "config": self.config.to_dict(),
            "conditions": "sonars",
            "attributes": list(SHIELD_ATTRIBUTES),
            "decisions": int(self.experience.visits.sum()),
            "collisions": int(self.experience.collisions.sum()),
            "actions": per_action,
            "rules_attributes": list(self.sonar.attributes_used),
            "rules": len(self.rules.rules),
        }

    def save(self, folder: Path) -> list[str]:
        """The table (``table.csv``; for sonars one per action, ``table_A.csv``), rules.json
        (usable by ``--rules FILE``), experience.npz (the counts; for sonars also the decision
        log) and learned.json (the summary) in ``folder``. Returns the file names."""
        from roughnav.fileio import atomic_path, atomic_write_json, atomic_write_text

        folder.mkdir(parents=True, exist_ok=True)
        names = []
        if self.sonar is None:
            write_table_csv(self.rows, folder / "table.csv")
            names.append("table.csv")
        else:
            cols = [*SHIELD_ATTRIBUTES, DECISION, SUPPORT]
            for a in range(N_ACTIONS):
                lines = [",".join(cols)] + [",".join(map(str, r)) for r in self.action_rows(a)]
                atomic_write_text(folder / f"table_{a}.csv", "\n".join(lines) + "\n")
                names.append(f"table_{a}.csv")
        self.rules.to_json(folder / "rules.json")
        e = self.experience
        with atomic_path(folder / "experience.npz") as tmp:
            np.savez_compressed(tmp, visits=e.visits, collisions=e.collisions,
                                log_keys=e.log_keys, log_moves=e.log_moves,
                                log_collided=e.log_collided)
        atomic_write_json(folder / "learned.json", self.summary())
        return [*names, "rules.json", "experience.npz", "learned.json"]


def reduce_experience(experience: Experience, cfg: RuleLearningConfig,
                      d_r: float | None = None) -> LearnedRules:
    """Steps 2-4 of the module docstring on collected experience (``d_r``: the sonar range the
    sonar levels divide; the simulator's default)."""
    from roughnav.roughsets import RuleSet, all_reducts, core, induce_rules
    from roughnav.sim.shield import forbidden_table

    if cfg.conditions == "sonars":
        from roughnav.sim.config import SimConfig

        return reduce_sonar_experience(experience, cfg, d_r or SimConfig().d_r)

    rows = experience_rows(experience, cfg.threshold, cfg.min_visits)
    if not rows:
        raise ConfigError(f"the experience describes no state (no action was tried "
                          f"{cfg.min_visits} times); practise longer or lower min_visits",
                          where="learned_rules")
    table = decision_table(rows)
    reducts = all_reducts(table, cfg.method)
    the_core = core(table, cfg.method)
    induced = induce_rules(table, "possible", reducts[0])
    # a rule that only states "nothing forbidden" forbids nothing: the shield needs the others
    # (the domain, the states the table describes, stays)
    kept = [r for r in induced.rules if NOTHING_FORBIDDEN not in r.decisions]
    rules = RuleSet(kept, induced.attributes, induced.decision, induced.kind, induced.domain,
                    induced.domain_attributes)
    return LearnedRules(cfg, experience, rows, the_core, reducts, rules, forbidden_table(rules))


def action_table(experience: Experience, action: int,
                 levels: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One action's sonar table from the decision log: (values (n, 11) of the distinct shield
    states it was tried in, tries, collisions)."""
    from roughnav.sim.state import decode_shield_keys

    sel = experience.log_moves == action
    keys, inv = np.unique(experience.log_keys[sel], return_inverse=True)
    tries = np.bincount(inv, minlength=keys.size).astype(np.int64)
    hits = np.bincount(inv, weights=experience.log_collided[sel],
                       minlength=keys.size).astype(np.int64)
    return decode_shield_keys(keys, levels), tries, hits


def reduce_sonar_experience(experience: Experience, cfg: RuleLearningConfig,
                            d_r: float) -> LearnedRules:
    """``conditions: sonars`` (module docstring): per action a table, its greedy ε-reduct, the
    table projected on it and labelled again, and its minimal certain rules for ``blocked``."""
    from roughnav.roughsets import DecisionTable, Rule, RuleSet, greedy_reduct, induce_rules
    from roughnav.sim.sonar_shield import LAST_MOVE_LABELS, SonarRules, level_labels
    from roughnav.sim.state import level_edges, shield_radix

    if experience.log_keys.size == 0:
        raise ConfigError("the experience holds no decision log (learn with conditions: "
                          "sonars)", where="learned_rules")
    k = cfg.levels
    if cfg.mirror:
        experience = mirrored(experience, k)
    names = list(SHIELD_ATTRIBUTES)
    kept: list[Any] = []
    tables: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    reducts: dict[int, list[str]] = {}
    radix = np.asarray(shield_radix(k), dtype=np.int64)
    labels = level_labels(level_edges(k, d_r, cfg.spacing), d_r)
    for a in range(N_ACTIONS):
        values, tries, hits = action_table(experience, a, k)
        blocked = hits > cfg.threshold * tries
        tables[a] = (values, blocked, tries)
        if not blocked.any() or blocked.all():  # nothing to tell apart: no rule, no reduct
            reducts[a] = []
            if blocked.all() and values.shape[0]:
                kept.append(Rule((), frozenset({a}), int(tries.sum())))
            continue
        table = DecisionTable.from_arrays(values, blocked.astype(np.int64), names, DECISION)
        reduct = greedy_reduct(table, "pos", epsilon=cfg.epsilon)
        reducts[a] = reduct
        cols = [names.index(c) for c in reduct]
        # classes of the reduct merge states: their tries and collisions summed, labelled again
        weights = np.cumprod(np.r_[radix[cols][1:][::-1], 1])[::-1]  # mixed radix over cols
        _, first, inv = np.unique(values[:, cols] @ weights, return_index=True,
                                  return_inverse=True)
        proj, inv = values[first][:, cols], inv.reshape(-1)
        p_tries = np.bincount(inv, weights=tries)
        p_hits = np.bincount(inv, weights=hits)
        p_blocked = p_hits > cfg.threshold * p_tries
        ptable = DecisionTable.from_arrays(proj, p_blocked.astype(np.int64), reduct, DECISION)
        induced = induce_rules(ptable, "certain", domain=None, decisions=[1])
        for rule in induced.rules:  # the compiled values back to the files' labels
            # the induced values are the table's int64 codes
            conds = tuple((attr, labels[int(v)] if attr in SONAR_ATTRIBUTES else v  # type: ignore[call-overload]
                           if attr == "Disgoal" else LAST_MOVE_LABELS[int(v)])  # type: ignore[call-overload]
                          for attr, v in rule.conditions)
            kept.append(Rule(conds, frozenset({a}), rule.support))
    rules = RuleSet(kept, tuple(names), DECISION, "possible", None)
    # the shield reads its levels from the rules' labels, as it does from a rule file
    sonar = SonarRules.from_ruleset(rules) if kept else SonarRules(rules, d_r / k)
    used = [c for c in names if any(c in r for r in reducts.values())]
    return LearnedRules(cfg, experience, [], [], [used], rules,
                        np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_), sonar, tables,
                        reducts, d_r)


def learn_rules(cfg: RuleLearningConfig | None = None, learner: Any = None, sim: Any = None,
                progress: Any = None) -> LearnedRules:
    """Practise, tabulate, reduce, induce: the whole knowledge acquisition. With ``conditions:
    sonars`` and ``rounds`` > 0, the robot then practises again in the same training worlds
    under the shield learned so far, ``rounds`` times, and the rules are learned anew from all
    the experience: the shield learns the states its own robot meets, not only those plain
    Q-learning met. ``progress()`` is called after each training world of each round."""
    from roughnav.sim.config import SimConfig

    cfg = cfg or RuleLearningConfig()
    sim = sim or SimConfig()
    if cfg.mirror and cfg.conditions == "sonars" and not mirror_symmetric(sim):
        raise ConfigError("the sonars are not laid out as their own mirror image "
                          "(sonar_angles_deg), so a mirrored experience is not this robot's",
                          where="learned_rules.mirror")
    worlds = training_worlds(cfg, sim.robot_radius, sim.goal_tolerance)
    experience = collect_experience(cfg, learner, sim, progress, worlds=worlds)
    learned = reduce_experience(experience, cfg, sim.d_r)
    for r in range(1, cfg.rounds + 1 if cfg.conditions == "sonars" else 1):
        more = collect_experience(cfg, learner, sim, progress, learned.shield(), r, worlds)
        experience = joined(experience, more)
        learned = reduce_experience(experience, cfg, sim.d_r)
    return learned


def practice_runs(cfg: RuleLearningConfig) -> int:
    """How many training runs :func:`learn_rules` makes (its progress calls)."""
    return cfg.worlds * (1 + (cfg.rounds if cfg.conditions == "sonars" else 0))


def fingerprint(learned: LearnedRules) -> str:
    """A short digest of the learned shield, for configuration records."""
    return learned.shield().fingerprint()


def describe(learned: LearnedRules) -> str:
    """A few lines for the terminal: the table, the core and reducts, the rules, the shield."""
    s = learned.summary()
    if learned.sonar is not None:
        return _describe_sonars(learned, s)
    core = "{" + ", ".join(s["core"]) + "}" if s["core"] else "∅"
    reds = "; ".join("{" + ", ".join(r) + "}" for r in s["reducts"][:10])
    dropped = [a for a in TABLE_ATTRIBUTES if a not in s["rules_reduct"]]
    lines = [
        f"experience: {s['decisions']:,} decisions, {s['collisions']:,} collisions in "
        f"{s['config']['worlds']} training worlds",
        f"decision table: {s['table_rows']} rows over {s['states_described']} states "
        f"({s['rows_nothing_forbidden']} with nothing forbidden)",
        f"core: {core}",
        f"reducts ({len(s['reducts'])}): {reds}",
        "Disahead " + ("survives the reduction" if "Disahead" in s["rules_reduct"]
                       else "is dropped by the reduction")
        + (f"; dropped: {', '.join(dropped)}" if dropped else "; no attribute is dropped"),
        f"rules: {s['rules']} on {{{', '.join(s['rules_reduct'])}}}; the shield restricts "
        f"{s['restricted_states']} of 256 states, {s['blocked_states']} with all five "
        "actions forbidden",
    ]
    return "\n".join(lines)


def json_summary(learned: LearnedRules) -> str:
    return json.dumps(learned.summary(), indent=2)


def _describe_sonars(learned: LearnedRules, s: dict[str, Any]) -> str:
    from roughnav.sim.sonar_shield import level_labels
    from roughnav.sim.state import level_edges

    cfg = learned.config
    levels = ", ".join(level_labels(level_edges(cfg.levels, learned.d_r, cfg.spacing),
                                    learned.d_r))
    lines = [
        f"experience: {s['decisions']:,} decisions, {s['collisions']:,} collisions in "
        f"{cfg.worlds} training worlds",
        f"conditions: the nine sonars at {cfg.levels} {cfg.spacing} levels ({levels} m), "
        f"Disgoal and the last move; one table per action, a greedy ε-reduct "
        f"(ε = {cfg.epsilon:g}) of each:",
    ]
    for move, a in s["actions"].items():
        red = a["reduct"]
        dropped = [c for c in SHIELD_ATTRIBUTES if c not in red]
        lines.append(f"  action {move:>4}: {a['states']:,} states ({a['blocked_states']:,} "
                     f"blocked), reduct {{{', '.join(red)}}} ({len(red)} of "
                     f"{len(SHIELD_ATTRIBUTES)}; dropped: {', '.join(dropped) or 'none'}), "
                     f"{a['rules']} rules")
    lines.append(f"rules: {s['rules']} over {{{', '.join(s['rules_attributes'])}}}; fallback "
                 f"'{cfg.fallback}', online refinement {'on' if cfg.online else 'off'}"
                 + (", loop breaker on" if cfg.loop_breaker else ""))
    return "\n".join(lines)
