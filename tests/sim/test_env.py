"""The Gymnasium environment: API compliance, determinism, equality with the fast path, masks,
and the Gymnasium contract (reset/step order, episode length, options, specs, copies)."""

from __future__ import annotations

import copy
import json
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import roughnav  # noqa: F401  (registers the ids)
from roughnav.errors import ConfigError, InputError, RoughnavError
from roughnav.sim.config import ACTION_BACK, SimConfig
from roughnav.sim.env import FlatObservation, NavEnv
from roughnav.sim.fast import run_actions, run_random
from roughnav.sim.shield import Shield
from roughnav.sim.state import flat_index
from roughnav.sim.world import load_world

NOISY = {"noise_std": 0.05, "dropout": 0.1}


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("roughnav:Nav-simple-v0", {}),
        ("roughnav:Nav-complex-v0", NOISY),
        ("roughnav:Nav-complex-v0", {"action_frame": "heading"}),
        ("roughnav:Nav-random-v0", {"seed": 5, **NOISY}),
        ("roughnav:Nav-complex-v0", {"shield": "paper", "back_move": "choice"}),
        ("roughnav:Nav-complex-v0", {"shield": "oracle", "on_all_forbidden": "retreat_yield"}),
        ("roughnav:Nav-simple-v0", {"shield": lambda obs: {0} if obs[0] == 0 else (),
                                    "reward_mode": "task"}),
    ],
)
def test_check_env_passes_without_warnings(env_id, kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, **kwargs)
        check_env(env.unwrapped)
        env.close()


def test_check_env_passes_through_flat_observation():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # check_env warns that it is given a wrapper (as it does for any wrapper); nothing else
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version.*")
        env = FlatObservation(gym.make("roughnav:Nav-complex-v0", shield="paper"))
        check_env(env)
        again = gym.make(env.spec)  # the wrapper is recorded in the spec and made again
        assert isinstance(again, FlatObservation)
        assert again.observation_space == gym.spaces.Discrete(256)
        obs, _ = again.reset(seed=3)
        assert obs == env.reset(seed=3)[0]


def test_spaces_and_info():
    env = gym.make("roughnav:Nav-complex-v0")
    assert env.action_space == gym.spaces.Discrete(5)
    assert env.observation_space == gym.spaces.MultiDiscrete([4, 4, 4, 4])
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.int64 and obs.shape == (4,)
    reset_keys = ("zones", "sonar", "goal_distance", "pose", "action_mask", "forced")
    assert set(info) == set(reset_keys)
    assert info["action_mask"].dtype == np.int8 and list(info["action_mask"]) == [1] * 5
    assert list(env.unwrapped.action_masks()) == [True] * 5
    obs, r, _term, _trunc, info = env.step(0)
    assert isinstance(r, float) and r in (-2.0, -0.2, 0.2, 2.0)
    assert set(info) == {*reset_keys, "collision", "cost", "is_success", "collisions",
                         "back_move", "action_taken", "moved", "intervention"}
    assert info["cost"] == (1.0 if info["collision"] else 0.0)
    assert info["zones"].shape == (3,) and info["sonar"].shape == (9,)
    assert info["action_taken"] == 0 and info["moved"] == pytest.approx(0.25)
    assert info["intervention"] is False and info["forced"] is False


def test_collision_continues_the_cycle_and_counts():
    # goal frame: action 0 drives into the obstacle on the diagonal; without the reflex the
    # robot pushes on into it
    env = NavEnv("complex", on_collision="continue")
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
    env = gym.make("roughnav:Nav-complex-v0", max_episode_steps=7)
    env.reset(seed=1)
    flags = [env.step(1)[2:4] for _ in range(7)]
    assert flags[-1] == (False, True) and all(f == (False, False) for f in flags[:-1])


