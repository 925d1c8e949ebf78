"""Compiled (numba ``@njit(cache=True)``) core of the simulator: sonar cones, swept-circle
collision, the paper's state boxes (eqs. 4, 5), reward (eq. 6) and one decision ``step``.

Everything here works on plain arrays so that other ``@njit`` code (the Q-learner's inner loop)
can call it directly. The layout of every array is fixed by the constants below and documented
in ``.coord/sim-fastpath-ready`` and docs/sim.md; it only ever grows, never reorders.

``W`` (a world) is the tuple ``(circles, segments, arena, goal)`` made by
:func:`roughnav.sim.world.World.pack`:
    circles  float64 (n, 3): x, y, radius
    segments float64 (m, 4): x1, y1, x2, y2  (thin wall segments)
    arena    float64 (4,):   xmin, ymin, xmax, ymax  (its four sides are walls)
    goal     float64 (3,):   centre x, centre y, half-size of the square
``P`` (parameters) is ``SimConfig.pack()``: float64 (N_PARAMS,), layout ``P_*`` in config.py.
``S`` (robot state) is float64 (4,): x, y, theta (rad, left positive), goal distance.
``noise`` is float64 (18,): [0:9] uniforms for the drop-outs, [9:18] standard normals for the
range noise. Only read when the corresponding parameter is > 0.
``sense`` is float64 (13,): [0:9] sonar readings, [9:12] zones F, L, R, [12] goal distance.
``obs`` is int64 (4,): the levels F, L, R, G (0..3 each).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from roughnav.sim.config import (
    ACTION_BACK,
    FRAME_GOAL,
    N_SONARS,
    P_COS_HALF,
    P_DR,
    P_DROPOUT,
    P_DS,
    P_FRAME,
    P_GOAL_TOL,
    P_NOISE,
    P_RADIUS,
    P_SENSE_GOAL,
    P_SIN_HALF,
    P_SONAR,
    P_STEP,
    TURN_ANGLES_DEG,
)

# ---- state array S ----
S_X = 0
S_Y = 1
S_THETA = 2
S_GOAL = 3
STATE_LEN = 4
# ---- sense array ----
SENSE_ZONES = 9  # 9, 10, 11 = zones F, L, R
SENSE_GOAL = 12
SENSE_LEN = 13
NOISE_LEN = 2 * N_SONARS
# ---- levels ----
ZONE_DA, ZONE_MD, ZONE_SA, ZONE_RF = 0, 1, 2, 3
GOAL_UV, GOAL_VF, GOAL_VM, GOAL_VN = 0, 1, 2, 3
N_STATES = 256

# Reward values of eq. (6).
R_GOAL = 2.0
R_DANGER = -2.0
R_AWAY = -0.2
R_TOWARD = 0.2

#: After a contact the robot is left this far (m) short of the obstacle, so that floating-point
#: round-off can never put it inside anything; the next move towards it hits at once.
CONTACT_GAP = 1e-9

#: Turn angles (radians) of actions 0..4, also read by other compiled code (the oracle shield).
TURNS = np.radians(np.asarray(TURN_ANGLES_DEG, dtype=np.float64))
_INF = math.inf
_TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------------------------
# small geometry helpers
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi)."""
    a = a - _TWO_PI * math.floor((a + math.pi) / _TWO_PI)
    if a >= math.pi:  # round-off at the upper end
        a -= _TWO_PI
    return a


@nb.njit(cache=True)
def goal_distance(goal: np.ndarray, x: float, y: float) -> float:
    """Distance from the point to the goal square (0 inside it)."""
    h = goal[2]
    dx = max(abs(x - goal[0]) - h, 0.0)
    dy = max(abs(y - goal[1]) - h, 0.0)
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def _ray_circle(ox, oy, ex, ey, cx, cy, r):
    """First t >= 0 with |o + t e - c| = r (e a unit vector, o outside the circle); inf if none."""
    fx = cx - ox
    fy = cy - oy
    b = ex * fx + ey * fy
    if b <= 0.0:  # the circle lies behind (o is outside, so a forward hit needs b > 0)
        return _INF
    disc = b * b - (fx * fx + fy * fy - r * r)
    if disc < 0.0:
        return _INF
    return b - math.sqrt(disc)


