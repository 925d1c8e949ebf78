"""A native batched Gymnasium vector env: N robots of :mod:`roughnav.sim.env` stepped in one
compiled call.

``gym.make_vec("roughnav:Nav-complex-v0", num_envs=64)`` makes a :class:`NavVectorEnv` (the ids
register it as their ``vector_entry_point``); the keyword arguments are ``gym.make``'s (world,
config, any SimConfig field, shield, the controller's options) plus ``max_episode_steps`` and
the vector env's own ``autoreset_mode``, ``full_info`` and ``copy``.

### One robot, one truth

Each step runs one numba loop over the robots, and the loop runs the controller's compiled
:func:`roughnav.sim.controller.step` (inlined: the same function) and ``reset`` for each: there
is no second copy of the dynamics. Python hands the records over as one handle
(:class:`Records`), and the loop reads their arrays as borrowed views
(:mod:`roughnav.sim.borrow`), which numba does not reference-count. Sub-env ``i`` gives
exactly the observations, rewards, flags and info of ``gym.make(id, **kwargs)`` reset with seed
``seed + i`` and wrapped as :class:`gymnasium.vector.SyncVectorEnv` would (tested with noise,
shields and autoresets).

### Seeds and noise

``reset(seed=s)`` seeds sub-env ``i`` with ``s + i`` (a list gives one seed per env, ``None``
keeps each env's generator), as ``SyncVectorEnv`` does. Each sub-env owns a
``numpy.random.Generator`` (``np_random``, a tuple) made by ``gymnasium.utils.seeding`` like
``gym.Env``'s, and its sonar noise is drawn from it in the single env's order (nothing is drawn
when noise is off). The compiled loop draws it, with numba's copy of numpy's algorithms (the
same numbers; the compiled learner draws the same way), from Generators handed over by address
(:mod:`roughnav.sim.generators`): unboxing N Generators on every call would cost about 8 us
apiece, and drawing with numpy one env after the other 2-3 us per env and step.

### Autoreset

``autoreset_mode`` (``metadata["autoreset_mode"]``) is a ``gymnasium.vector.AutoresetMode`` or
its value: ``NEXT_STEP`` (default; the step after an episode ended resets that env: its
observation is the reset one, reward 0, both flags False, and its action is ignored),
``SAME_STEP`` (the env is reset within the step that ended it; ``info["final_obs"]`` and
``info["final_info"]`` hold what the step ended with) or ``DISABLED`` (reset ended envs with
``reset(options={"reset_mask": mask})``; stepping an ended env is an error). ``reset_mask``
works in every mode. Episodes are truncated after ``max_episode_steps`` decisions, as gym.make's
TimeLimit does (registered: 500; ``None``: never).

### Info

Vector-env info dicts as Gymnasium makes them: ``info[key]`` an array over the envs and
``info["_" + key]`` the bool mask of the envs that have the key. By default (lean): after
``reset`` and ``step``, ``action_mask`` (int8, (N, n)); after ``step``, for the envs that
stepped, ``action_taken`` (0-5), ``collision``, ``cost`` and ``is_success``. With
``full_info=True``: all the keys of the single env's info (zones, sonar, goal_distance, pose,
forced, collisions, moved, intervention, back_move), equal to ``SyncVectorEnv``'s.

### Returned arrays

Every call returns fresh arrays, which no later call changes, none a view of another: the
observations copied as ``SyncVectorEnv(copy=True)`` copies them, rewards, flags and every info
array and mask as ``SyncVectorEnv`` makes them. ``copy=False`` returns the env's own
observations instead (read-only, overwritten by the next ``reset`` or ``step``), as
``SyncVectorEnv(copy=False)`` returns its buffer.

### Masks

:meth:`NavVectorEnv.action_masks` is ``(N, n)`` bool, row ``i`` the single env's
``action_masks()``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numba.core import types
from numba.experimental import structref

from roughnav._numba import numba as nb
from roughnav.errors import ConfigError, InputError
from roughnav.sim import controller as C
from roughnav.sim import kernels as K
from roughnav.sim.borrow import borrow
from roughnav.sim.config import ACTION_BACK, DEFAULT_MAX_STEPS
from roughnav.sim.env import NavEnv, RandomNavEnv, ResetNeeded, jsonable_spec
from roughnav.sim.generators import N_FIELDS, addresses, generator_at
from roughnav.sim.records import N_SONARS, N_ZONES, ROBOT, Noise, Sensing

#: the info keys of the lean default: state keys (after reset and step) and step keys
LEAN_STATE_KEYS: tuple[str, ...] = ("action_mask",)
LEAN_STEP_KEYS: tuple[str, ...] = ("action_taken", "collision", "cost", "is_success")
_INT64 = np.dtype(np.int64)
_STRIDES = (_INT64.itemsize,)  # of a contiguous (N,) int64 array


class Batch(NamedTuple):
    """The N robots' state and buffers; row ``i`` is sub-env ``i`` (the single env's records,
    one row each)."""

    robots: np.ndarray  # ROBOT (N,)
    uniform: np.ndarray  # float64 (N, 9): Noise.uniform of each env
    normal: np.ndarray  # float64 (N, 9): Noise.normal of each env
    sonar: np.ndarray  # float64 (N, 9): Sensing.sonar
    zones: np.ndarray  # float64 (N, 3): Sensing.zones
    levels: np.ndarray  # int64 (N, 4): Sensing.levels, the observations
    allowed: np.ndarray  # bool (N, 5 or 6): the controller's allowed set
    elapsed: np.ndarray  # int64 (N,): decisions this episode (the TimeLimit's count)
    collisions: np.ndarray  # int64 (N,): collisions this episode
    done: np.ndarray  # bool (N,): the episode ended (terminated or truncated) and awaits a reset

    @classmethod
    def zeros(cls, n: int, n_choices: int) -> Batch:
        return cls(np.zeros(n, dtype=ROBOT), np.zeros((n, N_SONARS)), np.zeros((n, N_SONARS)),
                   np.zeros((n, N_SONARS)), np.zeros((n, N_ZONES)),
                   np.zeros((n, 4), dtype=np.int64), np.ones((n, n_choices), dtype=np.bool_),
                   np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
                   np.zeros(n, dtype=np.bool_))


class Moves(NamedTuple):
    """What the last batched step did; row ``i`` is zero where env ``i`` did not move (it was
    reset instead), so that the info needs no masking of its values."""

    stepped: np.ndarray  # bool (N,): env i made a move (False: it was autoreset)
    move: np.ndarray  # int64 (N,): the move made, 0..5
    reward: np.ndarray  # float64 (N,)
    collided: np.ndarray  # bool (N,)
    terminated: np.ndarray  # bool (N,): the goal was reached
    truncated: np.ndarray  # bool (N,): max_episode_steps decisions were made
    moved: np.ndarray  # float64 (N,): distance moved (m)
    intervention: np.ndarray  # bool (N,): the shield restricted the decision
    cost: np.ndarray  # float64 (N,): the safety cost, 1.0 for a collision
    back_move: np.ndarray  # bool (N,): the move made was the back move

    @classmethod
    def zeros(cls, n: int) -> Moves:
        b = np.zeros(n, dtype=np.bool_)
        return cls(b, np.zeros(n, dtype=np.int64), np.zeros(n), b.copy(), b.copy(), b.copy(),
                   np.zeros(n), b.copy(), np.zeros(n), b.copy())


@structref.register
class _RecordsType(types.StructRef):
    """numba's type of :class:`Records`."""


