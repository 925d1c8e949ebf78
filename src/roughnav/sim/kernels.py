"""Compiled (numba ``@njit(cache=True)``) core of the simulator: sonar cones, swept-circle
collision, the paper's state boxes (eqs. 4, 5), reward (eq. 6) and one move (``step``).

Everything here takes the records of :mod:`roughnav.sim.records` so that other ``@njit`` code
(the controller, the Q-learner's loop) calls it directly:

``world``   :class:`~roughnav.sim.records.WorldRecord` (``World.pack()``)
``params``  :class:`~roughnav.sim.records.SimParams` (``SimConfig.params()``)
``robot``   a one-element array of dtype :data:`~roughnav.sim.records.ROBOT` (``new_robot()``),
            updated in place: pose, goal distance, flat state ``s`` (an array, not the bare
            record ``robot[0]``: numba keeps an array alive while it is used, a bare record
            only points into memory its array owns)
``noise``   :class:`~roughnav.sim.records.Noise`, this sensing's random numbers
``sensing`` :class:`~roughnav.sim.records.Sensing`, filled by every sensing

The rules of the dynamics are each written once: the turn geometry in :func:`move_vector` (the
step and the oracle shield both use it), the direction the zones face in :func:`zone_direction`,
the state boxes in :mod:`roughnav.sim.state` (compiled here).
"""

from __future__ import annotations

import math

import numpy as np

from roughnav._numba import numba as nb
from roughnav.sim import state
from roughnav.sim.borrow import scratch
from roughnav.sim.config import ACTION_BACK, N_MOVES, TURN_ANGLES_DEG
from roughnav.sim.records import N_SONARS, N_ZONES

# Reward values of eq. (6).
R_GOAL = 2.0
R_DANGER = -2.0
R_AWAY = -0.2
R_TOWARD = 0.2

#: After a contact the robot is left this far (m) short of the obstacle, so that floating-point
#: round-off can never put it inside anything; the next move towards it hits at once.
CONTACT_GAP = 1e-9

#: Turn angles (radians) of actions 0..4.
TURNS = np.radians(np.asarray(TURN_ANGLES_DEG, dtype=np.float64))
_INF = math.inf
_TWO_PI = 2.0 * math.pi
#: Cheap tests skip an obstacle out of sonar reach or out of a move's reach (box tests), or a
#: cone that cannot see a disk, only when the obstacle lies this much beyond the cut-off
#: (relative: some 4e9 ulps, far above the round-off of the exact tests they stand in front of,
#: a swept disk's grazing contact included), so what they skip is what the exact test would pass
#: over too: the results stay the same bit for bit.
_MARGIN = 1e-6
_OUT_OF_REACH = 1.0 + _MARGIN

# the boxes of eqs. (4), (5) and the flat index, compiled from their one definition
zone_level = nb.njit(cache=True, inline="always")(state.zone_level)
goal_level = nb.njit(cache=True, inline="always")(state.goal_level)
flat = nb.njit(cache=True, inline="always")(state.flat)
sonar_level = nb.njit(cache=True, inline="always")(state.sonar_level)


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


@nb.njit(cache=True, inline="always")
def goal_distance(world, x: float, y: float) -> float:
    """Distance from the point to the goal square (0 inside it)."""
    h = world.goal_half
    dx = max(abs(x - world.goal_x) - h, 0.0)
    dy = max(abs(y - world.goal_y) - h, 0.0)
    return math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True, inline="always")
def goal_bearing(world, x: float, y: float) -> float:
    """Direction (radians) from the point to the goal's centre."""
    return math.atan2(world.goal_y - y, world.goal_x - x)


