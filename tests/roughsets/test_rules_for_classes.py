"""induce_rules(decisions=...): the rules of some classes only, still sound and complete for
them."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.roughsets import DecisionTable, induce_rules, lower_approximation


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 60), m=st.integers(1, 5),
       kind=st.sampled_from(["certain", "possible"]))
def test_rules_of_one_class_are_sound_and_cover_it(seed: int, n: int, m: int, kind: str) -> None:
    rng = np.random.default_rng(seed)
    t = DecisionTable.from_arrays(rng.integers(0, 3, size=(n, m)), rng.integers(0, 3, size=n))
    c = int(t.dlabels[0])
    rules = induce_rules(t, kind, domain=None, decisions=[c])
    full = induce_rules(t, kind, domain=None)
    assert all(r.decisions == frozenset({c}) or (kind == "possible" and c in r.decisions)
               for r in rules.rules)
    assert len(rules.rules) <= sum(c in r.decisions for r in full.rules)
    rows = [dict(zip(t.conditions, map(int, t.codes[i]), strict=True)) for i in range(n)]
    labels = [int(t.dlabels[d]) for d in t.dcodes]
    lower = set(lower_approximation(t, c).tolist())
    for i, row in enumerate(rows):
        state = {a: t.labels[j][v] for j, (a, v) in enumerate(row.items())}
        hit = [r for r in rules.rules if r.matches(state)]
        if kind == "certain":
            assert bool(hit) == (i in lower)  # complete on the lower approximation, and sound
        elif labels[i] == c:
            assert hit  # every object of the class is covered by a possible rule
