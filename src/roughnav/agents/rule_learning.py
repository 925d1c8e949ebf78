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
   are forbidden" reading) on the first reduct, and the shield they make: the method
   ``hybrid-learned`` uses it with the ``retreat_yield`` fallback.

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

from roughnav.errors import ConfigError, check_keys
from roughnav.sim.config import N_ACTIONS
from roughnav.sim.state import N_STATES, TABLE_ATTRIBUTES, table_codes, unflatten

#: the decision of a state in which the experience forbids nothing
NOTHING_FORBIDDEN = "none"
#: the decision column and the support column of the learned table
DECISION = "D"
SUPPORT = "support"
#: the generator stream of the training worlds: SeedSequence([TRAINING_STREAM, seed, i]) draws
#: training world i, never equal to the plain-integer streams of the evaluation worlds
TRAINING_STREAM = zlib.crc32(b"roughnav training worlds")
#: the fallback of the method that uses learned rules (issue 9: one retreat, then the shield
#: yields if the robot is in an all-forbidden state again within the retreat window)
LEARNED_FALLBACK = "retreat_yield"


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
    """

    worlds: int = 30
    seed: int = 0
    cycles: int = 150
    circles: tuple[int, int] = field(default=(8, 24))
    threshold: float = 0.1
    min_visits: int = 10
    method: str = "gd"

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
    """Decisions and collisions per (flat state, move made), summed over the training worlds."""

    visits: np.ndarray  # int64 (256, 6)
    collisions: np.ndarray  # int64 (256, 6)

    def forbidden(self, threshold: float, min_visits: int) -> tuple[np.ndarray, np.ndarray]:
        """(forbidden, known): bool (256, 5) each. ``known``: tried at least ``min_visits``
        times; ``forbidden``: known, and collided in more than ``threshold`` of the tries."""
        v = self.visits[:, :N_ACTIONS]
        known = v >= min_visits
        rate = self.collisions[:, :N_ACTIONS] / np.maximum(v, 1)
        return known & (rate > threshold), known


def collect_experience(cfg: RuleLearningConfig, learner: Any = None, sim: Any = None,
                       progress: Any = None) -> Experience:
    """Plain Q-learning practises ``cfg.cycles`` cycles in every training world; its decisions
    and collisions are counted. ``learner``: a QLearningConfig (the report's by default);
    ``progress(worlds done)`` after each world."""
    from roughnav.agents.qlearning import QLearner, QLearningConfig
    from roughnav.sim.config import SimConfig

    learner = learner or QLearningConfig()
    sim = sim or SimConfig()
    visits = np.zeros((N_STATES, N_ACTIONS + 1), dtype=np.int64)
    collisions = np.zeros_like(visits)
    for i, world in enumerate(training_worlds(cfg, sim.robot_radius, sim.goal_tolerance)):
        fit = QLearner(learner, "qlearning", sim=sim).fit(
            world, cfg.cycles, np.random.default_rng([TRAINING_STREAM, cfg.seed, i, 1]))
        visits += fit.visit_table_
        collisions += fit.collision_table_
        if progress is not None:
            progress(i + 1)
    return Experience(visits, collisions)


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
    forbidden: np.ndarray  # bool (256, 5): the shield the rules make

    @property
    def reduct(self) -> list[str]:
        """The reduct the rules are induced on (the first: shortest, then alphabetical)."""
        return self.reducts[0]

    def summary(self) -> dict[str, Any]:
        """What a person reads first: the size of the experience and of the table, the
        reduction, the rules and the shield."""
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

    def save(self, folder: Path) -> list[str]:
        """table.csv, rules.json (usable by ``--rules FILE``), experience.npz (the counts) and
        learned.json (the summary) in ``folder``. Returns the file names."""
        from roughnav.fileio import atomic_path, atomic_write_json

        folder.mkdir(parents=True, exist_ok=True)
        write_table_csv(self.rows, folder / "table.csv")
        self.rules.to_json(folder / "rules.json")
        with atomic_path(folder / "experience.npz") as tmp:
            np.savez_compressed(tmp, visits=self.experience.visits,
                                collisions=self.experience.collisions)
        atomic_write_json(folder / "learned.json", self.summary())
        return ["table.csv", "rules.json", "experience.npz", "learned.json"]


def reduce_experience(experience: Experience, cfg: RuleLearningConfig) -> LearnedRules:
    """Steps 2-4 of the module docstring on collected experience."""
    from roughnav.roughsets import RuleSet, all_reducts, core, induce_rules
    from roughnav.sim.shield import forbidden_table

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


def learn_rules(cfg: RuleLearningConfig | None = None, learner: Any = None, sim: Any = None,
                progress: Any = None) -> LearnedRules:
    """Practise, tabulate, reduce, induce: the whole knowledge acquisition."""
    cfg = cfg or RuleLearningConfig()
    return reduce_experience(collect_experience(cfg, learner, sim, progress), cfg)


def fingerprint(learned: LearnedRules) -> str:
    """A short digest of the learned shield, for configuration records."""
    import hashlib

    return hashlib.sha256(learned.forbidden.tobytes()).hexdigest()


def describe(learned: LearnedRules) -> str:
    """A few lines for the terminal: the table, the core and reducts, the rules, the shield."""
    s = learned.summary()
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
