"""Register the Gymnasium ids. Imported by ``import roughnav``; it loads gymnasium and the small
``roughnav.sim.config`` only (the env module itself, with numba, is imported by
``gymnasium.make``).

Every id is registered with ``max_episode_steps`` = ``SimConfig.max_steps``'s default, so that
``gym.make(id)`` truncates where a learning cycle of ``roughnav reproduce`` ends and
``gym.make(id, max_episode_steps=N)`` sets another length (the env does not truncate by itself).
Each id's ``vector_entry_point`` is the native batched env of ``roughnav.sim.vector``, so
``gym.make_vec(id, num_envs=N)`` steps all N robots in one compiled call
(``vectorization_mode="sync"`` or ``"async"`` gives Gymnasium's own vectorisers).
"""

from __future__ import annotations

import gymnasium as gym

from roughnav.sim.config import DEFAULT_MAX_STEPS

ENV_IDS: tuple[str, ...] = ("Nav-simple-v0", "Nav-complex-v0", "Nav-random-v0")
# id: (single env class, vector env class, kwargs)
_ENTRY = {"Nav-simple-v0": ("NavEnv", "NavVectorEnv", {"world": "simple"}),
          "Nav-complex-v0": ("NavEnv", "NavVectorEnv", {"world": "complex"}),
          "Nav-random-v0": ("RandomNavEnv", "RandomNavVectorEnv", {})}


def register_envs() -> None:
    for env_id in ENV_IDS:
        if env_id not in gym.registry:
            single, vector, kwargs = _ENTRY[env_id]
            gym.register(id=env_id, entry_point=f"roughnav.sim.env:{single}",
                         vector_entry_point=f"roughnav.sim.vector:{vector}", kwargs=kwargs,
                         max_episode_steps=DEFAULT_MAX_STEPS)


register_envs()
