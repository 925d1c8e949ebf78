"""Gymnasium environment of the paper's sonar robot ("A new navigation method based on
reinforcement learning and rough sets", sections 4.1-4.5 and 5). Its defaults are the robot
behind ``roughnav reproduce``'s report: ``gym.make("roughnav:Nav-complex-v0")`` is that robot.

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

With ``back_move="choice"`` it is ``Discrete(6)``: action 5 is the back move (no turn, one step
backwards along the heading). With ``action_frame="goal"`` (the default) the turn is relative to
the bearing of the goal (action 0 heads straight for it); with ``"heading"`` it is relative to the
current heading. The sonar ring faces the direction the turns are measured from
(``zone_frame="action"``, default) or always the heading (``zone_frame="heading"``).

### The controller: what really moves

Every step is one decision of the shielded controller (:mod:`roughnav.sim.controller`), the same
compiled code the Q-learner runs, so the env's robot is the report's robot:

* **collision reflex** (``on_collision="back"``, default): after a move of one of the five
  actions that hit something, the next step makes the back move, whatever action is passed;
* **all five forbidden by the shield** (``on_all_forbidden``): ``"back"`` (default) makes the
  back move; ``"yield"`` lets the agent choose among all its actions; ``"retreat_yield"`` makes
  one back move, and yields if the robot is again in such a state within ``retreat_window``
  decisions; ``"patient"`` makes the back move but yields at every 200th back-off of an
  episode (a stall breaker);
* **online refinement** (``online=True``, with a rule shield): a (shield state, move) that
  collided is forbidden from then on, for the env's lifetime (``dead_ends=True``: also a move
  that led into a state where all five are forbidden; ``loop_breaker=True``: also a move that
  led into such a state 30 times in a row);
* **give-way**: everything forbidden and the back move itself just collided: the shield allows
  everything for that decision;
* ``info["forced"]`` (and ``info["action_mask"]``) announce the next decision in advance, and
  ``info["action_taken"]`` (0-5) says what moved.

**A forbidden action is never executed.** The shield's allowed set is the contract: an action it
forbids is replaced by the allowed action nearest in angle (no random number is drawn), and
``info["action_taken"]`` reports the replacement. Masking agents (sb3-contrib's MaskablePPO
reads :meth:`NavEnv.action_masks`) never pass one; agents that ignore masks still get the
shield's safety; a learner that chooses among the allowed actions, like the paper's step 2(3)
and the compiled learner, gets exactly the compiled learner's numbers.

### Observation Space

``MultiDiscrete([4, 4, 4, 4])``, dtype int64: levels ``[F, L, R, G]``.
Zones (eq. 4, distance from the body surface): 0 da (< d_s), 1 md (< d_r/2), 2 sa (< d_r),
3 rf (>= d_r, nothing seen). Goal (eq. 5, distance from the centre to the goal square, gap
resolved to thirds): 0 uv (>= d_r), 1 vf (>= 2/3 d_r), 2 vm (>= 1/3 d_r), 3 vn (< 1/3 d_r).
``FlatObservation`` turns it into ``Discrete(256)`` with s = ((F*4 + L)*4 + R)*4 + G.

### Rewards

``reward_mode="paper"`` (default), eq. (6): +2 on reaching the goal; otherwise -2 on a
collision or when the nearest sensed obstacle is <= d_s; otherwise -0.2 if the move increased
the goal distance, +0.2 if not. ``reward_mode="task"``: the same without the -2 case, for
constrained (safe) RL: the safety signal is then only ``info["cost"]`` (1.0 on a collision),
which Safety-Gymnasium's ``Gymnasium2SafetyGymnasium`` wrapper reads.

### Starting State

The world's start pose, or ``reset(options={"start": (x, y, heading_deg)})``. ``reset(seed=...)``
seeds ``self.np_random``, the only source of randomness (sonar noise and drop-outs, off by
default); the controller's memory (reflex, retreat window) is cleared at every reset.

### Episode End

Terminated when the robot's centre is closer than ``goal_tol`` (default d_s) to the goal square.
A collision does not end the episode (paper section 4.5, step 6): the robot stops at the
contact point. Truncated by ``gym.make``'s TimeLimit after ``max_episode_steps`` decisions
(registered: 500, ``SimConfig.max_steps``'s default; ``gym.make(..., max_episode_steps=N)``).
The env itself does not truncate (``max_steps=`` is refused: it is the learners' cycle length).

### Info

After ``step``: ``action_taken`` (0-5, the move made), ``collision`` (bool), ``cost`` (1.0 on a
collision step else 0.0), ``collisions`` (count this episode), ``is_success`` (goal reached),
``moved`` (m), ``intervention`` (the shield restricted this decision: at least one of the five
forbidden), ``back_move`` (the move was the back move). After ``reset`` and ``step``, for the
returned observation: ``zones`` float64 (3,) zone minima F, L, R (m); ``sonar`` float64 (9,);
``goal_distance`` (m); ``pose`` float64 (3,) x, y, theta (rad); ``action_mask`` int8 (5,) or
(6,), 1 = allowed, after any give-way or yield (all zero: everything forbidden, the next move
is the back move); ``forced`` (bool, the next step makes the back move whatever is passed).

### Arguments

``gymnasium.make("roughnav:Nav-simple-v0", **kwargs)`` / ``Nav-complex-v0`` / ``Nav-random-v0``
(``seed=N`` picks the random world). kwargs: ``world`` (World, built-in name, YAML path or a
world mapping), ``config`` (SimConfig or dict), any SimConfig field but ``max_steps`` (e.g.
``action_frame="heading"``, ``noise_std=0.02``, ``reward_mode="task"``), ``shield``,
``on_collision``, ``back_move``, ``on_all_forbidden``, ``retreat_window``, ``online``,
``dead_ends`` (the controller's, see
:class:`roughnav.sim.controller.ControllerConfig`; defaults ``"back"``, ``"forced"``,
``"back"``, 2, False, False) and ``render_mode`` (``"rgb_array"`` or ``"human"``). ``shield`` is ``None``
(default), ``"oracle"`` (forbid exactly the moves that would touch something), a rule source
(``"paper"``, ``"table3"``, a rule JSON or a decision-table CSV), a
:class:`roughnav.sim.shield.Shield`, an object with ``forbidden(codes) -> set`` taking the
decision-table codes of :func:`roughnav.sim.state.table_codes` (a ``roughnav.roughsets.RuleSet``),
a callable ``shield(obs) -> iterable of forbidden actions``, a (256, 5) bool array-like, True
= forbidden, or a sonar shield (rules over the nine individual sonars: a ``Shield`` with
``sonar``, or a rule file over them, :mod:`roughnav.sim.sonar_shield`). A table shield is
evaluated once for all 256 states when the env is made; ``env.spec`` records it as that table
(a sonar shield as its rules), so ``env.spec.to_json()`` and ``gym.make(env.spec)`` work.

### Masks under Gymnasium 1.x

Wrappers no longer forward attributes. Reach the mask with
``env.get_wrapper_attr("action_masks")()`` or ``env.unwrapped.action_masks()``; with
sb3-contrib use ``ActionMasker(env, lambda e: e.unwrapped.action_masks())``
(``ActionMasker(env, "action_masks")`` looks the method up on the outermost wrapper of a
``gym.make`` env and fails).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from roughnav._numba import numba as nb
from roughnav.errors import ConfigError, InputError, RoughnavError
from roughnav.sim import controller as C
from roughnav.sim.config import ACTION_BACK, SimConfig
from roughnav.sim.fast import FastSim
from roughnav.sim.state import N_STATES, flat_index
from roughnav.sim.world import World, load_world, random_world

_CONTROLLER = C.ControllerConfig()  # the defaults, written once in the controller
_SIM_FIELDS = frozenset(f.name for f in dataclasses.fields(SimConfig))


class ResetNeeded(RoughnavError, gym.error.ResetNeeded):
    """``step`` was called before ``reset``."""


# The env's two compiled calls: the controller, returning plain scalars (a tuple of scalars
# crosses back into Python faster than a NamedTuple, and cheaper than reading record fields from
# Python: about 1 us per step less, measured).
@nb.njit(cache=True)
def _reset(world, params, control, robot, x, y, heading, noise, sensing, allowed):
    C.reset(world, params, control, robot, x, y, heading, noise, sensing, allowed)
    r = robot[0]
    return r.forced, r.x, r.y, r.theta, r.goal_distance


@nb.njit(cache=True)
def _step(world, params, control, robot, action, noise, sensing, allowed):
    move, reward, collided, reached, moved, intervention = C.step(
        world, params, control, robot, action, noise, sensing, allowed)
    r = robot[0]
    return (move, reward, collided, reached, moved, intervention,
            r.forced, r.x, r.y, r.theta, r.goal_distance)


def _resolve_config(config: Any, overrides: dict[str, Any]) -> SimConfig:
    if "max_steps" in overrides:
        raise ConfigError("the env's episode length is gym.make(..., max_episode_steps=N); "
                          "SimConfig.max_steps is the learners' cycle length", where="max_steps")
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


def _resolve_world(world: Any, radius: float) -> World:
    if isinstance(world, World):
        world.check_robot(radius)
        return world
    if isinstance(world, dict):
        return World.from_dict(world, source="world", robot_radius=radius)
    if isinstance(world, str):
        return load_world(world, robot_radius=radius)
    raise ConfigError(f"must be a World, a world name or file, or a world mapping (got "
                      f"{type(world).__name__})", where="world")


def jsonable_spec(spec: Any, forbidden: np.ndarray) -> Any:
    """``spec`` with its kwargs JSON-able, so that ``to_json`` and ``gym.make(spec)`` (or
    ``gym.make_vec(spec)``) work: gym.make records the kwargs as given, and a shield, a world or
    a config object is written as the data it stands for (a shield as its table ``forbidden``)."""
    if spec is None or not spec.kwargs:
        return spec
    kwargs = dict(spec.kwargs)
    shield = kwargs.get("shield")
    sonar = getattr(shield, "sonar", None)
    if sonar is not None:  # a sonar shield: its rules, as a rule file holds them
        kwargs["shield"] = {"sonar_rules": sonar.rules.to_dict()}
    elif shield is not None and not isinstance(shield, str | list | dict):
        kwargs["shield"] = forbidden.tolist()
    if isinstance(kwargs.get("world"), World):
        kwargs["world"] = kwargs["world"].to_dict()
    if isinstance(kwargs.get("config"), SimConfig):
        kwargs["config"] = kwargs["config"].to_dict()
    return dataclasses.replace(spec, kwargs=kwargs)


class NavEnv(gym.Env[np.ndarray, np.int64]):
    """The paper's navigation task. See the module docstring for spaces, controller, rewards and
    info."""

    # gymnasium declares metadata an instance attribute
    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012
    _spec: Any = None

    def __init__(
        self,
        world: World | str | dict[str, Any] = "simple",
        config: SimConfig | dict[str, Any] | None = None,
        shield: Any = None,
        render_mode: str | None = None,
        *,
        on_collision: C.OnCollision = _CONTROLLER.on_collision,
        back_move: C.BackMove = _CONTROLLER.back_move,
        on_all_forbidden: C.OnAllForbidden = _CONTROLLER.on_all_forbidden,
        retreat_window: int = _CONTROLLER.retreat_window,
        online: bool = _CONTROLLER.online,
        dead_ends: bool = _CONTROLLER.dead_ends,
        loop_breaker: bool = _CONTROLLER.loop_breaker,
        **config_overrides: Any,
    ) -> None:
        self.config = _resolve_config(config, config_overrides)
        self.world = _resolve_world(world, self.config.robot_radius)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"unknown render mode {render_mode!r} (use 'rgb_array' or 'human')",
                where="render_mode",
            )
        self.render_mode = render_mode
        self.controller = C.ControllerConfig(on_collision, back_move, on_all_forbidden,
                                             retreat_window, online, dead_ends, loop_breaker)
        self._shield = C.resolve_shield(shield)
        self.forbidden = self._shield.forbidden
        self.shield_mode = ("none", "table", "oracle", "sonar")[self._shield.mode]
        self.sim = FastSim(self.world, self.config)
        self._control = self.control_record()
        self._n_choices = self.controller.n_choices
        self._allowed = np.ones(self._n_choices, dtype=np.bool_)
        self._noisy = self.config.noise_std > 0 or self.config.dropout > 0
        self.action_space: spaces.Discrete = spaces.Discrete(self.controller.n_choices)
        self.observation_space = spaces.MultiDiscrete([4, 4, 4, 4], dtype=np.int64)
        self._ready = False
        self._forced = False
        self._collisions = 0
        self._trail: list[tuple[float, float, float]] = []
        self._renderer: Any = None
        # what the frames caption: the move that led here, episodes and steps so far
        self._last = (-1, False, False, False)  # move, it was forced, it collided, goal reached
        self._episode = 0
        self._steps = 0
        self._bind()

    def control_record(self, robots: int = 1) -> C.ControlParams:
        """A fresh controller record of this env's shield and options, with an online memory for
        ``robots`` robots (the vector env's batch); the env's own is made once, so its online
        memory lasts for the env's lifetime, across episodes."""
        sh = self._shield
        return self.controller.record(sh.mode, sh.forbidden, sh.matcher(self.config.d_r), robots)

    def _bind(self) -> None:
        """The controller's compiled reset and step, resolved once for this env's types."""
        sim = self.sim
        common = (sim.record, sim.params, self._control, sim.robot)
        self._reset_fn = C.bind(_reset, *common, 0.0, 0.0, 0.0, sim.noise, sim.sensing,
                                self._allowed)
        self._step_fn = C.bind(_step, *common, 0, sim.noise, sim.sensing, self._allowed)

    # ---- gymnasium API ----
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        x, y, heading = self.start_pose(options)
        sim = self.sim
        if self._noisy:
            sim.draw(self.np_random)
        forced, *pose = self._reset_fn(sim.record, sim.params, self._control, sim.robot, x, y,
                                       heading, sim.noise, sim.sensing, self._allowed)
        self._ready = True
        self._forced = forced
        self._collisions = 0
        self._last = (-1, False, False, False)
        self._episode += 1
        self._steps = 0
        if self.render_mode is not None:
            self._trail = [sim.pose]
        info = self._state_info(forced, *pose)
        if self.render_mode == "human":
            self.render()
        return sim.sensing.levels.copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        if not self._ready:
            raise ResetNeeded("call reset() before step()")
        try:
            a = int(action)
        except (TypeError, ValueError):
            a = -1
        if a != action or not 0 <= a < self._n_choices:
            raise InputError(f"action must be an integer 0..{self._n_choices - 1} "
                             f"(got {action!r})")
        sim = self.sim
        if self._noisy:
            sim.draw(self.np_random)
        was_forced = self._forced
        move, r, collided, reached, moved, intervention, forced, x, y, theta, goal = \
            self._step_fn(sim.record, sim.params, self._control, sim.robot, a, sim.noise,
                          sim.sensing, self._allowed)
        self._forced = forced
        self._collisions += collided
        info = self._state_info(forced, x, y, theta, goal)
        info["action_taken"] = move
        info["collision"] = collided
        info["cost"] = 1.0 if collided else 0.0
        info["collisions"] = self._collisions
        info["is_success"] = reached
        info["moved"] = moved
        info["intervention"] = intervention
        info["back_move"] = move == ACTION_BACK
        if self.render_mode is not None:
            self._trail.append((x, y, theta))
            self._last = (move, was_forced, collided, reached)
            self._steps += 1
            if self.render_mode == "human":
                self.render()
        return sim.sensing.levels.copy(), r, reached, False, info

    def _state_info(self, forced: bool, x: float, y: float, theta: float,
                    goal_distance: float) -> dict[str, Any]:
        sensing = self.sim.sensing
        return {
            "zones": sensing.zones.copy(),
            "sonar": sensing.sonar.copy(),
            "goal_distance": goal_distance,
            "pose": np.array((x, y, theta)),
            "action_mask": self._allowed.view(np.int8).copy(),
            "forced": forced,
        }

    def start_pose(self, options: dict[str, Any] | None) -> tuple[float, float, float]:
        """The pose (x, y, heading in radians) a reset with ``options`` starts from; ConfigError
        for an unknown option or a bad start."""
        w = self.sim.record
        if not options:
            return w.start_x, w.start_y, w.start_heading
        if not isinstance(options, dict):
            raise ConfigError(f"must be a dict (got {type(options).__name__})", where="options")
        unknown = sorted(str(k) for k in options if k != "start")
        if unknown:
            raise ConfigError(f"unknown option {unknown[0]!r} (known: start)", where="options")
        start = options["start"]
        try:
            x, y, h = (float(v) for v in start)
            ok = all(math.isfinite(v) and not isinstance(v, bool) for v in start)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ConfigError(f"must be (x, y, heading in degrees), three finite numbers "
                              f"(got {start!r})", where="options['start']")
        d, what = self.world.clearance(x, y)
        if d <= self.config.robot_radius:
            place = "outside the arena" if what == "arena" else f"inside {what}"
            raise ConfigError(f"the robot (radius {self.config.robot_radius:g}) at ({x:g}, "
                              f"{y:g}) is {place}", where="options['start']")
        return x, y, math.radians(h)

    def shield_audit(self) -> tuple[int, int]:
        """The table shield's verdict in the current state against the geometry: (actions it
        forbids, of them physically free, by the oracle's swept-disk test); (0, 0) without a
        table shield. The experiments' false-alarm counts (:func:`roughnav.sim.controller.audit`)."""
        if not self._ready:
            raise ResetNeeded("call reset() before shield_audit()")
        sim = self.sim
        n, free = C.audit(sim.record, sim.params, self._control, sim.robot)
        return int(n), int(free)

    def action_masks(self) -> np.ndarray:
        """The actions a masking agent may choose in the current state (bool, 5 or 6): the
        allowed set; on a forced decision, where every action gives the back move, only action 0
        (a one-hot mask keeps a masked policy's distribution defined)."""
        if self._ready and self._forced:
            mask = np.zeros(self.action_space.n, dtype=np.bool_)
            mask[0] = True
            return mask
        return self._allowed.copy()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from roughnav.sim.render import EnvRenderer  # matplotlib only when rendering

            self._renderer = EnvRenderer(self.world, self.config, human=self.render_mode == "human")
        from roughnav.sim.render import FrameState

        move, was_forced, collided, reached = self._last
        allowed = np.zeros(6, dtype=bool)
        allowed[: self._n_choices] = self._allowed
        state = FrameState(self.sim.pose, self.sim.sensing.sonar, allowed,
                           int(self.sim.robot[0]["forbid"]), self._forced, move, was_forced,
                           collided, self._steps, self._episode, reached=reached)
        frame = self._renderer.draw(self._trail or [self.sim.pose], state)
        return frame if self.render_mode == "rgb_array" else None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ---- copies and the recorded spec ----
    def __getstate__(self) -> dict[str, Any]:
        # compiled entry points and the matplotlib figure are remade, not copied
        state = dict(self.__dict__)
        for key in ("_reset_fn", "_step_fn"):
            state.pop(key, None)
        state["_renderer"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()

    @property
    def spec(self) -> Any:
        return self._spec

    @spec.setter
    def spec(self, value: Any) -> None:
        self._spec = jsonable_spec(value, self.forbidden)


class RandomNavEnv(NavEnv):
    """:class:`NavEnv` in a random solvable world; ``seed`` picks the world (not the episode)."""

    def __init__(self, seed: int = 0, n_circles: int = 15, **kwargs: Any) -> None:
        if "world" in kwargs:
            raise ConfigError(
                "Nav-random-v0 makes its own world; use Nav-simple-v0 with world=...", where="world"
            )
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) \
                or not 0 <= seed < 2**63:
            raise ConfigError(f"must be an integer from 0 to 2**63 - 1 (got {seed!r})",
                              where="seed")
        cfg = _resolve_config(kwargs.get("config"),
                              {k: v for k, v in kwargs.items() if k in _SIM_FIELDS})
        world = random_world(
            np.random.default_rng(int(seed)),
            n_circles=n_circles,
            robot_radius=cfg.robot_radius,
            goal_tol=cfg.goal_tolerance,
            name=f"random-{int(seed)}",
        )
        super().__init__(world=world, **kwargs)


class FlatObservation(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Observation ``[F, L, R, G]`` -> flat ``Discrete(256)`` index ((F*4 + L)*4 + R)*4 + G."""

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.ObservationWrapper.__init__(self, env)
        self.observation_space = spaces.Discrete(N_STATES)

    def observation(self, observation: np.ndarray) -> np.int64:
        return np.int64(flat_index(observation))

    def action_masks(self) -> np.ndarray:
        # (a NavEnv underneath, which the typed Env does not know)
        return self.env.unwrapped.action_masks()  # type: ignore[attr-defined]