@nb.njit(cache=True, inline="always")
def _ray_segment(ox, oy, ex, ey, ax, ay, bx, by):
    """t >= 0 where the ray o + t e crosses segment ab; inf if it does not."""
    dx = bx - ax
    dy = by - ay
    den = ex * dy - ey * dx
    if den == 0.0:  # parallel: the segment's endpoints cover a collinear segment
        return _INF
    wx = ax - ox
    wy = ay - oy
    t = (wx * dy - wy * dx) / den
    s = (wx * ey - wy * ex) / den
    if t < 0.0 or s < 0.0 or s > 1.0:
        return _INF
    return t


# --------------------------------------------------------------------------------------------
# sonar
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def _cone_dirs(P, theta):
    """(9, 6): axis unit vector and the two edge unit vectors of every cone."""
    ch = P[P_COS_HALF]
    sh = P[P_SIN_HALF]
    dirs = np.empty((N_SONARS, 6))
    for i in range(N_SONARS):
        a = theta + P[P_SONAR + i]
        ux = math.cos(a)
        uy = math.sin(a)
        dirs[i, 0] = ux
        dirs[i, 1] = uy
        # rotate the axis by +half and -half
        dirs[i, 2] = ux * ch - uy * sh
        dirs[i, 3] = ux * sh + uy * ch
        dirs[i, 4] = ux * ch + uy * sh
        dirs[i, 5] = -ux * sh + uy * ch
    return dirs


@nb.njit(cache=True)
def _cone_segment(best, dirs, cosb, reach, ox, oy, ax, ay, bx, by):
    """Lower best[i] to the centre distance of the part of segment ab inside cone i.

    The part of a segment inside a (convex) cone is a sub-segment; the distance to it is the
    unconstrained nearest point if that lies in the cone, else the nearest of its ends, which
    are segment endpoints inside the cone or crossings of the cone's two edge rays.
    """
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = ((ox - ax) * dx + (oy - ay) * dy) / l2
        t = min(max(t, 0.0), 1.0)
    vx = ax + t * dx - ox
    vy = ay + t * dy - oy
    dn = math.sqrt(vx * vx + vy * vy)
    if dn >= reach:
        return
    wax = ax - ox
    way = ay - oy
    na = math.sqrt(wax * wax + way * way)
    wbx = bx - ox
    wby = by - oy
    nb_ = math.sqrt(wbx * wbx + wby * wby)
    for i in range(N_SONARS):
        ux = dirs[i, 0]
        uy = dirs[i, 1]
        if vx * ux + vy * uy >= dn * cosb:
            d = dn
        else:
            d = _INF
            if wax * ux + way * uy >= na * cosb:
                d = na
            if wbx * ux + wby * uy >= nb_ * cosb and nb_ < d:
                d = nb_
            t1 = _ray_segment(ox, oy, dirs[i, 2], dirs[i, 3], ax, ay, bx, by)
            if t1 < d:
                d = t1
            t2 = _ray_segment(ox, oy, dirs[i, 4], dirs[i, 5], ax, ay, bx, by)
            if t2 < d:
                d = t2
        if d < best[i]:
            best[i] = d


@nb.njit(cache=True)
def _cone_circle(best, dirs, cosb, reach, ox, oy, cx, cy, r):
    """Lower best[i] to the centre distance of the part of disk (c, r) inside cone i.

    Disk and cone are convex: if the disk's unconstrained nearest point (along o->c) is not in
    the cone, the constrained minimum lies on the cone's boundary, i.e. on an edge ray.
    """
    fx = cx - ox
    fy = cy - oy
    dc = math.sqrt(fx * fx + fy * fy)
    if dc - r >= reach:
        return
    for i in range(N_SONARS):
        if fx * dirs[i, 0] + fy * dirs[i, 1] >= dc * cosb:
            d = max(dc - r, 0.0)
        else:
            d = _ray_circle(ox, oy, dirs[i, 2], dirs[i, 3], cx, cy, r)
            d2 = _ray_circle(ox, oy, dirs[i, 4], dirs[i, 5], cx, cy, r)
            if d2 < d:
                d = d2
        if d < best[i]:
            best[i] = d


