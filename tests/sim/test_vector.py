"""The native vector env (roughnav.sim.vector): the same robot as gym.make's env under
SyncVectorEnv, Gymnasium's vector-env conventions (spaces, autoreset modes, seeding, info
masks, returned data, its vector wrappers), masks, errors, specs and copies."""

from __future__ import annotations

import copy
import json
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import AutoresetMode

import roughnav  # noqa: F401  (registers the ids)
from roughnav.errors import ConfigError, InputError, RoughnavError
from roughnav.sim.config import ACTION_BACK
from roughnav.sim.env import ResetNeeded
from roughnav.sim.shield import Shield
from roughnav.sim.vector import LEAN_STATE_KEYS, LEAN_STEP_KEYS, NavVectorEnv, RandomNavVectorEnv

NOISY = {"noise_std": 0.05, "dropout": 0.1}
N = 3


def _pair(env_id, kwargs, mode=AutoresetMode.NEXT_STEP, n=N, **native):
    """The native vector env and SyncVectorEnv of gym.make envs, made alike."""
    ours = gym.make_vec(env_id, num_envs=n, autoreset_mode=mode, full_info=True, **native,
                        **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": mode}, **kwargs)
    return ours, sync


def _lean(info):
    keep = {*LEAN_STATE_KEYS, *LEAN_STEP_KEYS}
    out = {}
    for key, value in info.items():
        name = key[1:] if key.startswith("_") else key
        if name in keep:
            out[key] = value
        elif name == "final_info":
            out[key] = value if key.startswith("_") else _lean(value)
        elif name == "final_obs":
            out[key] = value
    return out


def _same(a, b, what):
    assert data_equivalence(a, b, exact=True), (what, a, b)


def _run_both(ours, sync, steps, seed, lean=None):
    """Step both with the same random actions; everything returned must be equal. Returns the
    terminations and truncations seen."""
    _same(ours.reset(seed=seed), sync.reset(seed=seed), "reset")
    if lean is not None:
        lean.reset(seed=seed)
    rng = np.random.default_rng(seed)
    n = ours.single_action_space.n
    p = np.array([4.0] + [1.0] * (n - 1)) / (n + 3)  # mostly "head for the goal": goals happen
    ends = np.zeros(2, dtype=np.int64)
    for t in range(steps):
        actions = rng.choice(n, size=ours.num_envs, p=p)
        got, want = ours.step(actions), sync.step(actions)
        for name, a, b in zip(("obs", "reward", "terminated", "truncated", "info"), got, want,
                              strict=True):
            _same(a, b, (t, name))
        _same(ours.action_masks(), np.stack(sync.call("action_masks")), (t, "masks"))
        if lean is not None:
            lean_got = lean.step(actions)
            _same(lean_got[:4], got[:4], (t, "lean"))
            _same(lean_got[4], _lean(want[4]), (t, "lean info"))
        ends += (got[2].sum(), got[3].sum())
    return ends


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("roughnav:Nav-simple-v0", {}),
        ("roughnav:Nav-simple-v0", NOISY),
        ("roughnav:Nav-complex-v0", {"shield": "paper", **NOISY}),
        ("roughnav:Nav-complex-v0", {"shield": "oracle", "on_all_forbidden": "retreat_yield"}),
        ("roughnav:Nav-random-v0", {"seed": 3, "back_move": "choice", "dropout": 0.2,
                                    "reward_mode": "task"}),
    ],
)
def test_sub_env_i_is_gym_make_with_seed_plus_i_next_step(env_id, kwargs):
    """Observations, rewards, flags and the full info (with the _key masks) equal
    SyncVectorEnv's of gym.make envs, across NEXT_STEP autoresets (goal and time limit); the
    lean info is the same restricted to its keys."""
    kwargs = {**kwargs, "max_episode_steps": 50}
    ours, sync = _pair(env_id, kwargs)
    lean = gym.make_vec(env_id, num_envs=N, **kwargs)
    ends = _run_both(ours, sync, 150, seed=11, lean=lean)
    assert ends[1] > 0  # truncations happened; terminations in the simple world:
    assert ends[0] > 0 or "simple" not in env_id


