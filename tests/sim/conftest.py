"""Shared helpers for the simulator tests."""

from __future__ import annotations

import math

import pytest

from roughnav.sim import kernels as K
from roughnav.sim.config import SimConfig
from roughnav.sim.records import Noise, Sensing
from roughnav.sim.world import World


def empty_world(width: float = 10.0, height: float = 10.0, **kw) -> World:
    kw.setdefault("start", (5.0, 5.0, 0.0))
    kw.setdefault("goal", (width - 0.5, height - 0.5, 0.3))
    return World(width=width, height=height, **kw)


def readings(world: World, cfg: SimConfig, x: float, y: float, theta: float) -> Sensing:
    """Noise-free sonar readings and zone minima at a pose (the ring facing ``theta``)."""
    sensing = Sensing.zeros()
    K.sense_at(world.pack(), cfg.params(), x, y, theta, Noise.zeros(), sensing)
    return sensing


def point_segment_distance(px, py, ax, ay, bx, by) -> float:
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 == 0 else min(max(((px - ax) * dx + (py - ay) * dy) / l2, 0.0), 1.0)
    return math.hypot(px - (ax + t * dx), py - (ay + t * dy))


def _cross(ax, ay, bx, by) -> float:
    return ax * by - ay * bx


def segment_segment_distance(p, q, a, b) -> float:
    """Distance between segments pq and ab (0 if they cross)."""
    d1 = _cross(q[0] - p[0], q[1] - p[1], a[0] - p[0], a[1] - p[1])
    d2 = _cross(q[0] - p[0], q[1] - p[1], b[0] - p[0], b[1] - p[1])
    d3 = _cross(b[0] - a[0], b[1] - a[1], p[0] - a[0], p[1] - a[1])
    d4 = _cross(b[0] - a[0], b[1] - a[1], q[0] - a[0], q[1] - a[1])
    if d1 * d2 < 0 and d3 * d4 < 0:
        return 0.0
    return min(
        point_segment_distance(*p, *a, *b),
        point_segment_distance(*q, *a, *b),
        point_segment_distance(*a, *p, *q),
        point_segment_distance(*b, *p, *q),
    )


@pytest.fixture
def cfg() -> SimConfig:
    return SimConfig()
