"""Basic concepts (R's BC.*): the decision table, indiscernibility classes, lower and upper
approximations, the positive region, dependency, the generalized decision."""

from roughnav.roughsets.basic import concepts
from roughnav.roughsets.basic.concepts import *  # noqa: F403  (exactly its __all__)
from roughnav.roughsets.basic.table import (
    DecisionTable,
    Loaded,
    load_table,
)

__all__ = ["DecisionTable", "Loaded", "load_table", *concepts.__all__]