class Records(structref.StructRefProxy):
    """The records every batched reset and step reads and writes, held by one reference in
    numba's memory (make it with :func:`records`): the world, the robot's parameters, the
    controller's record, the :class:`Batch`, the Generators' table and the :class:`Moves` out.

    A call then takes this one handle instead of the records themselves, whose 27 arrays numba
    would unbox one by one on every call (measured: about 1.3 us a call, against 0.2). It keeps
    the arrays alive; Python reads and writes the very same arrays. It cannot be copied or
    pickled: an env makes it anew (``NavVectorEnv._bind``)."""


structref.define_proxy(Records, _RecordsType,
                       ["world", "params", "control", "batch", "generators", "out"])


@nb.njit(cache=True)
def records(world, params, control, batch, generators, out):
    """The :class:`Records` of these records (compiled once, then loaded from numba's cache)."""
    return Records(world, params, control, batch, generators, out)


@nb.njit(cache=True, inline="always")
def _borrowed(rec):
    """The records of ``rec`` as borrowed views (roughnav.sim.borrow): the caller holds ``rec``,
    which holds them, for the call."""
    return borrow((rec.world, rec.params, rec.control, rec.batch, rec.generators, rec.out))


# ------------------------------------------------------------------------------------------------
# compiled: one loop over the robots, each a call of the controller
# ------------------------------------------------------------------------------------------------
#: The controller's step (the very function the single env and the learner call) compiled into the
#: batch loop: a call would pass about a hundred machine words of records per robot (measured: the
#: inlined step is about 10% faster per robot; compiling it takes about 10 s more, once).
_controller_step = nb.njit(cache=True, inline="always")(C.step.py_func)


