"""The shielded controller (roughnav.sim.controller), through the env that exposes it: the
collision reflex, the forced back move, the give-way, the fallbacks, the back move as a choice,
the oracle, substitution of a forbidden action, and the per-cycle memory."""

from __future__ import annotations

import numpy as np
import pytest

from roughnav.errors import ConfigError
from roughnav.sim.config import ACTION_BACK
from roughnav.sim.controller import SUBSTITUTES, ControllerConfig
from roughnav.sim.env import NavEnv
from roughnav.sim.world import World

from .conftest import empty_world

EVERYTHING = np.ones((256, 5), dtype=bool)  # a shield that forbids all five actions everywhere


def _walled(**kw) -> World:
    """Start 0.25 m in front of a wall that lies towards the goal (goal frame: action 0 hits)."""
    return empty_world(start=(5.0, 5.0, 0.0), goal=(9.0, 5.0, 0.3),
                       walls=((5.0 + 0.2 + 0.1, 3.0, 5.0 + 0.2 + 0.1, 7.0),), **kw)


def test_defaults_are_reproduces():
    """The env's default robot is the one ``roughnav reproduce`` learns with."""
    from roughnav.agents.qlearning import QLearningConfig

    assert QLearningConfig().controller() == ControllerConfig()
    env = NavEnv("complex")
    assert env.controller == ControllerConfig("back", "forced", "back", 2)
    assert env.shield_mode == "none" and not env.forbidden.any()


def test_collision_reflex_backs_off_once_after_a_collision():
    env = NavEnv(_walled())
    env.reset(seed=0)
    _, r, _, _, info = env.step(0)  # into the wall
    assert info["collision"] and r == -2.0 and info["forced"]
    _, _, _, _, info = env.step(0)  # whatever is passed: the back move
    assert info["action_taken"] == ACTION_BACK and not info["collision"]
    assert not info["forced"]  # the reflex never follows a back move
    assert env.step(0)[4]["action_taken"] == 0  # the policy's choice again
    # without the reflex the robot pushes on into the wall
    env = NavEnv(_walled(), on_collision="continue")
    env.reset(seed=0)
    takes = [env.step(0)[4] for _ in range(3)]
    assert [i["action_taken"] for i in takes] == [0, 0, 0] and all(i["collision"] for i in takes)
    assert not any(i["forced"] for i in takes)


def test_reset_clears_the_controllers_memory():
    env = NavEnv(_walled())
    env.reset(seed=0)
    assert env.step(0)[4]["forced"]  # a reflex is pending ...
    _, info = env.reset()
    assert not info["forced"]  # ... and is gone after the reset
    assert env.step(1)[4]["action_taken"] == 1


def test_all_forbidden_back_and_the_give_way():
    """Everything forbidden: the back move; when the back move itself collides, the shield
    gives way for one decision (instead of pushing backwards into what stopped it)."""
    # facing away from the goal with a wall right behind: the back move hits it
    w = empty_world(start=(5.0, 5.0, 0.0), goal=(9.0, 5.0, 0.3),
                    walls=((4.7, 3.0, 4.7, 7.0),))
    env = NavEnv(w, shield=EVERYTHING)
    _, info = env.reset(seed=0)
    assert info["forced"] and list(info["action_mask"]) == [0] * 5
    _, _, _, _, info = env.step(3)
    assert info["action_taken"] == ACTION_BACK and info["collision"] and info["intervention"]
    assert not info["forced"] and list(info["action_mask"]) == [1] * 5  # the give-way
    _, _, _, _, info = env.step(3)
    assert info["action_taken"] == 3 and not info["intervention"]  # a free choice, counted so
    assert info["forced"]  # everything forbidden again: back


def test_fallback_yield_lets_the_policy_choose():
    env = NavEnv("simple", shield=EVERYTHING, on_all_forbidden="yield")
    _, info = env.reset(seed=0)
    assert not info["forced"] and list(info["action_mask"]) == [1] * 5
    for a in (2, 4, 0):
        _, _, _, _, info = env.step(a)
        assert info["action_taken"] == a and not info["intervention"]


@pytest.mark.parametrize("window", [0, 1, 2, 3])
def test_fallback_retreat_yield(window):
    """One back move (a retreat); an all-forbidden state within ``window`` decisions after it
    yields; after the window the next one retreats again."""
    env = NavEnv("complex", shield=EVERYTHING, on_all_forbidden="retreat_yield",
                 retreat_window=window)
    _, info = env.reset(seed=0)
    taken = []
    for _ in range(3 * (window + 1)):
        _, _, _, _, info = env.step(1)
        taken.append(info["action_taken"])
    assert taken == ([ACTION_BACK] + [1] * window) * 3


def test_retreat_window_restarts_at_reset():
    env = NavEnv("complex", shield=EVERYTHING, on_all_forbidden="retreat_yield")
    env.reset(seed=0)
    assert env.step(1)[4]["action_taken"] == ACTION_BACK
    _, info = env.reset()
    assert info["forced"]  # a new cycle: the first all-forbidden state retreats again
    assert env.step(1)[4]["action_taken"] == ACTION_BACK


def test_forbidden_action_is_replaced_by_the_nearest_allowed():
    table = np.zeros((256, 5), dtype=bool)
    table[:, [0, 1]] = True  # forbid 0° and +20° everywhere
    env = NavEnv("simple", shield=table, on_collision="continue")
    env.reset(seed=0)
    # 0° -> nearest allowed: -20° (+20° is forbidden); +20° -> +45° (25° away) before -20° (40°)
    assert env.step(0)[4]["action_taken"] == 3
    assert env.step(1)[4]["action_taken"] == 2
    assert env.step(4)[4]["action_taken"] == 4  # allowed: itself
    assert list(SUBSTITUTES[0]) == [0, 1, 3, 2, 4]
    assert list(SUBSTITUTES[ACTION_BACK]) == [2, 4, 1, 3, 0]  # 180°: the widest turns first


def test_oracle_forbids_exactly_the_moves_that_collide():
    env = NavEnv("complex", shield="oracle", action_frame="heading")
    _, info = env.reset(seed=0)
    rng = np.random.default_rng(0)
    restricted = collisions = 0
    for _ in range(400):
        mask = info["action_mask"]
        restricted += int(mask.sum() < 5)
        _, _, term, trunc, info = env.step(int(rng.integers(0, 5)))  # forbidden ones replaced
        collisions += info["collision"]
        if term or trunc:
            _, info = env.reset()
    assert restricted > 0 and collisions == 0


def test_back_move_as_a_choice_and_the_oracles_view_of_it():
    w = empty_world(start=(5.0, 5.0, 0.0), goal=(9.0, 5.0, 0.3),
                    walls=((4.7, 3.0, 4.7, 7.0),))  # the back move would hit this wall
    env = NavEnv(w, back_move="choice", shield="oracle")
    _, info = env.reset(seed=0)
    assert len(info["action_mask"]) == 6 and info["action_mask"][ACTION_BACK] == 0
    env = NavEnv(w, back_move="choice", shield=np.zeros((256, 5), dtype=bool))
    _, info = env.reset(seed=0)
    assert info["action_mask"][ACTION_BACK] == 1  # the rules never forbid it


def test_controller_config_is_validated():
    for bad in ({"on_collision": "stop"}, {"back_move": "never"},
                {"on_all_forbidden": "panic"}, {"retreat_window": -1},
                {"retreat_window": 1.5}, {"retreat_window": True}):
        with pytest.raises(ConfigError):
            ControllerConfig(**bad)
