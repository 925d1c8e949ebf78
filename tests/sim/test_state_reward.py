"""State boxes (eqs. 4, 5) at every boundary, the flat index, table codes and reward (eq. 6)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from roughnav.sim import kernels as K
from roughnav.sim import state
from roughnav.sim.config import SimConfig
from roughnav.sim.fast import FastSim
from roughnav.sim.records import Sensing, new_robot

from .conftest import empty_world

CFG = SimConfig()
DS, DR = CFG.d_s, CFG.d_r


def below(v: float) -> float:
    return math.nextafter(v, -math.inf)


ZONE_CASES = [
    (0.0, 0),
    (below(DS), 0),
    (DS, 1),  # d_s <= mid: md
    (below(DR / 2.0), 1),
    (DR / 2.0, 2),  # d_r/2 <= mid: sa
    (below(DR), 2),
    (DR, 3),  # mid >= d_r: rf (a sonar that sees nothing reads exactly d_r)
    (DR + 1.0, 3),
]
GOAL_CASES = [
    (0.0, 3),
    (below(DR / 3.0), 3),  # vn: d4 < d_r/3 (eq. 5's "d_r/2" resolved to thirds)
    (DR / 3.0, 2),
    (below(DR * 2.0 / 3.0), 2),
    (DR * 2.0 / 3.0, 1),
    (below(DR), 1),
    (DR, 0),  # uv: d4 >= d_r
    (50.0, 0),
]


@pytest.mark.parametrize(("mid", "level"), ZONE_CASES)
def test_zone_level_boundaries(mid, level):
    assert K.zone_level(mid, DS, DR) == level
    assert state.zone_level(mid, DS, DR) == level


@pytest.mark.parametrize(("d4", "level"), GOAL_CASES)
def test_goal_level_boundaries(d4, level):
    assert K.goal_level(d4, DR) == level
    assert state.goal_level(d4, DR) == level


def test_vn_and_vm_no_longer_overlap():
    # eq. (5) as printed puts (d_r/3, d_r/2) in both vm and vn; here it is vm only
    for d4 in np.linspace(DR / 3.0, below(DR / 2.0), 50):
        assert state.goal_level(d4, DR) == 2


def test_discretise_kernel_matches_python():
    sensing = Sensing.zeros()
    robot = new_robot()
    vals = [c[0] for c in ZONE_CASES]
    gvals = [c[0] for c in GOAL_CASES]
    for f, le, ri, g in itertools.product(vals[::2], vals[1::2], vals[::3], gvals):
        sensing.zones[:] = (f, le, ri)
        robot[0]["goal_distance"] = g
        K.discretise(CFG.params(), robot, sensing)
        obs = state.discretise((f, le, ri), g, DS, DR)
        assert list(sensing.levels) == list(obs)
        assert robot[0]["s"] == state.flat_index(obs)


def test_flat_index_roundtrip_and_order():
    seen = set()
    for s in range(256):
        obs = state.unflatten(s)
        assert state.flat_index(obs) == s == K.flat(*obs)
        seen.add(tuple(obs))
    assert len(seen) == 256
    assert state.flat_index([1, 2, 3, 0]) == ((1 * 4 + 2) * 4 + 3) * 4 + 0
    with pytest.raises(ValueError):
        state.flat_index([4, 0, 0, 0])


def test_table_codes_mapping_as_in_interfaces():
    # zone da->1, md->2, sa->3, rf->0 ; goal uv->0, vf->3, vm->2, vn->1
    assert state.table_codes([0, 1, 2, 3]) == {
        "Disgoal": 1,
        "Disleft": 2,
        "Disright": 3,
        "Disahead": 1,
    }
    assert state.table_codes([3, 3, 3, 0]) == {
        "Disgoal": 0,
        "Disleft": 0,
        "Disright": 0,
        "Disahead": 0,
    }
    assert state.table_codes([2, 0, 1, 1])["Disgoal"] == 3
    assert state.table_codes([2, 0, 1, 2])["Disgoal"] == 2


# ---------------------------------------------------------------------------------------------
# reward
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("mid", "d0", "d1", "collided", "reached", "expect"),
    [
        (1.0, 5.0, 4.9, False, True, 2.0),  # goal
        (0.0, 5.0, 0.1, True, True, 2.0),  # goal wins over a collision on the same step
        (0.1, 5.0, 4.9, False, False, -2.0),  # mid <= d_s
        (DS, 5.0, 4.9, False, False, -2.0),  # boundary: mid == d_s is danger (eq. 6 reads <=)
        (1.0, 5.0, 4.9, True, False, -2.0),  # collision even if the sonars miss it
        (math.nextafter(DS, 9), 5.0, 5.1, False, False, -0.2),  # moved away
        (1.0, 5.0, 5.0, False, False, 0.2),  # d1 - d0 == 0 counts as not away
        (1.0, 5.0, 4.0, False, False, 0.2),  # moved closer
    ],
)
def test_reward_cases(mid, d0, d1, collided, reached, expect):
    assert K.reward(mid, d0, d1, collided, reached, DS) == expect


def test_reward_cases_in_motion():
    # goal 1 m east; a wall 3 m north; heading frame so the motion is easy to predict
    cfg = SimConfig(action_frame="heading")
    w = empty_world(start=(2.0, 2.0, 0.0), goal=(3.6, 2.0, 0.3), walls=((0.5, 5.0, 9.5, 5.0),))
    sim = FastSim(w, cfg)
    sim.reset()
    assert sim.step(0) == (0.2, False, False)  # closer, nothing near
    assert sim.step(2)[0] == 0.2  # +45 deg: still closer
    x, y, _ = sim.pose
    sim.set_pose(x, y, math.pi)  # face west, away from the goal
    assert sim.step(0) == (-0.2, False, False)
    sim.set_pose(2.0, 4.4, math.pi / 2)  # below the wall, facing it: ends 0.15 m from it
    assert sim.step(0) == (-2.0, False, False)  # danger (mid <= d_s) without contact
    assert sim.step(0) == (-2.0, True, False)  # contact: stops at y = 5 - radius
    assert math.isclose(sim.pose[1], 5.0 - cfg.robot_radius, abs_tol=1e-8)
    sim.set_pose(2.0, 2.0, 0.0)
    for _ in range(8):
        r, _col, got = sim.step(0)
        if got:
            break
    assert got and r == 2.0
    assert sim.robot[0]["goal_distance"] < cfg.goal_tolerance