@pytest.mark.parametrize("kwargs", [{}, {"shield": Shield.from_source("paper"), **NOISY}])
def test_same_step_autoreset_equals_sync(kwargs):
    ours, sync = _pair("roughnav:Nav-simple-v0", {**kwargs, "max_episode_steps": 50},
                       mode=AutoresetMode.SAME_STEP)
    lean = gym.make_vec("roughnav:Nav-simple-v0", num_envs=N, autoreset_mode="SameStep",
                        max_episode_steps=50, **kwargs)
    assert ours.metadata["autoreset_mode"] == lean.metadata["autoreset_mode"] \
        == AutoresetMode.SAME_STEP
    ends = _run_both(ours, sync, 120, seed=5, lean=lean)
    assert ends.all()
    # final_obs belongs to the single observation space
    ours.reset(seed=0)
    info = {}
    while "final_obs" not in info:
        _, _, term, _, info = ours.step(np.zeros(N, dtype=np.int64))  # straight for the goal
    assert term.all() and info["_final_obs"].all() and (info["final_info"]["is_success"]).all()
    assert all(o in ours.single_observation_space and o[3] == 3 for o in info["final_obs"])
    # the returned observation and state are the reset's: the robots are back at the start
    assert np.allclose(info["pose"][:, :2], ours.world.start[:2]) and "cost" not in info


def test_disabled_autoreset_and_partial_reset():
    """As Gymnasium's test_autoreset_disabled / test_partial_reset: no autoreset, an ended env
    must be reset with reset_mask, which resets only those envs."""
    kwargs = {"max_episode_steps": 5, **NOISY}
    ours, sync = _pair("roughnav:Nav-complex-v0", kwargs, mode=AutoresetMode.DISABLED)
    _same(ours.reset(seed=[4, 5, 6]), sync.reset(seed=[4, 5, 6]), "reset")
    actions = np.array([1, 2, 3])
    for _ in range(5):
        got, want = ours.step(actions), sync.step(actions)
        _same(got, want, "step")
    assert got[3].all()
    with pytest.raises(ResetNeeded, match="reset_mask"):
        ours.step(actions)
    with pytest.raises(InputError, match="env 2: action"):  # a bad action is reported first
        ours.step(np.array([1, 2, 7]))
    mask = np.array([True, False, True])
    _same(ours.reset(options={"reset_mask": mask}), sync.reset(options={"reset_mask": mask}),
          "partial reset")
    with pytest.raises(ResetNeeded, match=r"envs \[1\]"):
        ours.step(actions)
    mask = np.array([False, True, False])
    _same(ours.reset(seed=[0, 9, 0], options={"reset_mask": mask}),
          sync.reset(seed=[0, 9, 0], options={"reset_mask": mask}), "partial reset")
    _same(ours.step(actions), sync.step(actions), "step after")


def test_next_step_autoreset_semantics():
    """Gymnasium's NEXT_STEP: the step after an episode ended returns the reset observation,
    reward 0 and no flags, and ignores the action; the other envs step on."""
    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, max_episode_steps=3)
    first, _ = envs.reset(seed=0)
    for _ in range(3):
        obs, rewards, term, trunc, info = envs.step(np.array([0, 1]))
    assert trunc.all() and not term.any()
    obs, rewards, term, trunc, info = envs.step(np.array([0, 1]))
    assert (obs == first).all() and (rewards == 0).all() and not (term | trunc).any()
    assert set(info) == {"action_mask", "_action_mask"}  # reset infos only
    _, _, _, _, info = envs.step(np.array([2, 2]))
    assert info["_cost"].all() and (info["action_taken"] == 2).all()


