"""Speed and size of replays, with issue 24's goals:

(a) rendering a 500-step episode to an animated GIF (frames drawn by the one frame drawer, then
    encoded): <= 10 s on 2 cores;
(b) the web viewer of a 300-cycle complex-world run (``roughnav reproduce``'s viewer.html: two
    methods side by side, three cycles each): file <= 5 MB, opens in headless Chromium in
    <= 2 s, plays at >= 30 frames/s. Load time is the page's own clock (navigation start to the
    first drawing done); frames/s as painted (one frame per animation frame: the display's
    rate is the ceiling) and as drawn (drawing alone, the headroom).

    python benchmarks/bench_replay.py [--folder results/reproduce] [--skip-browser]

Without ``--folder`` a 300-cycle complex-world run of seed 0 is made here (re-simulated, the
default configuration), for the viewer.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests.browser

GOAL_GIF_S = 10.0
GOAL_SIZE_MB = 5.0
GOAL_LOAD_S = 2.0
GOAL_FPS = 30.0


def bench_gif(out: Path) -> tuple[float, float, int]:
    """A 500-step episode (the random policy in the complex world: it times out at 500)."""
    import numpy as np

    from roughnav.agents.qlearning import QLearner
    from roughnav.experiments.replay import frame_states
    from roughnav.sim.config import SimConfig
    from roughnav.sim.render import encode_gif, render_frames
    from roughnav.sim.world import load_world

    world, sim = load_world("complex"), SimConfig()
    seed = 0
    while True:  # the first seed whose random walk runs the whole 500 decisions
        fit = QLearner(method="random", sim=sim).fit(world, 1, np.random.default_rng(seed),
                                                     record=(0,), trace=True)
        if fit.metrics_.steps[0] == sim.max_steps:
            break
        seed += 1
    states = frame_states(fit.traces_[0], 0, "random")
    t0 = time.perf_counter()
    frames = render_frames(world, sim, states)
    t1 = time.perf_counter()
    data = encode_gif(frames)
    t2 = time.perf_counter()
    out.write_bytes(data)
    return t1 - t0, t2 - t1, len(frames)


def bench_viewer(page: Path) -> dict[str, float]:
    from tests import browser

    why = browser.missing()
    if why is not None:
        raise SystemExit(f"no browser: {why}")
    with browser.chromium() as d:
        t0 = time.perf_counter()
        browser.open_page(d, page)
        wall = time.perf_counter() - t0
        load_ms = d.execute_script("return window.roughnav.loadMs")
        fps = d.execute_async_script(
            "const done = arguments[arguments.length - 1];"
            "window.roughnav.benchmark(300).then(done);")
        errors = browser.console_errors(d)
    return {"load_s": load_ms / 1000, "wall_s": wall, "painted": fps["painted"],
            "drawn": fps["drawn"], "errors": len(errors)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--folder", type=Path, default=None,
                    help="a roughnav reproduce folder whose viewer.html to measure")
    ap.add_argument("--skip-browser", action="store_true")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench-replay-"))
    draw_s, encode_s, n = bench_gif(tmp / "episode.gif")
    total = draw_s + encode_s
    print(f"(a) GIF of a {n - 1}-step episode ({n} frames): drawing {draw_s:.2f} s + encoding "
          f"{encode_s:.2f} s = {total:.2f} s (goal <= {GOAL_GIF_S:g} s: "
          f"{'met' if total <= GOAL_GIF_S else 'NOT met'}); "
          f"{(tmp / 'episode.gif').stat().st_size / 1e6:.2f} MB")
    if args.skip_browser:
        return
    if args.folder is not None:
        page = args.folder / "viewer.html"
    else:
        from roughnav.experiments import replay as rp
        from roughnav.experiments.viewer import Panel, headline_plan, write_viewer

        setup = rp.resimulated()
        world, start, methods, cycles = headline_plan(setup.cfg)
        panels = [Panel(m, rp.replay(setup, rp.spec_for(setup, world, start, m, 0), cycles),
                        setup.explain.get(m)) for m in methods]
        page = tmp / "viewer.html"
        write_viewer(page, panels, setup.ctx.worlds[world], setup.ctx.sim, "bench")
    size = page.stat().st_size / 1e6
    r = bench_viewer(page)

    def ok(good: bool) -> str:
        return "met" if good else "NOT met"

    print(f"(b) viewer {page}: {size:.2f} MB (goal <= {GOAL_SIZE_MB:g} MB: "
          f"{ok(size <= GOAL_SIZE_MB)}); loads in {r['load_s']:.3f} s by the page's clock "
          f"({r['wall_s']:.2f} s for the driver's whole get) (goal <= {GOAL_LOAD_S:g} s: "
          f"{ok(r['load_s'] <= GOAL_LOAD_S)}); plays at {r['painted']:.1f} frames/s painted "
          f"(goal >= {GOAL_FPS:g}: {ok(r['painted'] >= GOAL_FPS)}), {r['drawn']:.0f} frames/s "
          f"drawn alone; console errors: {r['errors']}")


if __name__ == "__main__":
    main()
