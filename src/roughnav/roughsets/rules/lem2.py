"""LEM2: a covering rule inducer (Grzymala-Busse 1992, "LERS — a system for learning from examples
based on rough sets"; R RoughSets' RI.LEM2Rules.RST).

Where :func:`~roughnav.roughsets.rules.induce_rules` finds every *minimal* rule of each object
(local reducts) and then covers, LEM2 grows one rule at a time, greedily, until a concept is
covered. The concepts are the decision classes' approximations on the chosen attributes P:

* ``kind="certain"``: the lower approximations, so every rule is certain (``[φ] ⊆ P_*(X_v)``:
  every object matching φ has decision v);
* ``kind="possible"``: the upper approximations, so each rule ``φ ⇒ v`` says v is possible in
  every matching object (``[φ] ⊆ P^*(X_v)``: v ∈ ∂_P(x)), this project's ``possible`` kind.

For a concept B, with G the part of B not yet covered (attribute-value pairs t = (a, v), [t] the
objects with a = v, [T] those matching every pair of T)::

    while G ≠ ∅:
        T := ∅
        while T = ∅ or [T] ⊄ B:
            among the pairs t ∉ T with [t] ∩ G ≠ ∅ choose the one with the largest |[t] ∩ G|;
            ties: the smallest |[t]|, then the first attribute (column order), then the first
            value (label order)
            T := T ∪ {t};  G := [t] ∩ G
        drop from T, in the order they were added, each t with [T − {t}] ⊆ B
        add T to the rules;  G := B − ⋃ [rules]
    drop, in the order they were found, each rule whose removal leaves B covered

Every condition is tested on whole objects (object counts weigh the pairs), so the rules do not
depend on row order or duplicates. The rules are sorted as :func:`induce_rules` sorts them and come
measured on the table (:func:`~roughnav.roughsets.quality.measure_rules`): support, confidence,
coverage and Laplace estimate.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from roughnav.errors import ConfigError
from roughnav.roughsets.basic.concepts import row_patterns
from roughnav.roughsets.basic.table import DecisionTable
from roughnav.roughsets.rules.minimal import sort_rules, table_domain
from roughnav.roughsets.rules.model import RuleSet
from roughnav.roughsets.rules.quality import measure_rules
from roughnav.roughsets.rules.rule import Rule

LEM2_KINDS = ("certain", "possible")


def _concept_rules(
    rows: np.ndarray, weight: np.ndarray, in_b: np.ndarray, cards: np.ndarray
) -> list[list[tuple[int, int]]]:
    """LEM2's rules for one concept B (``in_b``: which distinct rows lie in it): lists of
    (position in the columns, code)."""
    m = rows.shape[1]
    if m == 0:  # no attributes: one row, the empty rule
        return [[]]
    offsets = np.concatenate(([0], np.cumsum(cards)))
    flat = rows + offsets[:-1]  # pair number of each cell
    n_pairs = int(offsets[-1])
    block = np.zeros(n_pairs, dtype=np.int64)  # |[t]| over all objects
    for j in range(m):
        block[offsets[j] : offsets[j + 1]] = np.bincount(rows[:, j], weights=weight,
                                                         minlength=int(cards[j]))
    pair_col = np.repeat(np.arange(m), cards)
    pair_code = np.concatenate([np.arange(c) for c in cards]) if m else np.zeros(0, np.int64)

    def inside(cond: list[tuple[int, int]]) -> np.ndarray:
        ok = np.ones(rows.shape[0], dtype=bool)
        for j, v in cond:
            ok &= rows[:, j] == v
        return ok

    rules: list[list[tuple[int, int]]] = []
    covered = np.zeros(rows.shape[0], dtype=bool)
    goal = in_b.copy()
    while goal.any():
        cond: list[tuple[int, int]] = []
        match = np.ones(rows.shape[0], dtype=bool)
        g = goal.copy()
        while not cond or (match & ~in_b).any():
            score = np.bincount(flat[g].reshape(-1), weights=np.repeat(weight[g], m),
                                minlength=n_pairs)
            for j, _ in cond:  # pairs on attributes already in T are out
                score[offsets[j] : offsets[j + 1]] = 0
            best = np.flatnonzero(score == score.max())
            best = best[block[best] == block[best].min()]
            t = int(best[0])  # the first attribute, then the first value
            pair = (int(pair_col[t]), int(pair_code[t]))
            cond.append(pair)
            match &= rows[:, pair[0]] == pair[1]
            g &= rows[:, pair[0]] == pair[1]
        for pair in list(cond):
            rest = [p for p in cond if p != pair]
            if not (inside(rest) & ~in_b).any():
                cond = rest
        rules.append(cond)
        covered |= inside(cond)
        goal = in_b & ~covered
    blocks = [inside(c) & in_b for c in rules]
    keep = list(range(len(rules)))
    for k in range(len(rules)):
        others = [blocks[i] for i in keep if i != k]
        if others and not (in_b & ~np.logical_or.reduce(others)).any():
            keep.remove(k)
    return [rules[k] for k in keep]


def lem2_rules(
    table: DecisionTable,
    kind: str = "certain",
    attributes: Sequence[str] | None = None,
    *,
    domain: str | None = "table",
) -> RuleSet:
    """LEM2 rules of ``kind`` ("certain": lower approximations; "possible": upper
    approximations) on ``attributes`` (default: all condition attributes), measured on the
    table. ``domain`` as for :func:`~roughnav.roughsets.rules.induce_rules`."""
    if kind not in LEM2_KINDS:
        raise ConfigError(f"unknown LEM2 rule kind {kind!r} (choose from: {', '.join(LEM2_KINDS)})")
    if domain not in ("table", None):
        raise ConfigError(f"unknown domain {domain!r} (choose from: table, none)")
    cols = list(range(len(table.conditions))) if attributes is None else table.index_of(attributes)
    cols = sorted(set(cols))
    codes = np.asarray(table.codes, dtype=np.int64)[:, cols]
    nd = len(table.dlabels)
    if cols:
        rows, _, _, inv = row_patterns(codes)
    else:
        rows, inv = np.zeros((1, 0), dtype=np.int64), np.zeros(table.n_objects, dtype=np.int64)
    per = np.zeros((rows.shape[0], nd), dtype=np.int64)  # objects of each decision per row
    np.add.at(per, (inv, np.asarray(table.dcodes)), 1)
    weight = per.sum(axis=1)
    cards = np.asarray([int(table.cards[c]) for c in cols], dtype=np.int64)
    names = table.conditions
    out: list[Rule] = []
    for d in range(nd):
        # P-classes are rows: lower = rows holding decision d only; upper = rows holding d
        in_b = (per[:, d] == weight) if kind == "certain" else per[:, d] > 0
        if not in_b.any():
            continue
        for cond in _concept_rules(rows, weight, in_b, cards):
            conditions = tuple(
                (names[cols[j]], table.labels[cols[j]][v]) for j, v in sorted(cond)
            )
            out.append(Rule(conditions, frozenset([table.dlabels[d]])))
    sort_rules(out, names)
    attrs = tuple(names[c] for c in cols)
    dom = table_domain(table, cols) if domain == "table" else None
    rules = RuleSet(out, attrs, table.decision, kind, dom, attrs if dom is not None else ())
    return measure_rules(rules, table)


__all__ = ["LEM2_KINDS", "lem2_rules"]
