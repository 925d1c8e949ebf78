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


def flat_index(obs: Sequence[int] | np.ndarray) -> int:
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


def table_codes(obs: Sequence[int] | np.ndarray) -> dict[str, int]:
    """The decision table's condition values (section 4.4: 0 out of range, 1 near, 2 middle,
    3 far) for an observation [F, L, R, G]."""
    f, le, ri, g = (int(v) for v in obs)
    return {
        "Disgoal": GOAL_CODE[g],
        "Disleft": ZONE_CODE[le],
        "Disright": ZONE_CODE[ri],
        "Disahead": ZONE_CODE[f],
    }


def describe(obs: Sequence[int] | np.ndarray) -> str:
    """e.g. 'F=md L=rf R=da G=vf'."""
    f, le, ri, g = (int(v) for v in obs)
    return f"F={ZONE_LEVELS[f]} L={ZONE_LEVELS[le]} R={ZONE_LEVELS[ri]} G={GOAL_LEVELS[g]}"


# ------------------------------------------------------------------------------------------------
# the finer shield state: the individual sonars (the learned shield's ``conditions: sonars``)
# ------------------------------------------------------------------------------------------------
#: the sonar attributes, in the order of SimConfig.sonar_angles_deg (F F F L L L R R R): with the
#: default angles F1 -10°, F2 0°, F3 +10°, L1 +30°, L2 +50°, L3 +70°, R1 -30°, R2 -50°, R3 -70°
SONAR_ATTRIBUTES: tuple[str, ...] = ("F1", "F2", "F3", "L1", "L2", "L3", "R1", "R2", "R3")
#: the last move made (0..5 as the Q-table's columns); 6 before the first move of a cycle
LAST_MOVE_ATTRIBUTE = "last"
LAST_MOVE_START = 6
N_LAST_MOVES = 7
#: the conditions of a sonar shield: nine sonar levels, the goal's table code (as Disgoal of the
#: paper's table) and the last move
SHIELD_ATTRIBUTES: tuple[str, ...] = (*SONAR_ATTRIBUTES, "Disgoal", LAST_MOVE_ATTRIBUTE)
N_SHIELD_ATTRIBUTES = len(SHIELD_ATTRIBUTES)


#: how the sonar range [0, d_r] is cut into the shield's levels: ``uniform`` (K equal widths) or
#: ``geometric`` (each level half as wide as the next, the farthest [d_r / 2, d_r]: fine where a
#: step decides a collision, coarse far away, where no move is blocked)
SPACINGS: tuple[str, ...] = ("uniform", "geometric")


def level_edges(levels: int, d_r: float, spacing: str = "uniform") -> np.ndarray:
    """float64 (levels - 1,): the upper ends of the first ``levels - 1`` sonar levels over
    [0, d_r] (the last level ends at d_r), by :data:`SPACINGS`."""
    if spacing == "uniform":
        return np.array([i * d_r / levels for i in range(1, levels)], dtype=np.float64)
    if spacing == "geometric":
        return np.array([d_r / 2.0 ** (levels - i) for i in range(1, levels)], dtype=np.float64)
    raise ValueError(f"unknown spacing {spacing!r}")


def sonar_level(reading: float, edges: np.ndarray) -> int:
    """One sonar reading (m from the body surface, in [0, d_r]) at the levels whose upper ends are
    ``edges`` (:func:`level_edges`): 0 nearest, ``len(edges)`` farthest (a reading of d_r, no
    echo, included); a level includes its lower end."""
    k = 0
    while k < edges.shape[0] and reading >= edges[k]:
        k += 1
    return k


def shield_radix(levels: int) -> tuple[int, ...]:
    """How many values each attribute of :data:`SHIELD_ATTRIBUTES` takes."""
    return (*(levels,) * len(SONAR_ATTRIBUTES), 4, N_LAST_MOVES)


def shield_key_weights(levels: int) -> np.ndarray:
    """int64 weights of the mixed-radix key of a whole shield state (first attribute most
    significant); key = sum(values * weights)."""
    radix = shield_radix(levels)
    w = np.ones(len(radix), dtype=np.int64)
    for j in range(len(radix) - 2, -1, -1):
        w[j] = w[j + 1] * radix[j + 1]
    return w


def decode_shield_keys(keys: np.ndarray, levels: int) -> np.ndarray:
    """(n, 11) int64 attribute values of mixed-radix keys (inverse of :func:`shield_key_weights`)."""
    keys = np.asarray(keys, dtype=np.int64)
    out = np.empty((keys.shape[0], N_SHIELD_ATTRIBUTES), dtype=np.int64)
    rest = keys.copy()
    for j, r in reversed(list(enumerate(shield_radix(levels)))):
        out[:, j] = rest % r
        rest //= r
    return out