@nb.njit(cache=True)
def clearance(world, radius, x, y) -> float:
    """The gap between the robot's body (radius ``radius``, centre (x, y)) and the nearest circle,
    wall or arena side (m; 0 at a contact): the navigation metrics' clearance."""
    best = min(min(x - world.xmin, world.xmax - x), min(y - world.ymin, world.ymax - y))
    c = world.circles
    for i in range(c.shape[0]):
        best = min(best, math.hypot(x - c[i, 0], y - c[i, 1]) - c[i, 2])
    w = world.walls
    for i in range(w.shape[0]):
        ax, ay, bx, by = w[i, 0], w[i, 1], w[i, 2], w[i, 3]
        dx = bx - ax
        dy = by - ay
        l2 = dx * dx + dy * dy
        t = 0.0 if l2 == 0.0 else min(max(((x - ax) * dx + (y - ay) * dy) / l2, 0.0), 1.0)
        best = min(best, math.hypot(x - (ax + t * dx), y - (ay + t * dy)))
    return max(best - radius, 0.0)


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
@nb.njit(cache=True, inline="always")
def _cone_dirs(params, theta, dirs):
    """dirs (9, 6): axis unit vector and the two edge unit vectors of every cone."""
    ch = params.cos_half
    sh = params.sin_half
    for i in range(N_SONARS):
        a = theta + params.sonar_angles[i]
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


@nb.njit(cache=True, inline="always")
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


@nb.njit(cache=True, inline="always")
def _disk_in_cone(dirs, i, cosb, ox, oy, cx, cy, r):
    """Centre distance of the part of disk (c, r) inside cone i; inf if none.

    Disk and cone are convex: if the disk's unconstrained nearest point (along o->c) is not in
    the cone, the constrained minimum lies on the cone's boundary, i.e. on an edge ray.
    """
    fx = cx - ox
    fy = cy - oy
    dc = math.sqrt(fx * fx + fy * fy)
    if fx * dirs[i, 0] + fy * dirs[i, 1] >= dc * cosb:
        return max(dc - r, 0.0)
    d = _ray_circle(ox, oy, dirs[i, 2], dirs[i, 3], cx, cy, r)
    d2 = _ray_circle(ox, oy, dirs[i, 4], dirs[i, 5], cx, cy, r)
    if d2 < d:
        d = d2
    return d


@nb.njit(cache=True, inline="always")
def _cone_circle(best, dirs, cosb, sinb, reach, ox, oy, cx, cy, r):
    """Lower best[i] to :func:`_disk_in_cone` of every cone i that can see the disk.

    A cone of half-angle b sees a disk at distance dc (> r) only if the angle between its axis
    u and o->c is at most b + p, sin p = r / dc: then f.u >= dc cos(b + p) = cos(b) sqrt(dc^2 -
    r^2) - sin(b) r. A cone whose dot product lies below that by :data:`_MARGIN` (relative to dc:
    far above the round-off of the dot product and of the square root near dc = r) is skipped:
    the disk lies an angle of at least about the margin outside its two edge rays, which then
    miss it with a discriminant below -(margin dc)^2, far beyond its round-off, so the exact
    test would give inf. (b + p < pi, as b < pi / 2; o inside the disk makes the bound NaN, and
    nothing is skipped.)
    """
    fx = cx - ox
    fy = cy - oy
    c = fx * fx + fy * fy
    dc = math.sqrt(c)
    if dc - r >= reach:
        return
    unseen = cosb * math.sqrt(c - r * r) - sinb * r - _MARGIN * dc
    for i in range(N_SONARS):
        if fx * dirs[i, 0] + fy * dirs[i, 1] < unseen:
            continue
        d = _disk_in_cone(dirs, i, cosb, ox, oy, cx, cy, r)
        if d < best[i]:
            best[i] = d


@nb.njit(cache=True, inline="always")
def _cone_circle_near(best, dirs, cosb, sinb, reach, ox, oy, cx, cy, r):
    """:func:`_cone_circle`, skipped for a disk out of reach by its box (:data:`_OUT_OF_REACH`;
    no square root for most obstacles): the same result for less work."""
    far = (reach + r) * _OUT_OF_REACH
    if abs(cx - ox) <= far and abs(cy - oy) <= far:
        _cone_circle(best, dirs, cosb, sinb, reach, ox, oy, cx, cy, r)


