"""Worlds: a rectangular walled arena, circular obstacles, thin wall segments, a square goal and a
start pose. Loaded from (and saved to) YAML with a strict schema; a seeded random generator whose
worlds are solvable for the robot's radius.

YAML schema (lengths in metres, heading in degrees, left positive; origin at the arena's lower
left corner)::

    name: simple                 # optional, string
    description: ...             # optional, string
    arena: {width: 10.0, height: 10.0}
    start: {x: 1.0, y: 1.0, heading: 45.0}
    goal:  {x: 9.0, y: 9.0, half_size: 0.3}
    circles:                     # optional list
      - {x: 3.0, y: 4.6, r: 0.6}
    walls:                       # optional list of segments
      - {x1: 2.0, y1: 6.0, x2: 4.0, y2: 6.0}
"""

from __future__ import annotations

import math
import os
import reprlib
from collections import deque
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from roughnav.errors import ConfigError, InputError
from roughnav.fileio import atomic_write_text, parse_yaml, read_text

if TYPE_CHECKING:
    from roughnav.sim.records import WorldRecord

BUILTIN_WORLDS: tuple[str, ...] = ("simple", "complex")

#: A world file is a few kB (10,000 obstacles fit in ~300 kB); larger files are not world files.
MAX_WORLD_BYTES = 1 << 20
#: circles plus walls in one world: every step of the robot and every picture pays for each
MAX_OBSTACLES = 10_000
#: the largest grid the solvability check builds; a larger arena gets coarser cells
MAX_GRID_CELLS = 250_000
#: the largest magnitude of any number of a world (m, or degrees for a heading): a circle of
#: radius 1e12 next to a 10 m arena kept matplotlib's rasteriser busy for minutes, deep in C where
#: no stop signal reaches it, and one at 1e300 overflowed the simulator's geometry
MAX_COORDINATE = 1e6

#: Robot radius assumed when a world is validated without a SimConfig (SimConfig's default).
DEFAULT_ROBOT_RADIUS = 0.2

_TOP_KEYS = {"name", "description", "arena", "start", "goal", "circles", "walls"}
_REQUIRED = ("arena", "start", "goal")
_FIELDS = {
    "arena": ("width", "height"),
    "start": ("x", "y", "heading"),
    "goal": ("x", "y", "half_size"),
    "circles": ("x", "y", "r"),
    "walls": ("x1", "y1", "x2", "y2"),
}


@dataclass(frozen=True)
class World:
    """A navigation world. ``circles`` are (x, y, r); ``walls`` are (x1, y1, x2, y2);
    ``goal`` is (centre x, centre y, half-size); ``start`` is (x, y, heading in degrees)."""

    width: float
    height: float
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    circles: tuple[tuple[float, float, float], ...] = ()
    walls: tuple[tuple[float, float, float, float], ...] = ()
    name: str = "world"
    description: str = ""
    source: str = field(default="<memory>", compare=False)

    # ---- conversions ----
    def pack(self) -> WorldRecord:
        """The record the kernels take (:class:`roughnav.sim.records.WorldRecord`); obstacle
        tables C-contiguous float64, so every world uses the same compiled specialisation."""
        from roughnav.sim.records import WorldRecord

        circles = np.ascontiguousarray(np.asarray(self.circles, dtype=np.float64).reshape(-1, 3))
        walls = np.ascontiguousarray(np.asarray(self.walls, dtype=np.float64).reshape(-1, 4))
        (gx, gy, gh), (sx, sy, sh) = self.goal, self.start
        return WorldRecord(circles, walls, 0.0, 0.0, float(self.width), float(self.height),
                           float(gx), float(gy), float(gh), float(sx), float(sy),
                           math.radians(sh))

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"name": self.name}
        if self.description:
            d["description"] = self.description
        d["arena"] = {"width": self.width, "height": self.height}
        d["start"] = dict(zip(_FIELDS["start"], self.start, strict=True))
        d["goal"] = dict(zip(_FIELDS["goal"], self.goal, strict=True))
        d["circles"] = [dict(zip(_FIELDS["circles"], c, strict=True)) for c in self.circles]
        d["walls"] = [dict(zip(_FIELDS["walls"], w, strict=True)) for w in self.walls]
        return d

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None)

    @classmethod
    def from_dict(
        cls, data: Any, *, source: str = "<memory>", robot_radius: float = DEFAULT_ROBOT_RADIUS
    ) -> World:
        """Validate ``data`` (a parsed YAML document) and build a World; InputError naming the
        file and field on any problem."""
        return _parse(data, source, robot_radius)

    # ---- geometry queries (Python, for validation and tests) ----
    def clearance(self, x: float, y: float) -> tuple[float, str]:
        """Distance from the point to the nearest obstacle or arena side, and that thing's name."""
        best = (min(x, y, self.width - x, self.height - y), "arena")
        for i, (cx, cy, r) in enumerate(self.circles):
            d = math.hypot(x - cx, y - cy) - r
            if d < best[0]:
                best = (d, f"circles[{i}]")
        for i, w in enumerate(self.walls):
            d = _point_segment_distance(x, y, *w)
            if d < best[0]:
                best = (d, f"walls[{i}]")
        return best

    def check_robot(self, robot_radius: float) -> None:
        """InputError if a robot of this radius does not fit at the start pose."""
        x, y, _ = self.start
        d, what = self.clearance(x, y)
        if d <= robot_radius:
            where = "outside the arena" if what == "arena" else f"inside {what}"
            raise InputError(
                f"start: the robot (radius {robot_radius:g}) at ({x:g}, {y:g}) is {where}",
                where=self.source,
            )


