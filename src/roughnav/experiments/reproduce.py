"""``roughnav reproduce``: the paper's protocol over many seeds, in parallel, resumable.

Plan: for every seed and method, the simple world from scratch, the complex world from scratch,
and the complex world continued from that seed's simple-world Q-table ("transfer"). Each
finished run is written atomically to ``runs/<world>/<start>/<method>/seedNNN.npz`` the moment it
arrives; that file is the record that the run is done, so the same command run again (after a
crash or Ctrl-C) only runs what is missing, and the analysis always reads the files back, making
a resumed folder's summary identical to an uninterrupted one's.

The seeds are not part of a folder's configuration: each seed's runs are independent of the
others, so the same command with more seeds extends a finished folder (only the new seeds run),
and summary.json and report.md describe the seeds of the last command. provenance.json records
the seeds of every session.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from roughnav.errors import InputError
from roughnav.experiments.analysis import summarize
from roughnav.experiments.backends import Task, make_backend, run_all
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.context import (
    LEARNED_FOLDER,
    ProgressBar,
    build_context,
    folder_id,
    own_path,
)
from roughnav.experiments.figures import curve_figure, trajectory_figure
from roughnav.experiments.navigation import shortest_decisions
from roughnav.experiments.report import render_report
from roughnav.experiments.runs import (
    WALK,
    RunContext,
    RunResult,
    RunSpec,
    execute_run,
    load_result,
    save_result,
)
from roughnav.experiments.store import check_folder, folder_lock, prepare_folder
from roughnav.fileio import atomic_write_json, atomic_write_text, make_folders


def plan(cfg: ExperimentConfig) -> list[Task]:
    """Every run of the protocol; simple-world runs first so that transfer runs can start early,
    the random walks under each shield last."""
    offset = cfg.simple_cycles if cfg.transfer_schedule == "continue" else 0
    simple, scratch, transfer, walks = [], [], [], []
    for seed in range(cfg.seeds):
        for m in cfg.methods:
            first = RunSpec("simple", "scratch", m, seed, cfg.simple_cycles)
            simple.append(Task(first))
            scratch.append(Task(RunSpec("complex", "scratch", m, seed, cfg.complex_cycles)))
            transfer.append(Task(RunSpec("complex", "transfer", m, seed, cfg.complex_cycles,
                                         offset), after=first.key))
            if cfg.walk_cycles and m != "random":  # random already walks without a shield
                walks.append(Task(RunSpec("complex", WALK, m, seed, cfg.walk_cycles)))
    return simple + scratch + transfer + walks


def warm_up(ctx: RunContext) -> None:
    """Compile (or load from numba's cache) the learning loop once in the driver, so that
    worker processes find it in the on-disk cache instead of each compiling it."""
    execute_run(RunSpec("simple", "scratch", "qlearning", 0, 1), ctx)


def reproduce(cfg: ExperimentConfig, out: str | Path, *, backend: str = "local",
              workers: int | None = None, address: str | None = None, progress: bool = True,
              on_run: Callable[[RunResult], None] | None = None) -> dict[str, Any]:
    """Run (or finish, or extend with more seeds) the protocol into ``out`` and write
    summary.json, report.md and the figures. Returns the summary. ``workers`` is capped at the
    number of runs still to do and, for local workers, at the machine's cores."""
    out = Path(out)
    if address is not None:  # a wrong or dead address is refused before any work starts
        from roughnav.experiments.backends import check_reachable, parse_address

        hostport = parse_address(address)
        if hostport is not None:
            check_reachable(address, *hostport)
    # the shortest paths (for SPL) are searched beside the rule learning, which keeps one core
    shortest = _Background(_shortest_paths, cfg)
    ctx, record, learned = build_context(cfg, progress)
    fid = folder_id(record)
    tasks = plan(cfg)
    results: dict[str, RunResult] = {}

    def load(spec: RunSpec) -> RunResult | None:
        path = own_path(out, spec.relpath())
        return None if path is None else load_result(path, spec, fid, ctx.sim.max_steps)

    # refuse a folder of another configuration and read the finished runs before writing
    # anything (a corrupt run file, a planted link, are reported with the folder untouched)
    if check_folder(out, "reproduce", record):
        own_path(out, Path("figures"), folder=True)
        for t in tasks:
            r = load(t.spec)
            if r is not None:
                results[t.spec.key] = r
    todo = [t for t in tasks if t.spec.key not in results]
    if backend == "local" or address is None:  # a cluster's size is the cluster's
        # each worker is a process of some 130 MB computing flat out: more than the cores
        # only share them (1000 once started 240 processes, 4.2 GB for 10 seeds)
        cores = os.cpu_count() or 1
        workers = min(workers or cores, cores, max(len(todo), 1))
    # connect before writing anything: an unreachable cluster leaves no folder behind
    runner = make_backend(backend, ctx, workers, address, quiet=not progress) if todo else None
    try:
        with folder_lock(out):
            prepare_folder(out, "reproduce", record, list(range(cfg.seeds)))
            if learned is not None:
                learned.save(make_folders(out, LEARNED_FOLDER))
            if runner is not None:
                warm_up(ctx)
                bar = ProgressBar(len(tasks), len(results), progress, "runs")

                def store(result: RunResult) -> None:
                    path = make_folders(out, result.spec.relpath().parent) / \
                        result.spec.relpath().name
                    save_result(path, result, fid)
                    results[result.spec.key] = result
                    bar.update()
                    if on_run is not None:
                        on_run(result)

                try:
                    run_all(runner, todo, {k: r.q_table for k, r in results.items()}, store)
                finally:
                    bar.close()
                runner.close()
                runner = None
            summary = _analyse(out, ctx, cfg, tasks, record, load, progress, shortest.result())
    except BaseException:
        # Ctrl-C or an error: stop the runs in flight now; the finished ones are on disk
        if runner is not None:
            runner.abort()
        raise
    return summary


def _analyse(out: Path, ctx: RunContext, cfg: ExperimentConfig, tasks: list[Task],
             record: dict[str, Any], load: Callable[[RunSpec], RunResult | None],
             progress: bool, shortest: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """summary.json, report.md and the figures from the run files, read back from disk the same
    way whether or not the folder was resumed (so a resumed folder's outputs equal an
    uninterrupted one's). The figures come last: they take the longest."""
    by_condition: dict[str, list[RunResult]] = {}
    for t in tasks:
        r = load(t.spec)
        if r is None:
            raise InputError("has disappeared; run the same command again",
                             where=str(out / t.spec.relpath()))
        by_condition.setdefault(t.spec.condition, []).append(r)
    summary = summarize(by_condition, cfg.seeds, cfg.last,
                        {m: sh.forbidden for m, sh in ctx.shields.items()
                         if sh.sonar is None}, shortest)
    figures = figure_plan(ctx, by_condition)
    atomic_write_json(out / "summary.json", summary)
    viewer = None
    if cfg.methods:
        from roughnav.experiments.replay import Setup, explainers
        from roughnav.experiments.viewer import write_headline

        viewer = write_headline(Setup(cfg, ctx, out, folder_id(record), explainers(cfg, ctx)),
                                out, summary["navigation"]["shortest_path"]["complex"]["decisions"])
    atomic_write_text(out / "report.md",
                      render_report(summary, record, list(figures), viewer))
    make_folders(out, "figures")
    bar = ProgressBar(len(figures), 0, progress, "figures")
    try:
        for name, draw in figures.items():
            draw(out / name)
            bar.update()
    finally:
        bar.close()
    return summary


def _shortest_paths(cfg: ExperimentConfig) -> dict[str, dict[str, Any]]:
    from roughnav.sim.world import load_world

    sim = cfg.sim_config()
    return shortest_decisions({"simple": load_world(cfg.simple_world,
                                                    robot_radius=sim.robot_radius),
                               "complex": load_world(cfg.complex_world,
                                                     robot_radius=sim.robot_radius)}, sim)


class _Background:
    """``fn(*args)`` in a daemon thread (an interrupted command does not wait for it); its
    result, or its exception, at :meth:`result`."""

    def __init__(self, fn: Callable[..., Any], *args: Any) -> None:
        import threading

        self._out: list[Any] = []

        def run() -> None:
            try:
                self._out.append((True, fn(*args)))
            except BaseException as err:  # handed to the caller of result()
                self._out.append((False, err))

        self._thread = threading.Thread(target=run, daemon=True, name="roughnav-background")
        self._thread.start()

    def result(self) -> Any:
        self._thread.join()
        ok, value = self._out[0]
        if not ok:
            raise value
        return value


def figure_plan(ctx: RunContext,
                runs: dict[str, list[RunResult]]) -> dict[str, Callable[[Path], None]]:
    """The figures, by their path in the folder, each with the function that draws it there."""
    plan_: dict[str, Callable[[Path], None]] = {}
    groups: dict[str, dict[str, list[RunResult]]] = {}
    for cond, rs in runs.items():
        world, start, method = cond.split("/")
        if start == WALK:  # the random walks are the report's numbers, not its pictures
            continue
        groups.setdefault(f"{world}/{start}", {})[method] = rs
    for ws, by_method in groups.items():
        world, start = ws.split("/")
        tag = f"{world}_{start}"
        for method, rs in by_method.items():
            first = rs[0]
            title = (f"{method}, {world} world ({start}), seed {first.spec.seed}: cycles "
                     f"{', '.join(str(c + 1) for c in sorted(first.trajectories))}")
            plan_[f"figures/trajectories_{tag}_{method}.png"] = partial(
                trajectory_figure, ctx.worlds[world], first, title, ctx.sim.robot_radius)
        plan_[f"figures/learning_{tag}.png"] = partial(
            curve_figure, by_method, "steps", "steps per cycle",
            f"Learning curves, {world} world ({start}): mean and 95% band")
        plan_[f"figures/collisions_{tag}.png"] = partial(
            curve_figure, by_method, "accumulated_collisions", "accumulated collisions",
            f"Accumulated collisions, {world} world ({start}) (cf. Figure 6)")
    return plan_
