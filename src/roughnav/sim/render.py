"""Pictures: the world, trajectory plots like the paper's Figures 2-5, an animated GIF of a cycle,
and the env's ``rgb_array`` / ``human`` frames. Uses matplotlib (imported here only)."""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

# Figures are built with matplotlib.figure.Figure (no pyplot, no display needed); pyplot is
# imported only for the "human" render mode.
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle, Wedge

from roughnav.fileio import atomic_path, atomic_write_bytes
from roughnav.sim.config import N_SONARS, SimConfig
from roughnav.sim.world import World

OBSTACLE_COLOR = "0.6"  # gray, as in the paper's figures
GOAL_COLOR = "tab:green"
PATH_COLOR = "tab:blue"
ROBOT_COLOR = "tab:red"


def draw_world(ax: Any, world: World, *, robot_radius: float | None = None) -> None:
    """Arena, gray circles and walls, the goal square and the start pose on ``ax``."""
    ax.add_patch(Rectangle((0, 0), world.width, world.height, fill=False, lw=2, ec="black"))
    for cx, cy, r in world.circles:
        ax.add_patch(Circle((cx, cy), r, fc=OBSTACLE_COLOR, ec="0.35", lw=0.8))
    for x1, y1, x2, y2 in world.walls:
        ax.plot([x1, x2], [y1, y2], color="0.35", lw=3, solid_capstyle="round")
    gx, gy, gh = world.goal
    ax.add_patch(
        Rectangle((gx - gh, gy - gh), 2 * gh, 2 * gh, fc="none", ec=GOAL_COLOR, lw=2, label="goal")
    )
    sx, sy, sh = world.start
    if robot_radius:
        ax.add_patch(Circle((sx, sy), robot_radius, fc="none", ec="black", lw=1, ls="--"))
    ax.plot([sx], [sy], marker="o", color="black", ms=5, label="start")
    a = math.radians(sh)
    ax.annotate(
        "",
        xy=(sx + 0.5 * math.cos(a), sy + 0.5 * math.sin(a)),
        xytext=(sx, sy),
        arrowprops={"arrowstyle": "->", "color": "black"},
    )
    ax.set_xlim(-0.1, world.width + 0.1)
    ax.set_ylim(-0.1, world.height + 0.1)
    ax.set_aspect("equal")
    ax.set_axis_off()  # the arena rectangle is the frame


def plot_trajectories(
    world: World,
    paths: Sequence[np.ndarray],
    *,
    title: str | None = None,
    robot_radius: float | None = None,
    size: float = 5.0,
) -> Figure:
    """A figure of the world with each cycle's path (arrays of (x, y) rows); earlier cycles are
    drawn fainter and thinner, the last one solid, as in the paper's Figures 2-5."""
    fig = Figure(figsize=(size, size * world.height / world.width))
    ax = fig.add_axes((0.02, 0.02, 0.96, 0.9 if title else 0.96))
    draw_world(ax, world, robot_radius=robot_radius)
    n = len(paths)
    for i, p in enumerate(paths):
        p = np.asarray(p, dtype=float).reshape(-1, 2)
        last = i == n - 1
        alpha = 1.0 if last else 0.15 + 0.55 * (i + 1) / max(n, 1)
        ax.plot(p[:, 0], p[:, 1], color=PATH_COLOR, alpha=alpha, lw=1.8 if last else 0.8)
        if last and len(p):
            ax.plot([p[-1, 0]], [p[-1, 1]], marker="o", color=ROBOT_COLOR, ms=4)
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def save_figure(fig: Figure, out: str | os.PathLike[str], dpi: int = 120) -> None:
    """Save a figure atomically (format from the file suffix; ``-``: PNG to standard output).
    Drawn into memory first, with stop signals free to end it (drawing may take long), then
    written in one go."""
    fmt = Path(out).suffix.lower().lstrip(".") or "png"
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format=fmt)
    atomic_write_bytes(out, buf.getbuffer())


def save_world_png(
    world: World, out: str | os.PathLike[str], robot_radius: float | None = None
) -> None:
    fig = plot_trajectories(world, [], title=world.name, robot_radius=robot_radius)
    save_figure(fig, out)


def save_trajectory_plot(
    world: World, paths: Sequence[np.ndarray], out: str | os.PathLike[str], **kwargs: Any
) -> None:
    save_figure(plot_trajectories(world, paths, **kwargs), out)


def _robot_artists(ax: Any, config: SimConfig) -> tuple[Any, Any, list[Any], Any]:
    body = Circle((0, 0), config.robot_radius, fc=ROBOT_COLOR, ec="black", alpha=0.8, zorder=5)
    ax.add_patch(body)
    nose = Polygon([[0, 0], [0, 0]], closed=False, ec="black", lw=1.5, zorder=6)
    ax.add_patch(nose)
    cones = []
    for _ in range(N_SONARS):
        w = Wedge((0, 0), 0.0, 0, 0, fc="gold", ec="none", alpha=0.25, zorder=3)
        ax.add_patch(w)
        cones.append(w)
    (trail,) = ax.plot([], [], color=PATH_COLOR, lw=1.5, zorder=4)
    return body, nose, cones, trail


