"""Compatibility: the module path the docs named for basic concepts;
the module is now :mod:`roughnav.roughsets.basic.concepts`."""

from roughnav.roughsets.basic.concepts import *  # noqa: F403  (exactly its __all__)
from roughnav.roughsets.basic.concepts import __all__  # noqa: F401
