"""Speed of learning, with issue 4's goals:

(a) one 150-cycle hybrid run in the simple world (the whole run is one compiled call on the
    simulator's fast path): <= 0.5 s;
(b) the default ``roughnav reproduce`` (20 seeds, 4 methods, 150 + 300 + 300 cycles, the rules
    of hybrid-learned learned first) with 2 workers, as a user runs it (a fresh process, workers
    started, figures and report written): <= 60 s;
(c) the same from a fresh clone, numba's compilation included (issue 19): <= 90 s. The
    package's sources are copied to a temporary folder, so that numba's on-disk cache next to
    them is empty, and the command runs from there.

The JIT is compiled (or loaded from numba's disk cache) first and that time is shown apart.

    python benchmarks/bench_learning.py [--repeat 5] [--skip-reproduce] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from roughnav.agents.qlearning import QLearner
from roughnav.experiments.config import ExperimentConfig
from roughnav.sim.shield import Shield
from roughnav.sim.world import load_world

GOAL_RUN = 0.5
GOAL_REPRODUCE = 60.0
GOAL_FRESH = 90.0


def bench_run(repeat: int) -> tuple[float, float, int]:
    cfg = ExperimentConfig()
    sim = cfg.sim_config()
    world = load_world("simple")
    shield = Shield.from_source(cfg.rules, cfg.shield_domain)
    t0 = time.perf_counter()
    QLearner(cfg.learner, "hybrid", shield, sim).fit(world, 1, np.random.default_rng(0))
    compile_s = time.perf_counter() - t0
    times, steps = [], 0
    for seed in range(repeat):
        t0 = time.perf_counter()
        m = QLearner(cfg.learner, "hybrid", shield, sim).fit(
            world, 150, np.random.default_rng(seed)).metrics_
        times.append(time.perf_counter() - t0)
        steps = int(m.steps.sum())
    return compile_s, float(np.median(times)), steps


def bench_reproduce(workers: int, fresh: bool = False) -> float:
    import shutil
    from pathlib import Path

    import roughnav

    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ)
        if fresh:  # the sources without their numba cache, first on the path
            src = Path(roughnav.__file__).resolve().parent
            shutil.copytree(src, Path(tmp) / "src" / "roughnav",
                            ignore=shutil.ignore_patterns("__pycache__"))
            env["PYTHONPATH"] = os.path.join(tmp, "src")
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "roughnav", "reproduce", "--out",
                        os.path.join(tmp, "r"), "--workers", str(workers), "--quiet"],
                       check=True, stdout=subprocess.DEVNULL, env=env)
        return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-reproduce", action="store_true")
    args = ap.parse_args()
    ok = True
    print(f"machine: {os.cpu_count()} cores, python {sys.version.split()[0]}")
    compile_s, run_s, steps = bench_run(args.repeat)
    passed = run_s <= GOAL_RUN
    ok &= passed
    print(f"compile / cache load of the learning loop: {compile_s:.2f} s")
    print(f"(a) 150-cycle hybrid run, simple world: {run_s * 1000:.1f} ms median of "
          f"{args.repeat} ({steps} decisions, {steps / run_s:,.0f} decisions/s); goal <= "
          f"{GOAL_RUN} s: {'PASS' if passed else 'FAIL'}")
    if not args.skip_reproduce:
        rep_s = bench_reproduce(args.workers)
        passed = rep_s <= GOAL_REPRODUCE
        ok &= passed
        print(f"(b) roughnav reproduce (defaults, 20 seeds) with {args.workers} workers: "
              f"{rep_s:.1f} s; goal <= {GOAL_REPRODUCE:.0f} s on 2 cores: "
              f"{'PASS' if passed else 'FAIL'}")
        fresh_s = bench_reproduce(args.workers, fresh=True)
        passed = fresh_s <= GOAL_FRESH
        ok &= passed
        print(f"(c) the same from a fresh copy of the sources (numba compiles everything): "
              f"{fresh_s:.1f} s; goal <= {GOAL_FRESH:.0f} s on 2 cores: "
              f"{'PASS' if passed else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