def test_episode_length_is_max_episode_steps_registered_and_given():
    """The registered length is SimConfig.max_steps's default; max_episode_steps=1000 is
    honoured (nothing caps it at 500), and max_steps= is refused with the way to do it."""
    assert gym.spec("Nav-complex-v0").max_episode_steps == SimConfig().max_steps
    env = gym.make("roughnav:Nav-complex-v0", max_episode_steps=1000, on_collision="continue")
    env.reset(seed=0)
    n = 0
    while True:
        n += 1
        _, _, term, trunc, _ = env.step(0)  # pushes into the obstacle: never reaches the goal
        if term or trunc:
            break
    assert (n, term, trunc) == (1000, False, True)
    with pytest.raises(ConfigError, match="max_episode_steps"):
        gym.make("roughnav:Nav-complex-v0", max_steps=1000)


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
    # the physics only: no reflex (the controller's), so every action is the move made
    kwargs = {**NOISY, "action_frame": frame}
    env = gym.make("roughnav:Nav-simple-v0", max_episode_steps=60, on_collision="continue",
                   **kwargs)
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
        w.pack(), cfg.params(), actions, 60, np.random.default_rng(seed)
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
    env = NavEnv("complex", on_collision="continue", **NOISY)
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
    obs0, fobs, frew, *_ = run_actions(w.pack(), cfg.params(), actions, 10**9, rng)
    assert list(obs0) == list(obs)
    assert got == [(list(fobs[i]), frew[i]) for i in range(len(actions))]


def test_run_random_is_deterministic_and_counts():
    w = load_world("complex")
    params = SimConfig(**NOISY).params()
    a = run_random(w.pack(), params, 5000, 100, np.random.default_rng(4))
    b = run_random(w.pack(), params, 5000, 100, np.random.default_rng(4))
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
    kinds = (_FakeRules(), fn, table, Shield(table, "mine"), table.tolist())
    tables = [NavEnv("simple", shield=sh).forbidden for sh in kinds]
    for t in tables[1:]:
        assert np.array_equal(tables[0], t)
    assert tables[0].dtype == np.bool_ and (~tables[0]).sum() == 256 * 5 - 64 * 2


def test_mask_follows_the_observation():
    env = NavEnv("complex", shield=_FakeRules(), action_frame="heading")
    obs, info = env.reset(seed=0)
    forced = 0
    for _ in range(200):
        expect = [1, 0, 0, 1, 1] if obs[1] == 0 else [1] * 5
        assert list(info["action_mask"]) == expect
        if info["forced"]:  # the collision reflex: one choice, the back move whatever is passed
            forced += 1
            assert list(env.action_masks()) == [True, False, False, False, False]
        else:
            assert list(env.action_masks()) == [bool(v) for v in expect]
        a = int(env.np_random.integers(0, 5))
        obs, _r, term, trunc, info2 = env.step(a)
        # a forbidden action is replaced by an allowed one; a forced move is the back move
        taken = info2["action_taken"]
        assert taken == ACTION_BACK if info["forced"] else expect[taken] == 1
        assert taken == a or info["forced"] or not expect[a]
        info = info2
        if term or trunc:
            obs, info = env.reset()
    assert forced > 0


def test_all_forbidden_makes_the_back_move():
    env = NavEnv("simple", shield=np.ones((256, 5), dtype=bool))
    _, info = env.reset(seed=0)
    assert list(info["action_mask"]) == [0] * 5
    assert info["forced"] and list(env.action_masks()) == [True] + [False] * 4
    x0, y0, th0 = info["pose"]
    _obs, r, _term, _trunc, info = env.step(2)  # ignored: the back move happens instead
    assert info["back_move"] and info["action_taken"] == ACTION_BACK and info["intervention"]
    assert np.allclose(info["pose"], [x0 - 0.25 * np.cos(th0), y0 - 0.25 * np.sin(th0), th0])
    # and the fast path's action 5 is the same move
    w = load_world("simple")
    _, _fobs, frew, *_, fstates, _ = run_actions(
        w.pack(), SimConfig().params(), np.array([ACTION_BACK]), 500, np.random.default_rng(0)
    )
    assert np.array_equal(fstates[0, :3], info["pose"]) and frew[0] == r