def test_spaces_dtypes_and_returned_data_are_fresh():
    with warnings.catch_warnings():  # make_vec warns on missing or mistyped autoreset metadata
        warnings.simplefilter("error")
        envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=4)
        envs.reset(seed=0)
        envs.step(envs.action_space.sample())
    single = gym.make("roughnav:Nav-complex-v0")
    assert isinstance(envs, NavVectorEnv) and envs.num_envs == 4
    assert envs.single_observation_space == single.observation_space
    assert envs.single_action_space == single.action_space
    sync = gym.make_vec("roughnav:Nav-complex-v0", num_envs=4, vectorization_mode="sync")
    assert envs.observation_space == sync.observation_space
    assert envs.action_space == sync.action_space
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert isinstance(gym.make_vec("roughnav:Nav-random-v0", num_envs=2), RandomNavVectorEnv)
    obs, info = envs.reset(seed=0)
    assert obs in envs.observation_space and set(info) == {"action_mask", "_action_mask"}
    envs.action_space.seed(1)
    actions = envs.action_space.sample()
    obs2, rewards, term, trunc, info = envs.step(actions)
    assert obs2 in envs.observation_space
    assert rewards.dtype == np.float64 and rewards.shape == (4,)
    assert term.dtype == trunc.dtype == np.bool_ and term.shape == trunc.shape == (4,)
    assert set(info) == {k for key in (*LEAN_STATE_KEYS, *LEAN_STEP_KEYS) for k in (key, "_" + key)}
    assert info["action_mask"].dtype == np.int8 and info["action_mask"].shape == (4, 5)
    assert info["cost"].dtype == np.float64 and info["action_taken"].dtype == np.int64
    # nothing returned is reused by the next step (as gymnasium's check_returned_data_not_reused)
    kept = [x.copy() for x in (obs2, rewards, info["action_taken"], info["cost"])]
    envs.step(np.full(4, 3))
    for before, x in zip(kept, (obs2, rewards, info["action_taken"], info["cost"]), strict=True):
        assert np.array_equal(before, x)


def _arrays(x):
    """Every array in what reset or step returned (info values and masks, final_obs items)."""
    if isinstance(x, dict):
        return [a for v in x.values() for a in _arrays(v)]
    if isinstance(x, tuple | list):
        return [a for v in x for a in _arrays(v)]
    if isinstance(x, np.ndarray):
        return [a for v in x for a in _arrays(v)] if x.dtype == object else [x]
    return []


@pytest.mark.parametrize("mode", list(AutoresetMode))
@pytest.mark.parametrize("full_info", [False, True])
def test_returned_arrays_are_owned_by_the_caller(mode, full_info):
    """As gymnasium's SyncVectorEnv(copy=True): no two arrays a step or reset returns share
    memory, none shares it with the env's later returns, and what a caller kept stays as it was
    across the steps (and autoresets) after it."""
    envs = gym.make_vec("roughnav:Nav-simple-v0", num_envs=3, max_episode_steps=4,
                        autoreset_mode=mode, full_info=full_info, **NOISY)
    kept = [envs.reset(seed=0)]
    rng = np.random.default_rng(0)
    for _ in range(12):
        out = envs.step(rng.integers(0, 5, 3))
        if mode is AutoresetMode.DISABLED and (out[2] | out[3]).any():
            kept.append(envs.reset(options={"reset_mask": out[2] | out[3]}))
        kept.append(out)
    saved = [[a.copy() for a in _arrays(x)] for x in kept]
    arrays = [a for x in kept for a in _arrays(x)]
    for i, a in enumerate(arrays):
        assert a.flags.owndata, i  # a view of nothing
        for b in arrays[i + 1:]:
            assert not np.shares_memory(a, b)
    for x, copies in zip(kept, saved, strict=True):
        assert all(np.array_equal(a, c) for a, c in zip(_arrays(x), copies, strict=True))


def test_copy_false_returns_the_envs_own_observations_read_only():
    """copy=False, as gymnasium's SyncVectorEnv(copy=False): the observations are the env's own
    buffer (the next step overwrites it), here read-only; everything else is as with copy."""
    ours = gym.make_vec("roughnav:Nav-complex-v0", num_envs=3, copy=False, **NOISY)
    twin = gym.make_vec("roughnav:Nav-complex-v0", num_envs=3, **NOISY)
    obs, _ = ours.reset(seed=4)
    _same(obs, twin.reset(seed=4)[0], "reset")
    for a in ([0, 1, 2], [3, 4, 0], [1, 1, 1]):
        got, want = ours.step(np.array(a)), twin.step(np.array(a))
        assert got[0] is obs and not obs.flags.writeable
        _same(got, want, a)
    with pytest.raises(ValueError, match="read-only"):
        obs[0, 0] = 1


