"""A shield over the individual sonars: rough-set rules whose conditions are the nine sonar readings
at K distance levels, the goal level and the last move (``learned_rules.conditions: sonars``).

The paper's 256 states keep one number per zone, the nearest of its three sonars, and measured
against the oracle's exact geometry they cannot tell which action is free (the rough-set
dependency of the oracle's free/blocked label is about 0.4 on them, above 0.9 on the nine
sonars: docs/experiments.md). The Q-learner keeps its 256 states; only the shield looks closer.

A rule's conditions name attributes of :data:`roughnav.sim.state.SHIELD_ATTRIBUTES` with these
labels, so that rule and table files say what they mean and ``roughnav reduce`` reads them:

* a sonar (``F1`` .. ``R3``): its level as the interval of readings it covers, ``"0.2-0.4"``
  (metres from the body surface, lower end included; the last level includes d_r, no echo);
* ``Disgoal``: the decision table's code of the goal level (0 out of range, 1 near, 2 middle,
  3 far), as in the paper's table;
* ``last``: the last move, ``"0"``, ``"+20"``, ``"+45"``, ``"-20"``, ``"-45"``, ``"back"``, or
  ``"start"`` before the first move of a cycle.

A rule's decisions are the actions (0..4) it forbids. The controller matches the rules per
decision through :class:`RuleMatcher`, bitmaps built here: for every attribute and value the rules
that value does not contradict, so a decision is a few AND operations over the rules' words.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import ConfigError
from roughnav.sim.config import MOVE_LABELS, N_ACTIONS
from roughnav.sim.state import (
    GOAL_CODE,
    LAST_MOVE_ATTRIBUTE,
    LAST_MOVE_START,
    N_LAST_MOVES,
    N_SHIELD_ATTRIBUTES,
    SHIELD_ATTRIBUTES,
    SONAR_ATTRIBUTES,
    level_edges,
    shield_radix,
)

#: the labels of the last move, by index (the Q-table's move columns, then the start)
LAST_MOVE_LABELS: tuple[str, ...] = (*MOVE_LABELS, "start")
assert len(LAST_MOVE_LABELS) == N_LAST_MOVES and LAST_MOVE_LABELS[LAST_MOVE_START] == "start"
_GOAL_ATTR = SHIELD_ATTRIBUTES.index("Disgoal")
#: relative tolerance of a level's ends (labels are written with six decimals)
_TOLERANCE = 1e-4
_LAST_ATTR = SHIELD_ATTRIBUTES.index(LAST_MOVE_ATTRIBUTE)


def level_labels(levels: int | Sequence[float] | np.ndarray, d_r: float) -> tuple[str, ...]:
    """The labels of a sonar's levels over [0, d_r]: ``levels`` equal-width levels (an int), or
    the levels whose upper ends are ``levels`` (:func:`roughnav.sim.state.level_edges`), e.g.
    ``"0-0.0625"``, ``"0.0625-0.125"``, ..., ``"1-2"``."""
    edges = _edges(levels, d_r)
    ends = [0.0, *edges, d_r]
    return tuple(f"{_num(lo)}-{_num(hi)}" for lo, hi in itertools.pairwise(ends))


def _edges(levels: int | Sequence[float] | np.ndarray, d_r: float) -> list[float]:
    if isinstance(levels, int | np.integer):
        return [float(e) for e in level_edges(int(levels), d_r)]
    return [float(e) for e in levels]


def _num(x: float) -> str:
    return f"{round(x, 6):g}"


def _parse_level(label: Any, attribute: str) -> tuple[float, float]:
    try:
        lo, hi = (float(p) for p in str(label).split("-"))
        ok = math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi
    except ValueError:
        ok = False
    if not ok:
        raise ConfigError(f"sonar attribute {attribute}: {label!r} is not a level 'low-high' "
                          "(metres, e.g. '0.2-0.4')", where="shield")
    return lo, hi


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= _TOLERANCE * max(abs(a), abs(b), 1e-3)


def level_cells(attribute: str, label: Any, edges: Sequence[float] | np.ndarray, d_r: float) -> range:
    """The levels (indices over ``edges``, :func:`roughnav.sim.state.sonar_level`) that a sonar
    condition's label ``"low-high"`` covers: its ends must be ends of levels."""
    lo, hi = _parse_level(label, attribute)
    ends = [0.0, *edges, d_r]
    first = next((i for i, e in enumerate(ends[:-1]) if _close(e, lo)), None)
    last = next((i for i, e in enumerate(ends[1:]) if _close(e, hi)), None)
    if first is None or last is None or last < first:
        if hi > d_r * (1 + _TOLERANCE):
            raise ConfigError(f"{attribute}: level {label!r} lies beyond this robot's sonar "
                              f"range d_r = {d_r:g} m", where="shield")
        raise ConfigError(f"sonar attribute {attribute}: level {label!r} is not made of the "
                          f"rules' levels ({', '.join(level_labels(edges, d_r))})",
                          where="shield")
    return range(first, last + 1)


