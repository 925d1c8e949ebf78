"""The shortest path over the robot's own moves: a path the robot can drive, never below the
straight-line bound, and the bounds docs/experiments.md quotes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import roughnav  # noqa: F401
from roughnav.sim.config import SimConfig
from roughnav.sim.planning import shortest_path, straight_line_bound
from roughnav.sim.world import load_world, random_world


@pytest.mark.parametrize("seed", [7, 8, 21])
def test_the_path_is_driven_by_the_env_without_a_collision(seed: int) -> None:
    world = random_world(np.random.default_rng(seed), n_circles=18, robot_radius=0.2,
                         goal_tol=0.3)
    path = shortest_path(world)
    assert path.decisions >= path.lower_bound == straight_line_bound(world, SimConfig())
    env = gym.make("roughnav:Nav-simple-v0", world=world, back_move="choice",
                   max_episode_steps=500)
    env.reset(seed=0)
    for i, m in enumerate(path.moves):
        _, _, term, _, info = env.step(m)
        assert not info["collision"] and info["action_taken"] == m
        assert np.allclose(info["pose"], path.poses[i + 1])
        assert term == (i == len(path.moves) - 1)


def test_known_worlds() -> None:
    """random-7 (18 circles): 31 decisions, as the straight line to the goal square; random-8
    has no dead end: 44 decisions; the built-in worlds."""
    make = lambda s: random_world(np.random.default_rng(s), n_circles=18,  # noqa: E731
                                  robot_radius=0.2, goal_tol=0.3)
    assert shortest_path(make(7)).decisions == 31 == straight_line_bound(make(7), SimConfig())
    assert shortest_path(make(8)).decisions == 44
    assert shortest_path(load_world("simple")).decisions == 43
    assert shortest_path(load_world("complex")).decisions == 44


def test_limits_are_said() -> None:
    p = shortest_path(load_world("complex"), max_decisions=10)
    assert p.decisions == -1 and p.limit_hit and "search limit" in p.describe()
    p = shortest_path(load_world("complex"), max_nodes=1000)
    assert p.decisions == -1 and p.limit_hit


def test_an_arena_too_large_for_the_grid_is_not_searched() -> None:
    from roughnav.sim.world import World

    big = World.from_dict({"arena": {"width": 1_000_000, "height": 1_000_000},
                           "start": {"x": 1, "y": 1, "heading": 0},
                           "goal": {"x": 999_990, "y": 999_990, "half_size": 0.3}})
    p = shortest_path(big)
    assert p.decisions == -1 and p.limit_hit and "not searched" in p.describe()
    assert p.lower_bound == straight_line_bound(big, SimConfig())
