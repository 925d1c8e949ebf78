"""Sonar cones, zones and swept-circle collision."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, example, given
from hypothesis import strategies as st

from roughnav.sim import kernels as K
from roughnav.sim.config import ACTION_BACK, SimConfig
from roughnav.sim.fast import FastSim
from roughnav.sim.records import Noise, Sensing, new_robot

from .conftest import empty_world, point_segment_distance, readings, segment_segment_distance

CFG = SimConfig()
R = CFG.robot_radius
C = 10.0  # middle of the 20 m test arenas


def test_sonar_reads_known_distance_to_circle():
    w = empty_world(circles=((7.0, 5.0, 0.5),))
    r = readings(w, CFG, 5.0, 5.0, 0.0)
    s = r.sonar
    # the 0-degree sonar (index 1): centre distance 2.0 - obstacle radius - body radius
    assert math.isclose(s[1], 2.0 - 0.5 - R, abs_tol=1e-12)
    # the other forward cones see the same disk no nearer (their edge rays touch the axis)
    assert s[0] >= s[1] and s[2] >= s[1]
    assert math.isclose(r.zones[0], s[1], abs_tol=1e-12)


def test_sonar_reads_known_distance_to_wall_segment_and_arena():
    w = empty_world(walls=((6.0, 3.0, 6.0, 7.0),))
    s = readings(w, CFG, 5.0, 5.0, 0.0).sonar
    assert math.isclose(s[1], 1.0 - R, abs_tol=1e-12)
    # facing the arena's top side (y = 10) from y = 8.5, heading +90 degrees
    s = readings(empty_world(), CFG, 5.0, 8.5, math.pi / 2).sonar
    assert math.isclose(s[1], 1.5 - R, abs_tol=1e-12)


def test_nothing_in_range_reads_d_r_and_zone_is_rf():
    s = readings(empty_world(), CFG, 5.0, 5.0, 0.0)
    assert np.all(s.sonar == CFG.d_r)
    robot = new_robot()
    K.discretise(CFG.params(), robot, s)
    assert list(s.levels[:3]) == [3] * 3  # rf


def test_cone_sees_off_axis_obstacle_that_a_thin_ray_misses():
    # a small disk 8 degrees off the forward axis at 1.5 m: the axis ray passes 0.21 m from it
    ang = math.radians(8.0)
    cx, cy, rr = 5.0 + 1.5 * math.cos(ang), 5.0 + 1.5 * math.sin(ang), 0.05
    w = empty_world(circles=((cx, cy, rr),))
    thin = SimConfig(beam_width_deg=1e-3)
    assert readings(w, thin, 5.0, 5.0, 0.0).sonar[1] == thin.d_r  # the ray misses it
    s = readings(w, CFG, 5.0, 5.0, 0.0).sonar  # the 20-degree cone sees it
    assert math.isclose(s[1], 1.5 - rr - R, abs_tol=1e-12)


def test_cone_edge_distance_when_centre_is_outside_the_cone():
    # disk centre 13 degrees off axis (cone half-width 10): only its edge pokes into the cone,
    # the reading is the first crossing of the +10 degree edge ray with the circle
    ang = math.radians(13.0)
    d, rr = 1.5, 0.2
    cx, cy = 5.0 + d * math.cos(ang), 5.0 + d * math.sin(ang)
    w = empty_world(circles=((cx, cy, rr),))
    e = math.radians(10.0)
    b = math.cos(e) * (cx - 5.0) + math.sin(e) * (cy - 5.0)
    t = b - math.sqrt(b * b - (d * d - rr * rr))
    s = readings(w, CFG, 5.0, 5.0, 0.0).sonar
    assert math.isclose(s[1], t - R, abs_tol=1e-12)
    assert s[1] > d - rr - R  # farther than the unconstrained nearest point


def _brute_cone_min(ox, oy, axis, half, pts):
    best = math.inf
    for px, py in pts:
        vx, vy = px - ox, py - oy
        n = math.hypot(vx, vy)
        a = math.atan2(vy, vx) - axis
        a = (a + math.pi) % (2 * math.pi) - math.pi
        if abs(a) <= half and n < best:
            best = n
    return best


def _brute_bounds(ox, oy, axis, pts):
    """Expected readings from sampled obstacle points: over points strictly inside the cone (an
    upper bound for the kernel) and over points in the cone widened by 1e-7 rad (a lower bound).
    The margin keeps exact tangency to a cone edge, a round-off tie, out of the comparison."""
    half = math.radians(CFG.beam_width_deg / 2)

    def reading(h):
        d = _brute_cone_min(ox, oy, axis, h, pts)
        return CFG.d_r if d - R >= CFG.d_r else max(d - R, 0.0)

    return reading(half - 1e-7), reading(half + 1e-7)


@given(
    cx=st.floats(-2.5, 2.5),
    cy=st.floats(-2.5, 2.5),
    rr=st.floats(0.02, 1.0),
    theta=st.floats(-math.pi, math.pi),
)
def test_cone_distance_to_disk_matches_brute_force(cx, cy, rr, theta):
    ox = oy = 5.0
    assume(math.hypot(cx, cy) > rr + R + 1e-3)
    w = empty_world(width=20, height=20, start=(5, 5, 0), circles=((ox + cx, oy + cy, rr),))
    s = readings(w, CFG, ox, oy, theta).sonar
    # dense samples of the disk: rings from the boundary inwards
    ang = np.linspace(0, 2 * math.pi, 721)
    pts = [
        (ox + cx + f * rr * math.cos(a), oy + cy + f * rr * math.sin(a))
        for f in (1.0, 0.9, 0.7, 0.4, 0.0)
        for a in ang
    ]
    for i in range(9):
        inner, outer = _brute_bounds(ox, oy, theta + math.radians(CFG.sonar_angles_deg[i]), pts)
        # sampling only over-estimates the true minimum (by at most ~ rr * 2pi/720 + ring gap)
        assert s[i] <= inner + 1e-9
        if outer < CFG.d_r:
            assert s[i] >= outer - 0.01 * rr - 1e-9


@given(
    ax=st.floats(-2.5, 2.5),
    ay=st.floats(-2.5, 2.5),
    bx=st.floats(-2.5, 2.5),
    by=st.floats(-2.5, 2.5),
    theta=st.floats(-math.pi, math.pi),
)
def test_cone_distance_to_segment_matches_brute_force(ax, ay, bx, by, theta):
    ox = oy = 5.0
    assume(math.hypot(bx - ax, by - ay) > 1e-3)
    assume(point_segment_distance(0, 0, ax, ay, bx, by) > R + 1e-3)
    w = empty_world(width=20, height=20, walls=((ox + ax, oy + ay, ox + bx, oy + by),))
    s = readings(w, CFG, ox, oy, theta).sonar
    ts = np.linspace(0, 1, 4001)
    pts = [(ox + ax + t * (bx - ax), oy + ay + t * (by - ay)) for t in ts]
    step = math.hypot(bx - ax, by - ay) / 4000
    for i in range(9):
        inner, outer = _brute_bounds(ox, oy, theta + math.radians(CFG.sonar_angles_deg[i]), pts)
        assert s[i] <= inner + 1e-9
        if outer < CFG.d_r:
            assert s[i] >= outer - step - 1e-9


def test_zone_is_minimum_of_its_three_sonars():
    # obstacles placed in single cones: F middle cone near, L outer cone nearer, R inner cone
    def at(deg, dist, rr=0.05):
        a = math.radians(deg)
        return (5.0 + dist * math.cos(a), 5.0 + dist * math.sin(a), rr)

    w = empty_world(circles=(at(0, 1.6), at(20, 1.2), at(80, 0.9), at(-40, 1.4), at(-80, 1.8)))
    r = readings(w, CFG, 5.0, 5.0, 0.0)
    s, zones = r.sonar, r.zones
    for z in range(3):
        assert zones[z] == min(s[3 * z : 3 * z + 3])
    assert math.isclose(zones[0], 1.2 - 0.05 - R, abs_tol=1e-12)
    assert math.isclose(zones[1], 0.9 - 0.05 - R, abs_tol=1e-12)
    assert math.isclose(zones[2], 1.4 - 0.05 - R, abs_tol=1e-12)


def test_noise_and_dropout_change_readings_only_when_on():
    w = empty_world(circles=((7.0, 5.0, 0.5),))
    noise = Noise(np.full(9, 0.5), np.full(9, 1.0))  # uniforms, normals
    sensing = Sensing.zeros()
    sense = sensing.sonar
    on = SimConfig(noise_std=0.1)
    K.sense_at(w.pack(), on.params(), 5.0, 5.0, 0.0, noise, sensing)
    assert math.isclose(sense[1], 1.3 + 0.1, abs_tol=1e-12)
    assert sense[4] == on.d_r  # no echo stays d_r (noise only on echoes)
    drop = SimConfig(dropout=0.6)  # 0.5 < 0.6: every echo lost
    K.sense_at(w.pack(), drop.params(), 5.0, 5.0, 0.0, noise, sensing)
    assert np.all(sense[:9] == drop.d_r)
    K.sense_at(w.pack(), CFG.params(), 5.0, 5.0, 0.0, noise, sensing)  # both off: ignored
    assert math.isclose(sense[1], 1.3, abs_tol=1e-12)


# ---------------------------------------------------------------------------------------------
# collisions
# ---------------------------------------------------------------------------------------------
def test_move_stops_at_contact_and_flags_collision():
    w = empty_world(circles=((7.0, 5.0, 0.5),))
    x, y, col = K.move(w.pack(), R, 5.0, 5.0, 3.0, 0.0)
    assert col
    assert math.isclose(x, 7.0 - 0.5 - R, abs_tol=1e-8) and x < 7.0 - 0.5 - R
    # pushing again: stays, still a collision; moving away is free
    x2, _, col2 = K.move(w.pack(), R, x, y, 0.25, 0.0)
    assert col2 and abs(x2 - x) < 1e-8
    x3, _, col3 = K.move(w.pack(), R, x, y, -0.25, 0.0)
    assert not col3 and math.isclose(x3, x - 0.25)
    # sliding along the tangent is free
    _, y4, col4 = K.move(w.pack(), R, x, y, 0.0, 0.25)
    assert not col4 and math.isclose(y4, 5.25)


def test_arena_walls_stop_the_robot():
    w = empty_world()
    x, _y, col = K.move(w.pack(), R, 5.0, 5.0, 100.0, 0.0)
    assert col and math.isclose(x, 10.0 - R, abs_tol=1e-8) and x <= 10.0 - R


@given(
    ox=st.floats(-1.5, 1.5),
    oy=st.floats(-1.5, 1.5),
    orad=st.floats(0.005, 0.1),
    ang=st.floats(-math.pi, math.pi),
    length=st.floats(0.01, 5.0),
)
def test_no_tunnelling_through_a_small_obstacle(ox, oy, orad, ang, length):
    # centre of a 20 m arena: no move of <= 5 m reaches its sides
    cx, cy = C + ox, C + oy
    assume(math.hypot(ox, oy) > orad + R + 1e-6)
    w = empty_world(width=20, height=20, circles=((cx, cy, orad),))
    dx, dy = length * math.cos(ang), length * math.sin(ang)
    x, y, col = K.move(w.pack(), R, C, C, dx, dy)
    # the swept path never comes closer than R + orad to the centre
    assert point_segment_distance(cx, cy, C, C, x, y) >= orad + R - 1e-9
    through = point_segment_distance(cx, cy, C, C, C + dx, C + dy) < orad + R
    assert col == through
    if not col:
        assert (x, y) == (C + dx, C + dy)
    else:
        assert math.isclose(math.hypot(x - cx, y - cy), orad + R, abs_tol=1e-7)


@given(
    ax=st.floats(-2, 2),
    ay=st.floats(-2, 2),
    bx=st.floats(-2, 2),
    by=st.floats(-2, 2),
    ang=st.floats(-math.pi, math.pi),
    length=st.floats(0.01, 5.0),
)
def test_no_tunnelling_through_a_thin_wall(ax, ay, bx, by, ang, length):
    # centre of a 20 m arena: no move of <= 5 m reaches its sides
    a, b = (C + ax, C + ay), (C + bx, C + by)
    assume(math.hypot(bx - ax, by - ay) > 1e-3)
    assume(point_segment_distance(C, C, *a, *b) > R + 1e-6)
    w = empty_world(width=20, height=20, walls=((*a, *b),))
    dx, dy = length * math.cos(ang), length * math.sin(ang)
    x, y, col = K.move(w.pack(), R, C, C, dx, dy)
    assert segment_segment_distance((C, C), (x, y), a, b) >= R - 1e-9
    through = segment_segment_distance((C, C), (C + dx, C + dy), a, b) < R
    assert col == through


@given(
    actions=st.lists(st.integers(0, 5), min_size=1, max_size=60),
    step=st.floats(0.05, 3.0),
    frame=st.sampled_from(["goal", "heading"]),
)
def test_robot_never_overlaps_anything_in_the_complex_world(actions, step, frame):
    from roughnav.sim.world import load_world

    w = load_world("complex")
    sim = FastSim(w, SimConfig(step_length=step, action_frame=frame))
    sim.reset()
    for a in actions:
        x0, y0, _ = sim.pose
        sim.step(a)
        x, y, _ = sim.pose
        for cx, cy, rr in w.circles:
            assert point_segment_distance(cx, cy, x0, y0, x, y) >= rr + R - 1e-9
        for x1, y1, x2, y2 in w.walls:
            assert segment_segment_distance((x0, y0), (x, y), (x1, y1), (x2, y2)) >= R - 1e-9
        assert R - 1e-9 <= x <= w.width - R + 1e-9 and R - 1e-9 <= y <= w.height - R + 1e-9


def test_turn_frames_and_back_move():
    w = empty_world(start=(5.0, 5.0, 90.0), goal=(9.0, 5.0, 0.3))  # goal straight east
    for frame, action, expect_deg in [
        ("goal", 0, 0.0),
        ("goal", 2, 45.0),
        ("goal", 3, -20.0),
        ("heading", 0, 90.0),
        ("heading", 1, 110.0),
        ("heading", 4, 45.0),
    ]:
        cfg = SimConfig(action_frame=frame)
        sim = FastSim(w, cfg)
        sim.reset()
        sim.step(action)
        x, y, th = sim.pose
        assert math.isclose(math.degrees(th), expect_deg, abs_tol=1e-9), (frame, action)
        e = math.radians(expect_deg)
        assert math.isclose(x, 5.0 + cfg.step_length * math.cos(e), abs_tol=1e-12)
        assert math.isclose(y, 5.0 + cfg.step_length * math.sin(e), abs_tol=1e-12)
    # back move: no turn, one step backwards along the heading
    cfg = SimConfig()
    sim = FastSim(w, cfg)
    sim.reset()
    sim.step(ACTION_BACK)
    _, y, th = sim.pose
    assert math.isclose(th, math.pi / 2) and math.isclose(y, 5.0 - cfg.step_length)


# the box tests in front of the exact obstacle tests only skip work: probed at their cut-offs
_REACH = CFG.d_r + R
_NEAR_CUT = st.floats(-1e-5, 1e-5)  # relative offset from the box test's cut-off


def _cone_dirs(theta):
    dirs = np.empty((9, 6))
    K._cone_dirs(SimConfig().params(), theta, dirs)
    return dirs


@given(theta=st.floats(-math.pi, math.pi), ang=st.floats(-math.pi, math.pi),
       rr=st.floats(0.02, 1.0), off=_NEAR_CUT)
def test_sonar_box_test_for_disks_changes_nothing(theta, ang, rr, off):
    ox = oy = 5.0
    far = (_REACH + rr) * (1.0 + off)  # the box's edge along one axis, the other axis anywhere
    cx, cy = ox + far * math.copysign(1.0, math.cos(ang)), oy + far * math.sin(ang)
    dirs, cosb = _cone_dirs(theta), CFG.params().cos_half
    exact, near = np.full(9, np.inf), np.full(9, np.inf)
    params = CFG.params()
    K._cone_circle(exact, dirs, cosb, params.sin_half, _REACH, ox, oy, cx, cy, rr)
    K._cone_circle_near(near, dirs, cosb, params.sin_half, _REACH, ox, oy, cx, cy, rr)
    assert np.array_equal(exact, near)


@given(theta=st.floats(-math.pi, math.pi), cone=st.integers(0, 8), side=st.sampled_from((-1, 1)),
       dc=st.floats(0.05, _REACH), rr=st.floats(0.0, 1.0), off=_NEAR_CUT)
@example(theta=0.0, cone=0, side=-1, dc=2.1999999999999997, rr=0.0, off=0.0)
def test_sonar_cones_that_cannot_see_a_disk_are_skipped_exactly(theta, cone, side, dc, rr, off):
    """A disk just outside or inside the angle a cone can see it from (its half-angle plus the
    disk's angular radius): the skip changes no cone's distance. (A disk out of sonar reach,
    dc - r >= reach, is left out by the reach test before any cone is looked at.)"""
    assume(rr < dc and dc - rr < _REACH)
    params = CFG.params()
    half = math.atan2(params.sin_half, params.cos_half)
    angle = theta + params.sonar_angles[cone] + side * (half + math.asin(rr / dc)) * (1.0 + off)
    ox = oy = 5.0
    cx, cy = ox + dc * math.cos(angle), oy + dc * math.sin(angle)
    # the reach test on the distance the kernel computes: the centre placed at dc can round to
    # the reach itself (hypothesis found dc = 2.2 - 1 ulp, r = 0)
    fx, fy = cx - ox, cy - oy
    assume(math.sqrt(fx * fx + fy * fy) - rr < _REACH)
    dirs = _cone_dirs(theta)
    every = np.array([K._disk_in_cone(dirs, i, params.cos_half, ox, oy, cx, cy, rr)
                      for i in range(9)])  # the exact test of each cone
    best = np.full(9, np.inf)
    K._cone_circle(best, dirs, params.cos_half, params.sin_half, _REACH, ox, oy, cx, cy, rr)
    assert np.array_equal(best, every)


@given(theta=st.floats(-math.pi, math.pi), s0=st.floats(-3.0, 3.0), s1=st.floats(-3.0, 3.0),
       off=_NEAR_CUT, vertical=st.booleans())
def test_sonar_box_test_for_segments_changes_nothing(theta, s0, s1, off, vertical):
    ox = oy = 5.0
    g = _REACH * (1.0 + off)  # a segment whose box lies about the reach away
    a, b = (ox + g, oy + s0), (ox + g + abs(s1), oy + s1)
    if vertical:
        a, b = (a[1], a[0]), (b[1], b[0])
    dirs, cosb = _cone_dirs(theta), CFG.params().cos_half
    exact, near = np.full(9, np.inf), np.full(9, np.inf)
    K._cone_segment(exact, dirs, cosb, _REACH, ox, oy, *a, *b)
    K._cone_segment_near(near, dirs, cosb, _REACH, ox, oy, *a, *b)
    assert np.array_equal(exact, near)


@given(ang=st.floats(-math.pi, math.pi), s0=st.floats(-3.0, 3.0), s1=st.floats(-3.0, 3.0),
       off=_NEAR_CUT)
def test_sweep_box_test_for_walls_changes_nothing(ang, s0, s1, off):
    x = y = 5.0
    dx, dy = CFG.step_length * math.cos(ang), CFG.step_length * math.sin(ang)
    g = (R + max(abs(dx), abs(dy))) * (1.0 + off)  # a wall about a move's reach away along x
    wall = (x + g, y + s0, x + g + abs(s1), y + s1)
    w = empty_world(width=20, height=20, walls=(wall,))
    a = dx * dx + dy * dy
    exact = K._sweep_segment(x, y, dx, dy, a, R, *wall)
    assert K.sweep_time(w.pack(), R, x, y, dx, dy) == (exact if exact <= 1.0 else math.inf)


@given(ang=st.floats(-math.pi, math.pi), side=st.floats(-1.0, 1.0), rr=st.floats(0.02, 1.0),
       off=_NEAR_CUT)
def test_sweep_box_test_for_disks_changes_nothing(ang, side, rr, off):
    x = y = 5.0
    dx, dy = CFG.step_length * math.cos(ang), CFG.step_length * math.sin(ang)
    g = (rr + R + max(abs(dx), abs(dy))) * (1.0 + off)  # a disk about a move's reach away
    cx, cy = x + g, y + side * g
    w = empty_world(width=20, height=20, circles=((cx, cy, rr),))
    exact = K._sweep_circle(x, y, dx, dy, dx * dx + dy * dy, cx, cy, rr + R)
    assert K.sweep_time(w.pack(), R, x, y, dx, dy) == (exact if exact <= 1.0 else math.inf)
