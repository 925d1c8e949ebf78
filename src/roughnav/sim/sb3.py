"""Stable-Baselines3's ``VecEnv`` API over a Gymnasium vector env, e.g. the native batched env
of :mod:`roughnav.sim.vector`:

    envs = gym.make_vec("roughnav:Nav-complex-v0", num_envs=64, shield="paper",
                        autoreset_mode="SameStep")
    venv = SB3VecEnv(envs)                 # an SB3 VecEnv: PPO("MlpPolicy", venv), ...
    MaskablePPO("MlpPolicy", venv)         # sb3-contrib reads venv.env_method("action_masks")

SB3 resets an ended env within the step that ended it, so the Gymnasium env must use
``AutoresetMode.SAME_STEP``; its ``final_obs`` and ``final_info`` become SB3's
``infos[i]["terminal_observation"]`` and the ended env's info (with ``"TimeLimit.truncated"``),
as SB3's own ``DummyVecEnv`` gives them. ``env_method(name)`` calls the vector env's batched
method and hands out row ``i`` to env ``i`` (``action_masks`` is (N, n)).

stable-baselines3 is not a dependency of roughnav (install it with the ``deep`` extra); only
this module imports it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from roughnav.errors import ConfigError

try:
    from stable_baselines3.common.vec_env import VecEnv
except ImportError as err:  # pragma: no cover - the message is the point
    raise ImportError("roughnav.sim.sb3 needs stable-baselines3 (pip install "
                      "'roughnav[deep]' or stable-baselines3)") from err

_FINAL = ("final_obs", "final_info")


def unbatch(info: dict[str, Any], n: int) -> list[dict[str, Any]]:
    """A Gymnasium vector info (arrays and ``_key`` masks) as one dict per env (the keys each
    env has; ``final_obs``/``final_info`` left out)."""
    out: list[dict[str, Any]] = [{} for _ in range(n)]
    for key, values in info.items():
        if key.startswith("_") or key in _FINAL:
            continue
        mask = info.get("_" + key)
        rows = values.tolist() if values.ndim == 1 else list(values)
        for i in range(n) if mask is None or mask.all() else np.flatnonzero(mask):
            out[i][key] = rows[i]
    return out


class SB3VecEnv(VecEnv):
    """SB3 ``VecEnv`` of a Gymnasium vector env with same-step autoreset (module docstring)."""

    def __init__(self, envs: VectorEnv) -> None:
        mode = envs.metadata.get("autoreset_mode")
        if mode != AutoresetMode.SAME_STEP:
            raise ConfigError("SB3 resets within the step: make the vector env with "
                              f"autoreset_mode='SameStep' (it has {mode!r})",
                              where="autoreset_mode")
        self.envs = envs
        self._actions: np.ndarray | None = None
        super().__init__(envs.num_envs, envs.single_observation_space, envs.single_action_space)

    def reset(self) -> np.ndarray:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options = self._options[0] if self._options else {}
        if any(o != options for o in self._options):
            raise ConfigError("the vector env takes one options dict for all envs",
                              where="set_options")
        # (one seed per env, as gymnasium's vector envs take; its stub says int)
        obs, info = self.envs.reset(seed=seeds, options=options or None)  # type: ignore[arg-type]
        self.reset_infos = unbatch(info, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, terminated, truncated, info = self.envs.step(self._actions)
        dones = terminated | truncated
        infos = unbatch(info, self.num_envs)
        if dones.any():
            finals = unbatch(info["final_info"], self.num_envs)
            for i in np.flatnonzero(dones):
                infos[i] = {**finals[i], "terminal_observation": info["final_obs"][i],
                            "TimeLimit.truncated": bool(truncated[i] and not terminated[i])}
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.envs.close()

    def _indices(self, indices: Any) -> Sequence[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The vector env's attribute, the same for every env (``AttributeError`` if absent)."""
        value = getattr(self.envs, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.envs, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        """The vector env's batched method: row i of its (N, ...) result for env i (the whole
        result for every env if it is not batched)."""
        result = getattr(self.envs, method_name)(*method_args, **method_kwargs)
        batched = isinstance(result, np.ndarray) and result.shape[:1] == (self.num_envs,)
        return [result[i] if batched else result for i in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False for _ in self._indices(indices)]