def test_seeding_as_sync_vector_env():
    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=3, **NOISY)
    envs.reset(seed=42)
    assert envs.np_random_seed == (42, 43, 44)
    envs.reset(seed=None)  # keeps the generators
    assert envs.np_random_seed == (42, 43, 44)
    envs.reset(seed=[7, None, 9])
    assert envs.np_random_seed == (7, 43, 9)
    assert len(envs.np_random) == 3
    fresh = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, **NOISY)
    assert len(set(fresh.np_random_seed)) == 2  # unseeded: random seeds, made on first use

    def trajectory(seed):
        e = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, **NOISY)
        out = [e.reset(seed=seed)[0]]
        out += [e.step(np.array([a, 4 - a]))[0] for a in (0, 1, 2, 3, 4) * 4]
        return np.array(out)

    assert np.array_equal(trajectory(3), trajectory(3))
    assert not np.array_equal(trajectory(3), trajectory(4))
    with pytest.raises(ConfigError, match="seed"):
        envs.reset(seed=[1, 2])
    with pytest.raises(ConfigError, match="seed"):
        envs.reset(seed="1")
    with pytest.raises(gym.error.Error):  # gymnasium's own seed check, before anything changes
        envs.reset(seed=[1, 2, -3])
    assert envs.np_random_seed == (7, 43, 9)


def test_action_masks_batched():
    envs = gym.make_vec("roughnav:Nav-simple-v0", num_envs=2, shield=np.ones((256, 5), bool))
    assert envs.action_masks().shape == (2, 5) and envs.action_masks().all()  # before reset
    _, info = envs.reset(seed=0)
    assert (info["action_mask"] == 0).all()  # everything forbidden: the back move is forced
    assert envs.action_masks().tolist() == [[True, False, False, False, False]] * 2
    _, _, _, _, info = envs.step(np.array([2, 4]))
    assert (info["action_taken"] == ACTION_BACK).all()
    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, back_move="choice")
    envs.reset(seed=0)
    assert envs.action_masks().shape == (2, 6)


def test_gymnasium_vector_wrappers_read_the_autoreset_mode():
    envs = gym.wrappers.vector.RecordEpisodeStatistics(
        gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, max_episode_steps=6))
    envs.reset(seed=0)
    lengths = []
    for _ in range(14):
        *_, info = envs.step(np.array([1, 3]))
        if "episode" in info:
            lengths += info["episode"]["l"][info["_episode"]].tolist()
    assert lengths == [6, 6, 6, 6]  # no episode counts the autoreset step
    listed = gym.wrappers.vector.DictInfoToList(gym.make_vec("roughnav:Nav-complex-v0", num_envs=2))
    listed.reset(seed=0)
    *_, infos = listed.step(np.array([0, 1]))
    assert [sorted(i) for i in infos] == [sorted({*LEAN_STATE_KEYS, *LEAN_STEP_KEYS})] * 2


def test_errors():
    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, **NOISY)
    with pytest.raises(ResetNeeded):
        envs.step(np.zeros(2, dtype=np.int64))
    envs.reset(seed=0, options={"reset_mask": np.array([True, False])})
    with pytest.raises(ResetNeeded):  # env 1 was never reset
        envs.step(np.zeros(2, dtype=np.int64))
    envs.reset(seed=0)
    twin = copy.deepcopy(envs)
    for bad, match in (([0, 5], r"env 1: action must be an integer 0\.\.4 \(got 5\)"),
                       ([-1, 0], "env 0"), ([0.5, 1], "integers"), ([0, 1, 2], "shape"),
                       ("ab", "integers")):
        with pytest.raises(InputError, match=match):
            envs.step(bad)
    # a refused step draws nothing: the env goes on exactly as its copy
    _same(envs.step([1.0, 2.0]), twin.step(np.array([1, 2])), "after refused steps")
    for options, match in (({"goal": 1}, "unknown option 'goal'"),
                           ({"reset_mask": [True, False]}, "reset_mask"),
                           ({"reset_mask": np.zeros(2, bool)}, "at least one"),
                           ({"start": (0.05, 5.0, 0.0)}, "start")):
        with pytest.raises(ConfigError, match=match):
            envs.reset(options=options)
    for bad in ({"num_envs": 0}, {"max_episode_steps": 0}, {"autoreset_mode": "sometimes"},
                {"full_info": "yes"}, {"copy": 1}, {"render_mode": "rgb_array"}, {"shield": 3.0},
                {"d_s": -1}):
        with pytest.raises(RoughnavError):
            gym.make_vec("roughnav:Nav-complex-v0", **{"num_envs": 2, **bad})


