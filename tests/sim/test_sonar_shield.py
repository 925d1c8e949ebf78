"""The shield over the individual sonars: the compiled matching is the rule set's own reading, the
online memory forbids what collided, and env, vector env and both learners agree to the bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import roughnav  # noqa: F401
from roughnav.agents.qlearning import QLearner, QLearningConfig
from roughnav.agents.rule_learning import RuleLearningConfig, learn_rules
from roughnav.errors import ConfigError
from roughnav.roughsets import Rule, RuleSet
from roughnav.sim.config import SimConfig
from roughnav.sim.shield import Shield
from roughnav.sim.sonar_shield import (
    LAST_MOVE_LABELS,
    SonarRules,
    level_cells,
    level_labels,
    state_labels,
    value_index,
)
from roughnav.sim.state import (
    SHIELD_ATTRIBUTES,
    SONAR_ATTRIBUTES,
    SPACINGS,
    level_edges,
    sonar_level,
)
from roughnav.sim.world import load_world

SMALL = RuleLearningConfig(worlds=3, cycles=20)
D_R = SimConfig().d_r


@pytest.fixture(scope="module")
def learned():  # type: ignore[no-untyped-def]
    return learn_rules(SMALL)


def test_labels_say_what_they_mean() -> None:
    labels = level_labels(10, 2.0)
    assert labels[0] == "0-0.2" and labels[4] == "0.8-1" and labels[-1] == "1.8-2"
    edges = level_edges(10, 2.0)
    assert [level_cells("F1", lab, edges, 2.0) for lab in labels] == [range(i, i + 1)
                                                                       for i in range(10)]
    assert value_index("last", "+45") == 2 and value_index("last", "start") == 6
    for attr, bad in (("F1", "near"), ("F1", "0.1-0.2"), ("Disgoal", 7), ("last", "+90")):
        with pytest.raises(ConfigError):
            if attr == "F1":
                level_cells(attr, bad, edges, 2.0)
            else:
                value_index(attr, bad)


def test_geometric_levels_halve_toward_the_robot() -> None:
    edges = level_edges(6, 2.0, "geometric")
    assert edges.tolist() == [0.0625, 0.125, 0.25, 0.5, 1.0]
    assert level_labels(list(edges), 2.0) == (
        "0-0.0625", "0.0625-0.125", "0.125-0.25", "0.25-0.5", "0.5-1", "1-2")
    assert [sonar_level(x, edges) for x in (0.0, 0.0625, 0.2, 0.99, 1.0, 2.0)] == [
        0, 1, 2, 4, 5, 5]


@settings(max_examples=200, deadline=None)
@given(x=st.floats(0.0, 2.0), k=st.integers(2, 32))
def test_uniform_levels_are_the_equal_width_formula(x: float, k: int) -> None:
    """The edges' count is floor(x * K / d_r), but where the two roundings of a level's end
    differ (a reading on an end, to the last bit)."""
    edges = level_edges(k, D_R)
    want = min(int(x * k / D_R), k - 1)
    if not np.isclose(x * k / D_R, round(x * k / D_R), rtol=0, atol=1e-9):
        assert sonar_level(x, edges) == want


def test_rules_of_mixed_levels_match_by_interval() -> None:
    """A rule file whose labels have different widths: each condition covers the levels inside
    its interval, in the compiled matcher and in the reference reading alike."""
    rules = RuleSet([Rule((("F2", "0-0.125"),), frozenset({0}), 1),
                     Rule((("F2", "0-0.0625"), ("L1", "0.5-2")), frozenset({1}), 1)],
                    SHIELD_ATTRIBUTES, "D", "possible", None)
    sonar = SonarRules.from_ruleset(rules)
    assert sonar.width == 0.0 and sonar.ends == (0.0625, 0.125, 0.5, 2.0)
    m = sonar.matcher(D_R)
    assert m.edges.tolist() == [0.0625, 0.125, 0.5]
    far = [1.5] * 9
    for f2, l1, want in ((0.01, 1.0, {0, 1}), (0.1, 1.0, {0}), (0.01, 0.3, {0}),
                         (0.3, 1.0, set())):
        reading = [*far[:1], f2, *far[2:3], l1, *far[4:]]
        state = state_labels(reading, 3, 0, list(m.edges), D_R)
        assert sonar.forbidden_at(state) == want
    with pytest.raises(ConfigError, match="beyond"):
        sonar.matcher(1.0)


def _random_rules(rng: np.random.Generator, n: int, k: int, spacing: str = "uniform") -> RuleSet:
    labels = level_labels(level_edges(k, D_R, spacing), D_R)
    rules = []
    for _ in range(n):
        conds = []
        for attr in rng.choice(SHIELD_ATTRIBUTES, size=int(rng.integers(1, 4)), replace=False):
            if attr in SONAR_ATTRIBUTES:
                conds.append((str(attr), labels[int(rng.integers(0, k))]))
            elif attr == "Disgoal":
                conds.append((str(attr), int(rng.integers(0, 4))))
            else:
                conds.append((str(attr), LAST_MOVE_LABELS[int(rng.integers(0, 7))]))
        rules.append(Rule(tuple(conds), frozenset({int(rng.integers(0, 5))}), 1))
    return RuleSet(rules, SHIELD_ATTRIBUTES, "D", "possible", None)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 150), k=st.sampled_from([2, 5, 10]),
       spacing=st.sampled_from(SPACINGS))
def test_the_compiled_shield_forbids_what_the_rules_say(seed: int, n: int, k: int,
                                                        spacing: str) -> None:
    """At every decision of a random walk the env's mask is the complement of the rule set's
    own reading of the state (no fallback needed where something is allowed)."""
    rng = np.random.default_rng(seed)
    sonar = SonarRules.from_ruleset(_random_rules(rng, n, k, spacing))
    edges = list(sonar.edges_for(D_R))  # the levels the rules' own labels make
    env = gym.make("roughnav:Nav-complex-v0", shield=Shield.from_sonar_rules(sonar),
                   on_all_forbidden="yield").unwrapped
    obs, info = env.reset(seed=seed % 1000)
    last = 6
    for _ in range(60):
        want = sonar.forbidden_at(state_labels(info["sonar"], obs[3], last, edges, D_R))
        forbid = {a for a in range(5) if (env.sim.robot[0]["forbid"] >> a) & 1}
        assert forbid == want
        if len(want) < 5 and not info["forced"]:
            assert {a for a in range(5) if not info["action_mask"][a]} == want
        obs, _, term, _, info = env.step(int(rng.integers(0, 5)))
        last = info["action_taken"]
        if term:
            break


def test_online_refinement_forbids_what_collided() -> None:
    """With no rules at all, the online memory alone: once a move collided in a state, that
    state's mask forbids it, for the rest of the env's lifetime (across episodes)."""
    empty = SonarRules(RuleSet([], SHIELD_ATTRIBUTES, "D", "possible", None), 0.2)
    env = gym.make("roughnav:Nav-complex-v0", shield=Shield.from_sonar_rules(empty),
                   online=True).unwrapped
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    remembered: dict[int, set[int]] = {}
    collided = 0
    for t in range(3000):
        key = int(env.sim.robot[0]["key"])
        forbid = {a for a in range(5) if (env.sim.robot[0]["forbid"] >> a) & 1}
        assert remembered.get(key, set()) <= forbid
        _, _, term, _trunc, info = env.step(int(rng.integers(0, 5)))
        if info["collision"] and info["action_taken"] < 5:
            remembered.setdefault(key, set()).add(info["action_taken"])
            collided += 1
        if term or t % 500 == 499:
            env.reset()
    assert collided > 0 and env._control.memory_count[0] == len(remembered)


def test_learned_rules_round_trip_through_their_files(learned, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from roughnav.roughsets import DecisionTable

    assert learned.sonar is not None and len(learned.rules.rules) > 0
    names = learned.save(tmp_path)
    assert "table_0.csv" in names and "rules.json" in names
    table = DecisionTable.from_csv(tmp_path / "table_0.csv", decision="D")
    assert table.conditions == (*SHIELD_ATTRIBUTES, "support")
    assert set(table.dlabels) <= {"blocked", "free"}
    shield = Shield.from_source(str(tmp_path / "rules.json"))
    assert shield.sonar is not None
    assert shield.sonar.fingerprint() == learned.sonar.fingerprint()
    # the reducts name the sonars that matter, and the rules use nothing else
    used = set(learned.sonar.attributes_used)
    assert used <= {a for r in learned.action_reducts.values() for a in r}


@pytest.mark.parametrize("learner", [{}, {"on_all_forbidden": "back", "online": True},
                                     {"on_all_forbidden": "retreat_yield", "online": True},
                                     {"on_all_forbidden": "patient", "online": True},
                                     {"on_all_forbidden": "patient", "online": True,
                                      "loop_breaker": True}])
def test_python_engine_equals_compiled_with_a_sonar_shield(learned, learner) -> None:  # type: ignore[no-untyped-def]
    world = load_world("complex")
    cfg = SimConfig(max_steps=150, noise_std=0.05, dropout=0.05)
    shield = learned.shield()
    runs = [QLearner(QLearningConfig(**learner), "hybrid", shield, cfg, engine).fit(
        world, 4, np.random.default_rng(3), record=(0, 3)) for engine in ("compiled", "python")]
    a, b = runs
    assert a.metrics_.to_csv() == b.metrics_.to_csv()
    assert a.q_table_.tobytes() == b.q_table_.tobytes()
    assert a.audit_.tobytes() == b.audit_.tobytes()
    assert a.metrics_.interventions.sum() > 0 and a.audit_[2] > 0


def test_hybrid_learned_runs_as_its_shield_says(learned) -> None:  # type: ignore[no-untyped-def]
    q = QLearner(method="hybrid-learned", shield=learned.shield())
    assert q.config.on_all_forbidden == SMALL.fallback and q.config.online is SMALL.online


def test_vector_env_keeps_one_online_memory_per_robot(learned) -> None:  # type: ignore[no-untyped-def]
    """Sub-env i of the native vector env is gym.make(seed + i), online memory included."""
    kwargs = {"shield": learned.shield(), "online": True, "max_episode_steps": 60}
    vec = gym.make_vec("roughnav:Nav-complex-v0", num_envs=3, autoreset_mode="SameStep", **kwargs)
    singles = [gym.make("roughnav:Nav-complex-v0", **kwargs) for _ in range(3)]
    obs, _ = vec.reset(seed=7)
    sobs = [e.reset(seed=7 + i)[0] for i, e in enumerate(singles)]
    rng = np.random.default_rng(1)
    for _ in range(200):
        assert np.array_equal(obs, np.array(sobs))
        acts = rng.integers(0, 5, size=3)
        obs, _, _term, _trunc, _ = vec.step(acts)
        for i, e in enumerate(singles):
            o, _, t, tr, _ = e.step(int(acts[i]))
            sobs[i] = e.reset()[0] if (t or tr) else o
    assert vec.unwrapped._control.memory_count.sum() > 0


def test_dead_ends_are_remembered_where_another_action_stays() -> None:
    """With dead_ends, a move into a state where the shield forbids all five is forbidden in
    the state it was made from, where two actions stay allowed there."""
    rules = RuleSet([Rule((("F2", "0-0.25"),), frozenset({a}), 1) for a in range(5)],
                    SHIELD_ATTRIBUTES, "D", "possible", None)  # all five where F2 is near
    sonar = SonarRules.from_ruleset(rules)
    env = gym.make("roughnav:Nav-complex-v0", shield=Shield.from_sonar_rules(sonar),
                   online=True, dead_ends=True).unwrapped
    rng = np.random.default_rng(2)
    env.reset(seed=0)
    seen = 0
    for _ in range(3000):
        key, before = int(env.sim.robot[0]["key"]), int(env.sim.robot[0]["forbid"])
        _, _, term, _, info = env.step(int(rng.integers(0, 5)))
        m = info["action_taken"]
        if (m < 5 and not info["collision"] and int(env.sim.robot[0]["forbid"]) == 31
                and bin(before | (1 << m)).count("1") <= 3):  # two actions stay allowed
            seen += 1
            bits = env._control.memory_bits[0]
            slot = np.flatnonzero(env._control.memory_keys[0] == key + 1)
            assert slot.size == 1 and (bits[slot[0]] >> m) & 1
        if term:
            env.reset()
    assert seen > 0


def test_the_mirror_image_of_a_mirror_image_is_the_experience() -> None:
    from roughnav.agents.rule_learning import (
        MIRROR_MOVES,
        MIRROR_SONARS,
        Experience,
        mirror_symmetric,
        mirrored,
    )
    from roughnav.sim.state import shield_key_weights

    assert mirror_symmetric(SimConfig())
    assert not mirror_symmetric(SimConfig(sonar_angles_deg=(0, 5, 10, 30, 50, 70, -30, -50, -70)))
    angles = np.asarray(SimConfig().sonar_angles_deg)
    assert np.allclose(angles[list(MIRROR_SONARS)], -angles)
    rng = np.random.default_rng(0)
    values = np.column_stack([rng.integers(0, 8, size=(50, 9)), rng.integers(0, 4, 50),
                              rng.integers(0, 7, 50)])
    e = Experience(np.zeros((256, 6), np.int64), np.zeros((256, 6), np.int64),
                   values @ shield_key_weights(8), rng.integers(0, 6, 50).astype(np.int8),
                   rng.random(50) < 0.3)
    m = mirrored(e, 8)
    assert m.log_keys.size == 100
    twice = mirrored(Experience(e.visits, e.collisions, m.log_keys[50:], m.log_moves[50:],
                                m.log_collided[50:]), 8)
    assert np.array_equal(twice.log_keys[50:], e.log_keys)
    assert np.array_equal(twice.log_moves[50:], e.log_moves)
    assert [MIRROR_MOVES[MIRROR_MOVES[i]] for i in range(7)] == list(range(7))


def test_rule_learning_config_checks_its_new_fields() -> None:
    for bad in ({"conditions": "pixels"}, {"levels": 1}, {"spacing": "log"}, {"epsilon": 1.0},
                {"fallback": "x"},
                {"online": 1}, {"dead_ends": "yes"}, {"loop_breaker": 2}, {"rounds": -1},
                {"mirror": None}):
        with pytest.raises(ConfigError):
            RuleLearningConfig.from_dict(bad)


def test_mirror_images_are_refused_for_a_lopsided_robot() -> None:
    lopsided = SimConfig(sonar_angles_deg=(0, 5, 10, 30, 50, 70, -30, -50, -70))
    with pytest.raises(ConfigError, match="mirror"):
        learn_rules(RuleLearningConfig(worlds=1, cycles=2, mirror=True), sim=lopsided)


def test_the_loop_breaker_breaks_a_two_step_loop() -> None:
    """A policy that always goes straight on at a wall: the move leads where the rules forbid
    all five, the robot backs off to the same pose, and goes again. After LOOP_REPEATS such
    moves in a row the move is remembered in the state it was made from (the loop is broken)."""
    from roughnav.sim.controller import LOOP_REPEATS

    rules = RuleSet([Rule((("F2", "0-0.25"),), frozenset({a}), 1) for a in range(5)],
                    SHIELD_ATTRIBUTES, "D", "possible", None)  # all five where F2 is near
    env = gym.make("roughnav:Nav-complex-v0", shield=Shield.from_sonar_rules(
        SonarRules.from_ruleset(rules)), online=True, on_all_forbidden="patient",
        loop_breaker=True).unwrapped
    env.reset(seed=0)
    streak: dict[tuple[int, int], int] = {}
    broken = 0
    for _ in range(1500):
        key = int(env.sim.robot[0]["key"])
        _, _, term, trunc, info = env.step(0)
        m = info["action_taken"]
        if m < 5 and not info["collision"] and int(env.sim.robot[0]["forbid"]) == 31:
            streak = {(key, m): streak.get((key, m), 0) + 1}
            if streak[(key, m)] == LOOP_REPEATS:
                slot = np.flatnonzero(env._control.memory_keys[0] == key + 1)
                assert slot.size == 1 and (env._control.memory_bits[0][slot[0]] >> m) & 1
                broken += 1
                streak = {}
        if term or trunc:
            env.reset()
    assert broken > 0
