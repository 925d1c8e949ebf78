"""Compatibility: the module path the docs named for discretisation;
the module is now :mod:`roughnav.roughsets.preprocess.discretize`."""

from roughnav.roughsets.preprocess.discretize import (
    METHODS,
    Discretizer,
    boundary_cuts,
    equal_width_cuts,
    interval_labels,
    md_global_cuts,
    md_local_cuts,
    md_scores,
    quantile_cuts,
)

__all__ = [
    "METHODS",
    "Discretizer",
    "boundary_cuts",
    "equal_width_cuts",
    "interval_labels",
    "md_global_cuts",
    "md_local_cuts",
    "md_scores",
    "quantile_cuts",
]