def test_start_option_and_no_time_limit():
    envs = NavVectorEnv(2, world="simple", max_episode_steps=None, full_info=True)
    _, info = envs.reset(seed=0, options={"start": (2.0, 3.0, 90.0)})
    assert np.allclose(info["pose"], [[2.0, 3.0, np.pi / 2]] * 2)
    trunc = False
    for _ in range(600):
        _, _, _, trunc, _ = envs.step(np.array([1, 3]))
        assert not trunc.any()
    assert envs.max_episode_steps is None
    envs.max_episode_steps = 2  # read by the next step
    envs.reset(seed=0)
    assert [envs.step(np.array([1, 3]))[3].all() for _ in range(2)] == [False, True]
    with pytest.raises(ConfigError, match="max_episode_steps"):
        envs.max_episode_steps = 0


@pytest.mark.parametrize("copier", [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))])
def test_a_copy_continues_as_the_original(copier):
    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, **NOISY)
    envs.reset(seed=1)
    envs.step(np.array([0, 1]))
    twin = copier(envs)
    for a in ([1, 2], [3, 4], [0, 0]):
        _same(twin.step(np.array(a)), envs.step(np.array(a)), a)


def test_spec_to_json_and_make_vec_again():
    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=2, shield=Shield.from_source("paper"),
                        autoreset_mode=AutoresetMode.SAME_STEP, max_episode_steps=50, **NOISY)
    text = envs.spec.to_json()
    json.loads(text)
    again = gym.make_vec(gym.envs.registration.EnvSpec.from_json(text))
    assert isinstance(again, NavVectorEnv) and again.num_envs == 2
    assert again.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert again.max_episode_steps == 50
    assert np.array_equal(again.forbidden, envs.forbidden)
    _same(again.reset(seed=2), envs.reset(seed=2), "remade")


# ---------------------------------------------------------------------------------------------
# Stable-Baselines3 (not a dependency: these skip when it is not installed)
# ---------------------------------------------------------------------------------------------
def test_sb3_adapter_equals_dummy_vec_env_of_gym_make():
    """SB3VecEnv over the native env gives what SB3's own DummyVecEnv of gym.make envs gives:
    observations, float32 rewards, dones, terminal_observation, TimeLimit.truncated and the
    lean info keys."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import DummyVecEnv

    from roughnav.sim.sb3 import SB3VecEnv

    kwargs = {"max_episode_steps": 40, **NOISY}
    ours = SB3VecEnv(gym.make_vec("roughnav:Nav-simple-v0", num_envs=N, autoreset_mode="SameStep",
                                  **kwargs))
    theirs = DummyVecEnv([lambda: gym.make("roughnav:Nav-simple-v0", **kwargs)] * N)
    ours.seed(7)
    theirs.seed(7)
    assert np.array_equal(ours.reset(), theirs.reset())
    rng = np.random.default_rng(0)
    dones = 0
    for t in range(110):
        actions = rng.choice(5, size=N, p=[0.6, 0.1, 0.1, 0.1, 0.1])
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ours.step(actions), theirs.step(actions)
        assert np.array_equal(o1, o2) and np.array_equal(d1, d2), t
        assert r1.dtype == r2.dtype == np.float32 and np.array_equal(r1, r2), t
        for mine, single in zip(i1, i2, strict=True):
            assert {k: single[k] for k in mine}.keys() == mine.keys()
            assert all(np.array_equal(v, single[k]) for k, v in mine.items()), t
        dones += d1.sum()
    assert dones > 0
    masks = ours.env_method("action_masks")
    assert len(masks) == N and masks[0].shape == (5,) and ours.has_attr("action_masks")
    with pytest.raises(ConfigError, match="SameStep"):
        SB3VecEnv(gym.make_vec("roughnav:Nav-simple-v0", num_envs=2))


def test_maskable_ppo_learns_through_the_adapter():
    pytest.importorskip("sb3_contrib")
    import torch
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.vec_env import VecMonitor

    from roughnav.sim.sb3 import SB3VecEnv

    torch.set_num_threads(1)
    venv = VecMonitor(SB3VecEnv(gym.make_vec("roughnav:Nav-complex-v0", num_envs=8,
                                             autoreset_mode="SameStep", shield="paper")))
    model = MaskablePPO("MlpPolicy", venv, n_steps=16, batch_size=64, n_epochs=1, seed=0)
    model.learn(256)
    assert model.num_timesteps >= 256
