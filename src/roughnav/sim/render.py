"""Pictures: the world, trajectory plots like the paper's Figures 2-5, an animated GIF of a cycle,
and the env's ``rgb_array`` / ``human`` frames. Uses matplotlib (imported here only)."""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import matplotlib
import numpy as np

# Figures are built with matplotlib.figure.Figure (no pyplot, no display needed); pyplot is
# imported only for the "human" render mode.
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyBboxPatch, Rectangle, Wedge

from roughnav.errors import ConfigError
from roughnav.fileio import atomic_path, atomic_write_bytes
from roughnav.sim.config import (
    ACTION_BACK,
    N_ACTIONS,
    N_MOVES,
    N_SONARS,
    TURN_ANGLES_DEG,
    SimConfig,
    move_label,
)
from roughnav.sim.world import World

#: the colours of every picture: figures, frames and the web viewer (which reads this table)
STYLE: dict[str, str] = {
    "obstacle": "#999999", "obstacle_edge": "#595959", "goal": "#2ca02c", "path": "#1f77b4",
    "robot": "#d62728", "success": "#98df8a", "cone": "#ffd700", "allowed": "#2ca02c",
    "forbidden": "#d62728", "held": "#ff7f0e", "collision": "#ff00ff",
}
OBSTACLE_COLOR = STYLE["obstacle"]  # gray, as in the paper's figures
GOAL_COLOR = STYLE["goal"]
PATH_COLOR = STYLE["path"]
ROBOT_COLOR = STYLE["robot"]
#: metres of caption above the arena in a frame
CAPTION_M = 1.2
#: colours of a GIF's one palette (the frames are flat colours and anti-aliased edges)
GIF_COLORS = 64


def draw_world(ax: Any, world: World, *, robot_radius: float | None = None) -> None:
    """Arena, gray circles and walls, the goal square and the start pose on ``ax``."""
    ax.add_patch(Rectangle((0, 0), world.width, world.height, fill=False, lw=2, ec="black"))
    for cx, cy, r in world.circles:
        ax.add_patch(Circle((cx, cy), r, fc=OBSTACLE_COLOR, ec=STYLE["obstacle_edge"], lw=0.8))
    for x1, y1, x2, y2 in world.walls:
        ax.plot([x1, x2], [y1, y2], color=STYLE["obstacle_edge"], lw=3, solid_capstyle="round")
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


class FrameState(NamedTuple):
    """What one frame shows: the robot at a decision of a cycle. The mask is the decision about
    to be made here; ``last_move`` the move that brought the robot here (-1 at the start),
    ``last_forced`` whether that move was the forced back move, ``collided`` whether it hit
    something (the robot then stands at the contact point)."""

    pose: tuple[float, float, float]  # x, y, heading (rad)
    sonar: np.ndarray | None  # (9,) readings from the body surface, or None: full range
    allowed: np.ndarray  # bool (6,): what the decision here allows (after any fallback)
    forbid: int  # bits of the actions the shield's rules forbid here (before any fallback)
    forced: bool  # the next move is the back move, whatever is chosen
    last_move: int = -1
    last_forced: bool = False
    collided: bool = False
    step: int = 0  # decisions made so far in the cycle
    cycle: int = 0  # 1-based; 0: not shown
    label: str = ""  # the method (or any title)
    reached: bool = False


def move_directions(config: SimConfig, world: World, pose: Sequence[float]) -> np.ndarray:
    """The direction (rad) of each of the six moves from ``pose``: the five turns from the goal
    bearing (``action_frame="goal"``) or the heading, the back move straight backwards (the
    geometry of :func:`roughnav.sim.kernels.move_vector`)."""
    x, y, th = pose
    base = math.atan2(world.goal[1] - y, world.goal[0] - x) if config.action_frame == "goal" \
        else th
    return np.array([base + math.radians(a) for a in TURN_ANGLES_DEG] + [th + math.pi])