def _point_segment_distance(
    px: float, py: float, x1: float, y1: float, x2: float, y2: float
) -> float:
    dx, dy = x2 - x1, y2 - y1
    l2 = dx * dx + dy * dy
    t = 0.0 if l2 == 0 else min(max(((px - x1) * dx + (py - y1) * dy) / l2, 0.0), 1.0)
    return math.hypot(px - (x1 + t * dx), py - (y1 + t * dy))


# ---------------------------------------------------------------------------------------------
# parsing and validation
# ---------------------------------------------------------------------------------------------
def _show(value: Any) -> str:
    """A short repr for messages: bounded in depth and length, whatever the file holds."""
    return reprlib.repr(value)


def _parse(data: Any, source: str, robot_radius: float) -> World:
    def err(fieldname: str, msg: str) -> InputError:
        return InputError(f"{fieldname}: {msg}", where=source)

    if not isinstance(data, dict):
        raise InputError(
            "a world file must be a YAML mapping (arena, start, goal, ...)", where=source
        )
    for key in data:
        if key not in _TOP_KEYS:
            raise err(str(key), f"unknown key (allowed: {', '.join(sorted(_TOP_KEYS))})")
    for key in _REQUIRED:
        if key not in data:
            raise err(key, "missing (required)")

    def record(value: Any, name: str, kind: str) -> tuple[float, ...]:
        keys = _FIELDS[kind]
        if not isinstance(value, dict):
            raise err(name, f"must be a mapping with keys {', '.join(keys)}")
        for k in value:
            if k not in keys:
                raise err(f"{name}.{k}", f"unknown key (allowed: {', '.join(keys)})")
        out = []
        for k in keys:
            if k not in value:
                raise err(f"{name}.{k}", "missing (required)")
            v = value[k]
            try:  # a 400-digit integer is an int, but no float
                f = float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None
            except OverflowError:
                f = None
            if f is None or not math.isfinite(f):
                raise err(f"{name}.{k}", f"must be a finite number (got {_show(v)})")
            if abs(f) > MAX_COORDINATE:
                raise err(f"{name}.{k}", f"{f:g} is beyond the scale of a world (at most "
                                         f"{MAX_COORDINATE:g} in magnitude)")
            out.append(f)
        return tuple(out)

    name = data.get("name", Path(source).stem if source != "<memory>" else "world")
    if not isinstance(name, str):
        raise err("name", f"must be a string (got {_show(name)})")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        raise err("description", f"must be a string (got {_show(desc)})")

    width, height = record(data["arena"], "arena", "arena")
    if width <= 0:
        raise err("arena.width", f"must be > 0 (got {width:g})")
    if height <= 0:
        raise err("arena.height", f"must be > 0 (got {height:g})")
    start = record(data["start"], "start", "start")
    goal = record(data["goal"], "goal", "goal")

    def items(kind: str) -> list[tuple[float, ...]]:
        raw = data.get(kind) or []
        if not isinstance(raw, list):
            raise err(kind, "must be a list")
        return [record(v, f"{kind}[{i}]", kind) for i, v in enumerate(raw)]

    n_obstacles = sum(len(data[k]) for k in ("circles", "walls")
                      if isinstance(data.get(k), list))
    if n_obstacles > MAX_OBSTACLES:
        raise err("circles, walls", f"{n_obstacles:_} obstacles; a world holds at most "
                                    f"{MAX_OBSTACLES:_}")

    circles = items("circles")
    for i, (_, _, r) in enumerate(circles):
        if r <= 0:
            raise err(f"circles[{i}].r", f"radius must be > 0 (got {r:g})")
    walls = items("walls")
    for i, (x1, y1, x2, y2) in enumerate(walls):
        if x1 == x2 and y1 == y2:
            raise err(f"walls[{i}]", "has zero length")

    gx, gy, gh = goal
    if gh <= 0:
        raise err("goal.half_size", f"must be > 0 (got {gh:g})")
    if not (gh <= gx <= width - gh and gh <= gy <= height - gh):
        raise err("goal", f"square at ({gx:g}, {gy:g}) half-size {gh:g} is outside the arena")
    sx, sy, _ = start
    if not (0 < sx < width and 0 < sy < height):
        raise err("start", f"({sx:g}, {sy:g}) is outside the arena")

    world = World(
        width=width,
        height=height,
        start=(sx, sy, start[2]),
        goal=(gx, gy, gh),
        # (each circle and wall has 3 and 4 numbers: checked when they were read)
        circles=tuple(circles),  # type: ignore[arg-type]
        walls=tuple(walls),  # type: ignore[arg-type]
        name=name,
        description=desc,
        source=source,
    )
    d, what = world.clearance(gx, gy)
    if d <= 0 and what != "arena":
        raise err("goal", f"centre ({gx:g}, {gy:g}) is inside {what}")
    world.check_robot(robot_radius)
    return world