@nb.njit(cache=True, inline="always")
def first_bad_action(actions, n):
    """Index of the first action outside 0..n-1, or -1."""
    for i in range(actions.shape[0]):
        if actions[i] < 0 or actions[i] >= n:
            return i
    return -1


@nb.njit(cache=True, inline="always")
def _noise(params, batch, generators, i):
    """Env ``i``'s noise of one sensing, drawn from its Generator into its rows of the batch
    (nothing is drawn when noise is off)."""
    noise = Noise(batch.uniform[i], batch.normal[i])
    K.draw_noise(params, generator_at(generators, i), noise)
    return noise


@nb.njit(cache=True, inline="always")
def _reset_one(world, params, control, batch, generators, i, x, y, heading):
    C.reset(world, params, control, batch.robots[i:i + 1], x, y, heading,
            _noise(params, batch, generators, i),
            Sensing(batch.sonar[i], batch.zones[i], batch.levels[i]), batch.allowed[i])
    batch.elapsed[i] = 0
    batch.collisions[i] = 0
    batch.done[i] = False


@nb.njit(cache=True)
def reset_batch(rec, mask, x, y, heading):
    """Reset the envs where ``mask`` (of :class:`Records` ``rec``): the robot at (x, y) facing
    ``heading`` (radians), sensed with noise drawn from its Generator (row ``i`` of
    ``rec.generators``)."""
    world, params, control, batch, generators, _ = _borrowed(rec)
    mask = borrow(mask)
    for i in range(mask.shape[0]):
        if mask[i]:
            _reset_one(world, params, control, batch, generators, i, x, y, heading)


#: what :func:`step_batch` returns when an env whose episode ended would be stepped without
#: NEXT_STEP autoreset (below any ``-1 - i`` of a bad action)
ENDED = -(1 << 62)


