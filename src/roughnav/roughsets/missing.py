"""Compatibility: the module path the docs named for missing values;
the module is now :mod:`roughnav.roughsets.preprocess.missing`."""

from roughnav.roughsets.preprocess.missing import *  # noqa: F403  (exactly its __all__)
from roughnav.roughsets.preprocess.missing import __all__  # noqa: F401