def load_world(
    name_or_path: str | os.PathLike[str], *, robot_radius: float = DEFAULT_ROBOT_RADIUS
) -> World:
    """A built-in world by name (``simple``, ``complex``) or a YAML file by path."""
    text, source = _read_world_text(name_or_path)
    data = parse_yaml(text, source)
    try:
        return _parse(data, source, robot_radius)
    except RecursionError:  # self-referencing aliases or absurd nesting reached a repr or compare
        raise InputError("YAML nested too deeply", where=source) from None


def _read_world_text(name_or_path: str | os.PathLike[str]) -> tuple[str, str]:
    s = os.fspath(name_or_path)
    path = Path(s)
    if s in BUILTIN_WORLDS and not path.exists():
        ref = resources.files("roughnav") / "data" / "worlds" / f"{s}.yaml"
        return ref.read_text(encoding="utf-8"), f"<builtin {s}>"
    if not path.exists():
        raise InputError(
            f"no such world file (built-in worlds: {', '.join(BUILTIN_WORLDS)})", where=s
        )
    return read_text(path, MAX_WORLD_BYTES, "world file"), s


def save_world(world: World, path: str | os.PathLike[str]) -> None:
    """Write the world as YAML, atomically."""
    atomic_write_text(path, world.to_yaml())


