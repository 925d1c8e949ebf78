"""The rough-set shield of section 4.5: a (256, 5) table of forbidden actions per discrete state,
and the turning of any rule source into one.

The table is built at run time from a :class:`roughnav.roughsets.RuleSet` by enumerating the 256
states through :func:`roughnav.sim.state.table_codes` (the decision table's codes are not the
simulator's levels: docs/sim.md, "Decision-table codes"). Nothing about the rules is hard-coded:
the paper's induced rules, its published Table 3, and a user's own table or rule file go through
the same path.

This module sits in ``roughnav.sim`` beside the state it enumerates and the controller that
applies the table (:mod:`roughnav.sim.controller`): the Gymnasium env, the compiled learner and
the plain-Python learner all build their tables here, and none of them imports another to do so.

Where rules apply (``domain``). Step 2(3) consults the table "if current state s belongs to the
condition attributes of the obstacle avoidance decision table". Three readings:

``rules``   the RuleSet's own domain: the (Disleft, Disright) combinations of Table 2, i.e. of the
            reduct. Disahead was dropped by the reduction, so the rules also fire with nothing
            ahead.
``values``  every condition attribute of the source table (Table 1: all four) must take a value
            the table shows for it. Table 1 only describes states with an obstacle ahead
            (Disahead near or middle), so this keeps the rules to those states.
``rows``    the state's four codes must be one of the table's rows (the narrowest reading).

The rough-set package is imported lazily, so this module imports without it (and without numba
or gymnasium).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np

from roughnav.errors import ConfigError, InputError
from roughnav.sim.config import N_ACTIONS
from roughnav.sim.state import (
    LAST_MOVE_ATTRIBUTE,
    N_STATES,
    SHIELD_ATTRIBUTES,
    SONAR_ATTRIBUTES,
    TABLE_ATTRIBUTES,
    describe,
    table_codes,
    unflatten,
)

DOMAINS: tuple[str, ...] = ("rules", "values", "rows")
Domain = Literal["rules", "values", "rows"]


class _RuleSetLike(Protocol):
    def forbidden(self, state: Mapping[str, int]) -> frozenset[int]: ...


def forbidden_table(shield: Any, where: str = "shield") -> np.ndarray:
    """(256, 5) bool, True where ``shield`` forbids the action in that flat state. ``shield`` is a
    :class:`Shield`; a RuleSet-like object (``forbidden(codes) -> set of actions``, called with
    :func:`roughnav.sim.state.table_codes` of each state); a callable ``shield(obs) -> iterable
    of forbidden actions`` (obs = [F, L, R, G]); or a (256, 5) bool array-like, True =
    forbidden. Each state is asked once. ConfigError (naming ``where``) for anything else, and
    for an answer that is not a set of actions 0..4."""
    if isinstance(shield, Shield):
        return shield.forbidden.copy()
    if isinstance(shield, np.ndarray | list | tuple):
        table = np.asarray(shield)
        if table.shape != (N_STATES, N_ACTIONS) or table.dtype != np.bool_:
            raise ConfigError(
                f"a shield table must be a ({N_STATES}, {N_ACTIONS}) bool array, True = "
                f"forbidden (got {table.dtype} {table.shape})", where=where)
        return table.copy()
    forbidden_of: Callable[[np.ndarray], Iterable[int]]
    if callable(getattr(shield, "forbidden", None)):
        def forbidden_of(obs: np.ndarray) -> Iterable[int]:
            return shield.forbidden(table_codes(obs))
    elif callable(shield):
        forbidden_of = shield
    else:
        raise ConfigError(
            f"must be a Shield, a RuleSet-like object, a callable or a ({N_STATES}, "
            f"{N_ACTIONS}) bool array (got {type(shield).__name__})", where=where)
    table = np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_)
    for s in range(N_STATES):
        obs = unflatten(s)
        try:
            answer = forbidden_of(obs)
            actions = [_action(a) for a in (answer if answer is not None else ())]
        except ConfigError:
            raise
        except Exception as err:  # a user's callable: any failure is a bad shield
            raise ConfigError(
                f"in state {s} ({describe(obs)}) did not give an iterable of actions 0..4 "
                f"({err.__class__.__name__}: {_brief(err)})", where=where) from None
        for a in actions:
            if not 0 <= a < N_ACTIONS:
                raise ConfigError(f"forbids action {a} in state {s}; actions are 0..4",
                                  where=where)
            table[s, a] = True
    return table


def _action(a: Any) -> int:
    """An action number: an integer (or integral number), not a bool or a string."""
    if isinstance(a, bool | np.bool_ | str | bytes) or int(a) != a:
        raise TypeError(f"{a!r} is not an action number")
    return int(a)


def _brief(err: BaseException, limit: int = 80) -> str:
    text = " ".join(str(err).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def state_codes() -> list[dict[str, int]]:
    """The decision-table codes of the 256 flat states."""
    return [table_codes(unflatten(s)) for s in range(N_STATES)]


def domain_mask(table: Any, domain: Domain) -> np.ndarray:
    """(256,) bool: the states inside the source decision table's domain (``values``/``rows``)."""
    conds = list(table.conditions)
    rows = {tuple(r[a] for a in conds) for r in table.rows()}
    values = [{t[j] for t in rows} for j in range(len(conds))]
    mask = np.zeros(N_STATES, dtype=np.bool_)
    for s, codes in enumerate(state_codes()):
        key = tuple(codes[a] for a in conds)
        mask[s] = key in rows if domain == "rows" else all(
            v in values[j] for j, v in enumerate(key))
    return mask


