"""Feature selection (R's FS.*): discernibility matrices and functions (:mod:`.discernibility`),
the core, all reducts and greedy reducts (:mod:`.search`)."""

from roughnav.roughsets.reducts.discernibility import (
    DEFAULT_METHOD,
    METHODS,
    DiscernibilityFunction,
    discernibility_function,
    discernibility_matrix,
)
from roughnav.roughsets.reducts.search import (
    BITMAP_MAX_ATTRIBUTES,
    QUALITIES,
    ReductSearch,
    ReductSearchStopped,
    all_reducts,
    core,
    greedy_reduct,
    is_reduct,
    preserves,
    reducts,
    search_reducts,
)

__all__ = [
    "BITMAP_MAX_ATTRIBUTES",
    "DEFAULT_METHOD",
    "METHODS",
    "QUALITIES",
    "DiscernibilityFunction",
    "ReductSearch",
    "ReductSearchStopped",
    "all_reducts",
    "core",
    "discernibility_function",
    "discernibility_matrix",
    "greedy_reduct",
    "is_reduct",
    "preserves",
    "reducts",
    "search_reducts",
]
