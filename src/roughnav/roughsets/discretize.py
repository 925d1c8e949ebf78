"""Compatibility: the module path the docs named for discretisation;
the module is now :mod:`roughnav.roughsets.preprocess.discretize`."""

from roughnav.roughsets.preprocess.discretize import *  # noqa: F403  (exactly its __all__)
from roughnav.roughsets.preprocess.discretize import __all__  # noqa: F401
