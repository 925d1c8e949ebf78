"""World files: schema validation, built-in worlds, random solvable worlds."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from roughnav.errors import ConfigError, InputError, RoughnavError
from roughnav.sim import kernels as K
from roughnav.sim.config import SimConfig
from roughnav.sim.world import (
    BUILTIN_WORLDS,
    World,
    is_solvable,
    load_world,
    random_world,
    save_world,
)

GOOD = {
    "name": "t",
    "arena": {"width": 10.0, "height": 8.0},
    "start": {"x": 1.0, "y": 1.0, "heading": 0.0},
    "goal": {"x": 9.0, "y": 7.0, "half_size": 0.3},
    "circles": [{"x": 5.0, "y": 4.0, "r": 1.0}],
    "walls": [{"x1": 2.0, "y1": 5.0, "x2": 4.0, "y2": 5.0}],
}


def write(tmp_path, data) -> str:
    p = tmp_path / "w.yaml"
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data), encoding="utf-8")
    return str(p)


def test_good_world_loads_and_roundtrips(tmp_path):
    w = load_world(write(tmp_path, GOOD))
    assert w.width == 10 and w.circles == ((5.0, 4.0, 1.0),) and w.walls == ((2.0, 5.0, 4.0, 5.0),)
    out = tmp_path / "again.yaml"
    save_world(w, out)
    assert load_world(out) == w


def _set(*pairs):
    """A mutation of GOOD: pairs of (path, value); value KeyError deletes."""

    def f():
        d = yaml.safe_load(yaml.safe_dump(GOOD))
        for path, value in pairs:
            node = d
            for k in path[:-1]:
                node = node[k]
            if value is KeyError:
                del node[path[-1]]
            else:
                node[path[-1]] = value
        return d

    return f


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (_set((["colour"], "red")), "colour: unknown key"),
        (_set((["circles", 0, "z"], 1.0)), "circles[0].z: unknown key"),
        (_set((["circles", 0, "r"], -0.5)), "circles[0].r: radius must be > 0"),
        (_set((["circles", 0, "r"], "big")), "circles[0].r: must be a finite number"),
        (_set((["start", "x"], True)), "start.x: must be a finite number"),
        (_set((["start", "heading"], KeyError)), "start.heading: missing"),
        (_set((["goal"], KeyError)), "goal: missing"),
        (_set((["arena", "width"], 0)), "arena.width: must be > 0"),
        (
            _set((["start", "x"], 5.0), (["start", "y"], 4.5)),
            "start: the robot (radius 0.2) at (5, 4.5) is inside circles[0]",
        ),
        (_set((["start", "x"], 12.0)), "start: (12, 1) is outside the arena"),
        (
            _set((["start", "x"], 0.1)),
            "start: the robot (radius 0.2) at (0.1, 1) is outside the arena",
        ),
        (
            _set((["goal", "x"], 5.2), (["goal", "y"], 4.0)),
            "goal: centre (5.2, 4) is inside circles[0]",
        ),
        (_set((["goal", "x"], 9.9)), "goal: square at (9.9, 7) half-size 0.3 is outside the arena"),
        (_set((["walls", 0, "x2"], 2.0), (["walls", 0, "y2"], 5.0)), "walls[0]: has zero length"),
        (_set((["circles"], {"x": 1})), "circles: must be a list"),
        (_set((["name"], 3)), "name: must be a string"),
    ],
)
def test_world_validation_errors_name_file_and_field(tmp_path, make, field):
    p = write(tmp_path, make())
    with pytest.raises(InputError) as exc:
        load_world(p)
    msg = str(exc.value)
    assert msg.startswith(p + ": ")
    assert field in msg
    assert "\n" not in msg


def test_start_inside_a_wall_segment(tmp_path):
    data = _set((["start", "y"], 5.1), (["start", "x"], 3.0))()
    with pytest.raises(InputError, match=r"start: .* inside walls\[0\]"):
        load_world(write(tmp_path, data))


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("arena: [1, 2\n", "not valid YAML at line"),
        ("- 1\n- 2\n", "must be a YAML mapping"),
        ("!!python/object:os.system {}\n", "not valid YAML"),  # safe_load refuses tags
    ],
)
def test_bad_yaml(tmp_path, text, needle):
    with pytest.raises(InputError, match=needle):
        load_world(write(tmp_path, text))


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="no such world file"):
        load_world(tmp_path / "nope.yaml")


def test_errors_are_roughnav_errors():
    assert issubclass(InputError, RoughnavError)


# ---------------------------------------------------------------------------------------------
# built-in worlds
# ---------------------------------------------------------------------------------------------
def _straight_line_is_free(w: World, r: float) -> bool:
    sx, sy, _ = w.start
    gx, gy, _ = w.goal
    t = K.sweep_time(w.pack(), r, sx, sy, gx - sx, gy - sy)
    return math.isinf(t)


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_builtin_worlds_load_and_are_solvable(name):
    w = load_world(name)
    cfg = SimConfig()
    assert is_solvable(w, cfg.robot_radius, cfg.goal_tolerance)
    assert w.circles  # gray circles, as in Figure 1


def test_complex_is_denser_and_blocks_the_straight_line():
    simple, complex_ = load_world("simple"), load_world("complex")
    r = SimConfig().robot_radius
    assert len(complex_.circles) > len(simple.circles)
    area = sum(math.pi * c[2] ** 2 for c in complex_.circles)
    assert area > sum(math.pi * c[2] ** 2 for c in simple.circles)
    assert not _straight_line_is_free(complex_, r)
    # not even a thin ray gets through
    assert not _straight_line_is_free(complex_, 1e-6)
    assert _straight_line_is_free(simple, r)


def test_blocked_world_is_not_solvable():
    # a wall of circles across the arena, with gaps narrower than the robot
    circles = tuple((x, 5.0, 0.45) for x in np.arange(0.25, 10.5, 1.1))
    w = World(width=10, height=10, start=(1, 1, 0), goal=(9, 9, 0.3), circles=circles)
    assert not is_solvable(w, 0.2, 0.35)
    assert is_solvable(w, 0.01, 0.35)  # a point robot fits through the gaps


@settings(max_examples=10)
@given(seed=st.integers(0, 2**32 - 1))
def test_random_worlds_are_seeded_and_solvable(seed):
    a = random_world(np.random.default_rng(seed))
    b = random_world(np.random.default_rng(seed))
    assert a == b
    assert is_solvable(a, 0.2, 0.35)
    assert a.clearance(*a.start[:2])[0] > 0.2
    # it survives the YAML round trip and the loader's validation
    assert World.from_dict(yaml.safe_load(a.to_yaml()), source="x") == a


def test_random_world_impossible_request_raises():
    with pytest.raises(ConfigError, match="no solvable world"):
        random_world(np.random.default_rng(0), n_circles=400, r_min=0.8, r_max=1.0, max_tries=3)