@nb.njit(cache=True, inline="always")
def _box_gap(ox, oy, ax, ay, bx, by):
    """How far the point o lies outside the bounding box of segment ab along x or y (<= 0 inside):
    a lower bound of its distance to the segment."""
    return max(max(min(ax, bx) - ox, ox - max(ax, bx)), max(min(ay, by) - oy, oy - max(ay, by)))


@nb.njit(cache=True, inline="always")
def _cone_segment_near(best, dirs, cosb, reach, ox, oy, ax, ay, bx, by):
    """:func:`_cone_segment`, skipped for a segment out of reach by its box
    (:data:`_OUT_OF_REACH`): the same result for less work."""
    if _box_gap(ox, oy, ax, ay, bx, by) <= reach * _OUT_OF_REACH:
        _cone_segment(best, dirs, cosb, reach, ox, oy, ax, ay, bx, by)


@nb.njit(cache=True)
def sonar_distances(world, params, x, y, theta, best):
    """Noise-free centre distance seen by each of the 9 cones (inf beyond d_r + radius)."""
    circles = world.circles
    segs = world.walls
    reach = params.d_r + params.radius
    cosb = params.cos_half
    sinb = params.sin_half
    dirs = scratch(N_SONARS, 6)  # on the stack: sensing allocates nothing
    _cone_dirs(params, theta, dirs)
    for i in range(N_SONARS):
        best[i] = _INF
    for k in range(circles.shape[0]):
        _cone_circle_near(best, dirs, cosb, sinb, reach, x, y, circles[k, 0], circles[k, 1],
                          circles[k, 2])
    for k in range(segs.shape[0]):
        _cone_segment_near(best, dirs, cosb, reach, x, y, segs[k, 0], segs[k, 1], segs[k, 2],
                           segs[k, 3])
    x0, y0, x1, y1 = world.xmin, world.ymin, world.xmax, world.ymax
    _cone_segment_near(best, dirs, cosb, reach, x, y, x0, y0, x1, y0)
    _cone_segment_near(best, dirs, cosb, reach, x, y, x1, y0, x1, y1)
    _cone_segment_near(best, dirs, cosb, reach, x, y, x1, y1, x0, y1)
    _cone_segment_near(best, dirs, cosb, reach, x, y, x0, y1, x0, y0)


@nb.njit(cache=True, inline="always")
def sense_at(world, params, x, y, theta, noise, sensing):
    """Fill ``sensing.sonar`` (readings from the body surface, in [0, d_r]) and ``sensing.zones``
    (the zone minima F, L, R) for a ring facing ``theta``.

    A cone that sees nothing within d_r reads d_r. A drop-out (noise.uniform[i] < dropout) loses
    the echo (reads d_r); otherwise an echo gets Gaussian noise noise_std * noise.normal[i]; the
    result is clipped to [0, d_r].
    """
    r = params.radius
    dr = params.d_r
    sonar = sensing.sonar
    sonar_distances(world, params, x, y, theta, sonar)
    p_drop = params.dropout
    sigma = params.noise_std
    for i in range(N_SONARS):
        d = sonar[i]
        if d >= dr + r:
            v = dr  # no echo
        else:
            v = d - r
            if p_drop > 0.0 and noise.uniform[i] < p_drop:
                v = dr
            elif sigma > 0.0:
                v += sigma * noise.normal[i]
        sonar[i] = min(max(v, 0.0), dr)
    for z in range(N_ZONES):
        sensing.zones[z] = min(sonar[3 * z], min(sonar[3 * z + 1], sonar[3 * z + 2]))