def ring_direction(config: SimConfig, world: World, pose: Sequence[float]) -> float:
    """Where the sonar ring faces at ``pose`` (rad): the goal bearing or the heading, as the
    kernels point it (SimConfig.zones_face_goal)."""
    x, y, th = pose
    return math.atan2(world.goal[1] - y, world.goal[0] - x) if config.zones_face_goal else th


def status_lines(state: FrameState) -> list[str]:
    """The frame's caption: cycle and step, the move that led here, the mask of the decision
    here (the viewer shows the same lines)."""
    head = " · ".join(p for p in (state.label, f"cycle {state.cycle}" if state.cycle else "",
                                  f"step {state.step}") if p)
    if state.last_move < 0:
        last = "start"
    else:
        last = "moved " + move_label(state.last_move, "°") + (
            " (forced)" if state.last_forced else "")
    if state.collided:
        last += " — COLLISION"
    if state.reached:
        last += " — goal reached"
    marks = "".join("✓" if state.allowed[a] else "✗" for a in range(N_ACTIONS))
    nxt = "next: forced back move" if state.forced else f"allowed {marks}"
    return [head, f"{last}; {nxt}"]


class FrameDrawer:
    """Draws frames of the robot in one persistent figure: the world, the success region (the
    goal square grown by the goal tolerance), the trail, the body (red rim after a collision),
    the nine cones up to their readings, and the six moves of the decision here as rays (green:
    allowed; red: forbidden by the shield's rules; orange: forbidden by nothing but the
    controller's fallback, e.g. a forced back move), with a caption (:func:`status_lines`).
    The env's ``rgb_array`` frames, the replay's GIF and MP4 and the README picture all use it,
    and the web viewer draws the same layout with the same colours (:data:`STYLE`).

    The static world is drawn once and kept (blitting): a frame redraws only what moves."""

    def __init__(self, world: World, config: SimConfig, *, size: float = 4.0, dpi: int = 80,
                 figure: Figure | None = None) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection

        self.world, self.config = world, config
        self.fig = figure if figure is not None else Figure(
            figsize=(size, size * (world.height + CAPTION_M) / world.width), dpi=dpi)
        if figure is None:
            FigureCanvasAgg(self.fig)
        top = world.height / (world.height + CAPTION_M)
        self.ax = self.fig.add_axes((0.02, 0.02 * top, 0.96, 0.96 * top))
        draw_world(self.ax, world)
        gx, gy, gh = world.goal
        tol = config.goal_tolerance
        self.ax.add_patch(FancyBboxPatch(
            (gx - gh, gy - gh), 2 * gh, 2 * gh, boxstyle=f"round,pad={tol}", fc=STYLE["success"],
            ec=GOAL_COLOR, lw=1, ls="--", alpha=0.35, zorder=1))
        r = config.robot_radius
        (self.trail,) = self.ax.plot([], [], color=PATH_COLOR, lw=1.5, zorder=4)
        self.cones = [Wedge((0, 0), 0.0, 0, 0, fc=STYLE["cone"], ec="none", alpha=0.25,
                            zorder=3) for _ in range(N_SONARS)]
        for w in self.cones:
            self.ax.add_patch(w)
        self.rays = LineCollection([], lw=2.2, zorder=6, capstyle="round")
        self.ax.add_collection(self.rays)
        self.body = Circle((0, 0), r, fc=ROBOT_COLOR, ec="black", lw=1, zorder=5)
        self.ax.add_patch(self.body)
        (self.nose,) = self.ax.plot([], [], color="black", lw=1.5, zorder=7)
        self.dynamic = [self.trail, *self.cones, self.rays, self.body, self.nose]
        self._background: Any = None
        self._caption = ""
        # the caption is set with Pillow over the finished frame: matplotlib's text layout was
        # two thirds of a frame's time (measured), Pillow's is a small fraction of it
        from matplotlib import font_manager
        from PIL import ImageFont

        self._font = ImageFont.truetype(font_manager.findfont("DejaVu Sans"),
                                        max(8, round(self.fig.dpi * 8 / 72)))

    def _update(self, state: FrameState, trail_xy: np.ndarray) -> None:
        cfg, world = self.config, self.world
        x, y, th = state.pose
        r = cfg.robot_radius
        self.trail.set_data(trail_xy[:, 0], trail_xy[:, 1])
        half = cfg.beam_width_deg / 2.0
        ring = math.degrees(ring_direction(cfg, world, state.pose))
        for i, w in enumerate(self.cones):
            a = ring + cfg.sonar_angles_deg[i]
            reach = r + (cfg.d_r if state.sonar is None else float(state.sonar[i]))
            w.set_center((x, y))
            w.set_radius(reach)
            w.set_theta1(a - half)
            w.set_theta2(a + half)
        dirs = move_directions(cfg, world, state.pose)
        segs, colors = [], []
        for a in range(N_MOVES):
            if a == ACTION_BACK and not (state.forced or state.allowed[a]):
                continue  # the back move is shown when it is the move, or a choice
            ln = r + (2.0 if a < N_ACTIONS else 1.4) * cfg.step_length
            segs.append([(x + r * math.cos(dirs[a]), y + r * math.sin(dirs[a])),
                         (x + ln * math.cos(dirs[a]), y + ln * math.sin(dirs[a]))])
            colors.append(ray_color(state, a))
        self.rays.set_segments(segs)
        self.rays.set_color(colors)
        self.body.center = (x, y)
        self.body.set_edgecolor(STYLE["collision"] if state.collided else "black")
        self.body.set_linewidth(3 if state.collided else 1)
        self.nose.set_data([x, x + r * math.cos(th)], [y, y + r * math.sin(th)])
        self._caption = "\n".join(status_lines(state))

    def draw(self, state: FrameState, trail_xy: np.ndarray) -> np.ndarray:
        """The frame as an (h, w, 3) uint8 array."""
        # an Agg canvas (the Figure is drawn by Agg), whose blitting API the base class lacks
        canvas: Any = self.fig.canvas
        if self._background is None:
            for a in self.dynamic:
                a.set_visible(False)
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.fig.bbox)
            for a in self.dynamic:
                a.set_visible(True)
        self._update(state, np.asarray(trail_xy, dtype=float).reshape(-1, 2))
        canvas.restore_region(self._background)
        renderer = canvas.get_renderer()
        for a in self.dynamic:
            a.draw(renderer)
        from PIL import Image, ImageDraw

        frame = Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3])
        ImageDraw.Draw(frame).multiline_text((6, 3), self._caption, fill="black", font=self._font,
                                             spacing=2)
        return np.asarray(frame)


