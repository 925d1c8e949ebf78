"""The shortest collision-free path over the robot's own moves: a bound no learner can beat.

Breadth-first search from the world's start pose over the six moves the controller can make
(the five turns of section 4.2 and the back move), each tested with the simulator's exact swept
disk (:func:`roughnav.sim.kernels.is_free`: a move that would touch anything is not a move of
the path), until the simulator's goal test holds (the centre closer than ``goal_tol`` to the goal
square). Poses are the simulator's own floating-point results of each move, so a path found is
a path the robot can drive, decision for decision (tested by replaying it in the env).

The search is exhaustive up to one merge: a pose whose position falls in an already reached cell
of ``resolution`` metres, with a heading in an already reached bin of ``heading_bins``, is not
expanded again (without it the tree grows as 6^n). The length found is therefore exact for the
merged graph and, in every world measured, equals the plain lower bound (the straight line,
:func:`straight_line_bound`) or exceeds it only where obstacles are in the way. The search stops
at ``max_decisions`` decisions or ``max_nodes`` poses, and says so (``limit_hit``).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from roughnav._numba import numba as nb
from roughnav.sim import kernels as K
from roughnav.sim.config import N_MOVES, SimConfig

#: the default merge: positions within 2 cm, headings within 15°
RESOLUTION = 0.02
HEADING_BINS = 24
MAX_NODES = 4_000_000
#: the merge grid's cells at most (one byte each): a larger arena is not searched
MAX_CELLS = 200_000_000


class ShortestPath(NamedTuple):
    """The result of :func:`shortest_path`."""

    decisions: int  # moves of the shortest path; -1 if none was found within the limits
    moves: tuple[int, ...]  # the moves (0..4 the turns, 5 the back move), in order
    poses: np.ndarray  # float64 (decisions + 1, 3): x, y, heading after each move, start first
    limit_hit: bool  # the search stopped at a limit before finding a path (or proving none)
    expanded: int  # poses expanded
    lower_bound: int  # straight_line_bound of the world

    def describe(self) -> str:
        if self.expanded == 0:
            return (f"shortest path: not searched (the arena is too large for a grid of "
                    f"{MAX_CELLS:,} cells); lower bound {self.lower_bound}, straight line")
        if self.decisions >= 0:
            return (f"shortest path: {self.decisions} decisions (lower bound "
                    f"{self.lower_bound}, straight line)")
        if self.limit_hit:
            return f"shortest path: none found within the search limit ({self.expanded:,} poses)"
        return "shortest path: none (the goal cannot be reached without touching something)"


def straight_line_bound(world: Any, sim: SimConfig) -> int:
    """The fewest decisions any method can take: every decision moves the centre by one step at
    most, and the goal is reached once the centre is closer than ``goal_tol`` to the goal
    *square* (half-size ``world.goal_half``), not to its centre."""
    w = world.pack()
    dx = max(abs(w.start_x - w.goal_x) - w.goal_half, 0.0)
    dy = max(abs(w.start_y - w.goal_y) - w.goal_half, 0.0)
    d = math.hypot(dx, dy)
    if d < sim.goal_tolerance:
        return 0
    # reached when the distance after n steps is below the tolerance: n * step > d - tol
    return math.floor((d - sim.goal_tolerance) / sim.step_length) + 1


@nb.njit(cache=True, nogil=True)  # (reproduce searches in a thread beside its rule learning)
def _search(world, params, resolution, heading_bins, max_decisions, max_nodes):
    x0, y0 = world.xmin, world.ymin
    nx = int((world.xmax - x0) / resolution) + 2
    ny = int((world.ymax - y0) / resolution) + 2
    seen = np.zeros((nx, ny, heading_bins), dtype=np.bool_)
    xs = np.empty(max_nodes)
    ys = np.empty(max_nodes)
    ths = np.empty(max_nodes)
    parent = np.empty(max_nodes, dtype=np.int64)
    move = np.empty(max_nodes, dtype=np.int64)
    xs[0] = world.start_x
    ys[0] = world.start_y
    ths[0] = K.wrap_angle(world.start_heading)
    parent[0] = -1
    move[0] = -1
    n = 1
    if K.goal_distance(world, xs[0], ys[0]) < params.goal_tol:
        return 0, n, False, parent, move, xs, ys, ths
    two_pi = 2.0 * math.pi
    lo = 0
    for _depth in range(1, max_decisions + 1):
        hi = n
        if lo == hi:
            return -1, n, False, parent, move, xs, ys, ths  # nothing left: no path
        for i in range(lo, hi):
            x, y, th = xs[i], ys[i], ths[i]
            base = math.atan2(world.goal_y - y, world.goal_x - x) if params.turn_from_goal \
                else th
            for m in range(N_MOVES):
                dx, dy, nth = K.move_vector(world, params, x, y, th, m, base)
                if K.sweep_time(world, params.radius, x, y, dx, dy) <= 1.0:
                    continue
                px = x + dx
                py = y + dy
                ix = int((px - x0) / resolution)
                iy = int((py - y0) / resolution)
                ih = int((nth + math.pi) / two_pi * heading_bins) % heading_bins
                if seen[ix, iy, ih]:
                    continue
                seen[ix, iy, ih] = True
                if n >= max_nodes:
                    return -1, n, True, parent, move, xs, ys, ths
                xs[n] = px
                ys[n] = py
                ths[n] = nth
                parent[n] = i
                move[n] = m
                n += 1
                if K.goal_distance(world, px, py) < params.goal_tol:
                    return n - 1, n, False, parent, move, xs, ys, ths
        lo = hi
    return -1, n, lo < n, parent, move, xs, ys, ths


def shortest_path(world: Any, sim: SimConfig | None = None, *, max_decisions: int | None = None,
                  resolution: float = RESOLUTION, heading_bins: int = HEADING_BINS,
                  max_nodes: int = MAX_NODES) -> ShortestPath:
    """The shortest collision-free path of the robot from the world's start to the goal (module
    docstring). ``max_decisions`` defaults to ``sim.max_steps`` (a learning cycle's limit)."""
    sim = sim or SimConfig()
    limit = sim.max_steps if max_decisions is None else int(max_decisions)
    world.check_robot(sim.robot_radius)
    bound = straight_line_bound(world, sim)
    w = world.pack()
    cells = ((w.xmax - w.xmin) / resolution + 2) * ((w.ymax - w.ymin) / resolution + 2) \
        * heading_bins
    if cells > MAX_CELLS:
        return ShortestPath(-1, (), np.zeros((0, 3)), True, 0, bound)
    end, n, hit, parent, move, xs, ys, ths = _search(
        world.pack(), sim.params(), float(resolution), int(heading_bins), limit, int(max_nodes))
    if end < 0:
        return ShortestPath(-1, (), np.zeros((0, 3)), bool(hit), int(n), bound)
    chain = []
    i = int(end)
    while i >= 0:
        chain.append(i)
        i = int(parent[i])
    chain.reverse()
    poses = np.array([(xs[i], ys[i], ths[i]) for i in chain])
    moves = tuple(int(move[i]) for i in chain[1:])
    return ShortestPath(len(moves), moves, poses, False, int(n), bound)