def test_bad_shield_and_bad_arguments():
    with pytest.raises(ConfigError, match="shield"):
        NavEnv("simple", shield=np.ones((256, 4), dtype=bool))
    with pytest.raises(ConfigError, match="shield"):
        NavEnv("simple", shield=lambda obs: {7})
    for garbage in (lambda obs: 3, lambda obs: "ab", lambda obs: [1.5], lambda obs: [None],
                    lambda obs: 1 / 0, lambda: set()):
        with pytest.raises(RoughnavError, match="shield"):
            NavEnv("simple", shield=garbage)
    with pytest.raises(ConfigError, match="shield"):
        NavEnv("simple", shield=3.0)
    with pytest.raises(ConfigError, match="on_all_forbidden"):
        NavEnv("simple", on_all_forbidden="panic")
    with pytest.raises(ConfigError, match="retreat_window"):
        NavEnv("simple", retreat_window=-1)
    with pytest.raises(ConfigError, match="action_frame"):
        NavEnv("simple", action_frame="north")
    with pytest.raises(ConfigError, match="unknown key"):
        NavEnv("simple", step_lenght=0.3)
    with pytest.raises(InputError, match="no such world"):
        NavEnv("no-such-world")
    env = NavEnv("simple")
    env.reset(seed=0)
    for bad in (5, -1, 1.5, "a", None, [0]):
        with pytest.raises(InputError, match="action must be"):
            env.step(bad)
    env = NavEnv("simple", back_move="choice")
    env.reset(seed=0)
    assert env.action_space == gym.spaces.Discrete(6)
    assert env.step(ACTION_BACK)[4]["action_taken"] == ACTION_BACK
    with pytest.raises(InputError, match=r"action must be an integer 0\.\.5"):
        env.step(6)


def test_flat_observation_wrapper():
    env = FlatObservation(gym.make("roughnav:Nav-complex-v0"))
    assert env.observation_space == gym.spaces.Discrete(256)
    obs, _ = env.reset(seed=0)
    raw = env.unwrapped.sim.obs
    assert obs == flat_index(raw) and env.observation_space.contains(obs)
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
    for bad in (-1, 1.5, True):
        with pytest.raises(RoughnavError, match="seed"):
            gym.make("roughnav:Nav-random-v0", seed=bad)



# ---------------------------------------------------------------------------------------------
# the Gymnasium contract
# ---------------------------------------------------------------------------------------------
def test_step_before_reset_is_an_error():
    with pytest.raises(RoughnavError, match="reset"):
        NavEnv("simple").step(0)
    with pytest.raises(gym.error.ResetNeeded):
        NavEnv("simple").step(0)
    with pytest.raises(gym.error.ResetNeeded):  # through gym.make's wrappers too
        gym.make("roughnav:Nav-simple-v0").step(0)


def test_reset_start_option():
    env = NavEnv("simple")
    _, info = env.reset(seed=0, options={"start": (2.0, 3.0, 90.0)})
    assert np.allclose(info["pose"], [2.0, 3.0, np.pi / 2])
    _, info = env.reset()  # without the option: the world's start again
    assert np.allclose(info["pose"][:2], env.world.start[:2])
    assert env.reset(options={})[1]["pose"].tolist() == info["pose"].tolist()
    with pytest.raises(ConfigError, match="unknown option 'goal'"):
        env.reset(options={"start": (2.0, 3.0, 0.0), "goal": (1, 1)})
    for bad in ((2.0, 3.0), (2.0, "x", 0.0), (2.0, 3.0, float("nan")), 5, (0.05, 5.0, 0.0),
                (3.0, 4.4, 0.0)):  # too few, not numbers, NaN, not a tuple, outside, inside
        with pytest.raises(ConfigError, match="start"):
            env.reset(options={"start": bad})


class _Rules:
    def forbidden(self, codes):
        return frozenset({1, 2}) if codes["Disleft"] == 1 else frozenset()


@pytest.mark.parametrize("shield", [Shield.from_source("paper"), _Rules(),
                                    lambda obs: {0} if obs[0] == 0 else (), "paper", "oracle"])
