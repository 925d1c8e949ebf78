"""The web viewer: one self-contained HTML file (its data and script inside, nothing fetched; it
opens from disk) that plays replayed cycles: play/pause/step/scrub, the world, the robot, the
cones with their readings, each action's verdict with the rule that fired, the Q-values and the
greedy action, collisions; two runs (e.g. two methods on the same world and seed) side by side.

The page draws what the frames of :mod:`roughnav.sim.render` draw, in the same layout and the
same colours (:data:`roughnav.sim.render.STYLE`), with the captions written here by the frames'
own :func:`roughnav.sim.render.status_lines`, and the move directions and the ring computed
here by the frames' :func:`move_directions` and :func:`ring_direction`: the page only paints.

For the browser test, ``window.roughnav`` exposes ``ready``, ``loadMs`` (navigation start to
first paint of the page's script), ``seek(step)``, ``robotPixel(panel)`` (the robot's centre in
page pixels) and ``benchmark(frames)`` (frames drawn per second, as played).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from importlib.resources import files
from typing import Any

import numpy as np

from roughnav.agents.methods import METHOD_LABELS
from roughnav.agents.qlearning import (
    T_ALLOWED,
    T_CHOICE,
    T_COLLIDED,
    T_FORBID,
    T_FORCED,
    T_MOVE,
    T_Q,
    T_REWARD,
    T_SONAR,
    T_THETA,
    T_X,
    T_Y,
)
from roughnav.experiments.navigation import cycle_metrics
from roughnav.experiments.replay import Replay, frame_states, greedy
from roughnav.sim.config import MOVE_LABELS, N_ACTIONS, N_MOVES, SimConfig
from roughnav.sim.render import STYLE, move_directions, ring_direction, status_lines
from roughnav.sim.world import World


@dataclass(frozen=True)
class Panel:
    """One side of the viewer: a replayed run and the reasons its shield gave."""

    label: str
    replay: Replay
    explain: Any  # row -> reasons per action (replay.Setup.explain), or None


def _r(a: Any, nd: int) -> Any:
    return np.round(np.asarray(a, dtype=float), nd).tolist()


def _cycle_data(panel: Panel, cycle: int, trace: np.ndarray, world: World, sim: SimConfig,
                rules: dict[str, int], shortest: int) -> dict[str, Any]:
    states = frame_states(trace, cycle, panel.label)
    reasons = []
    for row in trace:
        why = panel.explain(row) if panel.explain is not None else [[] for _ in range(N_ACTIONS)]
        reasons.append([[rules.setdefault(w, len(rules)) for w in ws] for ws in why])
    m = panel.replay.result.metrics
    nav = cycle_metrics(m, shortest)
    return {
        "cycle": cycle + 1,
        "x": _r(trace[:, T_X], 4), "y": _r(trace[:, T_Y], 4), "theta": _r(trace[:, T_THETA], 4),
        "sonar": _r(trace[:, T_SONAR: T_SONAR + 9], 3),
        "ring": _r([ring_direction(sim, world, s.pose) for s in states], 4),
        "dirs": _r([move_directions(sim, world, s.pose) for s in states], 4),
        "allowed": [int(sum(1 << a for a in range(N_MOVES) if row[T_ALLOWED + a]))
                    for row in trace],
        "forbid": trace[:, T_FORBID].astype(int).tolist(),
        "forced": trace[:, T_FORCED].astype(int).tolist(),
        "choice": trace[:, T_CHOICE].astype(int).tolist(),
        "move": trace[:, T_MOVE].astype(int).tolist(),
        "collided": trace[:, T_COLLIDED].astype(int).tolist(),
        "reward": _r(trace[:, T_REWARD], 2),
        "q": _r(trace[:, T_Q: T_Q + N_MOVES], 3),
        "greedy": [greedy(row) for row in trace],
        "why": reasons,
        "caption": ["\n".join(status_lines(s)) for s in states],
        "metrics": {k: (None if not math.isfinite(float(v[cycle])) else round(float(v[cycle]), 4))
                    for k, v in nav.items()},
    }


def viewer_data(panels: Sequence[Panel], world: World, sim: SimConfig, shortest: int,
                title: str) -> dict[str, Any]:
    """The page's data: the world, the robot's geometry, and per panel its traced cycles."""
    rules: dict[str, int] = {}
    out_panels = []
    for p in panels:
        res = p.replay.result
        cycles = [_cycle_data(p, c, res.traces[c], world, sim, rules, shortest)
                  for c in sorted(res.traces)]
        out_panels.append({"label": p.label, "method": res.spec.method,
                           "method_label": METHOD_LABELS.get(res.spec.method, res.spec.method),
                           "run": res.spec.key, "check": p.replay.note,
                           "checked": p.replay.checked, "cycles": cycles,
                           # the whole run, one value per cycle: the curves under the world
                           "curve": {"decisions": res.metrics.steps.tolist(),
                                     "collisions": res.metrics.collisions.tolist(),
                                     "reached": res.metrics.reached.astype(int).tolist()}})
    return {
        "title": title,
        "style": STYLE,
        "world": {"width": world.width, "height": world.height,
                  "circles": [list(c) for c in world.circles],
                  "walls": [list(w) for w in world.walls], "goal": list(world.goal),
                  "start": list(world.start)},
        "robot": {"radius": sim.robot_radius, "step": sim.step_length, "d_r": sim.d_r,
                  "goal_tol": sim.goal_tolerance, "beam": sim.beam_width_deg,
                  "sonar_angles": list(sim.sonar_angles_deg)},
        "moves": list(MOVE_LABELS),
        "shortest": shortest,
        "rules": sorted(rules, key=rules.__getitem__),
        "panels": out_panels,
    }


def render_html(data: dict[str, Any]) -> str:
    """The self-contained page."""
    # "</" must not appear inside the script element: JSON escapes it as "<\/"
    blob = json.dumps(data, separators=(",", ":"), ensure_ascii=False).replace("</", "<\\/")
    page, script = (files("roughnav.data").joinpath("viewer", name).read_text("utf-8")
                    for name in ("viewer.html", "viewer.js"))
    # (the script goes in last: no placeholder text inside the data is replaced)
    return page.replace("%TITLE%", _escape(data["title"])).replace("%SCRIPT%", script) \
        .replace("%DATA%", blob)


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


#: the file ``roughnav reproduce`` writes beside report.md
HEADLINE_FILE = "viewer.html"


def headline_plan(cfg: Any) -> tuple[str, str, list[str], tuple[int, ...]]:
    """What reproduce's viewer shows: the complex world continued from the simple one (the
    paper's headline comparison), seed 0, the learned shield beside plain Q-learning (or the
    first two methods run), the first, middle and last cycles."""
    prefer = [m for m in ("hybrid-learned", "qlearning") if m in cfg.methods]
    methods = prefer if len(prefer) == 2 else list(cfg.methods[:2])
    n = cfg.complex_cycles
    return "complex", "transfer", methods, tuple(sorted({0, (n - 1) // 2, n - 1}))


def write_viewer(path: Any, panels: Sequence[Panel], world: World, sim: SimConfig,
                 title: str, shortest: int | None = None) -> None:
    """The page of ``panels`` at ``path`` (``shortest``: the world's shortest path in
    decisions, searched here when not given)."""
    from roughnav.experiments.navigation import shortest_decisions
    from roughnav.fileio import atomic_write_text

    if shortest is None:
        shortest = shortest_decisions({"w": world}, sim)["w"]["decisions"]
    atomic_write_text(path, render_html(viewer_data(panels, world, sim, shortest, title)))


def write_headline(setup: Any, out: Any, shortest: int | None = None) -> str:
    """Write reproduce's viewer into the folder ``out`` (each run replayed and checked against
    its stored file); returns what the report says of it."""
    from pathlib import Path

    from roughnav.experiments.replay import replay, spec_for

    world, start, methods, cycles = headline_plan(setup.cfg)
    panels = []
    for m in methods:
        done = replay(setup, spec_for(setup, world, start, m, 0), cycles)
        panels.append(Panel(f"{m}, seed 0", done, setup.explain.get(m)))
    title = f"roughnav reproduce: {world} world ({start}), seed 0, {' vs. '.join(methods)}"
    write_viewer(Path(out) / HEADLINE_FILE, panels, setup.ctx.worlds[world], setup.ctx.sim,
                 title, shortest)
    return (f"[{HEADLINE_FILE}]({HEADLINE_FILE}): the {world} world ({start}), seed 0, "
            f"{' beside '.join(methods)}, cycles {', '.join(str(c + 1) for c in cycles)}, "
            "replayed from the runs' seeds and checked against their stored files bit for bit; "
            "open it in a browser (no server needed): play, step, scrub, each move's verdict "
            "and the rule that fired, the Q-values.")