def _update_robot(
    artists: tuple[Any, Any, list[Any], Any],
    config: SimConfig,
    world: World,
    trail_xy: np.ndarray,
    pose: Sequence[float],
    sonar: Sequence[float] | np.ndarray | None,
) -> None:
    body, nose, cones, trail = artists
    x, y, th = pose
    body.center = (x, y)
    r = config.robot_radius
    nose.set_xy([[x, y], [x + r * math.cos(th), y + r * math.sin(th)]])
    half = config.beam_width_deg / 2.0
    ring = th  # the cones face where the kernels point them (SimConfig.zones_face_goal)
    if config.zones_face_goal:
        ring = math.atan2(world.goal[1] - y, world.goal[0] - x)
    for i, w in enumerate(cones):
        a = math.degrees(ring) + config.sonar_angles_deg[i]
        reach = r + (config.d_r if sonar is None else float(sonar[i]))
        w.set_center((x, y))
        w.set_radius(reach)
        w.set_theta1(a - half)
        w.set_theta2(a + half)
    trail.set_data(trail_xy[:, 0], trail_xy[:, 1])


def save_cycle_gif(
    world: World,
    poses: np.ndarray,
    out: str | os.PathLike[str],
    *,
    config: SimConfig | None = None,
    sonar: np.ndarray | None = None,
    fps: int = 10,
    size: float = 4.0,
    max_frames: int = 400,
) -> None:
    """An animated GIF of one cycle: ``poses`` (n, 3) rows x, y, theta; optional ``sonar`` (n, 9)
    readings draw each cone up to what it sees. Long cycles are subsampled to ``max_frames``."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    config = config or SimConfig()
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    idx = np.unique(np.linspace(0, len(poses) - 1, min(len(poses), max_frames)).astype(int))
    fig = Figure(figsize=(size, size * world.height / world.width))
    ax = fig.add_axes((0.02, 0.02, 0.96, 0.96))
    draw_world(ax, world)
    artists = _robot_artists(ax, config)

    def frame(k: int) -> list[Any]:
        i = idx[k]
        _update_robot(
            artists, config, world, poses[: i + 1, :2], poses[i], None if sonar is None else sonar[i]
        )
        return []

    anim = FuncAnimation(fig, frame, frames=len(idx), blit=False)
    with atomic_path(out, hold=False) as tmp:  # frame by frame: may take long
        anim.save(str(tmp), writer=PillowWriter(fps=fps))


def _non_interactive() -> set[str]:
    """Backends that cannot show a window (showing on them only warns)."""
    try:
        from matplotlib.backends import BackendFilter, backend_registry

        return set(backend_registry.list_builtin(BackendFilter.NON_INTERACTIVE))
    except ImportError:  # matplotlib < 3.9
        return {b.lower() for b in getattr(matplotlib.rcsetup, "non_interactive_bk", ["agg"])}


class EnvRenderer:
    """Draws the env's frames into one persistent figure (fast enough for ``rgb_array``)."""

    def __init__(
        self, world: World, config: SimConfig, *, human: bool = False, size: float = 5.0
    ) -> None:
        self.config = config
        self.world = world
        self.human = human
        if human:
            import matplotlib.pyplot as plt

            self._plt = plt
            self.fig = plt.figure(figsize=(size, size * world.height / world.width))
            self._interactive = matplotlib.get_backend().lower() not in _non_interactive()
            if self._interactive:
                plt.ion()
                self.fig.show()
        else:
            self.fig = Figure(figsize=(size, size * world.height / world.width), dpi=80)
        self.ax = self.fig.add_axes((0.02, 0.02, 0.96, 0.96))
        draw_world(self.ax, world)
        self.artists = _robot_artists(self.ax, config)
        if not human:
            from matplotlib.backends.backend_agg import FigureCanvasAgg

            FigureCanvasAgg(self.fig)

    def draw(self, trail: Sequence[tuple[float, float, float]], sense: np.ndarray) -> np.ndarray:
        xy = np.asarray([p[:2] for p in trail], dtype=float).reshape(-1, 2)
        _update_robot(self.artists, self.config, self.world, xy, trail[-1], sense[:N_SONARS])
        canvas = self.fig.canvas
        canvas.draw()
        if self.human and self._interactive:
            canvas.flush_events()
            self._plt.pause(0.001)
        # the figure's canvas is an Agg canvas (made with the Agg backend or a GUI one built on it)
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()  # type: ignore[attr-defined]

    def close(self) -> None:
        if self.human:
            self._plt.close(self.fig)