def value_index(attribute: str, label: Any) -> int:
    """The compiled index of ``label`` of ``Disgoal`` or ``last`` (a sonar's label covers
    levels: :func:`level_cells`)."""
    if attribute == "Disgoal":
        if isinstance(label, bool) or label not in GOAL_CODE:
            raise ConfigError(f"Disgoal: {label!r} is not a goal code 0..3", where="shield")
        return int(label)
    text = str(label)
    if text not in LAST_MOVE_LABELS:
        raise ConfigError(f"{LAST_MOVE_ATTRIBUTE}: {label!r} is not a move "
                          f"({', '.join(LAST_MOVE_LABELS)})", where="shield")
    return LAST_MOVE_LABELS.index(text)


class RuleMatcher(NamedTuple):
    """The rules as the compiled controller reads them."""

    masks: np.ndarray  # uint64 (11, V, words): bit r of masks[j, v] -- rule r allows value v of j
    actions: np.ndarray  # int64 (words * 64,): bits of the actions rule r forbids (0: padding)
    edges: np.ndarray  # float64 (K - 1,): the upper ends of the sonar levels (empty: no rules)
    key_weights: np.ndarray  # int64 (11,): the online memory's key over the rules' attributes


def empty_matcher() -> RuleMatcher:
    return RuleMatcher(np.zeros((N_SHIELD_ATTRIBUTES, 1, 0), dtype=np.uint64),
                       np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.float64),
                       np.zeros(N_SHIELD_ATTRIBUTES, np.int64))


@dataclass(frozen=True, eq=False)
class SonarRules:
    """Forbidding rules over the individual sonars (module docstring): ``rules`` a
    :class:`roughnav.roughsets.RuleSet` whose decisions are actions; the sonar levels are either
    of one ``width`` (m; K = d_r / width levels for a robot of sonar range d_r), or, where the
    labels' widths differ (``spacing: geometric``), ``width`` 0 and the levels cut at ``ends``
    (every end of a label; the last is the sonar range)."""

    rules: Any
    width: float
    ends: tuple[float, ...] = ()

    @classmethod
    def from_ruleset(cls, rules: Any) -> SonarRules:
        """The rules of a rule file; the levels are read from the sonar labels."""
        unknown = [a for a in rules.attributes if a not in SHIELD_ATTRIBUTES]
        if unknown:
            raise ConfigError(f"unknown attribute {unknown[0]!r} of a sonar shield (its "
                              f"attributes: {', '.join(SHIELD_ATTRIBUTES)})", where="shield")
        spans = {_parse_level(v, a) for r in rules.rules for a, v in r.conditions
                 if a in SONAR_ATTRIBUTES}
        for r in rules.rules:
            bad = [d for d in r.decisions
                   if isinstance(d, bool) or not isinstance(d, int) or not 0 <= d < N_ACTIONS]
            if bad:
                raise ConfigError(f"a rule forbids {bad[0]!r}; actions are 0..4", where="shield")
        widths = sorted(hi - lo for lo, hi in spans)
        if not widths:
            return cls(rules, 0.0)
        w = float(np.median(widths))
        if widths[-1] - widths[0] <= _TOLERANCE * widths[0] and all(
                _close(lo / w, round(lo / w)) for lo, _ in spans):
            return cls(rules, w)  # equal widths: K levels of one width
        ends: list[float] = []
        for e in sorted({x for span in spans for x in span if x > 0}):
            if not ends or not _close(ends[-1], e):
                ends.append(e)
        return cls(rules, 0.0, tuple(ends))

    def edges_for(self, d_r: float) -> np.ndarray:
        """The upper ends of the sonar levels for a robot whose sonar range is ``d_r``
        (ConfigError if the rules' levels do not fit it)."""
        if self.ends:
            if self.ends[-1] > d_r * (1 + _TOLERANCE):
                raise ConfigError(f"the rules' sonar levels reach {self.ends[-1]:g} m, beyond "
                                  f"this robot's sonar range d_r = {d_r:g} m", where="shield")
            return np.array([e for e in self.ends if e < d_r and not _close(e, d_r)],
                            dtype=np.float64)
        return level_edges(self.levels_for(d_r), d_r)

    def levels_for(self, d_r: float) -> int:
        """K for a robot whose sonar range is ``d_r`` (ConfigError if the rules' levels do not
        divide it)."""
        if self.ends:
            return len(self.edges_for(d_r)) + 1
        if self.width == 0.0:  # no rule names a sonar
            return 1
        k = round(d_r / self.width)
        if k < 1 or abs(k * self.width - d_r) > _TOLERANCE * d_r:
            raise ConfigError(f"the rules' sonar levels of {self.width:g} m do not divide this "
                              f"robot's sonar range d_r = {d_r:g} m", where="shield")
        return k

    def matcher(self, d_r: float) -> RuleMatcher:
        """The bitmaps of the compiled controller for a robot of sonar range ``d_r``."""
        edges = self.edges_for(d_r)
        radix = shield_radix(len(edges) + 1)
        n = len(self.rules.rules)
        words = (n + 63) // 64
        v_max = max(radix)
        allows = np.ones((N_SHIELD_ATTRIBUTES, v_max, words * 64), dtype=np.bool_)
        allows[:, :, n:] = False  # padding rules match nothing
        actions = np.zeros(words * 64, dtype=np.int64)
        used = np.zeros(N_SHIELD_ATTRIBUTES, dtype=np.bool_)
        for i, rule in enumerate(self.rules.rules):
            for a, label in rule.conditions:
                j = SHIELD_ATTRIBUTES.index(a)
                cells = (level_cells(a, label, edges, d_r) if a in SONAR_ATTRIBUTES
                         else [value_index(a, label)])
                allows[j, :, i] = False
                allows[j, cells, i] = True
                used[j] = True
            for d in rule.decisions:
                actions[i] |= 1 << int(d)
        masks = np.packbits(allows.reshape(-1, 8), axis=1, bitorder="little")
        masks = np.ascontiguousarray(masks.reshape(N_SHIELD_ATTRIBUTES, v_max, words * 8)
                                     ).view("<u8").astype(np.uint64)
        # the online memory's key: the mixed-radix number of the attributes the rules use (a key
        # of the sonars alone was measured too: it over-generalises, and the robot stalls)
        weights = np.zeros(N_SHIELD_ATTRIBUTES, dtype=np.int64)
        w = 1
        for j in range(N_SHIELD_ATTRIBUTES - 1, -1, -1):
            if used[j]:
                weights[j] = w
                w *= radix[j]
        return RuleMatcher(masks, actions, edges, weights)

    def forbidden_at(self, state: Mapping[str, Any]) -> frozenset[int]:
        """The actions the rules forbid in a state given by its labels (the reference of the
        compiled matching): a sonar condition holds where the state's level lies within the
        condition's."""
        out: set[int] = set()
        for rule in self.rules.rules:
            if all(_holds(a, v, state[a]) for a, v in rule.conditions):
                out |= {int(d) for d in rule.decisions}
        return frozenset(out)

    @property
    def attributes_used(self) -> tuple[str, ...]:
        named = {a for r in self.rules.rules for a, _ in r.conditions}
        return tuple(a for a in SHIELD_ATTRIBUTES if a in named)

    def fingerprint(self) -> str:
        text = repr(sorted((sorted(r.conditions, key=str), sorted(r.decisions))
                           for r in self.rules.rules)) + f"/{self.width!r}" + (
                               f"/{self.ends!r}" if self.ends else "")
        return hashlib.sha256(text.encode()).hexdigest()