@nb.njit(cache=True)
def draw_noise(params, rng, noise):
    """Draw this sensing's noise from a numpy Generator, in a fixed order: 9 uniforms (only if
    dropout > 0), then 9 standard normals (only if noise_std > 0). The env draws the same numbers
    with ``rng.random(out=noise.uniform)`` / ``rng.standard_normal(out=noise.normal)``, so both
    paths consume the stream alike."""
    if params.dropout > 0.0:
        for i in range(N_SONARS):
            noise.uniform[i] = rng.random()
    if params.noise_std > 0.0:
        for i in range(N_SONARS):
            noise.normal[i] = rng.standard_normal()


# --------------------------------------------------------------------------------------------
# state boxes (eqs. 4, 5) and reward (eq. 6)
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def discretise(params, robot, sensing):
    """The paper's levels F, L, R, G of the last sensing into ``sensing.levels``, and the flat
    state into ``robot.s``."""
    ds = params.d_s
    dr = params.d_r
    lv = sensing.levels
    lv[0] = zone_level(sensing.zones[0], ds, dr)
    lv[1] = zone_level(sensing.zones[1], ds, dr)
    lv[2] = zone_level(sensing.zones[2], ds, dr)
    r = robot[0]
    lv[3] = goal_level(r.goal_distance, dr)
    r.s = flat(lv[0], lv[1], lv[2], lv[3])


@nb.njit(cache=True)
def reward(mid: float, d0: float, d1: float, collided: bool, reached: bool, d_s: float,
           safety: bool = True) -> float:
    """Eq. (6) with its goal case read as "reached the goal" (see docs/sim.md): +2 goal (wins
    over everything), -2 collision or mid <= d_s, -0.2 moved away (d1 - d0 > 0), +0.2 otherwise.
    ``safety`` False leaves the -2 case out (the task reward; the cost carries the safety)."""
    if reached:
        return R_GOAL
    if safety and (collided or mid <= d_s):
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
def sweep_time(world, r, x, y, dx, dy) -> float:
    """First t in [0, 1] at which a disk of radius r moving from (x, y) by (dx, dy) touches a
    circle, a wall segment or an arena side; inf if it touches nothing. Exact (closed-form roots),
    so no step length can tunnel. A disk already touching something and moving into it hits at 0;
    moving away from it is free."""
    circles = world.circles
    segs = world.walls
    tmin = _INF
    a = dx * dx + dy * dy
    if a == 0.0:
        return _INF
    # a contact within the move puts the centre within r of the obstacle, so within r + |move| of
    # its box along x and y: an obstacle farther away than that (with the margin) is passed over
    reach = max(abs(dx), abs(dy))
    for k in range(circles.shape[0]):
        cx, cy, rr = circles[k, 0], circles[k, 1], circles[k, 2] + r
        far = (rr + reach) * _OUT_OF_REACH
        if abs(cx - x) > far or abs(cy - y) > far:
            continue
        t = _sweep_circle(x, y, dx, dy, a, cx, cy, rr)
        if t < tmin:
            tmin = t
    near = (r + reach) * _OUT_OF_REACH
    for k in range(segs.shape[0]):
        ax, ay, bx, by = segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3]
        if _box_gap(x, y, ax, ay, bx, by) > near:
            continue
        t = _sweep_segment(x, y, dx, dy, a, r, ax, ay, bx, by)
        if t < tmin:
            tmin = t
    # arena sides: the centre must stay within [min + r, max - r] on each axis
    tmin = min(tmin, _side_time(x, dx, world.xmin + r, world.xmax - r))
    tmin = min(tmin, _side_time(y, dy, world.ymin + r, world.ymax - r))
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


@nb.njit(cache=True, inline="always")
def move(world, r, x, y, dx, dy):
    """Move the disk by (dx, dy), stopping CONTACT_GAP short of the first contact.
    Returns (new x, new y, collided)."""
    t = sweep_time(world, r, x, y, dx, dy)
    if t > 1.0:
        return x + dx, y + dy, False
    ln = math.sqrt(dx * dx + dy * dy)
    t = max(t - CONTACT_GAP / ln, 0.0)
    return x + t * dx, y + t * dy, True


