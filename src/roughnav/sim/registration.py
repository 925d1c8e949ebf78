"""Register the Gymnasium ids. Imported by ``import roughnav``; it loads gymnasium only (the env
module itself, with numba, is imported by ``gymnasium.make``)."""

from __future__ import annotations

import gymnasium as gym

ENV_IDS: tuple[str, ...] = ("Nav-simple-v0", "Nav-complex-v0", "Nav-random-v0")


def register_envs() -> None:
    registered = gym.registry
    if "Nav-simple-v0" not in registered:
        gym.register(
            id="Nav-simple-v0", entry_point="roughnav.sim.env:NavEnv", kwargs={"world": "simple"}
        )
    if "Nav-complex-v0" not in registered:
        gym.register(
            id="Nav-complex-v0", entry_point="roughnav.sim.env:NavEnv", kwargs={"world": "complex"}
        )
    if "Nav-random-v0" not in registered:
        gym.register(id="Nav-random-v0", entry_point="roughnav.sim.env:RandomNavEnv")


register_envs()