def _holds(attribute: str, condition: Any, value: Any) -> bool:
    if attribute not in SONAR_ATTRIBUTES:
        return bool(condition == value)
    lo, hi = _parse_level(condition, attribute)
    v_lo, v_hi = _parse_level(value, attribute)
    return (lo <= v_lo or _close(lo, v_lo)) and (v_hi <= hi or _close(v_hi, hi))


def state_labels(sonar: Sequence[float], goal_level: int, last_move: int,
                 levels: int | Sequence[float] | np.ndarray, d_r: float) -> dict[str, Any]:
    """The labels of a shield state from the nine readings, the goal level (0..3) and the last
    move (0..5, or 6 at the start), the sonars at ``levels`` (K equal widths, or the levels'
    upper ends): what :meth:`SonarRules.forbidden_at` takes."""
    from roughnav.sim.state import sonar_level

    edges = np.asarray(_edges(levels, d_r), dtype=np.float64)
    names = level_labels(edges, d_r)
    out: dict[str, Any] = {a: names[sonar_level(float(x), edges)]
                           for a, x in zip(SONAR_ATTRIBUTES, sonar, strict=True)}
    out["Disgoal"] = GOAL_CODE[int(goal_level)]
    out[LAST_MOVE_ATTRIBUTE] = LAST_MOVE_LABELS[int(last_move)]
    return out


def values_to_labels(values: np.ndarray, levels: int | Sequence[float] | np.ndarray,
                     d_r: float) -> list[list[Any]]:
    """Rows of compiled attribute values (n, 11) as label rows (the inverse of
    :func:`level_cells` and :func:`value_index`); the sonars at ``levels`` (K equal widths, or
    the levels' upper ends)."""
    v = np.asarray(values)
    names = np.asarray(level_labels(levels, d_r), dtype=object)
    cols = [names[v[:, j]] for j in range(len(SONAR_ATTRIBUTES))]
    cols.append(v[:, _GOAL_ATTR].astype(object))  # Python ints, as the files hold them
    cols.append(np.asarray(LAST_MOVE_LABELS, dtype=object)[v[:, _LAST_ATTR]])
    return [list(row) for row in zip(*(c.tolist() for c in cols), strict=True)]