def test_spec_to_json_and_back_with_a_shield(shield):
    env = gym.make("roughnav:Nav-complex-v0", shield=shield, noise_std=0.01,
                   world=load_world("complex"), max_episode_steps=300)
    text = env.spec.to_json()
    json.loads(text)
    again = gym.make(gym.envs.registration.EnvSpec.from_json(text))
    assert np.array_equal(again.unwrapped.forbidden, env.unwrapped.forbidden)
    assert again.unwrapped.shield_mode == env.unwrapped.shield_mode
    assert again.spec.max_episode_steps == 300
    assert again.unwrapped.world == env.unwrapped.world
    a, b = env.reset(seed=4), again.reset(seed=4)
    assert a[0].tolist() == b[0].tolist() and a[1]["sonar"].tolist() == b[1]["sonar"].tolist()


def _noisy_readings(env, n=5):
    out = []
    for _ in range(n):
        out.append(env.step(1)[4]["sonar"].tolist())
    return out


@pytest.mark.parametrize("copier", [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))])
def test_a_copy_is_an_independent_working_env(copier):
    """Noise stays random in a copy (it used to read frozen buffers), the copy continues exactly
    as the original would, and it renders."""
    env = NavEnv("complex", noise_std=0.05, dropout=0.1, render_mode="rgb_array")
    env.reset(seed=2)
    env.step(0)
    env.render()  # the original has a figure
    twin = copier(env)
    expected = _noisy_readings(env)
    got = _noisy_readings(twin)
    assert got == expected
    assert len({tuple(r) for r in got}) == len(got)  # each sensing draws new noise
    frame = twin.render()
    assert frame.dtype == np.uint8 and frame.std() > 0
    assert twin.step(0)[4]["pose"].tolist() == env.step(0)[4]["pose"].tolist()
    env.close()
    twin.close()


def test_reaching_action_masks_under_gymnasium_1():
    """As docs/sim.md says: through gym.make's wrappers the method is reached with
    get_wrapper_attr or env.unwrapped; attribute lookup on the outermost wrapper fails (which is
    what sb3-contrib's ActionMasker(env, "action_masks") does)."""
    env = gym.make("roughnav:Nav-complex-v0", shield="paper")
    env.reset(seed=0)
    mask = env.get_wrapper_attr("action_masks")()
    assert mask.dtype == np.bool_ and mask.shape == (5,)
    assert mask.tolist() == env.unwrapped.action_masks().tolist()
    with pytest.raises(AttributeError):
        env.action_masks  # noqa: B018

    def masker(e):  # the callable form that works: ActionMasker(env, masker)
        return e.unwrapped.action_masks()

    assert masker(env).tolist() == mask.tolist()


# ---------------------------------------------------------------------------------------------
# safe-RL conventions
# ---------------------------------------------------------------------------------------------
class _ToSafetyGymnasium(gym.Wrapper):
    """What Safety-Gymnasium's Gymnasium2SafetyGymnasium does: the cost from info["cost"] as a
    sixth return value (safety-gymnasium itself pins gymnasium 0.28, so it is not installed)."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, info["cost"], terminated, truncated, info


def test_task_reward_leaves_the_safety_signal_to_the_cost():
    actions = np.random.default_rng(5).integers(0, 5, size=400)
    paper = gym.make("roughnav:Nav-complex-v0", on_collision="continue")
    task = _ToSafetyGymnasium(gym.make("roughnav:Nav-complex-v0", on_collision="continue",
                                       reward_mode="task"))
    paper.reset(seed=1)
    task.reset(seed=1)
    costs = danger = 0
    for a in actions:
        _, r_paper, _, _, info_p = paper.step(int(a))
        _, r_task, cost, term, trunc, info_t = task.step(int(a))
        assert info_p["pose"].tolist() == info_t["pose"].tolist()  # the same robot
        assert cost == info_t["cost"] == (1.0 if info_t["collision"] else 0.0)
        if r_paper == -2.0:  # eq. (6)'s safety case: in the reward, not in the task reward
            danger += 1
            assert r_task in (-0.2, 0.2)
        else:
            assert r_task == r_paper
        costs += cost
        if term or trunc:
            paper.reset()
            task.reset()
    assert costs > 0 and danger > costs  # closeness and collisions both left the reward