@nb.njit(cache=True)
def step_batch(rec, actions, max_steps, next_step):
    """One decision of every env of :class:`Records` ``rec``, each sensing with noise drawn from
    its Generator (row ``i`` of ``rec.generators``), what it did written to ``rec.out``: with
    ``next_step`` (NEXT_STEP autoreset) an env whose episode ended is reset at the world's
    start, the others make ``actions[i]`` through :func:`roughnav.sim.controller.step`. An
    episode ends on reaching the goal or after ``max_steps`` decisions (0: never).

    Returns how many envs were reset (with ``next_step``) or ended their episode in this step
    (without). Nothing is drawn or moved (one compiled call checks and steps) when it returns
    ``-1 - i``, ``actions[i]`` being the first action outside the allowed set's range, or
    :data:`ENDED`: without ``next_step``, an env whose episode ended awaits a reset."""
    # the caller owns every array: views without reference counts (roughnav.sim.borrow)
    world, params, control, batch, generators, out = _borrowed(rec)
    actions = borrow(actions)
    bad = first_bad_action(actions, batch.allowed.shape[1])
    if bad >= 0:
        return -1 - bad
    n = actions.shape[0]
    if not next_step:
        for i in range(n):
            if batch.done[i]:
                return ENDED
    count = 0
    for i in range(n):
        if batch.done[i]:  # (only with next_step)
            count += 1
            _reset_one(world, params, control, batch, generators, i, world.start_x,
                       world.start_y, world.start_heading)
            out.stepped[i] = False
            out.move[i] = 0
            out.reward[i] = 0.0
            out.collided[i] = False
            out.terminated[i] = False
            out.truncated[i] = False
            out.moved[i] = 0.0
            out.intervention[i] = False
            out.cost[i] = 0.0
            out.back_move[i] = False
            continue
        move, reward, collided, reached, moved, intervention = _controller_step(
            world, params, control, batch.robots[i:i + 1], actions[i],
            _noise(params, batch, generators, i),
            Sensing(batch.sonar[i], batch.zones[i], batch.levels[i]), batch.allowed[i])
        batch.elapsed[i] += 1
        batch.collisions[i] += collided
        truncated = max_steps > 0 and batch.elapsed[i] >= max_steps
        out.stepped[i] = True
        out.move[i] = move
        out.reward[i] = reward
        out.collided[i] = collided
        out.terminated[i] = reached
        out.truncated[i] = truncated
        out.moved[i] = moved
        out.intervention[i] = intervention
        out.cost[i] = 1.0 if collided else 0.0
        out.back_move[i] = move == ACTION_BACK
        batch.done[i] = reached or truncated
        if batch.done[i] and not next_step:
            count += 1
    return count


# ------------------------------------------------------------------------------------------------
# info arrays, by key (the single env's info keys, one array over the envs each)
# ------------------------------------------------------------------------------------------------
#: every info key of the full info: state keys (after reset and step) and step keys
STATE_INFO_KEYS: tuple[str, ...] = ("zones", "sonar", "goal_distance", "pose", "action_mask",
                                    "forced")
STEP_INFO_KEYS: tuple[str, ...] = ("action_taken", "collision", "cost", "collisions",
                                   "is_success", "moved", "intervention", "back_move")

#: x, y and theta of a ROBOT row (its first three fields, float64 one after the other) as one
#: float64 (3,) field: the robots viewed through it are the (N, 3) poses, without a copy
assert ROBOT.fields is not None  # a structured dtype
_POSE = np.dtype({"names": ["pose"], "formats": [(np.float64, 3)],
                  "offsets": [ROBOT.fields["x"][1]], "itemsize": ROBOT.itemsize})


def info_sources(batch: Batch, moves: Moves) -> dict[str, np.ndarray]:
    """Each info key's values over the envs, a view of the batch's state (the state keys) or of
    the last step's :class:`Moves` (the step keys); an info holds copies of them. Made once per
    env: making a view costs about as much as copying it."""
    robots = batch.robots
    return {"zones": batch.zones, "sonar": batch.sonar, "goal_distance": robots["goal_distance"],
            "pose": robots.view(_POSE)["pose"], "action_mask": batch.allowed.view(np.int8),
            "forced": robots["forced"], "action_taken": moves.move, "collision": moves.collided,
            "cost": moves.cost, "collisions": batch.collisions, "is_success": moves.terminated,
            "moved": moves.moved, "intervention": moves.intervention,
            "back_move": moves.back_move}


