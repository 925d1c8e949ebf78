"""The navigation simulator: worlds, the compiled sonar/collision kernels, the paper's state and
reward, a Gymnasium environment and pictures.

Importing this package is light (no numba, gymnasium or matplotlib); the submodules load them:
``roughnav.sim.world``, ``.config``, ``.state`` (pure Python), ``.kernels`` and ``.fast`` (numba),
``.env`` (gymnasium), ``.render`` (matplotlib).
"""
