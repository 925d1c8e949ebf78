"""Q-learning building blocks against hand computations, and short runs end to end."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from roughnav.agents.qlearning import (
    POLICY_BOLTZMANN,
    POLICY_EPSILON,
    POLICY_RANDOM,
    CycleMetrics,
    QLearner,
    QLearningConfig,
    boltzmann_probs,
    check_q_table,
    q_update,
    select_action,
    state_value,
)
from roughnav.errors import ConfigError
from roughnav.sim.config import N_ACTIONS
from roughnav.sim.config import N_MOVES as N_COLUMNS
from roughnav.sim.shield import Shield
from roughnav.sim.world import load_world

ALL = np.ones(N_ACTIONS, dtype=np.bool_)


def test_q_update_matches_hand_computation() -> None:
    Q = np.zeros((256, N_COLUMNS))
    Q[7, 2] = 1.0
    # (1 - 0.5) * 1.0 + 0.5 * (0.2 + 0.9 * 2.0) = 0.5 + 1.0 = 1.5
    assert q_update(Q, 7, 2, 0.2, 2.0, False, 0.5, 0.9) == pytest.approx(1.5)
    assert Q[7, 2] == pytest.approx(1.5)
    # at the goal there is no bootstrap: 0.5 * 1.5 + 0.5 * 2.0 = 1.75
    assert q_update(Q, 7, 2, 2.0, 100.0, True, 0.5, 0.9) == pytest.approx(1.75)
    # nothing else moved
    Q[7, 2] = 0.0
    assert not Q.any()


def test_state_value_over_all_allowed_and_back() -> None:
    Q = np.zeros((256, N_COLUMNS))
    Q[3] = [1.0, 5.0, -1.0, 2.0, 0.5, -7.0]
    allowed = np.array([True, False, True, True, False])
    assert state_value(Q, 3, allowed, False, False) == 5.0  # eq. (7) as printed: all five
    assert state_value(Q, 3, allowed, False, True) == 2.0  # only what the shield allows
    # a forced next move (nothing allowed, or the collision reflex): the back move's value
    assert state_value(Q, 3, np.zeros(5, dtype=bool), True, True) == -7.0
    assert state_value(Q, 3, allowed, True, True) == -7.0


def test_boltzmann_probabilities() -> None:
    q = np.array([1.0, 2.0, 0.0, -1.0, 0.5, 0.0])
    out = np.empty(N_ACTIONS)
    boltzmann_probs(q, ALL, 5.0, out)
    e = np.exp(q[:5] / 5.0)
    np.testing.assert_allclose(out, e / e.sum())
    # forbidden actions get 0, the rest are renormalised (step 2(3) read as re-drawing)
    allowed = np.array([True, False, True, False, True])
    boltzmann_probs(q, allowed, 5.0, out)
    e2 = np.where(allowed, e, 0.0)
    np.testing.assert_allclose(out, e2 / e2.sum())
    # no overflow at a tiny temperature: all mass on the maximiser
    boltzmann_probs(np.array([1000.0, 0, 0, 0, 0, 0]), ALL, 1e-3, out)
    np.testing.assert_allclose(out, [1, 0, 0, 0, 0])


def test_select_action_follows_the_probabilities() -> None:
    q = np.array([0.0, 1.0, 2.0, 0.5, -1.0, 0.0])
    allowed = np.array([True, True, False, True, True])
    probs = np.empty(N_ACTIONS)
    rng = np.random.default_rng(1)
    n = 20_000
    counts = np.bincount([select_action(q, allowed, POLICY_BOLTZMANN, 2.0, rng, probs)
                          for _ in range(n)], minlength=N_ACTIONS)
    expected = np.empty(N_ACTIONS)
    boltzmann_probs(q, allowed, 2.0, expected)
    assert counts[2] == 0
    np.testing.assert_allclose(counts / n, expected, atol=0.015)


@given(mask=st.lists(st.booleans(), min_size=5, max_size=5).filter(any),
       policy=st.sampled_from([POLICY_BOLTZMANN, POLICY_EPSILON, POLICY_RANDOM]),
       seed=st.integers(0, 2**32 - 1),
       q=st.lists(st.floats(-50, 50), min_size=6, max_size=6))
def test_select_action_never_picks_a_forbidden_action(mask, policy, seed, q) -> None:
    allowed = np.array(mask)
    rng = np.random.default_rng(seed)
    probs = np.empty(N_ACTIONS)
    explore = 0.3 if policy == POLICY_EPSILON else 1.0
    for _ in range(20):
        a = select_action(np.array(q), allowed, policy, explore, rng, probs)
        assert allowed[a]


def test_temperature_schedule() -> None:
    cfg = QLearningConfig(temperature=5.0, temperature_decay=0.9, temperature_min=0.5)
    t = cfg.schedule(30)
    assert t[0] == 5.0
    assert t[1] == pytest.approx(4.5)
    assert t[10] == pytest.approx(5.0 * 0.9**10)
    assert (np.diff(t) <= 0).all()
    assert t.min() == 0.5 and t[-1] == 0.5  # the floor
    np.testing.assert_allclose(cfg.schedule(5, offset=10), t[10:15])
    eps = QLearningConfig(exploration="epsilon", epsilon=0.3, epsilon_decay=0.5, epsilon_min=0.05)
    np.testing.assert_allclose(eps.schedule(4), [0.3, 0.15, 0.075, 0.05])


@pytest.mark.parametrize("bad", [{"alpha": 1.5}, {"gamma": -0.1}, {"temperature": 0.0},
                                 {"temperature_min": math.inf}, {"exploration": "ucb"},
                                 {"q_init": math.nan}, {"on_collision": "stop"}])
def test_config_rejects_bad_values(bad) -> None:
    with pytest.raises(ConfigError):
        QLearningConfig(**bad)
    with pytest.raises(ConfigError):
        QLearningConfig.from_dict({"nope": 1})


def test_check_q_table() -> None:
    assert check_q_table(np.zeros((256, 6), dtype=np.int32)).dtype == np.float64
    for bad in (np.zeros((256, 5)), np.zeros((255, 6)), np.full((256, 6), np.nan),
                np.array([["a"] * 6] * 256)):
        with pytest.raises(ConfigError):
            check_q_table(bad)


# ---------------------------------------------------------------- end to end on the fast path
def test_all_forbidden_means_back_moves() -> None:
    """Everything forbidden: the back move, except right after a back move that hit something,
    when the shield gives way for one decision (instead of pushing on backwards)."""
    world = load_world("simple")
    shield = Shield(np.ones((256, 5), dtype=np.bool_), "all")
    m = QLearner(method="hybrid", shield=shield).fit(world, 2, np.random.default_rng(0)).metrics_
    np.testing.assert_array_equal(m.interventions, m.back_moves)
    assert (m.back_moves >= m.steps // 2).all()
    assert (m.steps - m.back_moves <= m.collisions).all()


def test_shield_restricts_the_moves_actually_made() -> None:
    """Forbid everything but action 4 (right 45°): every free move heads 45° right of the goal
    bearing (the default goal action frame)."""
    world = load_world("simple")
    f = np.ones((256, 5), dtype=np.bool_)
    f[:, 4] = False
    cfg = QLearningConfig(on_collision="continue")
    learner = QLearner(cfg, method="hybrid", shield=Shield(f, "only4"))
    learner.fit(world, 1, np.random.default_rng(0), record=(0,))
    path = learner.trajectories_[0]
    gx, gy, _ = world.goal
    steps = 0
    for (x0, y0), (x1, y1) in itertools.pairwise(path):
        if math.hypot(x1 - x0, y1 - y0) < 0.2:  # a collision cut the move short
            continue
        bearing = math.atan2(gy - y0, gx - x0)
        turn = math.remainder(math.atan2(y1 - y0, x1 - x0) - bearing, 2 * math.pi)
        assert math.degrees(turn) == pytest.approx(-45.0, abs=1e-6)
        steps += 1
    assert steps > 5


def test_oracle_never_collides() -> None:
    world = load_world("complex")
    m = QLearner(method="oracle").fit(world, 5, np.random.default_rng(3)).metrics_
    assert m.collisions.sum() == 0
    assert m.interventions.sum() > 0


def test_back_move_as_a_choice() -> None:
    """With back_move="choice" the policy may pick the back move itself; the oracle still
    never collides, and the back move shows up in the counts."""
    world = load_world("complex")
    cfg = QLearningConfig(back_move="choice", temperature=50.0)
    m = QLearner(cfg, "oracle").fit(world, 3, np.random.default_rng(1)).metrics_
    assert m.collisions.sum() == 0
    assert m.back_moves.sum() > 0


def test_short_training_beats_random() -> None:
    """60 cycles of Q-learning: shorter, safer and better-rewarded cycles than random actions
    (in the goal frame every action heads roughly for the goal, so random is a fair floor)."""
    world = load_world("simple")
    rand = QLearner(method="random").fit(world, 30, np.random.default_rng(0)).metrics_
    learned = QLearner(method="qlearning").fit(world, 60, np.random.default_rng(0)).metrics_
    assert learned.steps[-20:].mean() < rand.steps.mean()
    assert learned.collisions[-20:].mean() < 0.5 * rand.collisions.mean()
    assert learned.returns[-20:].mean() > rand.returns.mean() + 5.0
    assert learned.reached[-20:].all()


def test_same_seed_same_numbers_and_metrics_csv() -> None:
    world = load_world("simple")
    a = QLearner(method="qlearning").fit(world, 5, np.random.default_rng(9))
    b = QLearner(method="qlearning").fit(world, 5, np.random.default_rng(9))
    np.testing.assert_array_equal(a.q_table_, b.q_table_)
    text = a.metrics_.to_csv().splitlines()
    assert text[0].startswith("cycle,steps,collisions,return,reached")
    assert len(text) == 6
    m = CycleMetrics.from_dict(a.metrics_.as_dict())
    np.testing.assert_array_equal(m.accumulated_collisions, np.cumsum(a.metrics_.collisions))


def test_learner_rejects_bad_arguments() -> None:
    with pytest.raises(ConfigError):
        QLearner(method="sarsa")  # type: ignore[arg-type]
    with pytest.raises(ConfigError):
        QLearner(method="hybrid")
    with pytest.raises(ConfigError):
        QLearner().fit(load_world("simple"), 1, np.random.default_rng(0),
                       q_init=np.zeros((256, 5)))