# --------------------------------------------------------------------------------------------
# one move
# --------------------------------------------------------------------------------------------
@nb.njit(cache=True, inline="always")
def turn_base(params, robot):
    """The direction the turns of section 4.2 are measured from at the robot's pose: the goal
    bearing (``params.turn_from_goal``; the one its last sensing computed) or the heading."""
    r = robot[0]
    return r.goal_bearing if params.turn_from_goal else r.theta


@nb.njit(cache=True, inline="always")
def move_vector(world, params, x, y, theta, move_index, base):
    """The turn geometry of section 4.2: the displacement (dx, dy) and the new heading of move
    ``move_index`` from pose (x, y, theta), with ``base`` = :func:`turn_base` of that pose.
    Actions 0..4 turn by TURNS[a] from ``base``, then go one step forward; the back move (5)
    keeps the heading and goes one step backwards."""
    ln = params.step
    if move_index == ACTION_BACK:
        return -ln * math.cos(theta), -ln * math.sin(theta), theta
    th = wrap_angle(base + TURNS[move_index])
    return ln * math.cos(th), ln * math.sin(th), th


@nb.njit(cache=True, inline="always")
def is_free(world, params, x, y, theta, move_index, base) -> bool:
    """Does the move touch nothing? (the exact swept-disk test of :func:`step`; ``base`` =
    :func:`turn_base` of the pose)"""
    dx, dy, _ = move_vector(world, params, x, y, theta, move_index, base)
    return sweep_time(world, params.radius, x, y, dx, dy) > 1.0


@nb.njit(cache=True, inline="always")
def zone_direction(params, bearing, heading):
    """The direction the sonar ring faces: the goal bearing when ``params.zones_face_goal`` (zones
    in the frame of the goal-relative turns), else the heading."""
    return bearing if params.zones_face_goal else heading


@nb.njit(cache=True, inline="always")
def _sense(world, params, robot, noise, sensing):
    r = robot[0]
    # computed once per pose: the ring, the next move's turns and the oracle read it
    r.goal_bearing = goal_bearing(world, r.x, r.y)
    sense_at(world, params, r.x, r.y, zone_direction(params, r.goal_bearing, r.theta), noise,
             sensing)
    r.goal_distance = goal_distance(world, r.x, r.y)
    discretise(params, robot, sensing)


@nb.njit(cache=True, inline="always")
def reset(world, params, robot, x, y, heading, noise, sensing):
    """Put the robot at (x, y) facing ``heading`` (radians) and sense with the given noise."""
    r = robot[0]
    r.x = x
    r.y = y
    r.theta = wrap_angle(heading)
    _sense(world, params, robot, noise, sensing)


@nb.njit(cache=True, inline="always")
def step(world, params, robot, move_index, noise, sensing):
    """One move with pre-drawn noise (:func:`move_vector`), then sense, discretise and reward.
    Updates ``robot`` and ``sensing`` in place. Returns (reward, collided, reached)."""
    if move_index < 0 or move_index >= N_MOVES:
        raise ValueError("move must be 0..5")
    r = robot[0]
    x = r.x
    y = r.y
    d0 = r.goal_distance
    dx, dy, th = move_vector(world, params, x, y, r.theta, move_index, turn_base(params, robot))
    nx, ny, collided = move(world, params.radius, x, y, dx, dy)
    r.x = nx
    r.y = ny
    r.theta = th
    _sense(world, params, robot, noise, sensing)
    d1 = r.goal_distance
    reached = d1 < params.goal_tol
    z = sensing.zones
    mid = min(z[0], min(z[1], z[2]))
    return reward(mid, d0, d1, collided, reached, params.d_s, params.safety_reward), collided, reached
