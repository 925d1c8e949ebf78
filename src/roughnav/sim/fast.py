"""The fast path: compiled multi-step runners and :class:`FastSim`, a thin Python holder of the
arrays the kernels work on (the Gymnasium env steps through it, so both give identical
trajectories).

From another ``@numba.njit`` function call :func:`roughnav.sim.kernels.reset` /
:func:`roughnav.sim.kernels.step` directly (see .coord/sim-fastpath-ready and docs/sim.md).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from roughnav.sim import kernels as K
from roughnav.sim.config import N_ACTIONS, N_SONARS, P_DROPOUT, P_NOISE, SimConfig
from roughnav.sim.world import World


@nb.njit(cache=True)
def run_random(W, P, start, n_steps, max_steps, rng):
    """``n_steps`` decisions with uniformly random actions 0..4 (drawn from ``rng`` before each
    step's noise), resetting on reaching the goal or after ``max_steps`` decisions.
    Returns (cycles finished, goals reached, collisions, total reward)."""
    S = np.empty(K.STATE_LEN)
    noise = np.zeros(K.NOISE_LEN)
    sense = np.empty(K.SENSE_LEN)
    obs = np.empty(4, dtype=np.int64)
    K.reset(W, P, S, start, rng, noise, sense, obs)
    cycles = 0
    goals = 0
    collisions = 0
    total = 0.0
    t = 0
    for _ in range(n_steps):
        a = rng.integers(0, N_ACTIONS)
        r, col, reached = K.step(W, P, S, a, rng, noise, sense, obs)
        total += r
        t += 1
        if col:
            collisions += 1
        if reached or t >= max_steps:
            cycles += 1
            if reached:
                goals += 1
            t = 0
            K.reset(W, P, S, start, rng, noise, sense, obs)
    return cycles, goals, collisions, total


@nb.njit(cache=True)
def run_actions(W, P, start, actions, max_steps, rng):
    """Reset, then play ``actions`` (int64, values 0..5) exactly as a Gymnasium loop that resets
    after termination or truncation. Returns arrays
    (obs0 (4,), obs (n, 4), rewards (n,), collided (n,), reached (n,), truncated (n,),
    states (n, 4) = x, y, theta, goal distance after each step, sense (n, 13))."""
    n = actions.shape[0]
    S = np.empty(K.STATE_LEN)
    noise = np.zeros(K.NOISE_LEN)
    sense = np.empty(K.SENSE_LEN)
    ob = np.empty(4, dtype=np.int64)
    obs0 = np.empty(4, dtype=np.int64)
    obs = np.empty((n, 4), dtype=np.int64)
    rewards = np.empty(n)
    collided = np.zeros(n, dtype=np.bool_)
    reached = np.zeros(n, dtype=np.bool_)
    truncated = np.zeros(n, dtype=np.bool_)
    states = np.empty((n, K.STATE_LEN))
    senses = np.empty((n, K.SENSE_LEN))
    K.reset(W, P, S, start, rng, noise, sense, ob)
    obs0[:] = ob
    t = 0
    for i in range(n):
        r, col, got = K.step(W, P, S, actions[i], rng, noise, sense, ob)
        t += 1
        obs[i, :] = ob
        rewards[i] = r
        collided[i] = col
        reached[i] = got
        truncated[i] = (not got) and t >= max_steps
        states[i, :] = S
        senses[i, :] = sense
        if got or t >= max_steps:
            t = 0
            K.reset(W, P, S, start, rng, noise, sense, ob)
    return obs0, obs, rewards, collided, reached, truncated, states, senses


class FastSim:
    """One robot in one world, stepped from Python by the compiled kernels.

    The arrays ``W``, ``P``, ``S``, ``sense``, ``obs`` are the kernels' (layouts in
    roughnav.sim.kernels); they are updated in place. Noise is drawn with numpy from ``rng`` in
    the order of :func:`roughnav.sim.kernels.draw_noise` (drawing in numpy avoids numba's costly
    unboxing of a Generator on every Python-level call).
    """

    def __init__(self, world: World, config: SimConfig | None = None) -> None:
        self.world = world
        self.config = config or SimConfig()
        world.check_robot(self.config.robot_radius)
        self.W = world.pack()
        self.P = self.config.pack()
        self.start = world.start_array()
        self.S = np.zeros(K.STATE_LEN)
        self.noise = np.zeros(K.NOISE_LEN)
        self.sense = np.zeros(K.SENSE_LEN)
        self.obs = np.zeros(4, dtype=np.int64)
        self._u = self.noise[:N_SONARS]
        self._z = self.noise[N_SONARS:]
        self._drop = self.P[P_DROPOUT] > 0.0
        self._gauss = self.P[P_NOISE] > 0.0

    def _draw(self, rng: np.random.Generator | None) -> None:
        if self._drop or self._gauss:
            if rng is None:
                raise ValueError("noise is on: pass a numpy Generator")
            if self._drop:
                rng.random(out=self._u)
            if self._gauss:
                rng.standard_normal(out=self._z)

    def reset(self, rng: np.random.Generator | None = None) -> np.ndarray:
        self._draw(rng)
        K.reset_core(self.W, self.P, self.S, self.start, self.noise, self.sense, self.obs)
        return self.obs

    def step(self, action: int, rng: np.random.Generator | None = None) -> tuple[float, bool, bool]:
        """Returns (reward, collided, reached); obs, sense and S are updated in place."""
        self._draw(rng)
        return K.step_core(self.W, self.P, self.S, action, self.noise, self.sense, self.obs)

    @property
    def pose(self) -> tuple[float, float, float]:
        return float(self.S[K.S_X]), float(self.S[K.S_Y]), float(self.S[K.S_THETA])
