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

import hashlib
import json
import os
import stat
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from roughnav.errors import InputError
from roughnav.experiments.analysis import summarize
from roughnav.experiments.backends import Task, make_backend, run_all
from roughnav.experiments.config import ExperimentConfig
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
from roughnav.sim.shield import Shield

RECORDED_CYCLES = 5  # paths kept per run for the trajectory figures


def shield_info(shield: Shield | None) -> dict[str, Any] | None:
    if shield is None:
        return None
    if shield.sonar is not None:
        return {"conditions": "sonars", "rules": len(shield.sonar.rules.rules),
                "attributes": list(shield.sonar.attributes_used),
                "fallback": shield.fallback, "online": shield.online,
                "dead_ends": shield.dead_ends, "loop_breaker": shield.loop_breaker,
                "sha256": shield.fingerprint()}
    info = {"restricted_states": shield.restricted_states,
            "blocked_states": shield.blocked_states,
            "forbidden_sha256": hashlib.sha256(shield.forbidden.tobytes()).hexdigest()}
    if shield.fallback is not None:  # a learned table: how it is run
        info.update(conditions="zones", fallback=shield.fallback, online=shield.online)
    return info


#: the folder of an output folder where the learned rules are kept
LEARNED_FOLDER = "rules_learned"


def build_context(cfg: ExperimentConfig, progress: bool = False
                  ) -> tuple[RunContext, dict[str, Any], Any]:
    """Resolve worlds and shields in the driver (the rules of ``hybrid-learned`` are learned
    here, once, from the configuration's seed); return the context, the complete configuration
    record (with the worlds' contents and each shield's fingerprint, so a changed world file,
    rule file or learned table is a different configuration; without the number of seeds,
    which only says how many of the independent runs are asked for) and the learned rules
    (or None)."""
    from roughnav.sim.world import load_world

    sim = cfg.sim_config()
    worlds = {"simple": load_world(cfg.simple_world, robot_radius=sim.robot_radius),
              "complex": load_world(cfg.complex_world, robot_radius=sim.robot_radius)}
    shields: dict[str, Shield] = {}
    if "hybrid" in cfg.methods:
        # (shield_domain is checked in ExperimentConfig: one of DOMAINS)
        shields["hybrid"] = Shield.from_source(cfg.rules, cfg.shield_domain)  # type: ignore[arg-type]
    learned = None
    if "hybrid-learned" in cfg.methods:
        learned = _learn_rules(cfg, sim, progress)
        shields["hybrid-learned"] = learned.shield()
    ctx = RunContext(worlds, cfg.learner, sim, shields, RECORDED_CYCLES)
    return ctx, context_record(cfg, ctx), learned


def context_record(cfg: ExperimentConfig, ctx: RunContext) -> dict[str, Any]:
    """The complete configuration record of a folder (config.json's ``config``)."""
    record = cfg.to_dict()
    del record["seeds"]
    record["worlds"] = {k: w.to_dict() for k, w in ctx.worlds.items()}
    record["shields"] = {m: shield_info(sh) for m, sh in ctx.shields.items()}
    return record


def _learn_rules(cfg: ExperimentConfig, sim: Any, progress: bool) -> Any:
    from roughnav.agents.rule_learning import learn_rules, practice_runs

    bar = _Bar(practice_runs(cfg.learned_rules), 0, progress, "learning rules")
    try:
        return learn_rules(cfg.learned_rules, cfg.learner, sim, progress=bar.update)
    finally:
        bar.close()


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


class _Bar:
    """click's progress bar on stderr, or nothing."""

    def __init__(self, total: int, done: int, enabled: bool, label: str) -> None:
        self.bar = None
        if enabled:
            import click

            self.bar = click.progressbar(length=total, label=label, file=sys.stderr,
                                         show_pos=True, show_eta=True)
            self.bar.__enter__()
            self.bar.update(done)

    def update(self) -> None:
        if self.bar is not None:
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.__exit__(None, None, None)


def folder_id(record: dict[str, Any]) -> str:
    """The fingerprint of a folder's configuration, which its run files carry."""
    return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()


def own_path(out: Path, rel: Path, folder: bool = False) -> Path | None:
    """``out/rel`` if it exists as roughnav left it (a regular file, or a folder if ``folder``),
    None if it does not exist yet. ``InputError`` if something else is in its place or on the
    way to it: a symbolic link, a file where a folder belongs, a folder where a file does."""
    here = out
    for i, part in enumerate(rel.parts):
        here = here / part
        try:
            st = os.lstat(here)
        except FileNotFoundError:
            return None
        except OSError as err:
            raise InputError(f"cannot be read ({err.strerror})", where=str(here)) from None
        if stat.S_ISLNK(st.st_mode):
            raise InputError("is a symbolic link; roughnav does not follow links in its output "
                             "folder: remove it", where=str(here))
        if i < len(rel.parts) - 1 or folder:
            if not stat.S_ISDIR(st.st_mode):
                raise InputError("is not a folder, where roughnav keeps its outputs: remove it",
                                 where=str(here))
        elif not stat.S_ISREG(st.st_mode):
            raise InputError("is not a regular file, where this run's result file belongs: "
                             "remove it to run the run again", where=str(here))
    return here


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
                bar = _Bar(len(tasks), len(results), progress, "runs")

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
    bar = _Bar(len(figures), 0, progress, "figures")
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
