"""Register the Gymnasium ids. Imported by ``import roughnav``; it loads gymnasium and the small
``roughnav.sim.config`` only (the env module itself, with numba, is imported by
``gymnasium.make``).

Every id is registered with ``max_episode_steps`` = ``SimConfig.max_steps``'s default, so that
``gym.make(id)`` truncates where a learning cycle of ``roughnav reproduce`` ends and
``gym.make(id, max_episode_steps=N)`` sets another length (the env does not truncate by itself).
"""

from __future__ import annotations

import gymnasium as gym

from roughnav.sim.config import DEFAULT_MAX_STEPS

ENV_IDS: tuple[str, ...] = ("Nav-simple-v0", "Nav-complex-v0", "Nav-random-v0")
_ENTRY = {"Nav-simple-v0": ("roughnav.sim.env:NavEnv", {"world": "simple"}),
          "Nav-complex-v0": ("roughnav.sim.env:NavEnv", {"world": "complex"}),
          "Nav-random-v0": ("roughnav.sim.env:RandomNavEnv", {})}


def register_envs() -> None:
    for env_id in ENV_IDS:
        if env_id not in gym.registry:
            entry, kwargs = _ENTRY[env_id]
            gym.register(id=env_id, entry_point=entry, kwargs=kwargs,
                         max_episode_steps=DEFAULT_MAX_STEPS)


register_envs()
