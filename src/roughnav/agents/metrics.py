"""What a learning run measures: per-cycle metrics (``metrics.csv``) and the shield audit's
counts. Shared by the compiled learner (:mod:`roughnav.agents.qlearning`) and the Gymnasium
one (:mod:`roughnav.agents.gym_qlearning`), so neither imports the other for them."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

#: what ``RunBuffers.audit`` counts, in order: decisions whose state the table shield forbids
#: all five actions in, of them those where some action was physically free; forbidden actions
#: summed over decisions, of them the physically free ones (the report's false alarms)
AUDIT_FIELDS: tuple[str, ...] = ("all_forbidden", "all_forbidden_free", "forbidden",
                                 "forbidden_free")


class CycleMetrics(NamedTuple):
    """Per-cycle metrics of one run, one array per field (length = number of cycles). The
    compiled loop fills them in place; ``metrics.csv`` has one column per field (``return`` for
    ``returns``), then ``accumulated_collisions``."""

    steps: np.ndarray  # int64: decisions in the cycle
    collisions: np.ndarray  # int64
    returns: np.ndarray  # float64: summed reward
    reached: np.ndarray  # bool: the goal was reached
    path_length: np.ndarray  # float64: metres moved
    interventions: np.ndarray  # int64: decisions the shield restricted
    back_moves: np.ndarray  # int64: back moves made (forced or chosen)
    min_clearance: np.ndarray  # float64: the smallest gap between body and obstacles (m; NaN:
    # a run file written before it was measured)

    @classmethod
    def zeros(cls, n: int) -> CycleMetrics:
        return cls(*(np.zeros(n, dtype=METRIC_DTYPES[name]) for name in METRIC_NAMES))

    def as_dict(self) -> dict[str, np.ndarray]:
        """Columns by their CSV names (``return`` for ``returns``)."""
        return dict(zip(METRIC_NAMES, self, strict=True))

    @classmethod
    def from_dict(cls, d: dict[str, np.ndarray]) -> CycleMetrics:
        return cls(*(np.asarray(d[k]) for k in METRIC_NAMES))

    def chunk(self, start: int, stop: int) -> CycleMetrics:
        """Views of cycles start .. stop - 1 (the compiled loop writes through them)."""
        return CycleMetrics(*(col[start:stop] for col in self))

    @property
    def n_cycles(self) -> int:
        return int(self.steps.shape[0])

    @property
    def accumulated_collisions(self) -> np.ndarray:
        """Figure 6's curve: collisions summed over cycles 1..k."""
        return np.cumsum(self.collisions)

    def to_csv(self) -> str:
        """CSV text, one row per cycle (numbered from 1): integers as they are, booleans as 0/1,
        floats with 6 significant digits."""
        lines = ["cycle," + ",".join(METRIC_NAMES) + ",accumulated_collisions"]
        cols = [col.astype(np.int64) if col.dtype == np.bool_ else col for col in self]
        fmts = ["{:.6g}" if col.dtype.kind == "f" else "{}" for col in cols]
        acc = self.accumulated_collisions
        for c in range(self.n_cycles):
            row = ",".join(f.format(col[c]) for f, col in zip(fmts, cols, strict=True))
            lines.append(f"{c + 1},{row},{acc[c]}")
        return "\n".join(lines) + "\n"

    @classmethod
    def from_csv(cls, path: Any) -> CycleMetrics:
        """Read :meth:`to_csv`'s text back (ValueError, IndexError or OSError if it is not)."""
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if data.shape[1] == len(METRIC_NAMES) + 1:  # written before min_clearance was measured
            data = np.insert(data, len(METRIC_NAMES), np.nan, axis=1)
        if data.shape[1] != len(METRIC_NAMES) + 2:
            raise ValueError(f"{data.shape[1]} columns, not {len(METRIC_NAMES) + 2}")
        return cls(*(data[:, i + 1].astype(METRIC_DTYPES[name])
                     for i, name in enumerate(METRIC_NAMES)))


#: the metrics' column names in metrics.csv and run files, and their dtypes
METRIC_NAMES: tuple[str, ...] = tuple("return" if f == "returns" else f
                                      for f in CycleMetrics._fields)
METRIC_DTYPES: dict[str, type] = dict(zip(METRIC_NAMES, (
    np.int64, np.int64, np.float64, np.bool_, np.float64, np.int64, np.int64, np.float64),
    strict=True))
