"""The paper's discrete state (section 4.1): the boxes of eqs. (4) and (5), level names, the flat
index and the mapping to the decision table's codes (section 4.4).

obs = [F, L, R, G], each 0..3:
    zones F, L, R: 0 da (mid < d_s), 1 md (d_s <= mid < d_r/2), 2 sa (d_r/2 <= mid < d_r),
                   3 rf (mid >= d_r: nothing seen)
    goal G:        0 uv (d4 >= d_r), 1 vf (2/3 d_r <= d4 < d_r), 2 vm (1/3 d_r <= d4 < 2/3 d_r),
                   3 vn (d4 < 1/3 d_r)  -- eq. (5)'s "vn: d4 < d_r/2" read as d_r/3 (docs/sim.md)
flat index s = ((F*4 + L)*4 + R)*4 + G  (0..255)

Each rule is written here once, in plain Python; roughnav.sim.kernels compiles the same functions
with numba (this module does not import numba).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

ZONE_LEVELS: tuple[str, ...] = ("da", "md", "sa", "rf")
GOAL_LEVELS: tuple[str, ...] = ("uv", "vf", "vm", "vn")
OBS_NAMES: tuple[str, ...] = ("F", "L", "R", "G")
N_LEVELS = 4
N_STATES = N_LEVELS**4

#: decision-table code of each zone level: da -> 1 near, md -> 2 middle, sa -> 3 far, rf -> 0 out
ZONE_CODE: tuple[int, ...] = (1, 2, 3, 0)
#: decision-table code of each goal level: uv -> 0 out, vf -> 3 far, vm -> 2 middle, vn -> 1 near
GOAL_CODE: tuple[int, ...] = (0, 3, 2, 1)
TABLE_ATTRIBUTES: tuple[str, ...] = ("Disgoal", "Disleft", "Disright", "Disahead")


def zone_level(mid: float, d_s: float, d_r: float) -> int:
    """Eq. (4); equality goes to the farther level."""
    if mid < d_s:
        return 0
    if mid < d_r / 2.0:
        return 1
    if mid < d_r:
        return 2
    return 3


def goal_level(d4: float, d_r: float) -> int:
    """Eq. (5) with its gap resolved to thirds; equality goes to the farther level."""
    if d4 >= d_r:
        return 0
    if d4 >= d_r * 2.0 / 3.0:
        return 1
    if d4 >= d_r / 3.0:
        return 2
    return 3


def discretise(zones: Sequence[float], goal_dist: float, d_s: float, d_r: float) -> np.ndarray:
    """int64 obs [F, L, R, G] from the zone minima (F, L, R) and the goal distance."""
    f, le, ri = zones
    return np.array(
        [
            zone_level(f, d_s, d_r),
            zone_level(le, d_s, d_r),
            zone_level(ri, d_s, d_r),
            goal_level(goal_dist, d_r),
        ],
        dtype=np.int64,
    )


def flat(f: int, le: int, ri: int, g: int) -> int:
    """s = ((F*4 + L)*4 + R)*4 + G, for levels known to be 0..3."""
    return ((f * N_LEVELS + le) * N_LEVELS + ri) * N_LEVELS + g


def flat_index(obs: Sequence[int]) -> int:
    """s = ((F*4 + L)*4 + R)*4 + G of an observation [F, L, R, G]; ValueError if a level is not
    0..3."""
    f, le, ri, g = (int(v) for v in obs)
    for v in (f, le, ri, g):
        if not 0 <= v < N_LEVELS:
            raise ValueError(f"observation levels must be 0..3, got {list(obs)}")
    return flat(f, le, ri, g)


def unflatten(s: int) -> np.ndarray:
    """Inverse of :func:`flat_index`: int64 [F, L, R, G]."""
    s = int(s)
    if not 0 <= s < N_STATES:
        raise ValueError(f"flat state must be 0..255, got {s}")
    return np.array([(s >> 6) & 3, (s >> 4) & 3, (s >> 2) & 3, s & 3], dtype=np.int64)


def table_codes(obs: Sequence[int]) -> dict[str, int]:
    """The decision table's condition values (section 4.4: 0 out of range, 1 near, 2 middle,
    3 far) for an observation [F, L, R, G]."""
    f, le, ri, g = (int(v) for v in obs)
    return {
        "Disgoal": GOAL_CODE[g],
        "Disleft": ZONE_CODE[le],
        "Disright": ZONE_CODE[ri],
        "Disahead": ZONE_CODE[f],
    }


def describe(obs: Sequence[int]) -> str:
    """e.g. 'F=md L=rf R=da G=vf'."""
    f, le, ri, g = (int(v) for v in obs)
    return f"F={ZONE_LEVELS[f]} L={ZONE_LEVELS[le]} R={ZONE_LEVELS[ri]} G={GOAL_LEVELS[g]}"
