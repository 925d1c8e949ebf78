"""The navigation simulator: worlds, the compiled sonar/collision kernels, the paper's state and
reward, the shielded controller, a Gymnasium environment and pictures.

Importing this package is light (no numba, gymnasium or matplotlib); the submodules load them:
``roughnav.sim.world``, ``.config``, ``.records``, ``.state``, ``.shield`` (numpy only),
``.kernels``, ``.controller`` and ``.fast`` (numba), ``.env`` (gymnasium), ``.render``
(matplotlib).
"""
