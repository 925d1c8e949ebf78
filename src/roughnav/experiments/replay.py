"""Replays of learning cycles: a run re-simulated from its seed and configuration, decision by
decision, checked against what was stored.

A run's numbers are a pure function of its spec and configuration (:func:`execute_run`), so a
replay runs the whole run again with the cycles asked for traced (the compiled learner keeps
every decision of them: pose, sonars, the shield's verdict, the Q-row, the move; tracing
changes no number) and compares the result with the stored run file bit for bit: every
per-cycle metric, the Q-table, the collision and visit tables, the shield audit and the
recorded paths. A folder of ``roughnav reproduce`` gives the configuration (config.json, the
worlds as recorded there, the learned rules of ``rules_learned/``); without a folder the
default configuration is re-simulated and there is nothing stored to check against.

The frames (:mod:`roughnav.sim.render`), the video and the web viewer
(:mod:`roughnav.experiments.viewer`) are drawn from the traces.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from roughnav.agents.qlearning import (
    T_ALLOWED,
    T_COLLIDED,
    T_FORBID,
    T_FORCED,
    T_LAST,
    T_LEVELS,
    T_MOVE,
    T_Q,
    T_REACHED,
    T_SONAR,
    T_THETA,
    T_X,
    T_Y,
)
from roughnav.errors import ConfigError, InputError, RoughnavError
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.context import (
    LEARNED_FOLDER,
    RECORDED_CYCLES,
    context_record,
    folder_id,
    own_path,
)
from roughnav.experiments.runs import WALK, RunContext, RunResult, RunSpec, execute_run, load_result
from roughnav.experiments.store import CONFIG_FILE, read_own_json
from roughnav.sim.config import ACTION_BACK, N_ACTIONS, N_MOVES
from roughnav.sim.render import FrameState


class ReplayMismatch(RoughnavError):
    """A replay did not reproduce the stored run."""


@dataclass(frozen=True, eq=False)
class Setup:
    """What replays of one configuration share."""

    cfg: ExperimentConfig
    ctx: RunContext
    folder: Path | None  # the reproduce folder the runs are stored in (None: re-simulated only)
    fid: str  # the configuration's fingerprint (the run files carry it)
    explain: dict[str, Callable[[np.ndarray], list[list[str]]]]  # method -> reasons per action


def from_folder(folder: str | Path) -> Setup:
    """The configuration of a ``roughnav reproduce`` folder, rebuilt from its config.json (and
    its learned rules) and checked to be the very configuration recorded there."""
    from roughnav.experiments.context import shield_info
    from roughnav.sim.shield import Shield
    from roughnav.sim.world import World

    folder = Path(folder)
    where = str(folder / CONFIG_FILE)
    stored = read_own_json(folder / CONFIG_FILE)
    if stored is None:
        raise InputError(f"no {CONFIG_FILE}: not a roughnav reproduce folder", where=str(folder))
    if not isinstance(stored, dict) or stored.get("kind") != "reproduce" or \
            not isinstance(stored.get("config"), dict):
        raise InputError("is not the record of a roughnav reproduce folder", where=where)
    record = dict(stored["config"])
    worlds_data, shields_data = record.pop("worlds", None), record.pop("shields", None)
    if not isinstance(worlds_data, dict) or not isinstance(shields_data, dict):
        raise InputError("lacks the worlds or shields of the configuration", where=where)
    cfg = ExperimentConfig.from_dict(record, where=where)
    sim = cfg.sim_config()
    worlds = {k: World.from_dict(v, source=f"{where}: worlds.{k}", robot_radius=sim.robot_radius)
              for k, v in worlds_data.items()}
    shields: dict[str, Shield] = {}
    if "hybrid" in cfg.methods:
        shields["hybrid"] = Shield.from_source(cfg.rules, cfg.shield_domain)  # type: ignore[arg-type]  # checked by ExperimentConfig
    if "hybrid-learned" in cfg.methods:
        rules = own_path(folder, Path(LEARNED_FOLDER) / "rules.json")
        if rules is None:
            raise InputError(f"no {LEARNED_FOLDER}/rules.json: the learned rules of the run are "
                             "missing", where=str(folder))
        lr = cfg.learned_rules
        base = Shield.from_source(str(rules))
        shields["hybrid-learned"] = Shield(base.forbidden, "learned", base.sonar, lr.fallback,
                                           lr.online, lr.dead_ends)
    for m, sh in shields.items():
        if shield_info(sh) != shields_data.get(m):
            raise InputError(f"the {m} shield rebuilt here differs from the one the runs used "
                             f"(its rules changed since?)", where=where)
    ctx = RunContext(worlds, cfg.learner, sim, shields, RECORDED_CYCLES)
    full = context_record(cfg, ctx)
    if full != stored["config"]:
        raise InputError("the configuration rebuilt from it differs from the record (written by "
                         "another version of roughnav?)", where=where)
    return Setup(cfg, ctx, folder, folder_id(full), explainers(cfg, ctx))


def resimulated(cfg: ExperimentConfig | None = None, progress: bool = False) -> Setup:
    """The configuration ``cfg`` (default: ``roughnav reproduce``'s) with nothing stored: its
    rules learned here, as reproduce learns them."""
    from roughnav.experiments.context import build_context

    cfg = cfg or ExperimentConfig()
    ctx, record, _ = build_context(cfg, progress)
    return Setup(cfg, ctx, None, folder_id(record), explainers(cfg, ctx))


def explainers(cfg: ExperimentConfig, ctx: RunContext
               ) -> dict[str, Callable[[np.ndarray], list[list[str]]]]:
    """Per method, a function from a trace row to the reasons each of the five actions is
    forbidden (the rules that fired; the online memory; the geometry for the oracle)."""
    from roughnav.sim.shield import load_rules
    from roughnav.sim.state import GOAL_CODE, sonar_level, table_codes

    out: dict[str, Callable[[np.ndarray], list[list[str]]]] = {}

    def reasons(fired: Sequence[tuple[str, int]], bits: int) -> list[list[str]]:
        """Per action, the descriptions of the fired rules (text, actions bits) forbidding it."""
        per = []
        for a in range(N_ACTIONS):
            why = [text for text, acts in fired if (acts >> a) & 1]
            if (bits >> a) & 1 and not why:
                why = ["online memory: this move collided here before"]
            elif why and not (bits >> a) & 1:
                why = [f"{w} (overridden: the move was found free here)" for w in why]
            per.append(why)
        return per

    if "hybrid" in ctx.shields:
        rules, _ = load_rules(cfg.rules)
        table: dict[tuple[int, ...], list[tuple[str, int]]] = {}  # 256 states at most

        def hybrid(row: np.ndarray) -> list[list[str]]:
            key = tuple(int(v) for v in row[T_LEVELS: T_LEVELS + 4])
            if key not in table:
                table[key] = [(r.describe("forbid", "generalized"),
                               sum(1 << int(d) for d in r.decisions))
                              for r in rules.matching(table_codes(key))]
            return reasons(table[key], int(row[T_FORBID]))

        out["hybrid"] = hybrid
    learned = ctx.shields.get("hybrid-learned")
    if learned is not None and learned.sonar is not None:
        # the controller's own bitmaps (RuleMatcher): rule r matches where every attribute's
        # mask of the state's value has bit r
        d_r = ctx.sim.d_r
        m = learned.sonar.matcher(d_r)
        texts = [r.describe("forbid", "generalized") for r in learned.sonar.rules.rules]

        def sonar(row: np.ndarray) -> list[list[str]]:
            vals = [sonar_level(float(x), m.edges) for x in row[T_SONAR: T_SONAR + 9]]
            vals += [GOAL_CODE[int(row[T_LEVELS + 3])], int(row[T_LAST])]
            word = np.bitwise_and.reduce([m.masks[j, v] for j, v in enumerate(vals)])
            hit = np.flatnonzero(np.unpackbits(word.view(np.uint8), bitorder="little"))
            return reasons([(texts[i], int(m.actions[i])) for i in hit if i < len(texts)],
                           int(row[T_FORBID]))

        out["hybrid-learned"] = sonar

    def geometry(row: np.ndarray) -> list[list[str]]:
        return [[] if row[T_ALLOWED + a] else ["the move would touch an obstacle (geometry)"]
                for a in range(N_ACTIONS)]

    out["oracle"] = geometry
    return out


def parse_cycles(text: str, cycles: int) -> tuple[int, ...]:
    """``1,50,300`` (1-based; ``last`` the last cycle) as 0-based indices; ConfigError naming
    the bad one."""
    out = []
    for part in (p.strip() for p in str(text).split(",")):
        if part == "last":
            out.append(cycles - 1)
            continue
        try:
            c = int(part)
        except ValueError:
            c = 0
        if not 1 <= c <= cycles:
            raise ConfigError(f"cycle {part!r} is not a cycle of this run (1 .. {cycles}, or "
                              "last)", where="--cycle")
        out.append(c - 1)
    return tuple(sorted(set(out)))


def spec_for(setup: Setup, world: str, start: str, method: str, seed: int) -> RunSpec:
    """The run of ``reproduce``'s plan with these coordinates; ConfigError if it has none."""
    cfg = setup.cfg
    if method not in cfg.methods:
        raise ConfigError(f"method {method!r} is not among this configuration's "
                          f"({', '.join(cfg.methods)})", where="--method")
    if world not in setup.ctx.worlds:
        raise ConfigError(f"unknown world {world!r} (simple or complex)", where="--world")
    if start not in ("scratch", "transfer", WALK) or (start != "scratch" and world != "complex"):
        raise ConfigError(f"no {start!r} runs in the {world} world (the complex world has "
                          "scratch, transfer and walk runs; the simple one scratch)",
                          where="--start")
    if start == WALK:
        if method == "random" or not cfg.walk_cycles:
            raise ConfigError("no random walk under the random policy" if method == "random"
                              else "this configuration has no random walks (walk_cycles 0)",
                              where="--start")
        return RunSpec(world, start, method, seed, cfg.walk_cycles)
    cycles = cfg.simple_cycles if world == "simple" else cfg.complex_cycles
    offset = cfg.simple_cycles if start == "transfer" and cfg.transfer_schedule == "continue" \
        else 0
    return RunSpec(world, start, method, seed, cycles, offset)


@dataclass(frozen=True, eq=False)
class Replay:
    """A replayed run: its traced cycles, and what the check against the stored run found."""

    result: RunResult
    checked: bool  # compared with a stored run file (else re-simulated only)
    note: str  # what was compared, or why nothing was


def _stored(setup: Setup, spec: RunSpec) -> RunResult | None:
    if setup.folder is None:
        return None
    path = own_path(setup.folder, spec.relpath())
    if path is None:
        return None
    return load_result(path, spec, setup.fid, setup.ctx.sim.max_steps)


def replay(setup: Setup, spec: RunSpec, cycles: Sequence[int]) -> Replay:
    """Re-simulate ``spec`` with ``cycles`` (0-based) traced; check it against the stored run
    when the folder has it (ReplayMismatch if any number differs)."""
    q_init = None
    if spec.start == "transfer":  # continued from the same seed's simple-world table
        first = RunSpec("simple", "scratch", spec.method, spec.seed, setup.cfg.simple_cycles)
        stored_first = _stored(setup, first)
        q_init = (stored_first or execute_run(first, setup.ctx)).q_table
    result = execute_run(spec, setup.ctx, q_init, trace=tuple(cycles))
    stored = _stored(setup, spec)
    if stored is None:
        where = "no folder" if setup.folder is None else "the folder has no file for this run"
        return Replay(result, False, f"re-simulated ({where}: nothing stored to compare)")
    bad = differences(stored, result)
    if bad:
        assert setup.folder is not None  # a stored run comes from a folder
        raise ReplayMismatch(f"the replay of {spec.key} differs from the stored run in: "
                             f"{', '.join(bad[:5])}", where=str(setup.folder / spec.relpath()))
    return Replay(result, True, f"reproduces {spec.relpath()} bit for bit (every per-cycle "
                  "metric of all cycles, the Q-table, the collision and visit tables, the shield "
                  "audit, the recorded paths)")


def differences(stored: RunResult, result: RunResult) -> list[str]:
    """The names of what differs between two results of one run (empty: identical bit for bit;
    a metric a stored file of an older format lacks, NaN there, is not compared)."""
    bad = []
    for name, a in stored.metrics.as_dict().items():
        b = result.metrics.as_dict()[name]
        known = ~np.isnan(a) if a.dtype.kind == "f" else np.ones(a.shape, bool)
        if a.shape != b.shape or a.dtype != b.dtype or not np.array_equal(a[known], b[known]):
            bad.append(f"metric {name}")
    for name in ("q_table", "collision_table", "visit_table", "audit"):
        if not np.array_equal(getattr(stored, name), getattr(result, name)):
            bad.append(name)
    for c, p in stored.trajectories.items():
        if c not in result.trajectories or not np.array_equal(p, result.trajectories[c]):
            bad.append(f"path of cycle {c + 1}")
    return bad


def frame_states(trace: np.ndarray, cycle: int, label: str = "") -> list[FrameState]:
    """One :class:`FrameState` per row of a traced cycle (0-based ``cycle``)."""
    out = []
    for t, row in enumerate(trace):
        prev = trace[t - 1] if t else None
        out.append(FrameState(
            (float(row[T_X]), float(row[T_Y]), float(row[T_THETA])), row[T_SONAR: T_SONAR + 9],
            row[T_ALLOWED: T_ALLOWED + N_MOVES] > 0, int(row[T_FORBID]), bool(row[T_FORCED]),
            -1 if prev is None else int(prev[T_MOVE]),
            False if prev is None else bool(prev[T_FORCED]),
            False if prev is None else bool(prev[T_COLLIDED]), t, cycle + 1, label,
            False if prev is None else bool(prev[T_REACHED])))
    return out


def greedy(row: np.ndarray) -> int:
    """The greedy action among the allowed ones (first maximiser; the back move when forced)."""
    if row[T_FORCED]:
        return ACTION_BACK
    q = row[T_Q: T_Q + N_MOVES]
    ok = row[T_ALLOWED: T_ALLOWED + N_MOVES] > 0
    return int(np.flatnonzero(ok)[np.argmax(q[ok])])


def trace_digest(results: Sequence[RunResult]) -> str:
    """sha256 of the traced cycles of ``results`` (what a replay's pictures are drawn from)."""
    import hashlib

    h = hashlib.sha256()
    for r in results:
        for c in sorted(r.traces):
            h.update(f"{r.spec.key}/{c}".encode())
            h.update(np.ascontiguousarray(r.traces[c]).tobytes())
    return h.hexdigest()