@nb.njit(cache=True)
def sonar_distances(W, P, x, y, theta, best):
    """Noise-free centre distance seen by each of the 9 cones (inf beyond d_r + radius)."""
    circles, segs, arena, _goal = W
    reach = P[P_DR] + P[P_RADIUS]
    cosb = P[P_COS_HALF]
    dirs = _cone_dirs(P, theta)
    for i in range(N_SONARS):
        best[i] = _INF
    for k in range(circles.shape[0]):
        _cone_circle(best, dirs, cosb, reach, x, y, circles[k, 0], circles[k, 1], circles[k, 2])
    for k in range(segs.shape[0]):
        _cone_segment(best, dirs, cosb, reach, x, y, segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3])
    x0, y0, x1, y1 = arena[0], arena[1], arena[2], arena[3]
    _cone_segment(best, dirs, cosb, reach, x, y, x0, y0, x1, y0)
    _cone_segment(best, dirs, cosb, reach, x, y, x1, y0, x1, y1)
    _cone_segment(best, dirs, cosb, reach, x, y, x1, y1, x0, y1)
    _cone_segment(best, dirs, cosb, reach, x, y, x0, y1, x0, y0)


@nb.njit(cache=True)
def sense_core(W, P, x, y, theta, noise, sense):
    """Fill ``sense``: 9 readings (from the body surface, in [0, d_r]), 3 zone minima, goal dist.

    A cone that sees nothing within d_r reads d_r. A drop-out (noise[i] < dropout) loses the echo
    (reads d_r); otherwise an echo gets Gaussian noise noise_std * noise[9 + i]; the result is
    clipped to [0, d_r].
    """
    r = P[P_RADIUS]
    dr = P[P_DR]
    sonar_distances(W, P, x, y, theta, sense)
    p_drop = P[P_DROPOUT]
    sigma = P[P_NOISE]
    for i in range(N_SONARS):
        d = sense[i]
        if d >= dr + r:
            v = dr  # no echo
        else:
            v = d - r
            if p_drop > 0.0 and noise[i] < p_drop:
                v = dr
            elif sigma > 0.0:
                v += sigma * noise[N_SONARS + i]
        sense[i] = min(max(v, 0.0), dr)
    for z in range(3):
        sense[SENSE_ZONES + z] = min(sense[3 * z], min(sense[3 * z + 1], sense[3 * z + 2]))
    sense[SENSE_GOAL] = goal_distance(W[3], x, y)


@nb.njit(cache=True)
def draw_noise(P, rng, noise):
    """Draw this decision's noise from a numpy Generator, in a fixed order: 9 uniforms (only if
    dropout > 0), then 9 standard normals (only if noise_std > 0). The env draws the same numbers
    with ``rng.random(9)`` / ``rng.standard_normal(9)``, so both paths consume the stream alike."""
    if P[P_DROPOUT] > 0.0:
        for i in range(N_SONARS):
            noise[i] = rng.random()
    if P[P_NOISE] > 0.0:
        for i in range(N_SONARS):
            noise[N_SONARS + i] = rng.standard_normal()


# --------------------------------------------------------------------------------------------
# state boxes (eqs. 4, 5) and reward (eq. 6)
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def zone_level(mid: float, d_s: float, d_r: float) -> int:
    """Eq. (4): 0 da (mid < d_s), 1 md (< d_r/2), 2 sa (< d_r), 3 rf (mid >= d_r)."""
    if mid < d_s:
        return ZONE_DA
    if mid < d_r / 2.0:
        return ZONE_MD
    if mid < d_r:
        return ZONE_SA
    return ZONE_RF


@nb.njit(cache=True, inline="always")
def goal_level(d4: float, d_r: float) -> int:
    """Eq. (5), gap resolved to thirds: 0 uv (d4 >= d_r), 1 vf (>= 2/3 d_r), 2 vm (>= 1/3 d_r),
    3 vn (d4 < d_r/3)."""
    if d4 >= d_r:
        return GOAL_UV
    if d4 >= d_r * 2.0 / 3.0:
        return GOAL_VF
    if d4 >= d_r / 3.0:
        return GOAL_VM
    return GOAL_VN


