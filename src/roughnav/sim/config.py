"""Simulator parameters (:class:`SimConfig`), the actions, and the kernels' parameter record
(:meth:`SimConfig.params`, a :class:`roughnav.sim.records.SimParams`).

Lengths are metres, angles degrees in the dataclass (radians inside the kernels). The defaults
are chosen so that the paper's state boxes (section 4.1) mean something for a robot of this
size; see docs/sim.md for the reasoning behind each value.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Literal

import numpy as np

from roughnav.errors import ConfigError, check_keys
from roughnav.sim.records import N_SONARS, SimParams

ActionFrame = Literal["goal", "heading"]
ZoneFrame = Literal["action", "heading"]
RewardMode = Literal["paper", "task"]

#: The default frame for the five turn angles, chosen by measurement (benchmarks/action_frame.py,
#: docs/experiments.md): in the heading frame the 256 states hold no goal bearing and neither
#: learner reaches the goal in the complex world.
DEFAULT_ACTION_FRAME: ActionFrame = "goal"

#: Turn angles of actions 0..4 in degrees, left positive (paper section 4.2, same numbering as
#: the decision table's D). Move 5 is the back move (no turn, one step backwards).
TURN_ANGLES_DEG: tuple[float, ...] = (0.0, 20.0, 45.0, -20.0, -45.0)
N_ACTIONS = len(TURN_ANGLES_DEG)  # the decision table's actions
ACTION_BACK = N_ACTIONS  # the back move's index
N_MOVES = N_ACTIONS + 1  # the five actions and the back move (the Q-table's columns)


def move_label(move: int, unit: str = "") -> str:
    """``"0"``, ``"+20"``, ``"+45"``, ``"-20"``, ``"-45"`` (with ``unit`` appended, e.g. "°"),
    or ``"back"`` for the back move."""
    if move == ACTION_BACK:
        return "back"
    a = TURN_ANGLES_DEG[move]
    return ("0" if a == 0 else f"{a:+g}") + unit


#: what the controller does where the shield forbids all five actions (roughnav.sim.controller)
FALLBACKS: tuple[str, ...] = ("back", "yield", "retreat_yield", "patient")

#: the moves' names, as the columns of a saved Q-table
MOVE_LABELS: tuple[str, ...] = tuple(move_label(m) for m in range(N_MOVES))

#: decisions per learning cycle (one episode of the Gymnasium env) before truncation
DEFAULT_MAX_STEPS = 500

#: Sonar axes in degrees relative to the direction the ring faces, three per zone, in the order
#: F, F, F, L, L, L, R, R, R. With the default 20 degree beams the forward zone spans -20..20 and
#: the side zones 20..80 and -80..-20: each zone covers the directions of the moves the decision
#: table ties to it (forward 0°; left turns +20°, +45°; right turns -20°, -45°). Measured against
#: the first layout (F -20/0/20, L 40/60/80, which tiles -90..90 but puts the ±20° moves in the
#: forward zone): the hybrid's complex-world collisions fall from 0.40 to 0.15 of Q-learning's
#: (docs/experiments.md).
DEFAULT_SONAR_ANGLES_DEG: tuple[float, ...] = (
    -10.0,
    0.0,
    10.0,  # forward
    30.0,
    50.0,
    70.0,  # left
    -30.0,
    -50.0,
    -70.0,  # right
)

@dataclass(frozen=True)
class SimConfig:
    """Physical and sensing parameters of the simulated robot.

    Attributes:
        robot_radius: radius of the circular body (m).
        step_length: length of the forward move after each turn, and of the back move (m).
        d_s: the paper's minimal safe distance (m), measured from the body surface. A bit more
            than one step, so an obstacle the next move could hit is always "danger" (da).
        d_r: the paper's maximum sonar range (m), measured from the body surface; several steps.
        beam_width_deg: full opening angle of each sonar cone (degrees, 0 < w < 180).
        sonar_angles_deg: nine cone axes relative to the heading, order F F F L L L R R R.
        noise_std: standard deviation of the Gaussian range noise (m); 0 turns it off.
        dropout: probability per sonar and decision of a lost echo (reads d_r); 0 turns it off.
        action_frame: ``"goal"``: the turn is relative to the bearing of the goal; ``"heading"``:
            relative to the current heading.
        zone_frame: ``"action"``: the sonar zones F, L, R face the direction the turn angles are
            measured from (the goal bearing in the goal frame, the heading in the heading frame),
            so that "left zone" and "turn left" mean the same side, which the decision table's
            rules presuppose; ``"heading"``: the zones always face the heading (the direction of
            the last move).
        max_steps: decisions per learning cycle before truncation (the learners'; the
            Gymnasium env's episode length is ``gym.make(..., max_episode_steps=N)``, registered
            with the same default).
        goal_tol: the goal is reached when the distance from the robot's centre to the goal
            square is below this; ``None`` means ``d_s`` (the paper's eq. (6), typo resolved).
        reward_mode: ``"paper"``: eq. (6); ``"task"``: eq. (6) without its -2 for a collision or
            for closeness (the safety signal is then only the cost, for constrained RL).
    """

    robot_radius: float = 0.2
    step_length: float = 0.25
    d_s: float = 0.3
    d_r: float = 2.0
    beam_width_deg: float = 20.0
    sonar_angles_deg: tuple[float, ...] = field(default=DEFAULT_SONAR_ANGLES_DEG)
    noise_std: float = 0.0
    dropout: float = 0.0
    action_frame: ActionFrame = DEFAULT_ACTION_FRAME
    zone_frame: ZoneFrame = "action"
    max_steps: int = DEFAULT_MAX_STEPS
    goal_tol: float | None = None
    reward_mode: RewardMode = "paper"

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> ConfigError:
            return ConfigError(f"{why} (got {getattr(self, name)!r})", where=f"SimConfig.{name}")

        for name in ("robot_radius", "step_length", "d_s", "d_r"):
            v = getattr(self, name)
            if not _is_real(v) or not v > 0 or not math.isfinite(v):
                raise bad(name, "must be a positive finite number")
        if not _is_real(self.beam_width_deg) or not 0 < self.beam_width_deg < 180:
            raise bad("beam_width_deg", "must be in (0, 180) degrees")
        if len(self.sonar_angles_deg) != N_SONARS or not all(
            _is_real(a) and math.isfinite(a) for a in self.sonar_angles_deg
        ):
            raise bad("sonar_angles_deg", f"must be {N_SONARS} finite angles (3 per zone F, L, R)")
        if not _is_real(self.noise_std) or not 0 <= self.noise_std < math.inf:
            raise bad("noise_std", "must be a finite number >= 0")
        if not _is_real(self.dropout) or not 0 <= self.dropout <= 1:
            raise bad("dropout", "must be a probability in [0, 1]")
        if self.action_frame not in ("goal", "heading"):
            raise bad("action_frame", "must be 'goal' or 'heading'")
        if self.zone_frame not in ("action", "heading"):
            raise bad("zone_frame", "must be 'action' or 'heading'")
        if self.reward_mode not in ("paper", "task"):
            raise bad("reward_mode", "must be 'paper' or 'task'")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int | np.integer):
            raise bad("max_steps", "must be an integer")
        if self.max_steps < 1:
            raise bad("max_steps", "must be >= 1")
        if self.goal_tol is not None and (
            not _is_real(self.goal_tol) or not self.goal_tol > 0 or not math.isfinite(self.goal_tol)
        ):
            raise bad("goal_tol", "must be a positive finite number or None")
        object.__setattr__(self, "sonar_angles_deg", tuple(float(a) for a in self.sonar_angles_deg))

    @property
    def zones_face_goal(self) -> bool:
        """The sonar ring faces the goal bearing: the zones face the direction the turns are
        measured from (``zone_frame="action"``), and in the goal frame that is the goal bearing;
        otherwise the ring faces the heading."""
        return self.zone_frame == "action" and self.action_frame == "goal"

    @property
    def goal_tolerance(self) -> float:
        """The effective goal tolerance (``goal_tol`` or, by default, ``d_s``)."""
        return self.d_s if self.goal_tol is None else float(self.goal_tol)

    def replace(self, **changes: Any) -> SimConfig:
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["sonar_angles_deg"] = list(self.sonar_angles_deg)
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, where: str = "SimConfig") -> SimConfig:
        check_keys(cls, data, where)
        d = dict(data)
        if "sonar_angles_deg" in d and d["sonar_angles_deg"] is not None:
            d["sonar_angles_deg"] = tuple(d["sonar_angles_deg"])
        return cls(**d)

    def params(self) -> SimParams:
        """The record the kernels read."""
        half = math.radians(self.beam_width_deg) / 2.0
        return SimParams(
            radius=float(self.robot_radius),
            step=float(self.step_length),
            d_s=float(self.d_s),
            d_r=float(self.d_r),
            goal_tol=float(self.goal_tolerance),
            noise_std=float(self.noise_std),
            dropout=float(self.dropout),
            turn_from_goal=self.action_frame == "goal",
            zones_face_goal=self.zones_face_goal,
            cos_half=math.cos(half),
            sin_half=math.sin(half),
            sonar_angles=np.radians(np.asarray(self.sonar_angles_deg, dtype=np.float64)),
            safety_reward=self.reward_mode == "paper",
        )


def _is_real(v: object) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
