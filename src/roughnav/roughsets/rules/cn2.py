"""CN2 decision lists (P. Clark and T. Niblett, "The CN2 induction algorithm", Machine Learning
3, 1989), in the variant of R RoughSets' ``RI.CN2Rules.RST``.

Rules are found one at a time, each on the objects no earlier rule covers, until every object is
covered:

1. every attribute-value pair holding for some uncovered object is a one-condition rule, scored
   by the Laplace estimate of its majority class among the uncovered objects it matches,
   (n_c + 1) / (n + k) with k the number of classes of the table;
2. the ``beam`` best rules are each extended by one pair on an attribute they do not use; the
   ``beam`` best extensions (duplicates dropped) are the next beam, as long as the best of them
   scores more than the best rule so far; then the best rule so far is the list's next rule;
3. the objects it matches leave the uncovered set, whatever their class.

Ties go to the earlier candidate: the beam's order, then attributes in column order and values
in code order. The default beam of 10 is Orange's (``BeamSearchAlgorithm``); R's ``K`` is 3.
Pairs are counted for all attributes at once with one ``bincount`` per beam rule, so a search
costs a few passes over the uncovered objects per condition.

The rules form a decision list (``RuleSet.ordered``): the first rule whose conditions a row
satisfies decides it, and a row no rule matches gets the default class (the training majority).
Each rule is stored as a generalized rule, φ ⇒ D ∈ {the classes of the training objects it
decides}, with their counts (:func:`~roughnav.roughsets.quality.measure_rules` counts, for a
decision list, the objects matching a rule and no earlier one): it votes for its class
distribution, whose arg-max is the majority class CN2 gives it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from roughnav.errors import ConfigError
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.quality import measure_rules
from roughnav.roughsets.rules.rule import Rule

DEFAULT_BEAM = 10


def _matches(flat: np.ndarray, pair_col: np.ndarray, rule: list[int]) -> np.ndarray:
    """Which objects (rows of pair numbers ``flat``) satisfy every pair of ``rule``."""
    mask = np.ones(flat.shape[0], dtype=bool)
    for p in rule:
        mask &= flat[:, pair_col[p]] == p
    return mask


def _best_rule(flat: np.ndarray, y: np.ndarray, pair_col: np.ndarray, k: int,
               beam: int) -> list[int]:
    """The pairs of the best rule on the objects ``flat`` (their pair numbers), ``y`` their
    classes."""
    n_pairs = pair_col.size

    def scores(mask: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Laplace estimate and cover of each pair added to the rule matching ``mask``."""
        f, c = (flat, y) if mask is None else (flat[mask], y[mask])
        counts = np.bincount((f * k + c[:, None]).reshape(-1), minlength=n_pairs * k)
        counts = counts.reshape(n_pairs, k)
        cover = counts.sum(axis=1)
        return (counts.max(axis=1) + 1) / (cover + k), cover

    lap, cover = scores(None)
    lap = np.where(cover > 0, lap, -1.0)
    order = np.argsort(-lap, kind="stable")
    best_rule, best = [int(order[0])], float(lap[order[0]])
    frontier = [[int(p)] for p in order[:beam] if lap[p] > 0]
    while frontier:
        cands: list[tuple[float, list[int]]] = []
        seen: set[frozenset[int]] = set()
        for rule in frontier:
            lap, cover = scores(_matches(flat, pair_col, rule))
            used = np.isin(pair_col, pair_col[rule])
            ok = (cover > 0) & ~used
            for p in np.flatnonzero(ok):
                cands.append((float(lap[p]), [*rule, int(p)]))
        if not cands:
            break
        order = np.argsort(-np.asarray([s for s, _ in cands]), kind="stable")
        if cands[order[0]][0] <= best:
            break
        best, best_rule = cands[order[0]]
        frontier = []
        for i in order:
            key = frozenset(cands[i][1])
            if key not in seen:
                seen.add(key)
                frontier.append(cands[i][1])
                if len(frontier) == beam:
                    break
    return best_rule


def cn2_rules(table: DecisionTable, attributes: Sequence[str] | None = None,
              beam: int = DEFAULT_BEAM) -> RuleSet:
    """CN2's decision list on ``attributes`` (default: all), measured on the table (see the
    module docstring)."""
    if not isinstance(beam, int) or isinstance(beam, bool) or beam < 1:
        raise ConfigError(f"the CN2 beam must be a positive integer, got {beam!r}")
    cols = sorted(set(range(len(table.conditions)) if attributes is None
                      else table.index_of(attributes)))
    names = tuple(table.conditions[c] for c in cols)
    codes = np.asarray(table.codes, dtype=np.int64)[:, cols]
    y = np.asarray(table.dcodes, dtype=np.int64)
    k = len(table.dlabels)
    cards = np.asarray([int(table.cards[c]) for c in cols], dtype=np.int64)
    offsets = np.concatenate(([0], np.cumsum(cards)))
    flat = codes + offsets[:-1]  # the pair number of each cell
    pair_col = np.repeat(np.arange(len(cols)), cards)
    pair_code = np.concatenate([np.arange(c) for c in cards]) if cols else np.zeros(0, np.int64)
    out: list[Rule] = []
    left = np.arange(table.n_objects)
    while left.size and cols:
        here = flat[left]
        rule = _best_rule(here, y[left], pair_col, k, beam)
        match = _matches(here, pair_col, rule)
        decided = np.unique(y[left[match]])
        conditions = tuple(sorted(((names[pair_col[p]], table.labels[cols[pair_col[p]]][pair_code[p]])
                                   for p in rule), key=lambda c: names.index(c[0])))
        out.append(Rule(conditions, frozenset(table.dlabels[d] for d in decided.tolist())))
        left = left[~match]
    if not cols and table.n_objects:  # no attributes: one empty rule decides everything
        out.append(Rule((), frozenset(table.dlabels[d] for d in np.unique(y).tolist())))
    rules = RuleSet(out, names, table.decision, "generalized", None, (), ordered=True)
    return measure_rules(rules, table)


__all__ = ["DEFAULT_BEAM", "cn2_rules"]