# ---------------------------------------------------------------------------------------------
# solvability and random worlds
# ---------------------------------------------------------------------------------------------
def grid(world: World, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """The centres (xs, ys) of a grid of cells of size ``cell`` over the arena, or of larger
    cells when the arena would need more than :data:`MAX_GRID_CELLS` of them."""
    cell = max(cell, math.sqrt(world.width * world.height / MAX_GRID_CELLS))
    nx = min(max(math.ceil(world.width / cell), 1), MAX_GRID_CELLS)
    ny = min(max(math.ceil(world.height / cell), 1), max(MAX_GRID_CELLS // nx, 1))
    return (np.arange(nx) + 0.5) * (world.width / nx), (np.arange(ny) + 0.5) * (world.height / ny)


def free_grid(world: World, xs: np.ndarray, ys: np.ndarray, margin: float) -> np.ndarray:
    """free[i, j]: is the clearance (distance to the nearest obstacle or side) at the point
    (xs[j], ys[i]) above ``margin``? Each obstacle only visits the points within ``margin`` of
    it, so the cost is bounded by the grid and the obstacles' sizes, not their product."""
    X, Y = np.meshgrid(xs, ys)
    free = np.minimum.reduce([X, Y, world.width - X, world.height - Y]) > margin

    def box(x0: float, x1: float, y0: float, y1: float) -> tuple[slice, slice]:
        return (slice(np.searchsorted(ys, y0 - margin), np.searchsorted(ys, y1 + margin, "right")),
                slice(np.searchsorted(xs, x0 - margin), np.searchsorted(xs, x1 + margin, "right")))

    for cx, cy, r in world.circles:
        b = box(cx - r, cx + r, cy - r, cy + r)
        free[b] &= np.hypot(X[b] - cx, Y[b] - cy) - r > margin
    for x1, y1, x2, y2 in world.walls:
        b = box(min(x1, x2), max(x1, x2), min(y1, y2), max(y1, y2))
        dx, dy = x2 - x1, y2 - y1
        t = np.clip(((X[b] - x1) * dx + (Y[b] - y1) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        free[b] &= np.hypot(X[b] - (x1 + t * dx), Y[b] - (y1 + t * dy)) > margin
    return free


def is_solvable(world: World, robot_radius: float, goal_tol: float, cell: float = 0.05) -> bool:
    """True if a disk of ``robot_radius`` can move from the start into the goal region (centre
    closer than ``goal_tol`` to the goal square) without touching anything.

    Breadth-first search on a 4-connected grid whose cells are free when the clearance at their
    centre exceeds robot_radius + h/2, h the cell size (``cell``, coarser in arenas too large for
    :data:`MAX_GRID_CELLS` cells). Any point of the straight move between two neighbouring
    centres is within h/2 of one of them and clearance is 1-Lipschitz, so every grid path is a
    collision-free continuous path: "solvable" is never a false positive (it may be a false
    negative for passages narrower than a cell).
    """
    xs, ys = grid(world, cell)
    h = max(world.width / len(xs), world.height / len(ys))
    free = free_grid(world, xs, ys, robot_radius + h / 2.0)
    gx, gy, gh = world.goal
    X, Y = np.meshgrid(xs, ys)
    ddx = np.maximum(np.abs(X - gx) - gh, 0.0)
    ddy = np.maximum(np.abs(Y - gy) - gh, 0.0)
    target = free & (np.hypot(ddx, ddy) < goal_tol)
    if not target.any():
        return False
    sx, sy, _ = world.start
    # the start must connect to a free cell centre by a straight, clear move
    i0 = min(int(sy / world.height * len(ys)), len(ys) - 1)
    j0 = min(int(sx / world.width * len(xs)), len(xs) - 1)
    d, _ = world.clearance(sx, sy)
    if not free[i0, j0] or d - math.hypot(xs[j0] - sx, ys[i0] - sy) <= robot_radius:
        return False
    seen = np.zeros_like(free)
    seen[i0, j0] = True
    queue = deque([(i0, j0)])
    ny, nx = free.shape
    while queue:
        i, j = queue.popleft()
        if target[i, j]:
            return True
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            a, b = i + di, j + dj
            if 0 <= a < ny and 0 <= b < nx and free[a, b] and not seen[a, b]:
                seen[a, b] = True
                queue.append((a, b))
    return False


def random_world(
    rng: np.random.Generator,
    *,
    width: float = 10.0,
    height: float = 10.0,
    n_circles: int = 15,
    r_min: float = 0.3,
    r_max: float = 0.8,
    robot_radius: float = DEFAULT_ROBOT_RADIUS,
    goal_half: float = 0.3,
    goal_tol: float = 0.35,
    max_tries: int = 200,
    name: str = "random",
) -> World:
    """A random world that is solvable (see :func:`is_solvable`) for ``robot_radius``.

    Start and goal are drawn in opposite corners' quarters (so the trip crosses the arena),
    circles uniformly; a draw that is not solvable is discarded and redrawn, up to ``max_tries``
    times. All randomness comes from ``rng``, so the same seed gives the same world.
    """
    if n_circles < 0 or r_min <= 0 or r_max < r_min or width <= 0 or height <= 0:
        raise ConfigError(
            "random_world: need n_circles >= 0, 0 < r_min <= r_max, width, height > 0"
        )
    margin = robot_radius + 0.3
    for _ in range(max_tries):
        flip = rng.random() < 0.5  # which diagonal the trip runs along
        sx = rng.uniform(margin, width * 0.25)
        sy = rng.uniform(margin, height * 0.25)
        gx = rng.uniform(width * 0.75, width - goal_half - 0.05)
        gy = rng.uniform(height * 0.75, height - goal_half - 0.05)
        if flip:
            sy, gy = height - sy, height - gy
        heading = math.degrees(math.atan2(gy - sy, gx - sx))
        circles = []
        for _ in range(n_circles):
            r = float(rng.uniform(r_min, r_max))
            cx = float(rng.uniform(0.0, width))
            cy = float(rng.uniform(0.0, height))
            # keep the start body and the goal square (with a margin) clear
            if math.hypot(cx - sx, cy - sy) < r + margin:
                continue
            ddx = max(abs(cx - gx) - goal_half, 0.0)
            ddy = max(abs(cy - gy) - goal_half, 0.0)
            if math.hypot(ddx, ddy) < r + goal_tol + robot_radius:
                continue
            circles.append((round(cx, 3), round(cy, 3), round(r, 3)))
        world = World(
            width=float(width),
            height=float(height),
            start=(round(float(sx), 3), round(float(sy), 3), round(heading, 1)),
            goal=(round(float(gx), 3), round(float(gy), 3), float(goal_half)),
            circles=tuple(circles),
            name=name,
            description="random world (roughnav.sim.world.random_world)",
        )
        if world.clearance(*world.start[:2])[0] > robot_radius and is_solvable(
            world, robot_radius, goal_tol
        ):
            return world
    raise ConfigError(
        f"random_world: no solvable world in {max_tries} tries; use fewer or smaller circles"
    )
