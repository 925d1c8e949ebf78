"""Register the Gymnasium ids, without making ``import roughnav`` import gymnasium.

``import roughnav`` calls :func:`register_when_gymnasium_loads`: if gymnasium is already
imported the ids are registered at once; otherwise a finder on ``sys.meta_path`` waits for
gymnasium's own import and registers them right after it, whichever comes first, ``import
roughnav`` or ``import gymnasium``. So ``gym.make("roughnav:Nav-complex-v0")`` (gymnasium imports
roughnav), ``import roughnav; import gymnasium; gym.make("Nav-complex-v0")`` and the reverse
order all find the ids, while the rough-set commands never pay for loading gymnasium (about
0.1–0.3 s). Registering loads only gymnasium and the small ``roughnav.sim.config`` (the env
module itself, with numba, is imported by ``gymnasium.make``).

Every id is registered with ``max_episode_steps`` = ``SimConfig.max_steps``'s default, so that
``gym.make(id)`` truncates where a learning cycle of ``roughnav reproduce`` ends and
``gym.make(id, max_episode_steps=N)`` sets another length (the env does not truncate by itself).
Each id's ``vector_entry_point`` is the native batched env of ``roughnav.sim.vector``, so
``gym.make_vec(id, num_envs=N)`` steps all N robots in one compiled call
(``vectorization_mode="sync"`` or ``"async"`` gives Gymnasium's own vectorisers).
"""

from __future__ import annotations

import contextlib
import importlib.util
import sys
from typing import Any

ENV_IDS: tuple[str, ...] = ("Nav-simple-v0", "Nav-complex-v0", "Nav-random-v0")
# id: (single env class, vector env class, kwargs)
_ENTRY = {"Nav-simple-v0": ("NavEnv", "NavVectorEnv", {"world": "simple"}),
          "Nav-complex-v0": ("NavEnv", "NavVectorEnv", {"world": "complex"}),
          "Nav-random-v0": ("RandomNavEnv", "RandomNavVectorEnv", {})}


def register_envs() -> None:
    """Register the ids with gymnasium (imports it); registering twice does nothing."""
    import gymnasium as gym

    from roughnav.sim.config import DEFAULT_MAX_STEPS

    for env_id in ENV_IDS:
        if env_id not in gym.registry:
            single, vector, kwargs = _ENTRY[env_id]
            gym.register(id=env_id, entry_point=f"roughnav.sim.env:{single}",
                         vector_entry_point=f"roughnav.sim.vector:{vector}", kwargs=kwargs,
                         max_episode_steps=DEFAULT_MAX_STEPS)


class _AfterGymnasium:
    """A ``sys.meta_path`` finder that finds nothing itself: when ``gymnasium`` is looked for, it
    lets the other finders find the module and wraps the loader's ``exec_module``, so that
    :func:`register_envs` runs once gymnasium is complete (and the finder leaves ``sys.meta_path``
    then: a mere ``importlib.util.find_spec("gymnasium")`` does not use it up)."""

    def __init__(self) -> None:
        self.busy = False

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> Any:
        if name != "gymnasium" or self.busy:
            return None
        self.busy = True  # the search below asks this finder too
        try:
            spec = importlib.util.find_spec(name)
        finally:
            self.busy = False
        loader = None if spec is None else spec.loader
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        run = loader.exec_module

        def exec_module(module: Any) -> None:
            run(module)
            with contextlib.suppress(ValueError):
                sys.meta_path.remove(self)
            register_envs()

        # (the loader's method wrapped on purpose: see the class docstring)
        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def register_when_gymnasium_loads() -> None:
    """Register now if gymnasium is imported, else as soon as it is."""
    if "gymnasium" in sys.modules:
        register_envs()
    elif not any(isinstance(f, _AfterGymnasium) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterGymnasium())
