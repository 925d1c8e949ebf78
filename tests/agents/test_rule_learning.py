"""Rules learned from experience: the table the experience writes, its rough-set reduction, the
shield it makes, the command line, and where the training worlds come from."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.agents.rule_learning import (
    NOTHING_FORBIDDEN,
    TRAINING_STREAM,
    Experience,
    RuleLearningConfig,
    experience_rows,
    learn_rules,
    reduce_experience,
    training_worlds,
)
from roughnav.errors import ConfigError
from roughnav.sim.state import N_STATES, TABLE_ATTRIBUTES, table_codes, unflatten

SMALL = RuleLearningConfig(worlds=2, cycles=8, conditions="zones")


def _experience(rng: np.random.Generator, states: int) -> Experience:
    """Random counts in a few states: visits 0..40, collisions <= visits."""
    visits = np.zeros((N_STATES, 6), dtype=np.int64)
    chosen = rng.choice(N_STATES, size=states, replace=False)
    visits[chosen] = rng.integers(0, 40, size=(states, 6))
    collisions = (visits * rng.random(visits.shape)).astype(np.int64)
    return Experience(visits, collisions)


def test_the_table_says_what_the_experience_says() -> None:
    v = np.zeros((N_STATES, 6), dtype=np.int64)
    c = np.zeros_like(v)
    v[10, :5] = [10, 10, 9, 10, 100]  # action 2: too rarely tried to judge
    c[10, :5] = [1, 2, 9, 0, 11]  # 0: 10% (not more: allowed), 1: 20%, 4: 11% -> forbidden
    v[20, 0] = 50  # a state with nothing forbidden
    rows = experience_rows(Experience(v, c), threshold=0.1, min_visits=10)
    codes10, codes20 = table_codes(unflatten(10)), table_codes(unflatten(20))
    assert rows == [{**codes10, "D": 1, "support": 10}, {**codes10, "D": 4, "support": 100},
                    {**codes20, "D": NOTHING_FORBIDDEN, "support": 50}]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), states=st.integers(1, 40),
       threshold=st.sampled_from([0.0, 0.1, 0.3]), method=st.sampled_from(["gd", "pos"]))
def test_the_shield_restates_the_table_and_generalises_by_the_reduct(
        seed: int, states: int, threshold: float, method: str) -> None:
    """Whatever the reduct, the minimal rules restate the learned table: in a described state
    the shield forbids what the experience forbids there. Elsewhere the rules fire only on the
    value combinations of the reduct's attributes the table shows (the rules' own domain, as
    for the paper's rules), so a state the robot never met is judged by the reduct: like the
    described states with the same values on it, or not at all."""
    e = _experience(np.random.default_rng(seed), states)
    cfg = RuleLearningConfig(threshold=threshold, min_visits=5, method=method, conditions="zones")
    try:
        learned = reduce_experience(e, cfg)
    except ConfigError:  # no state tried 5 times: nothing to learn
        assert not (e.visits[:, :5] >= 5).any()
        return
    forbidden, known = e.forbidden(threshold, 5)
    described = known.any(axis=1)
    if method == "gd":  # gd reducts keep every state's generalised decision
        assert (learned.forbidden[described] == forbidden[described]).all()
    else:  # pos reducts keep the positive region only: never more than the table says
        assert not (learned.forbidden[described] & ~forbidden[described]).any()
    cols = [TABLE_ATTRIBUTES.index(a) for a in learned.rules.attributes]
    proj = [tuple(table_codes(unflatten(s))[TABLE_ATTRIBUTES[c]] for c in cols)
            for s in range(N_STATES)]
    seen = {proj[s]: learned.forbidden[s] for s in np.flatnonzero(described)}
    for s in np.flatnonzero(~described):
        expected = seen.get(proj[s], np.zeros(5, dtype=bool))
        assert (learned.forbidden[s] == expected).all() or method == "pos"
    assert learned.reduct in learned.reducts
    assert set(learned.core) <= set(learned.reduct) <= set(TABLE_ATTRIBUTES)


def test_learning_is_a_pure_function_of_the_configuration() -> None:
    a, b = learn_rules(SMALL), learn_rules(SMALL)
    assert a.forbidden.tobytes() == b.forbidden.tobytes()
    assert a.experience.visits.tobytes() == b.experience.visits.tobytes()
    other = learn_rules(RuleLearningConfig(worlds=2, cycles=8, seed=1, conditions="zones"))
    assert other.experience.visits.tobytes() != a.experience.visits.tobytes()


def test_training_worlds_are_not_evaluation_worlds() -> None:
    """Training worlds come from their own stream; the generator's plain seeds (world random,
    Nav-random-v0, the benchmarks) never give one of them."""
    from roughnav.sim.world import random_world

    cfg = RuleLearningConfig(worlds=20)
    train = {w.circles for w in training_worlds(cfg, 0.2, 0.3)}
    assert len(train) == 20
    for seed in range(60):
        assert random_world(np.random.default_rng(seed), n_circles=18, goal_tol=0.3).circles \
            not in train
    assert TRAINING_STREAM not in range(60)


def test_config_is_validated() -> None:
    for bad in ({"worlds": 0}, {"threshold": 1.0}, {"circles": [5, 2]}, {"method": "skowron"},
                {"min_visits": True}, {"bogus": 1}):
        with pytest.raises(ConfigError):
            RuleLearningConfig.from_dict(bad)
    assert RuleLearningConfig.from_dict({"circles": [3, 4]}).circles == (3, 4)


def test_rules_learn_writes_a_table_that_reads_back_and_rules_the_shield_takes(
        tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from roughnav.cli import main
    from roughnav.roughsets import DecisionTable
    from roughnav.sim.shield import Shield

    out = tmp_path / "rules"
    with pytest.raises(SystemExit) as done:
        main(["rules", "learn", "--worlds", "2", "--cycles", "8", "--conditions", "zones", "--quiet",
              "--out", str(out)])
    assert done.value.code == 0
    text = capsys.readouterr().out
    for words in ("experience:", "decision table:", "core:", "reducts (", "Disahead ",
                  f"roughnav reduce {out}/table.csv"):
        assert words in text, words
    learned = learn_rules(SMALL)
    summary = json.loads((out / "learned.json").read_text())
    assert summary["core"] == learned.core and summary["reducts"] == learned.reducts
    # the table in the paper's Table 1 form, with its support per row, reads back
    header = (out / "table.csv").read_text().splitlines()[0]
    assert header == "Disgoal,Disleft,Disright,Disahead,D,support"
    table = DecisionTable.from_csv(out / "table.csv", decision="D", conditions=TABLE_ATTRIBUTES)
    assert table.n_objects == len(learned.rows)
    # and rules.json is a rule source: the shield of the learned rules
    shield = Shield.from_source(str(out / "rules.json"))
    assert shield.forbidden.tobytes() == learned.forbidden.tobytes()
    # the same command again: the folder is this configuration's, nothing changes
    before = (out / "rules.json").read_bytes()
    with pytest.raises(SystemExit):
        main(["rules", "learn", "--worlds", "2", "--cycles", "8", "--conditions", "zones", "--quiet",
              "--out", str(out)])
    assert (out / "rules.json").read_bytes() == before


def test_train_with_learned_rules_records_them(tmp_path: Path) -> None:
    from roughnav.experiments.config import ExperimentConfig
    from roughnav.experiments.reproduce import LEARNED_FOLDER
    from roughnav.experiments.train import train

    cfg = ExperimentConfig(learned_rules=SMALL)
    res = train("simple", "hybrid-learned", 3, 0, tmp_path / "t", cfg=cfg)
    assert res.metrics.n_cycles == 3
    assert (tmp_path / "t" / LEARNED_FOLDER / "rules.json").is_file()
    config = json.loads((tmp_path / "t" / "config.json").read_text())["config"]
    assert config["learned_rules"] == SMALL.to_dict() and config["rules"] is None