def ray_color(state: FrameState, a: int) -> str:
    """A move's ray: allowed, forbidden by the rules, or held back by the controller alone."""
    if state.forced and a == ACTION_BACK:
        return STYLE["allowed"]
    if not state.forced and state.allowed[a]:
        return STYLE["allowed"]
    return STYLE["forbidden"] if a < N_ACTIONS and (state.forbid >> a) & 1 else STYLE["held"]


def render_frames(world: World, config: SimConfig, states: Sequence[FrameState], *,
                  size: float = 4.0, dpi: int = 80) -> list[np.ndarray]:
    """Every state as a frame, each with the trail of the states before it (one cycle)."""
    drawer = FrameDrawer(world, config, size=size, dpi=dpi)
    xy = np.array([s.pose[:2] for s in states], dtype=float).reshape(-1, 2)
    return [drawer.draw(s, xy[: i + 1]) for i, s in enumerate(states)]


def encode_gif(frames: Sequence[np.ndarray], fps: int = 10, comment: str = "") -> bytes:
    """An animated GIF of ``frames`` (one shared palette, no dithering: the frames are flat
    colours, and one palette quantises every frame alike and fast)."""
    from PIL import Image

    if not frames:
        raise ValueError("no frames")
    # the palette of a few frames spread over the whole (the first alone lacks the trail)
    sample = np.vstack([frames[i] for i in np.linspace(0, len(frames) - 1, 8).astype(int)])
    palette = Image.fromarray(sample).quantize(colors=GIF_COLORS,
                                               method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE)
              for f in frames]
    buf = io.BytesIO()
    extra = {"comment": comment.encode("utf-8")} if comment else {}
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=round(1000 / fps), loop=0, optimize=False, **extra)
    return buf.getvalue()


