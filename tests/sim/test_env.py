"""The Gymnasium environment: API compliance, determinism, equality with the fast path, masks."""

from __future__ import annotations

import copy
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import roughnav  # noqa: F401  (registers the ids)
from roughnav.errors import ConfigError, InputError
from roughnav.sim import kernels as K
from roughnav.sim.config import ACTION_BACK, SimConfig
from roughnav.sim.env import FlatObservation, NavEnv
from roughnav.sim.fast import run_actions, run_random
from roughnav.sim.world import load_world

NOISY = {"noise_std": 0.05, "dropout": 0.1}


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("roughnav:Nav-simple-v0", {}),
        ("roughnav:Nav-complex-v0", NOISY),
        ("roughnav:Nav-complex-v0", {"action_frame": "heading"}),
        ("roughnav:Nav-random-v0", {"seed": 5, **NOISY}),
    ],
)
def test_check_env_passes_without_warnings(env_id, kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, **kwargs)
        check_env(env.unwrapped)
        env.close()


def test_spaces_and_info():
    env = gym.make("roughnav:Nav-complex-v0")
    assert env.action_space == gym.spaces.Discrete(5)
    assert env.observation_space == gym.spaces.MultiDiscrete([4, 4, 4, 4])
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.int64 and obs.shape == (4,)
    for key in (
        "zones",
        "sonar",
        "goal_distance",
        "pose",
        "collision",
        "cost",
        "is_success",
        "action_mask",
        "collisions",
        "back_move",
    ):
        assert key in info
    assert info["action_mask"].dtype == np.int8 and list(info["action_mask"]) == [1] * 5
    assert list(env.unwrapped.action_masks()) == [True] * 5
    obs, r, _term, _trunc, info = env.step(0)
    assert isinstance(r, float) and r in (-2.0, -0.2, 0.2, 2.0)
    assert info["cost"] == (1.0 if info["collision"] else 0.0)
    assert info["zones"].shape == (3,) and info["sonar"].shape == (9,)


def test_collision_continues_the_cycle_and_counts():
    env = NavEnv("complex")  # goal frame: action 0 drives into the obstacle on the diagonal
    env.reset(seed=0)
    costs = []
    for _ in range(60):
        _obs, r, term, trunc, info = env.step(0)
        costs.append(info["cost"])
        assert not term and not trunc
    assert sum(costs) > 0
    assert info["collisions"] == int(sum(costs))
    assert r == -2.0 and info["collision"]


