"""Compatibility: the module path the docs named for prediction by rule voting;
the module is now :mod:`roughnav.roughsets.rules.voting`."""

from roughnav.roughsets.rules.voting import *  # noqa: F403  (exactly its __all__)
from roughnav.roughsets.rules.voting import __all__  # noqa: F401