def load_rules(source: str) -> tuple[Any, Any]:
    """(RuleSet, source DecisionTable or None) from ``paper`` (rules induced at run time from the
    packaged Table 1), ``table3`` (the paper's Table 3 as printed), a rule JSON file, or a
    decision-table CSV (rules induced by the rough-set engine, as for the paper's table)."""
    from roughnav.roughsets import paper  # lazy

    if source == "paper":
        return paper.paper_rules(), paper.paper_table()
    if source == "table3":
        return paper.paper_table3(), paper.paper_table()
    path = Path(source)
    if not path.is_file():
        raise InputError(f"{source}: no such rule source (use paper, table3, a .json rule file "
                         "or a .csv decision table)")
    suffix = path.suffix.lower()
    if suffix == ".json":
        from roughnav.roughsets import RuleSet

        return RuleSet.from_json(path), None
    if suffix == ".csv":
        return _rules_from_table_csv(path)
    raise InputError(f"{source}: a rule source must be .json (rules) or .csv (decision table)")


def _rules_from_table_csv(path: Path) -> tuple[Any, Any]:
    from roughnav.roughsets import DecisionTable, all_reducts, induce_rules

    # '#' lines are comments here, as in the packaged paper tables (not in general CSV files)
    table = DecisionTable.from_csv(path, decision="D", comment="#")
    extra = [a for a in table.conditions if a not in TABLE_ATTRIBUTES and a != "U"]
    if extra:
        raise InputError(f"{path}: unknown condition column {extra[0]!r} (the shield's "
                         f"attributes are {', '.join(TABLE_ATTRIBUTES)} and decision D)")
    if "U" in table.conditions:  # an object-number column, as in the paper's tables
        table = table.project([a for a in table.conditions if a != "U"])
    bad = [d for d in table.dlabels if not (isinstance(d, int) and 0 <= d < N_ACTIONS)]
    if bad:
        raise InputError(f"{path}: decision D must be an action 0..4, got {bad[0]!r}")
    reduct = all_reducts(table, "pos")[0]
    return induce_rules(table, "possible", reduct), table