def save_gif(frames: Sequence[np.ndarray], out: str | os.PathLike[str], fps: int = 10,
             comment: str = "") -> None:
    atomic_write_bytes(out, encode_gif(frames, fps, comment))


def save_mp4(frames: Sequence[np.ndarray], out: str | os.PathLike[str], fps: int = 10) -> None:
    """An H.264 MP4 through imageio's ffmpeg plugin (the optional extra ``video``:
    ``pip install roughnav[video]``, which brings a static ffmpeg in the imageio-ffmpeg wheel)."""
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary)
    except ImportError:
        raise ConfigError("an MP4 needs imageio and imageio-ffmpeg: pip install "
                          "'roughnav[video]' (or write a .gif)", where=str(out)) from None
    # even sizes for yuv420p; macro_block_size 2 pads at most one pixel
    with atomic_path(out, hold=False) as tmp, imageio.get_writer(
            str(tmp), format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p",
            macro_block_size=2, ffmpeg_log_level="error", output_params=["-f", "mp4"]) as writer:
        wr: Any = writer  # imageio's writers are typed by their base class, without append_data
        for f in frames:
            wr.append_data(f)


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
    """An animated GIF of a path alone: ``poses`` (n, 3) rows x, y, theta; optional ``sonar``
    (n, 9) readings draw each cone up to what it sees (no mask known: every move drawn
    allowed). Long paths are subsampled to ``max_frames``. A replay with the controller's
    verdicts: :mod:`roughnav.experiments.replay`."""
    config = config or SimConfig()
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    idx = np.unique(np.linspace(0, len(poses) - 1, min(len(poses), max_frames)).astype(int))
    free = np.ones(N_MOVES, dtype=bool)
    free[ACTION_BACK] = False
    drawer = FrameDrawer(world, config, size=size)
    frames = [drawer.draw(FrameState(tuple(poses[i]), None if sonar is None else sonar[i], free,
                                     0, False, step=int(i)), poses[: i + 1, :2]) for i in idx]
    save_gif(frames, out, fps)


def _non_interactive() -> set[str]:
    """Backends that cannot show a window (showing on them only warns)."""
    try:
        from matplotlib.backends import BackendFilter, backend_registry

        return set(backend_registry.list_builtin(BackendFilter.NON_INTERACTIVE))
    except ImportError:  # matplotlib < 3.9
        return {b.lower() for b in getattr(matplotlib.rcsetup, "non_interactive_bk", ["agg"])}


class EnvRenderer:
    """The env's frames (:class:`FrameDrawer`), in memory or in a window (``human``)."""

    def __init__(
        self, world: World, config: SimConfig, *, human: bool = False, size: float = 5.0
    ) -> None:
        self.human = human
        fig = None
        if human:
            import matplotlib.pyplot as plt

            self._plt = plt
            fig = plt.figure(figsize=(size, size * (world.height + CAPTION_M) / world.width))
            self._interactive = matplotlib.get_backend().lower() not in _non_interactive()
            if self._interactive:
                plt.ion()
                fig.show()
        self.drawer = FrameDrawer(world, config, size=size, figure=fig)
        self.fig = self.drawer.fig

    def draw(self, trail: Sequence[tuple[float, float, float]], state: FrameState) -> np.ndarray:
        xy = np.asarray([p[:2] for p in trail], dtype=float).reshape(-1, 2)
        frame = self.drawer.draw(state, xy)
        if self.human and self._interactive:
            self.fig.canvas.draw()
            self.fig.canvas.flush_events()
            self._plt.pause(0.001)
        return frame

    def close(self) -> None:
        if self.human:
            self._plt.close(self.fig)