@nb.njit(cache=True)
def discretise(sense, P, obs):
    """obs[0..3] = levels F, L, R, G from a filled ``sense`` array."""
    ds = P[P_DS]
    dr = P[P_DR]
    obs[0] = zone_level(sense[SENSE_ZONES], ds, dr)
    obs[1] = zone_level(sense[SENSE_ZONES + 1], ds, dr)
    obs[2] = zone_level(sense[SENSE_ZONES + 2], ds, dr)
    obs[3] = goal_level(sense[SENSE_GOAL], dr)


@nb.njit(cache=True, inline="always")
def flat_index(obs) -> int:
    """s = ((F*4 + L)*4 + R)*4 + G, 0..255."""
    return ((obs[0] * 4 + obs[1]) * 4 + obs[2]) * 4 + obs[3]


@nb.njit(cache=True)
def reward(mid: float, d0: float, d1: float, collided: bool, reached: bool, d_s: float) -> float:
    """Eq. (6) with its goal case read as "reached the goal" (see docs/sim.md): +2 goal (wins
    over everything), -2 collision or mid <= d_s, -0.2 moved away (d1 - d0 > 0), +0.2 otherwise."""
    if reached:
        return R_GOAL
    if collided or mid <= d_s:
        return R_DANGER
    if d1 - d0 > 0.0:
        return R_AWAY
    return R_TOWARD


# --------------------------------------------------------------------------------------------
# motion
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def _side_time(p, d, lo, hi):
    """First time t >= 0 at which p + t*d reaches the end of [lo, hi] it moves towards (inf if
    it does not move on this axis)."""
    if d < 0.0:
        return max((lo - p) / d, 0.0)
    if d > 0.0:
        return max((hi - p) / d, 0.0)
    return _INF


@nb.njit(cache=True)
def sweep_time(W, r, x, y, dx, dy) -> float:
    """First t in [0, 1] at which a disk of radius r moving from (x, y) by (dx, dy) touches a
    circle, a wall segment or an arena side; inf if it touches nothing. Exact (closed-form roots),
    so no step length can tunnel. A disk already touching something and moving into it hits at 0;
    moving away from it is free."""
    circles, segs, arena, _goal = W
    tmin = _INF
    a = dx * dx + dy * dy
    if a == 0.0:
        return _INF
    for k in range(circles.shape[0]):
        t = _sweep_circle(x, y, dx, dy, a, circles[k, 0], circles[k, 1], circles[k, 2] + r)
        if t < tmin:
            tmin = t
    for k in range(segs.shape[0]):
        t = _sweep_segment(x, y, dx, dy, a, r, segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3])
        if t < tmin:
            tmin = t
    # arena sides: the centre must stay within [min + r, max - r] on each axis
    tmin = min(tmin, _side_time(x, dx, arena[0] + r, arena[2] - r))
    tmin = min(tmin, _side_time(y, dy, arena[1] + r, arena[3] - r))
    if tmin > 1.0:
        return _INF
    return tmin


@nb.njit(cache=True, inline="always")
def _sweep_circle(x, y, dx, dy, a, cx, cy, rr):
    """First t >= 0 with |p + t v - c| = rr (a = v.v); inf if none or moving away."""
    fx = x - cx
    fy = y - cy
    b = fx * dx + fy * dy  # half of the usual b
    c = fx * fx + fy * fy - rr * rr
    if b >= 0.0:  # not approaching the centre
        return _INF
    if c <= 0.0:  # touching or (round-off) overlapping, and moving in
        return 0.0
    disc = b * b - a * c
    if disc < 0.0:
        return _INF
    return (-b - math.sqrt(disc)) / a


@nb.njit(cache=True)
def _sweep_segment(x, y, dx, dy, a, r, ax, ay, bx, by):
    """First contact of the moving disk with segment ab: the capsule around ab of radius r is
    its two end circles plus the two parallel sides."""
    t = _sweep_circle(x, y, dx, dy, a, ax, ay, r)
    t2 = _sweep_circle(x, y, dx, dy, a, bx, by, r)
    if t2 < t:
        t = t2
    sx = bx - ax
    sy = by - ay
    l2 = sx * sx + sy * sy
    if l2 == 0.0:
        return t
    ln = math.sqrt(l2)
    nx = -sy / ln
    ny = sx / ln
    f0 = (x - ax) * nx + (y - ay) * ny
    fv = dx * nx + dy * ny
    if f0 < 0.0:  # work on the side of the line where the disk is
        f0 = -f0
        fv = -fv
    if fv >= 0.0:
        return t
    ts = 0.0 if f0 <= r else (r - f0) / fv
    if ts < t:
        px = x + ts * dx
        py = y + ts * dy
        s = ((px - ax) * sx + (py - ay) * sy) / l2
        if 0.0 <= s <= 1.0:
            t = ts
    return t


