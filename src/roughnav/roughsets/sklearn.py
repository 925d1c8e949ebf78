"""Compatibility: the module path the docs named for the scikit-learn estimators;
the module is now :mod:`roughnav.roughsets.classify.sklearn`."""

from roughnav.roughsets.classify.sklearn import *  # noqa: F403  (exactly its __all__)
from roughnav.roughsets.classify.sklearn import __all__  # noqa: F401
