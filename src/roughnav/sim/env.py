"""Gymnasium environment of the paper's sonar robot ("A new navigation method based on
reinforcement learning and rough sets", sections 4.1-4.5 and 5).

### Description

A circular robot in a walled rectangular arena with circular obstacles and thin wall segments
must reach a square goal. Each decision it turns by one of five angles and moves one step. It
senses with nine sonar cones, three per zone (forward, left, right); a zone reads the minimum of
its three sonars. The continuous readings are boxed into the paper's 4 x 4 x 4 x 4 = 256 states.

### Action Space

``Discrete(5)``: turn then move ``step_length`` forward. Turn angles, left positive:

| action | turn  |
|--------|-------|
| 0      | 0°    |
| 1      | +20°  |
| 2      | +45°  |
| 3      | -20°  |
| 4      | -45°  |

With ``action_frame="goal"`` (the default, ``config.DEFAULT_ACTION_FRAME``) the turn is relative
to the bearing of the goal (action 0 heads straight for it); with ``"heading"`` it is relative to
the current heading. The sonar ring faces the same direction the turns are measured from
(``zone_frame="action"``, default) or always the heading (``zone_frame="heading"``).
The sixth, "back" move (no turn, one step backwards) is not an action: the env makes it itself
when the shield forbids all five actions (``info["action_mask"]`` all zero); whatever action was
passed is then ignored and ``info["back_move"]`` is True.

### Observation Space

``MultiDiscrete([4, 4, 4, 4])``, dtype int64: levels ``[F, L, R, G]``.
Zones (eq. 4, distance from the body surface): 0 da (< d_s), 1 md (< d_r/2), 2 sa (< d_r),
3 rf (>= d_r, nothing seen). Goal (eq. 5, distance from the centre to the goal square, gap
resolved to thirds): 0 uv (>= d_r), 1 vf (>= 2/3 d_r), 2 vm (>= 1/3 d_r), 3 vn (< 1/3 d_r).
``FlatObservation`` turns it into ``Discrete(256)`` with s = ((F*4 + L)*4 + R)*4 + G.

### Rewards (eq. 6)

+2 on reaching the goal; otherwise -2 on a collision or when the nearest sensed obstacle is
<= d_s; otherwise -0.2 if the move increased the goal distance, +0.2 if not.

### Starting State

The world's start pose. ``reset(seed=...)`` seeds ``self.np_random``, the only source of
randomness (sonar noise and drop-outs, off by default).

### Episode End

Terminated when the robot's centre is closer than ``goal_tol`` (default d_s) to the goal square.
A collision does not end the episode (paper section 4.5, step 6): the robot stops at the
contact point. Truncated after ``config.max_steps`` decisions (default 500).

### Info

``zones`` float64 (3,) zone minima F, L, R (m); ``sonar`` float64 (9,) readings;
``goal_distance`` (m); ``pose`` float64 (3,) x, y, theta (rad); ``collision`` (bool, this step);
``cost`` (1.0 on a collision step else 0.0, the Safety-Gymnasium convention); ``collisions``
(count this episode); ``is_success`` (goal reached); ``action_mask`` int8 (5,) for the returned
observation (1 = allowed; all ones without a shield); ``back_move`` (bool).

### Arguments

``gymnasium.make("roughnav:Nav-simple-v0", **kwargs)`` / ``Nav-complex-v0`` / ``Nav-random-v0``
(``seed=N`` picks the random world). kwargs: ``world`` (World, built-in name or YAML path),
``config`` (SimConfig or dict), any SimConfig field (e.g. ``action_frame="heading"``,
``noise_std=0.02``), ``shield`` and ``render_mode`` (``"rgb_array"`` or ``"human"``).
``shield`` is one of: an object with ``forbidden(codes) -> set`` taking the decision-table codes
of :func:`roughnav.sim.state.table_codes` (a ``roughnav.roughsets.RuleSet``); a callable
``shield(obs) -> iterable of forbidden actions``; or a (256, 5) bool array, True = forbidden.
It is evaluated once for all 256 states when the env is made.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from roughnav.errors import ConfigError, InputError
from roughnav.sim import kernels as K
from roughnav.sim.config import ACTION_BACK, N_ACTIONS, SimConfig
from roughnav.sim.fast import FastSim
from roughnav.sim.state import N_STATES, table_codes, unflatten
from roughnav.sim.world import World, load_world, random_world

Shield = (
    Any  # RuleSet-like (.forbidden(codes)), callable(obs) -> forbidden actions, or (256, 5) bool
)


def shield_mask_table(shield: Shield | None) -> np.ndarray:
    """(256, 5) int8 table of allowed actions (1 = allowed) for every flat state."""
    if shield is None:
        return np.ones((N_STATES, N_ACTIONS), dtype=np.int8)
    if isinstance(shield, np.ndarray):
        if shield.shape != (N_STATES, N_ACTIONS) or shield.dtype != np.bool_:
            raise ConfigError(
                f"a shield table must be a (256, 5) bool array, True = forbidden "
                f"(got {shield.dtype} {shield.shape})",
                where="shield",
            )
        return (~shield).astype(np.int8)
    forbidden_of: Callable[[np.ndarray], Iterable[int]]
    if hasattr(shield, "forbidden"):

        def forbidden_of(obs: np.ndarray) -> Iterable[int]:
            return shield.forbidden(table_codes(obs))
    elif callable(shield):
        forbidden_of = shield
    else:
        raise ConfigError(
            f"must be a RuleSet-like object, a callable or a (256, 5) bool array "
            f"(got {type(shield).__name__})",
            where="shield",
        )
    table = np.ones((N_STATES, N_ACTIONS), dtype=np.int8)
    for s in range(N_STATES):
        for a in forbidden_of(unflatten(s)):
            a = int(a)
            if not 0 <= a < N_ACTIONS:
                raise ConfigError(
                    f"forbids action {a} in state {s}; actions are 0..4", where="shield"
                )
            table[s, a] = 0
    return table


def _resolve_config(
    config: SimConfig | dict[str, Any] | None, overrides: dict[str, Any]
) -> SimConfig:
    if config is None:
        cfg = SimConfig()
    elif isinstance(config, SimConfig):
        cfg = config
    elif isinstance(config, dict):
        cfg = SimConfig.from_dict(config)
    else:
        raise ConfigError(
            f"must be a SimConfig or a dict (got {type(config).__name__})", where="config"
        )
    if overrides:
        cfg = SimConfig.from_dict({**cfg.to_dict(), **overrides}, where="env kwargs")
    return cfg


class NavEnv(gym.Env[np.ndarray, np.int64]):
    """The paper's navigation task. See the module docstring for spaces, rewards and info."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: World | str = "simple",
        config: SimConfig | dict[str, Any] | None = None,
        shield: Shield | None = None,
        render_mode: str | None = None,
        **config_overrides: Any,
    ) -> None:
        self.config = _resolve_config(config, config_overrides)
        if isinstance(world, World):
            world.check_robot(self.config.robot_radius)
            self.world = world
        else:
            self.world = load_world(world, robot_radius=self.config.robot_radius)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"unknown render mode {render_mode!r} (use 'rgb_array' or 'human')",
                where="render_mode",
            )
        self.render_mode = render_mode
        self.sim = FastSim(self.world, self.config)
        self.mask_table = shield_mask_table(shield)
        self._mask_bool = self.mask_table.astype(bool)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.observation_space = spaces.MultiDiscrete([4, 4, 4, 4], dtype=np.int64)
        self._t = 0
        self._collisions = 0
        self._s = 0
        self._trail: list[tuple[float, float, float]] = []
        self._renderer: Any = None

    # ---- gymnasium API ----
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        obs = self.sim.reset(self.np_random)
        self._t = 0
        self._collisions = 0
        self._s = K.flat_index(obs)
        if self.render_mode is not None:
            self._trail = [self.sim.pose]
        info = self._info(False, False, False)
        if self.render_mode == "human":
            self.render()
        return obs.copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        try:
            a = int(action)
        except (TypeError, ValueError):
            raise InputError(f"action must be an integer 0..4 (got {action!r})") from None
        if a != action or not 0 <= a < N_ACTIONS:
            raise InputError(f"action must be an integer 0..4 (got {action!r})")
        back = not self._mask_bool[self._s].any()
        if back:
            a = ACTION_BACK
        r, collided, reached = self.sim.step(a, self.np_random)
        obs = self.sim.obs
        self._s = K.flat_index(obs)
        self._t += 1
        self._collisions += collided
        terminated = bool(reached)
        truncated = (not terminated) and self._t >= self.config.max_steps
        if self.render_mode is not None:
            self._trail.append(self.sim.pose)
        info = self._info(bool(collided), terminated, back)
        if self.render_mode == "human":
            self.render()
        return obs.copy(), float(r), terminated, truncated, info

    def _info(self, collided: bool, reached: bool, back: bool) -> dict[str, Any]:
        sense = self.sim.sense
        return {
            "zones": sense[K.SENSE_ZONES : K.SENSE_ZONES + 3].copy(),
            "sonar": sense[: K.SENSE_ZONES].copy(),
            "goal_distance": float(sense[K.SENSE_GOAL]),
            "pose": self.sim.S[:3].copy(),
            "collision": collided,
            "cost": 1.0 if collided else 0.0,
            "collisions": self._collisions,
            "is_success": reached,
            "action_mask": self.mask_table[self._s].copy(),
            "back_move": back,
        }

    def action_masks(self) -> np.ndarray:
        """Allowed actions (bool, 5) in the current state: what sb3-contrib's MaskablePPO reads."""
        return self._mask_bool[self._s].copy()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from roughnav.sim.render import EnvRenderer  # matplotlib only when rendering

            self._renderer = EnvRenderer(self.world, self.config, human=self.render_mode == "human")
        frame = self._renderer.draw(self._trail or [self.sim.pose], self.sim.sense)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class RandomNavEnv(NavEnv):
    """:class:`NavEnv` in a random solvable world; ``seed`` picks the world (not the episode)."""

    def __init__(self, seed: int = 0, n_circles: int = 15, **kwargs: Any) -> None:
        if "world" in kwargs:
            raise ConfigError(
                "Nav-random-v0 makes its own world; use Nav-simple-v0 with world=...", where="world"
            )
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
            raise ConfigError(f"must be an integer (got {seed!r})", where="seed")
        cfg = _resolve_config(
            kwargs.pop("config", None),
            {k: kwargs.pop(k) for k in list(kwargs) if k not in ("shield", "render_mode")},
        )
        world = random_world(
            np.random.default_rng(int(seed)),
            n_circles=n_circles,
            robot_radius=cfg.robot_radius,
            goal_tol=cfg.goal_tolerance,
            name=f"random-{int(seed)}",
        )
        super().__init__(world=world, config=cfg, **kwargs)


class FlatObservation(gym.ObservationWrapper):
    """Observation ``[F, L, R, G]`` -> flat ``Discrete(256)`` index ((F*4 + L)*4 + R)*4 + G."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = spaces.Discrete(N_STATES)

    def observation(self, observation: np.ndarray) -> np.int64:
        return np.int64(K.flat_index(observation))

    def action_masks(self) -> np.ndarray:
        return self.env.unwrapped.action_masks()  # type: ignore[attr-defined]