@nb.njit(cache=True)
def move(W, r, x, y, dx, dy):
    """Move the disk by (dx, dy), stopping CONTACT_GAP short of the first contact.
    Returns (new x, new y, collided)."""
    t = sweep_time(W, r, x, y, dx, dy)
    if t > 1.0:
        return x + dx, y + dy, False
    ln = math.sqrt(dx * dx + dy * dy)
    t = max(t - CONTACT_GAP / ln, 0.0)
    return x + t * dx, y + t * dy, True


# --------------------------------------------------------------------------------------------
# one decision
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True)
def zone_direction(W, P, x, y, heading):
    """The direction the sonar ring faces: the goal bearing when ``P[P_SENSE_GOAL]`` (zones in
    the frame of the goal-relative turns), else the heading."""
    if P[P_SENSE_GOAL] != 0.0:
        goal = W[3]
        return math.atan2(goal[1] - y, goal[0] - x)
    return heading


@nb.njit(cache=True)
def reset_core(W, P, S, start, noise, sense, obs):
    """Put the robot at ``start`` (x, y, theta), sense with the given noise, fill obs."""
    S[S_X] = start[0]
    S[S_Y] = start[1]
    S[S_THETA] = wrap_angle(start[2])
    sense_core(W, P, S[S_X], S[S_Y], zone_direction(W, P, S[S_X], S[S_Y], S[S_THETA]), noise, sense)
    S[S_GOAL] = sense[SENSE_GOAL]
    discretise(sense, P, obs)


@nb.njit(cache=True)
def reset(W, P, S, start, rng, noise, sense, obs):
    """reset_core with this sensing's noise drawn from ``rng`` (a numpy Generator)."""
    draw_noise(P, rng, noise)
    reset_core(W, P, S, start, noise, sense, obs)


@nb.njit(cache=True)
def step_core(W, P, S, action, noise, sense, obs):
    """One decision with pre-drawn noise: turn (actions 0..4) then move one step forward, or the
    back move (action 5: no turn, one step backwards along the heading); then sense, discretise
    and reward. Updates S, sense, obs in place. Returns (reward, collided, reached)."""
    if action < 0 or action > ACTION_BACK:
        raise ValueError("action must be 0..5")
    goal = W[3]
    x = S[S_X]
    y = S[S_Y]
    th = S[S_THETA]
    d0 = S[S_GOAL]
    ln = P[P_STEP]
    if action == ACTION_BACK:
        dx = -ln * math.cos(th)
        dy = -ln * math.sin(th)
    else:
        base = math.atan2(goal[1] - y, goal[0] - x) if P[P_FRAME] == FRAME_GOAL else th
        th = wrap_angle(base + TURNS[action])
        dx = ln * math.cos(th)
        dy = ln * math.sin(th)
    nx, ny, collided = move(W, P[P_RADIUS], x, y, dx, dy)
    S[S_X] = nx
    S[S_Y] = ny
    S[S_THETA] = th
    sense_core(W, P, nx, ny, zone_direction(W, P, nx, ny, th), noise, sense)
    d1 = sense[SENSE_GOAL]
    S[S_GOAL] = d1
    discretise(sense, P, obs)
    reached = d1 < P[P_GOAL_TOL]
    mid = min(sense[SENSE_ZONES], min(sense[SENSE_ZONES + 1], sense[SENSE_ZONES + 2]))
    return reward(mid, d0, d1, collided, reached, P[P_DS]), collided, reached


@nb.njit(cache=True)
def step(W, P, S, action, rng, noise, sense, obs):
    """step_core with this decision's noise drawn from ``rng`` (a numpy Generator)."""
    draw_noise(P, rng, noise)
    return step_core(W, P, S, action, noise, sense, obs)
