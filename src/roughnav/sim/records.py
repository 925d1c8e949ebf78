"""The records at the simulator's compiled boundary: what the numba kernels and the controller
take and fill, by name (no packed arrays read by index constants).

Immutable inputs are NamedTuples of floats and arrays (numba types them field by field, and
``@njit(cache=True)`` caches functions that take them):

* :class:`WorldRecord` -- obstacles, arena, goal and start of a :class:`roughnav.sim.world.World`
  (``World.pack()``);
* :class:`SimParams` -- the robot's body and sensors (``SimConfig.params()``);
* :class:`Noise` -- one sensing's random numbers (drawn by the caller, so that the Gymnasium env
  can draw them with numpy and the compiled learner with numba from the same Generator).

The mutable state of one robot is a numpy record of dtype :data:`ROBOT` (``new_robot()``), which
the kernels and the controller update in place by field name, and :class:`Sensing`, the buffers
the last sensing wrote. A numpy record is passed to numba by reference, so nothing is copied or
boxed per decision; an immutable NamedTuple state returned by every step costs a Python object
per call when the env steps from Python (measured: 2.2 us against 0.6 us per call).

This module imports numpy only.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: sonars per robot: three per zone, zones F, L, R
N_SONARS = 9
N_ZONES = 3


class WorldRecord(NamedTuple):
    """A world as the kernels read it. The arena's four sides are walls."""

    circles: np.ndarray  # float64 (n, 3): one row per circle, x, y, radius
    walls: np.ndarray  # float64 (m, 4): one row per thin wall segment, x1, y1, x2, y2
    xmin: float
    ymin: float
    xmax: float
    ymax: float
    goal_x: float  # centre of the goal square
    goal_y: float
    goal_half: float  # half of its side
    start_x: float
    start_y: float
    start_heading: float  # radians, left (counter-clockwise) positive


class SimParams(NamedTuple):
    """The robot's body, motion, sensors and reward, from :class:`roughnav.sim.config.SimConfig`.
    Angles in radians."""

    radius: float  # body radius
    step: float  # length of a forward (and of the back) move
    d_s: float  # minimal safe distance
    d_r: float  # sonar range, from the body surface
    goal_tol: float  # the goal is reached when the centre is closer than this to the square
    noise_std: float  # Gaussian range noise (0: off)
    dropout: float  # probability of a lost echo (0: off)
    turn_from_goal: bool  # the turns are relative to the goal bearing (else to the heading)
    zones_face_goal: bool  # the sonar ring faces the goal bearing (else the heading)
    cos_half: float  # cos and sin of half the beam width
    sin_half: float
    sonar_angles: np.ndarray  # float64 (9,): cone axes relative to the ring, order F F F L L L R R R
    safety_reward: bool  # eq. (6)'s -2 for a collision or closeness is in the reward


class Noise(NamedTuple):
    """One sensing's random numbers. Read only when the matching parameter is > 0."""

    uniform: np.ndarray  # float64 (9,): a drop-out when uniform[i] < dropout
    normal: np.ndarray  # float64 (9,): standard normals, scaled by noise_std

    @classmethod
    def zeros(cls) -> Noise:
        return cls(np.zeros(N_SONARS), np.zeros(N_SONARS))


class Sensing(NamedTuple):
    """What the last sensing wrote."""

    sonar: np.ndarray  # float64 (9,): readings from the body surface, in [0, d_r]
    zones: np.ndarray  # float64 (3,): zone minima F, L, R
    levels: np.ndarray  # int64 (4,): the paper's levels F, L, R, G (eqs. 4, 5)

    @classmethod
    def zeros(cls) -> Sensing:
        return cls(np.zeros(N_SONARS), np.zeros(N_ZONES), np.zeros(4, dtype=np.int64))


#: One robot's mutable state. The kernels write the pose and the state; the controller
#: (roughnav.sim.controller) writes the decision fields and its per-cycle memory.
ROBOT = np.dtype(
    [
        ("x", np.float64),
        ("y", np.float64),
        ("theta", np.float64),  # heading, radians in [-pi, pi), left positive
        ("goal_distance", np.float64),  # centre to goal square (0 inside)
        ("goal_bearing", np.float64),  # direction from the centre to the goal's centre, radians
        ("s", np.int64),  # flat discrete state ((F*4 + L)*4 + R)*4 + G of the last sensing
        # the decision in state s (the controller's)
        ("n_allowed", np.int64),  # how many of the five actions the shield allows
        ("forced", np.bool_),  # the next move is the back move, whatever is chosen
        ("reflex", np.bool_),  # ... because the last move of the five collided
        ("yielded", np.bool_),  # the shield gave way: everything forbidden, all allowed
        ("since_retreat", np.int64),  # decisions since the last retreat (saturates)
        ("last_move", np.int64),  # the move that led here (0..5; 6 at the start of a cycle)
        ("key", np.int64),  # the shield state's key (flat state for a table, sonar rules' key)
        ("forbid", np.int64),  # bits of the actions the rule shield forbids here (no fallback)
        ("row", np.int64),  # this robot's row of the controller's online memory
        ("backoffs", np.int64),  # back-offs this cycle, for the ``patient`` fallback
        # the ``patient`` fallback's loop breaker: the last (shield state, move) that led into
        # a state where everything is forbidden, and how often in a row
        ("loop_key", np.int64),
        ("loop_move", np.int64),
        ("loop_count", np.int64),
    ],
    align=True,
)


def new_robot() -> np.ndarray:
    """A zeroed robot: a one-element array of dtype :data:`ROBOT`; pass ``robot[0]`` to the
    kernels (a numpy record is passed by reference)."""
    return np.zeros(1, dtype=ROBOT)