@dataclass(frozen=True, eq=False)
class Shield:
    """Forbidden actions per state. ``forbidden[s, a]`` is True when action ``a`` is excluded in
    flat state ``s``; what happens where all five are forbidden is the controller's
    ``on_all_forbidden`` (the back move by default).

    A sonar shield (``sonar``, :class:`roughnav.sim.sonar_shield.SonarRules`) looks at the
    individual sonars instead of the 256 states: its ``forbidden`` table is all False (the rules
    are matched per decision by the controller). ``fallback``, ``online``, ``dead_ends`` and
    ``loop_breaker``:
    how a learned shield is to be run (the controller's options for the method
    ``hybrid-learned``); None / False leave the learner's own options."""

    forbidden: np.ndarray
    source: str = "custom"
    sonar: Any = None
    fallback: str | None = None
    online: bool = False
    dead_ends: bool = False
    loop_breaker: bool = False

    @classmethod
    def from_sonar_rules(cls, sonar: Any, source: str = "custom", **how: Any) -> Shield:
        return cls(np.zeros((N_STATES, N_ACTIONS), dtype=np.bool_), source, sonar, **how)

    def fingerprint(self) -> str:
        """A digest of what the shield forbids (and how it is run), for configuration records."""
        import hashlib

        text = hashlib.sha256(self.forbidden.tobytes()).hexdigest()
        if self.sonar is not None:
            text += self.sonar.fingerprint()
        if self.fallback is not None or self.online:
            text += f"/{self.fallback}/{self.online}/{self.dead_ends}"
            if self.loop_breaker:  # (absent before the option came: fingerprints unchanged)
                text += "/loops"
        return hashlib.sha256(text.encode()).hexdigest()

    def __post_init__(self) -> None:
        f = np.asarray(self.forbidden)
        if f.shape != (N_STATES, N_ACTIONS) or f.dtype != np.bool_:
            raise ConfigError(f"a shield table must be a ({N_STATES}, {N_ACTIONS}) bool array, "
                              f"got {f.dtype} {f.shape}")
        object.__setattr__(self, "forbidden", np.ascontiguousarray(f))

    @classmethod
    def from_rules(cls, ruleset: _RuleSetLike, source: str = "custom", *, table: Any = None,
                   domain: Domain = "rules") -> Shield:
        """Enumerate the states; with ``domain`` ``values``/``rows`` keep the rules to the states
        the source decision ``table`` describes (see the module docstring)."""
        if domain not in DOMAINS:
            raise ConfigError(f"unknown shield domain {domain!r} (choose from: "
                              f"{', '.join(DOMAINS)})")
        f = forbidden_table(ruleset)
        if domain != "rules":
            if table is None:
                raise ConfigError(f"shield domain {domain!r} needs a decision table; a rule "
                                  "file only has its own domain (use domain 'rules')")
            f &= domain_mask(table, domain)[:, None]
        return cls(f, source)

    @classmethod
    def from_source(cls, source: str, domain: Domain = "rules") -> Shield:
        """``paper``, ``table3``, a rule JSON or a decision-table CSV: see :func:`load_rules`.
        A rule file over the individual sonars (``roughnav rules learn``'s with ``conditions:
        sonars``) makes a sonar shield."""
        rules, table = load_rules(source)
        if set(rules.attributes) & set(SHIELD_ATTRIBUTES[: len(SONAR_ATTRIBUTES)]) or (
                LAST_MOVE_ATTRIBUTE in rules.attributes):
            from roughnav.sim.sonar_shield import SonarRules

            if domain != "rules":
                raise ConfigError(f"shield domain {domain!r} is for the paper's table; a sonar "
                                  "shield's rules apply wherever they match (use 'rules')")
            return cls.from_sonar_rules(SonarRules.from_ruleset(rules), source)
        return cls.from_rules(rules, source, table=table, domain=domain)

    @property
    def restricted_states(self) -> int:
        """How many states have at least one forbidden action."""
        return int(self.forbidden.any(axis=1).sum())

    @property
    def blocked_states(self) -> int:
        """How many states forbid all five actions (the back move)."""
        return int(self.forbidden.all(axis=1).sum())