def _masked(values: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """A copy of ``values`` with the rows outside ``mask`` zero, as Gymnasium fills the envs that
    lack a key (``None``: every env has it)."""
    if mask is None:
        return values.copy()
    rows = mask if values.ndim == 1 else mask[:, None]
    return np.where(rows, values, values.dtype.type(0))  # (about 30% faster than indexing)


def _resolve_autoreset(mode: Any) -> AutoresetMode:
    if isinstance(mode, AutoresetMode):
        return mode
    try:
        return AutoresetMode(mode)
    except ValueError:
        valid = ", ".join(repr(m.value) for m in AutoresetMode)
        raise ConfigError(f"must be a gymnasium.vector.AutoresetMode or one of {valid} (got "
                          f"{mode!r})", where="autoreset_mode") from None


def _positive_int(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ConfigError(f"must be an integer >= 1 (got {value!r})", where=name)
    return int(value)


class NavVectorEnv(VectorEnv):
    """N robots of :class:`roughnav.sim.env.NavEnv` stepped in one compiled call. See the module
    docstring for seeds, autoreset, info and masks.

    Args:
        num_envs: N.
        max_episode_steps: decisions per episode before truncation (``None``: never).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default), ``SAME_STEP`` or ``DISABLED``
            (or their values ``"NextStep"``, ``"SameStep"``, ``"Disabled"``).
        full_info: the single env's full info instead of the lean keys.
        copy: ``reset`` and ``step`` return a copy of the observations (as Gymnasium's
            ``SyncVectorEnv(copy=True)``); ``False``: the env's own observations, read-only, which
            the next ``reset`` or ``step`` overwrites.
        **kwargs: the single env's keyword arguments (``gym.make``'s), the same for all envs.
    """

    # gymnasium declares metadata an instance attribute (each env copies it with its mode)
    metadata: dict[str, Any] = {"render_modes": [],  # noqa: RUF012
                                "autoreset_mode": AutoresetMode.NEXT_STEP}
    #: the single env each sub-env is (it resolves and checks the keyword arguments)
    single_env_class: ClassVar[type[NavEnv]] = NavEnv
    _spec: Any = None

    def __init__(
        self,
        num_envs: int = 1,
        *,
        max_episode_steps: int | None = DEFAULT_MAX_STEPS,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        full_info: bool = False,
        copy: bool = True,
        **kwargs: Any,
    ) -> None:
        self.num_envs = _positive_int(num_envs, "num_envs")
        self.max_episode_steps = max_episode_steps
        self.autoreset_mode = _resolve_autoreset(autoreset_mode)
        if not isinstance(full_info, bool):
            raise ConfigError(f"must be True or False (got {full_info!r})", where="full_info")
        self.full_info = full_info
        if not isinstance(copy, bool):
            raise ConfigError(f"must be True or False (got {copy!r})", where="copy")
        self.copy = copy
        if kwargs.get("render_mode") is not None:
            raise ConfigError("the native vector env does not render; use gym.make_vec(..., "
                              "vectorization_mode='sync') for frames", where="render_mode")
        # one single env resolves and checks everything (world, config, shield, controller); its
        # records are the ones every robot of the batch reads
        self.env = self.single_env_class(**kwargs)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
        self.render_mode = None
        self.single_action_space = self.env.action_space
        self.single_observation_space = self.env.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        n = self.num_envs
        self._n_choices = int(self.env.action_space.n)
        self._shape = (n,)  # of the actions
        self._next_step = self.autoreset_mode is AutoresetMode.NEXT_STEP
        self._batch = Batch.zeros(n, self._n_choices)
        self._moves = Moves.zeros(n)
        self._noisy = self.env._noisy
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._seeds: list[int | None] = [None] * n
        self._generators = np.zeros((n, N_FIELDS), dtype=np.uintp)  # generators.addresses rows
        self._unreset = np.ones(n, dtype=np.bool_)  # never reset yet
        self._ready = False  # every env was reset
        self._all = np.ones(n, dtype=np.bool_)
        self._bind()

    def _bind(self) -> None:
        """The compiled batched reset and step, resolved once for this env's types, and the
        arrays a step reads its outputs from."""
        sim, b = self.env.sim, self._batch
        # the records every reset and step passes, as one handle
        if not hasattr(self, "_control"):  # one online memory row per robot, kept by copies
            self._control = self.env.control_record(self.num_envs)
        b.robots["row"] = np.arange(self.num_envs)
        self._records = records(sim.record, sim.params, self._control, b, self._generators,
                                self._moves)
        self._reset_fn = C.bind(reset_batch, self._records, self._all, 0.0, 0.0, 0.0)
        self._step_fn = C.bind(step_batch, self._records, np.zeros(self.num_envs, np.int64), 0,
                               True)
        sources = info_sources(b, self._moves)
        state_keys, step_keys = (STATE_INFO_KEYS, STEP_INFO_KEYS) if self.full_info else \
            (LEAN_STATE_KEYS, LEAN_STEP_KEYS)
        self._state_sources = tuple((key, "_" + key, sources[key]) for key in state_keys)
        self._step_sources = tuple((key, "_" + key, sources[key]) for key in step_keys)
        self._masks_source = sources["action_mask"]
        self._forced_view = sources["forced"]
        if self.copy:
            self._observe: Callable[[], np.ndarray] = b.levels.copy
        else:
            levels = b.levels.view()
            levels.flags.writeable = False  # the env's own: nothing the user does may change it
            self._observe = lambda: levels

    @property
    def max_episode_steps(self) -> int | None:
        """Decisions per episode before truncation (``None``: never)."""
        return self._max_steps or None

    @max_episode_steps.setter
    def max_episode_steps(self, value: int | None) -> None:
        # the compiled step's count, 0 for never
        self._max_steps = 0 if value is None else _positive_int(value, "max_episode_steps")

    # ---- the single env's resolved set-up ----
    @property
    def world(self) -> Any:
        return self.env.world

    @property
    def config(self) -> Any:
        return self.env.config

    @property
    def controller(self) -> C.ControllerConfig:
        return self.env.controller

    @property
    def shield_mode(self) -> str:
        return self.env.shield_mode

    @property
    def forbidden(self) -> np.ndarray:
        return self.env.forbidden

    # ---- seeds ----
    # a tuple, one per sub-env, and read-only (reset(seed=...) sets them); VectorEnv's is one
    # Generator, settable
    @property  # type: ignore[misc]
    def np_random(self) -> tuple[np.random.Generator, ...]:  # type: ignore[override]
        """Each sub-env's generator (made with a random seed on first use, as gym.Env's)."""
        return tuple(self._rng(i) for i in range(self.num_envs))

    @property
    def np_random_seed(self) -> tuple[int, ...]:  # type: ignore[override]  # one seed per sub-env
        for i in range(self.num_envs):
            self._rng(i)
        return tuple(self._seeds)  # type: ignore[arg-type]  # every seed is set by _rng above

    def _rng(self, i: int) -> np.random.Generator:
        if self._rngs[i] is None:
            self._set_rng(i, *seeding.np_random())
        rng = self._rngs[i]
        assert rng is not None  # set just above
        return rng

    def _set_rng(self, i: int, rng: np.random.Generator, seed: int | None) -> None:
        self._rngs[i], self._seeds[i] = rng, seed
        self._generators[i] = addresses(rng)  # the compiled loop draws from it by address

    def _seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, int | np.integer) and not isinstance(seed, bool):
            return [int(seed) + i for i in range(n)]
        if isinstance(seed, str | bytes) or not isinstance(seed, Sequence) or len(seed) != n:
            raise ConfigError(f"must be None, an integer (env i gets seed + i) or a list of "
                              f"{n} seeds (got {seed!r})", where="seed")
        return list(seed)

    def _ensure_rngs(self, mask: np.ndarray) -> None:
        """A Generator for each env in ``mask`` (the compiled reset draws from it)."""
        if self._noisy:
            for i in np.flatnonzero(mask):
                self._rng(int(i))

    # ---- gymnasium API ----
    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every env, or those of ``options["reset_mask"]`` (bool (N,)); the other options
        are the single env's (``start``), for every env reset."""
        seeds = self._seed_list(seed)
        if options is not None and not isinstance(options, dict):
            raise ConfigError(f"must be a dict (got {type(options).__name__})", where="options")
        options = dict(options or {})
        mask = self._reset_mask(options.pop("reset_mask", None))
        x, y, heading = self.env.start_pose(options)
        # every seed checked (by gymnasium's seeding) before any env changes
        fresh = {i: seeding.np_random(seeds[i]) for i in np.flatnonzero(mask)
                 if seeds[i] is not None}
        for i, (rng, used) in fresh.items():
            self._set_rng(int(i), rng, used)
        self._ensure_rngs(mask)
        self._reset_fn(self._records, mask, x, y, heading)
        self._unreset &= ~mask
        self._ready = not self._unreset.any()
        return self._observe(), self._info(None if mask is self._all else mask, False)

    def _reset_mask(self, mask: Any) -> np.ndarray:
        if mask is None:
            return self._all
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ \
                or mask.shape != (self.num_envs,):
            raise ConfigError(f"must be a numpy bool array of shape ({self.num_envs},) (got "
                              f"{getattr(mask, 'dtype', type(mask).__name__)} "
                              f"{getattr(mask, 'shape', '')})", where="options['reset_mask']")
        if not mask.any():
            raise ConfigError("must reset at least one env", where="options['reset_mask']")
        return mask.copy()

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._ready:
            raise ResetNeeded("call reset() before step() (every env must have been reset)")
        a = actions
        # int64 (N,) contiguous goes straight to the compiled step, which checks the range
        if not (a.__class__ is np.ndarray and a.dtype is _INT64 and a.shape == self._shape
                and a.strides == _STRIDES):
            a = self._actions(a)
        m = self._moves
        n = self._step_fn(self._records, a, self._max_steps, self._next_step)
        # n: NEXT_STEP: envs reset instead of stepped; otherwise: episodes ended (0: every env
        # moved and goes on, the common step)
        info = self._moved_info(self._all) if n == 0 else self._uncommon_info(a, n)
        return self._observe(), m.reward.copy(), m.terminated.copy(), m.truncated.copy(), info

    def _uncommon_info(self, a: np.ndarray, n: int) -> dict[str, Any]:
        """The info of a step that reset ``n`` envs (NEXT_STEP) or in which ``n`` episodes
        ended, or the error the step was refused with (``n`` < 0)."""
        if n == ENDED:
            raise ResetNeeded(f"envs {np.flatnonzero(self._batch.done).tolist()} ended their "
                              f"episode: reset them with reset(options={{'reset_mask': mask}})")
        if n < 0:  # a bad action: nothing was drawn or moved
            self._check_actions(a, -1 - n)
        if self._next_step:  # these envs were reset instead of stepped
            return self._info(None, False) if n == self.num_envs else \
                self._moved_info(self._moves.stepped)
        if self.autoreset_mode is AutoresetMode.SAME_STEP:
            return self._reset_ended()
        return self._moved_info(self._all)  # DISABLED: the caller resets the ended envs

    def _reset_ended(self) -> dict[str, Any]:
        """SAME_STEP: reset the envs whose episode this step ended; the step's info, with what
        they ended with in ``final_obs`` and ``final_info``."""
        b, sim = self._batch, self.env.sim
        done = b.done.copy()
        final_obs = np.full(self.num_envs, None, dtype=object)
        for i in np.flatnonzero(done):
            final_obs[i] = b.levels[i].copy()
        info = {"final_obs": final_obs, "_final_obs": done,
                "final_info": self._info(done, done, mask_steps=True),
                "_final_info": done.copy()}
        self._reset_fn(self._records, done, sim.record.start_x, sim.record.start_y,
                       sim.record.start_heading)
        # the ended envs' step is in final_info; Moves holds it too: masked out of the top level
        info.update(self._info(None, False if done.all() else ~done, mask_steps=True))
        return info

    def _actions(self, actions: Any) -> np.ndarray:
        """The actions as int64 (N,), C-contiguous (their range is checked by the compiled step,
        before anything is drawn or moved)."""
        a = np.asarray(actions)
        n = self._n_choices
        if a.dtype.kind in "biu" or (a.dtype.kind == "f" and np.all(a == np.round(a))):
            a = np.ascontiguousarray(a, dtype=np.int64)
        else:
            raise InputError(f"actions must be integers 0..{n - 1}, one per env (got "
                             f"{a.dtype} {a.tolist()!r})")
        if a.shape != self._shape:
            raise InputError(f"actions must have shape ({self.num_envs},), one per env (got "
                             f"{a.shape})")
        return a

    def _check_actions(self, a: np.ndarray, bad: int) -> None:
        """Raise for ``a[bad]``, the first action out of range (``bad`` -1: none)."""
        if bad >= 0:
            raise InputError(f"env {bad}: action must be an integer 0..{self._n_choices - 1} "
                             f"(got {a[bad]})")

    def _info(self, state: np.ndarray | None, stepped: np.ndarray | bool | None, *,
              mask_steps: bool = False) -> dict[str, Any]:
        """The vector info: the state keys for the envs in ``state``, the step keys for those in
        ``stepped``. A mask is a bool array, ``None`` for every env, or ``False`` for none (the
        keys are then left out, as Gymnasium leaves out a key no env has). The step values are
        read from :class:`Moves`, whose rows are zero where an env did not move, unless
        ``mask_steps``."""
        info: dict[str, Any] = {}
        state_mask = self._all if state is None else state
        for key, mask_key, values in self._state_sources:
            info[key] = _masked(values, state)
            info[mask_key] = state_mask.copy()
        if stepped is False:
            return info
        step_mask = self._all if stepped is None else stepped
        values_mask = stepped if mask_steps else None
        for key, mask_key, values in self._step_sources:
            # (stepped is an array here: False returned above, True is not passed by the callers)
            info[key] = _masked(values, values_mask)  # type: ignore[arg-type]
            info[mask_key] = step_mask.copy()  # type: ignore[union-attr]
        return info

    def _moved_info(self, stepped: np.ndarray) -> dict[str, Any]:
        """The info of a step in which the envs of ``stepped`` moved, ``_info(None, stepped)``;
        written out for the lean keys (the generic loop costs about 0.5 us more per step)."""
        if self.full_info:
            return self._info(None, stepped)
        m, every = self._moves, self._all
        return {"action_mask": self._masks_source.copy(), "_action_mask": every.copy(),
                "action_taken": m.move.copy(), "_action_taken": stepped.copy(),
                "collision": m.collided.copy(), "_collision": stepped.copy(),
                "cost": m.cost.copy(), "_cost": stepped.copy(),
                "is_success": m.terminated.copy(), "_is_success": stepped.copy()}

    def action_masks(self) -> np.ndarray:
        """(N, n) bool: row i is sub-env i's ``action_masks()`` (the allowed set; on a forced
        decision only action 0)."""
        masks = self._batch.allowed.copy()
        forced = self._forced_view if self._ready else self._forced_view & ~self._unreset
        if forced.any():
            masks[forced] = False
            masks[forced, 0] = True
        return masks

    def close_extras(self, **kwargs: Any) -> None:
        self.env.close()

    # ---- copies and the recorded spec ----
    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        for key in ("_reset_fn", "_step_fn", "_records", "_state_sources", "_step_sources",
                    "_masks_source", "_forced_view", "_observe", "_generators"):
            state.pop(key, None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._generators = np.zeros((self.num_envs, N_FIELDS), dtype=np.uintp)
        for i, rng in enumerate(self._rngs):  # addresses belong to one process: read them anew
            if rng is not None:
                self._generators[i] = addresses(rng)
        self._bind()

    @property
    def spec(self) -> Any:
        return self._spec

    @spec.setter
    def spec(self, value: Any) -> None:
        value = jsonable_spec(value, self.forbidden)
        if value is not None and isinstance(value.kwargs.get("autoreset_mode"), AutoresetMode):
            kwargs = {**value.kwargs, "autoreset_mode": value.kwargs["autoreset_mode"].value}
            value = dataclasses.replace(value, kwargs=kwargs)
        self._spec = value


class RandomNavVectorEnv(NavVectorEnv):
    """:class:`NavVectorEnv` of :class:`roughnav.sim.env.RandomNavEnv`: ``seed`` picks the one
    random world all the robots share."""

    single_env_class: ClassVar[type[NavEnv]] = RandomNavEnv