def test_truncation_at_step_limit():
    env = NavEnv("complex", max_steps=7)
    env.reset(seed=1)
    flags = [env.step(1)[2:4] for _ in range(7)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def test_goal_terminates_with_reward_2():
    env = NavEnv("simple")  # the straight line is free in "simple"
    env.reset(seed=0)
    for _ in range(200):
        obs, r, term, _trunc, info = env.step(0)
        if term:
            break
    assert term and r == 2.0 and info["is_success"] and info["goal_distance"] < env.config.d_s
    assert obs[3] == 3  # vn


def _trajectory(env, seed, actions):
    out = []
    obs, info = env.reset(seed=seed)
    out.append((obs.tolist(), info["pose"].tolist()))
    for a in actions:
        obs, r, term, trunc, info = env.step(int(a))
        out.append((obs.tolist(), r, term, trunc, info["pose"].tolist(), info["sonar"].tolist()))
        if term or trunc:
            obs, info = env.reset()
    return out


def test_same_seed_same_trajectory_and_different_seed_differs():
    actions = np.random.default_rng(3).integers(0, 5, size=300)
    a = _trajectory(gym.make("roughnav:Nav-complex-v0", **NOISY), 11, actions)
    b = _trajectory(gym.make("roughnav:Nav-complex-v0", **NOISY), 11, actions)
    c = _trajectory(gym.make("roughnav:Nav-complex-v0", **NOISY), 12, actions)
    assert a == b
    assert a != c


@pytest.mark.parametrize("frame", ["goal", "heading"])
def test_fast_path_equals_gym_env_step_for_step(frame):
    kwargs = {**NOISY, "action_frame": frame, "max_steps": 60}
    env = gym.make("roughnav:Nav-simple-v0", **kwargs)
    n = 1500
    actions = np.random.default_rng(7).integers(0, 5, size=n).astype(np.int64)
    # gymnasium seeds np_random as Generator(PCG64(seed)), i.e. np.random.default_rng(seed)
    seed = 2024
    obs, _ = env.reset(seed=seed)
    rows = []
    for a in actions:
        o, r, term, trunc, info = env.step(int(a))
        rows.append((o.copy(), r, info["collision"], term, trunc, info["pose"], info["sonar"]))
        if term or trunc:
            env.reset()
    w = load_world("simple")
    cfg = SimConfig(**kwargs)
    obs0, fobs, frew, fcol, freach, ftrunc, fstates, fsense = run_actions(
        w.pack(), cfg.pack(), w.start_array(), actions, cfg.max_steps, np.random.default_rng(seed)
    )
    assert list(obs0) == list(obs)
    for i, (o, r, col, term, trunc, pose, sonar) in enumerate(rows):
        assert list(fobs[i]) == list(o), i
        assert frew[i] == r and fcol[i] == col and freach[i] == term and ftrunc[i] == trunc, i
        assert np.array_equal(fstates[i, :3], pose), i
        assert np.array_equal(fsense[i, :9], sonar), i
    # the run covered the events (random turns reach the goal only in the goal frame)
    assert fcol.any() and ftrunc.any() and (freach.any() or frame == "heading")


def test_fast_path_equals_env_with_a_shared_generator():
    # independent of how gymnasium seeds: give both the same generator state
    env = NavEnv("complex", **NOISY)
    env.reset(seed=0)
    rng = np.random.default_rng(99)
    env.np_random = copy.deepcopy(rng)
    obs, _ = env.reset()
    actions = np.random.default_rng(1).integers(0, 5, size=400).astype(np.int64)
    got = []
    for a in actions:
        o, r, term, trunc, _ = env.step(int(a))
        got.append((list(o), r))
        if term or trunc:
            env.reset()
    w = load_world("complex")
    cfg = SimConfig(**NOISY)
    obs0, fobs, frew, *_ = run_actions(
        w.pack(), cfg.pack(), w.start_array(), actions, cfg.max_steps, rng
    )
    assert list(obs0) == list(obs)
    assert got == [(list(fobs[i]), frew[i]) for i in range(len(actions))]


def test_run_random_is_deterministic_and_counts():
    w = load_world("complex")
    P = SimConfig(**NOISY).pack()
    a = run_random(w.pack(), P, w.start_array(), 5000, 100, np.random.default_rng(4))
    b = run_random(w.pack(), P, w.start_array(), 5000, 100, np.random.default_rng(4))
    assert a == b
    cycles, goals, collisions, _total = a
    assert cycles >= 5000 // 100 and 0 <= goals <= cycles and 0 < collisions <= 5000


# ---------------------------------------------------------------------------------------------
# shield / action mask
# ---------------------------------------------------------------------------------------------
class _FakeRules:
    """A RuleSet-like shield: forbids turning left when the left zone is near (Disleft = 1)."""

    def forbidden(self, codes):
        return frozenset({1, 2}) if codes["Disleft"] == 1 else frozenset()


def test_shield_kinds_give_the_same_mask():
    def fn(obs):
        return {1, 2} if obs[1] == 0 else set()

    table = np.zeros((256, 5), dtype=bool)
    for s in range(256):
        if (s >> 4) & 3 == 0:
            table[s, [1, 2]] = True
    masks = [NavEnv("simple", shield=sh).mask_table for sh in (_FakeRules(), fn, table)]
    assert np.array_equal(masks[0], masks[1]) and np.array_equal(masks[0], masks[2])
    assert masks[0].dtype == np.int8 and masks[0].sum() == 256 * 5 - 64 * 2


def test_mask_follows_the_observation():
    env = NavEnv("complex", shield=_FakeRules(), action_frame="heading")
    obs, info = env.reset(seed=0)
    for _ in range(200):
        expect = [1, 0, 0, 1, 1] if obs[1] == 0 else [1] * 5
        assert list(info["action_mask"]) == expect
        assert list(env.action_masks()) == [bool(v) for v in expect]
        obs, _r, term, trunc, info = env.step(int(env.np_random.integers(0, 5)))
        if term or trunc:
            obs, info = env.reset()


def test_all_forbidden_makes_the_back_move():
    env = NavEnv("simple", shield=np.ones((256, 5), dtype=bool))
    _, info = env.reset(seed=0)
    assert list(info["action_mask"]) == [0] * 5
    x0, y0, th0 = info["pose"]
    _obs, r, _term, _trunc, info = env.step(2)  # ignored: the back move happens instead
    assert info["back_move"]
    assert np.allclose(info["pose"], [x0 - 0.25 * np.cos(th0), y0 - 0.25 * np.sin(th0), th0])
    # and the fast path's action 5 is the same move
    w = load_world("simple")
    P = SimConfig().pack()
    _, _fobs, frew, *_, fstates, _ = run_actions(
        w.pack(), P, w.start_array(), np.array([ACTION_BACK]), 500, np.random.default_rng(0)
    )
    assert np.array_equal(fstates[0, :3], info["pose"]) and frew[0] == r


def test_bad_shield_and_bad_arguments():
    with pytest.raises(ConfigError, match="shield"):
        NavEnv("simple", shield=np.ones((256, 4), dtype=bool))
    with pytest.raises(ConfigError, match="shield"):
        NavEnv("simple", shield=lambda obs: {7})
    with pytest.raises(ConfigError, match="action_frame"):
        NavEnv("simple", action_frame="north")
    with pytest.raises(ConfigError, match="unknown key"):
        NavEnv("simple", step_lenght=0.3)
    with pytest.raises(InputError, match="no such world"):
        NavEnv("no-such-world")
    env = NavEnv("simple")
    env.reset(seed=0)
    for bad in (5, -1, 1.5, "a"):
        with pytest.raises(InputError, match="action must be"):
            env.step(bad)


def test_flat_observation_wrapper():
    env = FlatObservation(gym.make("roughnav:Nav-complex-v0"))
    assert env.observation_space == gym.spaces.Discrete(256)
    obs, _ = env.reset(seed=0)
    raw = env.unwrapped.sim.obs
    assert obs == K.flat_index(raw) and env.observation_space.contains(obs)
    obs, *_ = env.step(0)
    assert env.observation_space.contains(obs)
    assert env.action_masks().shape == (5,)


def test_rgb_array_render():
    env = gym.make("roughnav:Nav-complex-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0
    env.close()


def test_random_env_seed_picks_the_world():
    a = gym.make("roughnav:Nav-random-v0", seed=1).unwrapped.world
    b = gym.make("roughnav:Nav-random-v0", seed=1).unwrapped.world
    c = gym.make("roughnav:Nav-random-v0", seed=2).unwrapped.world
    assert a == b and a != c
