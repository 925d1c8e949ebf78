"""The fast path of the physics: compiled multi-step runners and :class:`FastSim`, a thin Python
holder of one robot's records (the Gymnasium env steps through it, so both give identical
trajectories).

These run the kernels' moves only (no shield, reflex or fallback: that is the controller's,
:mod:`roughnav.sim.controller`). From another ``@numba.njit`` function call
:func:`roughnav.sim.kernels.reset` / :func:`roughnav.sim.kernels.step` directly (docs/sim.md).
"""

from __future__ import annotations

import numpy as np

from roughnav._numba import numba as nb
from roughnav.sim import kernels as K
from roughnav.sim.config import N_ACTIONS, SimConfig
from roughnav.sim.records import (
    N_SONARS,
    N_ZONES,
    ROBOT,
    Noise,
    Sensing,
    SimParams,
    WorldRecord,
    new_robot,
)
from roughnav.sim.world import World


@nb.njit(cache=True)
def _buffers():
    noise = Noise(np.zeros(N_SONARS), np.zeros(N_SONARS))
    sensing = Sensing(np.zeros(N_SONARS), np.zeros(N_ZONES), np.zeros(4, dtype=np.int64))
    return np.zeros(1, dtype=ROBOT), noise, sensing


@nb.njit(cache=True)
def run_random(world, params, n_steps, max_steps, rng):
    """``n_steps`` moves with uniformly random actions 0..4 (drawn from ``rng`` before each
    move's noise) from the world's start, resetting on reaching the goal or after ``max_steps``
    moves. Returns (cycles finished, goals reached, collisions, total reward)."""
    robot, noise, sensing = _buffers()
    K.draw_noise(params, rng, noise)
    K.reset(world, params, robot, world.start_x, world.start_y, world.start_heading, noise,
            sensing)
    cycles = 0
    goals = 0
    collisions = 0
    total = 0.0
    t = 0
    for _ in range(n_steps):
        a = rng.integers(0, N_ACTIONS)
        K.draw_noise(params, rng, noise)
        r, col, reached = K.step(world, params, robot, a, noise, sensing)
        total += r
        t += 1
        if col:
            collisions += 1
        if reached or t >= max_steps:
            cycles += 1
            if reached:
                goals += 1
            t = 0
            K.draw_noise(params, rng, noise)
            K.reset(world, params, robot, world.start_x, world.start_y, world.start_heading,
                    noise, sensing)
    return cycles, goals, collisions, total


@nb.njit(cache=True)
def run_actions(world, params, moves, max_steps, rng):
    """Reset, then make ``moves`` (int64, values 0..5) exactly as a Gymnasium loop that resets
    after termination or truncation (physics only). Returns arrays
    (obs0 (4,), obs (n, 4), rewards (n,), collided (n,), reached (n,), truncated (n,),
    poses (n, 4) = x, y, theta, goal distance after each move, sonar (n, 9))."""
    n = moves.shape[0]
    robot, noise, sensing = _buffers()
    obs0 = np.empty(4, dtype=np.int64)
    obs = np.empty((n, 4), dtype=np.int64)
    rewards = np.empty(n)
    collided = np.zeros(n, dtype=np.bool_)
    reached = np.zeros(n, dtype=np.bool_)
    truncated = np.zeros(n, dtype=np.bool_)
    poses = np.empty((n, 4))
    sonar = np.empty((n, 9))
    K.draw_noise(params, rng, noise)
    K.reset(world, params, robot, world.start_x, world.start_y, world.start_heading, noise,
            sensing)
    obs0[:] = sensing.levels
    t = 0
    for i in range(n):
        K.draw_noise(params, rng, noise)
        r, col, got = K.step(world, params, robot, moves[i], noise, sensing)
        t += 1
        obs[i, :] = sensing.levels
        rewards[i] = r
        collided[i] = col
        reached[i] = got
        truncated[i] = (not got) and t >= max_steps
        poses[i, 0] = robot[0].x
        poses[i, 1] = robot[0].y
        poses[i, 2] = robot[0].theta
        poses[i, 3] = robot[0].goal_distance
        sonar[i, :] = sensing.sonar
        if got or t >= max_steps:
            t = 0
            K.draw_noise(params, rng, noise)
            K.reset(world, params, robot, world.start_x, world.start_y, world.start_heading,
                    noise, sensing)
    return obs0, obs, rewards, collided, reached, truncated, poses, sonar


def draw(params: SimParams, rng: np.random.Generator | None, noise: Noise) -> None:
    """One sensing's noise into ``noise``, drawn with numpy from ``rng`` in the order of
    :func:`roughnav.sim.kernels.draw_noise` (nothing is drawn when noise and drop-outs are off).
    Drawing in numpy avoids numba's costly unboxing of a Generator on every Python-level call."""
    if params.dropout > 0.0 or params.noise_std > 0.0:
        if rng is None:
            raise ValueError("noise is on: pass a numpy Generator")
        if params.dropout > 0.0:
            rng.random(out=noise.uniform)
        if params.noise_std > 0.0:
            rng.standard_normal(out=noise.normal)


class FastSim:
    """One robot in one world, moved from Python by the compiled kernels (physics only).

    Records (roughnav.sim.records): ``record`` (the world), ``params``, ``robot`` (the
    one-element ``ROBOT`` array the kernels update), ``noise``, ``sensing``.
    Noise is drawn with numpy by :func:`draw`.
    Nothing here is a view of anything else, so a copy (``copy.deepcopy``, pickle) is a working,
    independent simulator.
    """

    def __init__(self, world: World, config: SimConfig | None = None) -> None:
        self.world = world
        self.config = config or SimConfig()
        world.check_robot(self.config.robot_radius)
        self.record: WorldRecord = world.pack()
        self.params = self.config.params()
        self.robot = new_robot()
        self.noise = Noise.zeros()
        self.sensing = Sensing.zeros()

    def draw(self, rng: np.random.Generator | None) -> None:
        """This sensing's noise (nothing is drawn when noise and drop-outs are off)."""
        draw(self.params, rng, self.noise)

    def reset(self, rng: np.random.Generator | None = None,
              start: tuple[float, float, float] | None = None) -> np.ndarray:
        """The robot at the world's start (or ``start`` = x, y, heading in radians); returns the
        observation levels [F, L, R, G] (the sensing buffer, updated in place)."""
        w = self.record
        x, y, h = (w.start_x, w.start_y, w.start_heading) if start is None else start
        self.draw(rng)
        K.reset(w, self.params, self.robot, x, y, h, self.noise, self.sensing)
        return self.sensing.levels

    def step(self, move: int, rng: np.random.Generator | None = None) -> tuple[float, bool, bool]:
        """Returns (reward, collided, reached); the robot and the sensing are updated in place."""
        self.draw(rng)
        return K.step(self.record, self.params, self.robot, move, self.noise, self.sensing)

    @property
    def obs(self) -> np.ndarray:
        return self.sensing.levels

    @property
    def pose(self) -> tuple[float, float, float]:
        r = self.robot[0]
        return float(r["x"]), float(r["y"]), float(r["theta"])

    def set_pose(self, x: float, y: float, theta: float) -> None:
        """Move the robot without sensing (for tests and tools)."""
        r = self.robot[0]
        r["x"], r["y"], r["theta"] = x, y, theta
        r["goal_distance"] = K.goal_distance(self.record, x, y)
        r["goal_bearing"] = K.goal_bearing(self.record, x, y)
