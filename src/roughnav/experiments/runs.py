"""One run = one (world, start, method, seed): its spec, the pure function that executes it, and its
result file.

:func:`execute_run` is a pure function of its arguments (the random generator is derived from
the seed and the run's name), so it gives identical numbers in this process, in a worker process
or in a Ray task. Workers get everything they need in the arguments (worlds, shield table,
configs): nothing is read from files on the worker, so a Ray cluster needs no shared disk.
"""

from __future__ import annotations

import errno
import io
import os
import stat
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from roughnav.agents.metrics import AUDIT_FIELDS, METRIC_NAMES, CycleMetrics
from roughnav.agents.qlearning import QLearner, QLearningConfig, check_q_table
from roughnav.errors import InputError, RoughnavError
from roughnav.fileio import atomic_path
from roughnav.sim.config import N_ACTIONS, N_MOVES
from roughnav.sim.shield import Shield
from roughnav.sim.state import N_STATES

RESULT_FORMAT = 4  # 2: which run of which folder; 3: the visit table and the shield audit;
# 4: the minimum clearance per cycle
#: older formats still read (what they lack is NaN: the minimum clearance of format 3)
READABLE_FORMATS = (3, RESULT_FORMAT)


#: the start of a random-walk baseline run: uniform actions among those the method's shield
#: allows, no learning
WALK = "walk"


@dataclass(frozen=True)
class RunSpec:
    """What to run. ``world`` is a key of :attr:`RunContext.worlds` (``simple``/``complex``)."""

    world: str
    start: str  # "scratch", "transfer" (from the simple world's Q-table) or WALK
    method: str
    seed: int
    cycles: int
    schedule_offset: int = 0

    @property
    def condition(self) -> str:
        """``<world>/<start>/<method>``, the key of summary.json's ``conditions``."""
        return f"{self.world}/{self.start}/{self.method}"

    @property
    def key(self) -> str:
        return f"{self.condition}/seed{self.seed:03d}"

    def rng(self) -> np.random.Generator:
        """The run's own generator: seed and run name together, so no two runs share a stream
        and the stream does not depend on which runs are scheduled or in what order."""
        return np.random.default_rng([self.seed, zlib.crc32(self.condition.encode())])

    def relpath(self) -> Path:
        return Path("runs") / self.world / self.start / self.method / f"seed{self.seed:03d}.npz"


@dataclass(frozen=True, eq=False)
class RunContext:
    """What every run shares: the worlds (``World`` objects), the configs and the rule methods'
    shield tables."""

    worlds: dict[str, Any]
    learner: QLearningConfig
    sim: Any  # SimConfig
    shields: dict[str, Shield]  # rule method (hybrid, hybrid-learned) -> its shield
    record: int = 0  # how many cycles' paths to keep, evenly spaced, first and last included
    engine: str = "compiled"  # the learner's: "compiled" or "python" (the same numbers)


@dataclass(frozen=True, eq=False)
class RunResult:
    spec: RunSpec
    q_table: np.ndarray
    metrics: CycleMetrics
    trajectories: dict[int, np.ndarray]
    collision_table: np.ndarray  # (256, 6) collisions per state and move made
    visit_table: np.ndarray  # (256, 6) decisions per state and move made
    audit: np.ndarray  # (4,) the table shield against the geometry (qlearning.AUDIT_FIELDS)
    traces: dict[int, np.ndarray] = field(default_factory=dict)  # traced cycles (qlearning.TRACE_FIELDS)


def record_cycles(n: int, k: int) -> tuple[int, ...]:
    """``k`` cycle indices spread evenly over ``0 .. n-1``, the last cycle always among them."""
    if k <= 0:
        return ()
    return tuple(sorted({round(x) for x in np.linspace(n - 1, 0, k)}))


def execute_run(spec: RunSpec, ctx: RunContext, q_init: np.ndarray | None = None,
                progress: Callable[[int], None] | None = None,
                trace: tuple[int, ...] = ()) -> RunResult:
    """Run one learning run (pure: the same arguments give the same numbers anywhere);
    ``progress(cycles done)`` is called as the run goes. ``trace``: cycles to keep decision by
    decision too (``RunResult.traces``; a replay's), which changes no number."""
    # (spec.method and ctx.engine are checked against METHODS and ENGINES where they are set)
    learner = QLearner(ctx.learner, spec.method, ctx.shields.get(spec.method),  # type: ignore[arg-type]
                       ctx.sim, ctx.engine, random_policy=spec.start == WALK)  # type: ignore[arg-type]
    learner.fit(ctx.worlds[spec.world], spec.cycles, spec.rng(), q_init=q_init,
                record=tuple(sorted({*record_cycles(spec.cycles, ctx.record), *trace})),
                schedule_offset=spec.schedule_offset, progress=progress, trace=bool(trace))
    paths = learner.trajectories_
    if trace:  # the run's own recorded paths, as an untraced run keeps them
        paths = {c: p for c, p in paths.items() if c in record_cycles(spec.cycles, ctx.record)}
    return RunResult(spec, learner.q_table_, learner.metrics_, paths,
                     learner.collision_table_, learner.visit_table_, learner.audit_,
                     {c: learner.traces_[c] for c in trace if c in learner.traces_})


# ------------------------------------------------------------------------------------------------
# result files: npz without object arrays, written atomically; each records which run it is (and
# of which folder's configuration), and loading checks that and every value's range
# ------------------------------------------------------------------------------------------------
def save_result(path: Path, result: RunResult, folder_id: str = "") -> None:
    """Write ``result`` to ``path``; ``folder_id`` is the fingerprint of the configuration of the
    folder it belongs to (checked by :func:`load_result`)."""
    cycles = sorted(result.trajectories)
    paths = [result.trajectories[c] for c in cycles]
    lengths = np.array([len(p) for p in paths], dtype=np.int64)
    arrays: dict[str, np.ndarray] = {
        "format": np.array(RESULT_FORMAT),
        "run": np.array(result.spec.key),
        "cycles": np.array(result.spec.cycles, dtype=np.int64),
        "schedule_offset": np.array(result.spec.schedule_offset, dtype=np.int64),
        "folder": np.array(folder_id),
        "q_table": result.q_table,
        "collision_table": result.collision_table,
        "visit_table": result.visit_table,
        "shield_audit": result.audit,
        "traj_cycles": np.array(cycles, dtype=np.int64),
        "traj_lengths": lengths,
        "traj_xy": np.concatenate(paths) if paths else np.zeros((0, 2)),
    }
    for name, col in result.metrics.as_dict().items():
        arrays[f"m_{name}"] = col
    with atomic_path(path) as tmp:
        # (numpy's stub types **kwds as its own options; they are the arrays to save)
        np.savez_compressed(tmp, **arrays)  # type: ignore[arg-type]


def _scalar(data: dict[str, np.ndarray], key: str, kind: str) -> Any:
    v = data[key]
    if v.shape != () or v.dtype.kind not in kind:
        raise ValueError(key)
    return v.item()


def _check_metrics(m: CycleMetrics, max_steps: int | None) -> None:
    """Every value where the learning loop can put it (a file edited or damaged by hand is not
    taken into summary.json)."""
    ints = {"steps": m.steps, "collisions": m.collisions, "interventions": m.interventions,
            "back_moves": m.back_moves}
    for name, col in ints.items():
        if col.dtype.kind not in "iu" or col.ndim != 1:
            raise ValueError(f"{name}: not integers")
    if m.reached.dtype != np.bool_:
        raise ValueError("reached: not booleans")
    for name, col in (("return", m.returns), ("path_length", m.path_length)):
        if col.dtype.kind != "f" or not np.isfinite(col).all():
            raise ValueError(f"{name}: not finite numbers")
    if (m.steps < 0).any() or (max_steps is not None and (m.steps > max_steps).any()):
        raise ValueError(f"steps outside 0 .. {max_steps if max_steps is not None else 'max'}")
    for name in ("collisions", "interventions", "back_moves"):
        col = ints[name]
        if (col < 0).any() or (col > m.steps).any():
            raise ValueError(f"{name}: outside 0 .. steps of the cycle")
    if (m.path_length < 0).any():
        raise ValueError("path_length: negative")
    if m.min_clearance.dtype.kind != "f" or (m.min_clearance < 0).any() or \
            np.isinf(m.min_clearance).any():
        raise ValueError("min_clearance: not a finite number >= 0")


def load_result(path: Path, spec: RunSpec, folder_id: str | None = None,
                max_steps: int | None = None) -> RunResult:
    """Read a result file back; InputError naming the file if it is not a valid one for
    ``spec`` (and, when given, for the folder ``folder_id`` and runs of at most ``max_steps``
    steps per cycle). Never opened through a symbolic link."""
    where = str(path)
    try:
        # (non-blocking: opening a planted FIFO must not wait for a writer)
        fh = open(os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0)  # noqa: SIM115
                          | getattr(os, "O_NONBLOCK", 0)), "rb")
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise InputError("is a symbolic link; roughnav does not follow links in its output "
                             "folder: delete it to run the run again", where=where) from None
        raise InputError(f"cannot be read ({err.strerror}); delete it to run it again",
                         where=where) from None
    st = os.fstat(fh.fileno())
    if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_Q_FILE_BYTES:
        fh.close()  # a pipe or a device would be read forever
        raise InputError("not a result file (not a regular file of at most "
                         f"{MAX_Q_FILE_BYTES >> 20} MiB); delete it to run it again",
                         where=where)
    try:
        with fh, np.load(fh, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception as err:  # zip/npy errors have many types; all mean "not a result file"
        raise InputError(f"not a readable result file ({err.__class__.__name__}); delete it to "
                         "run it again", where=where) from None
    try:
        if _scalar(data, "format", "iu") not in READABLE_FORMATS:
            raise ValueError(f"format is not one of {READABLE_FORMATS}")
        if "m_min_clearance" not in data:  # format 3
            data["m_min_clearance"] = np.full(data["m_steps"].shape, np.nan)
        run = _scalar(data, "run", "U")
        if run != spec.key:
            raise InputError(f"holds the run {run[:80]!r}, not {spec.key!r}; delete it to run it "
                             "again", where=where)
        if (_scalar(data, "cycles", "iu"), _scalar(data, "schedule_offset", "iu")) != \
                (spec.cycles, spec.schedule_offset):
            raise ValueError("cycles")
        if folder_id is not None and _scalar(data, "folder", "U") != folder_id:
            raise InputError("belongs to an output folder of another configuration; delete it to "
                             "run it again", where=where)
        q = data["q_table"]
        if q.shape != (N_STATES, N_MOVES) or q.dtype.kind != "f" or not np.isfinite(q).all():
            raise ValueError("q_table")
        collision_table = data["collision_table"]
        if collision_table.shape != (N_STATES, N_MOVES) or collision_table.dtype.kind != "i":
            raise ValueError("collision_table")
        visit_table = data["visit_table"]
        if visit_table.shape != (N_STATES, N_MOVES) or visit_table.dtype.kind != "i":
            raise ValueError("visit_table")
        audit = data["shield_audit"]
        if audit.shape != (len(AUDIT_FIELDS),) or audit.dtype.kind != "i":
            raise ValueError("shield_audit")
        metrics = CycleMetrics.from_dict({k: data[f"m_{k}"] for k in METRIC_NAMES})
        if any(len(v) != spec.cycles for v in metrics.as_dict().values()):
            raise ValueError("cycles")
        _check_metrics(metrics, max_steps)
        if (collision_table < 0).any() or int(collision_table.sum()) != int(metrics.collisions.sum()):
            raise ValueError("collision_table does not add up to the collisions")
        if (visit_table < collision_table).any() or \
                int(visit_table.sum()) != int(metrics.steps.sum()):
            raise ValueError("visit_table does not add up to the decisions")
        if (audit < 0).any() or audit[1] > audit[0] or audit[3] > audit[2]:
            raise ValueError("shield_audit: counts out of order")
        lengths = data["traj_lengths"]
        xy = data["traj_xy"]
        cycles = data["traj_cycles"]
        if xy.ndim != 2 or xy.shape[1] != 2 or lengths.ndim != 1 or (lengths < 0).any() or \
                int(lengths.sum()) != xy.shape[0] or cycles.shape != lengths.shape or \
                not np.isfinite(xy).all() or ((cycles < 0) | (cycles >= spec.cycles)).any():
            raise ValueError("trajectories")
        bounds = np.concatenate(([0], np.cumsum(lengths)))
        traj = {int(c): xy[bounds[i]: bounds[i + 1]] for i, c in enumerate(cycles)}
    except InputError:
        raise
    except (KeyError, ValueError, TypeError) as err:
        raise InputError(f"malformed result file ({err}); delete it to run it again",
                         where=where) from None
    return RunResult(spec, q, metrics, traj, collision_table, visit_table, audit)


Q_KEY = "q_table"


#: a Q-table file larger than this is refused unread (a run file with trajectories is < 10 MiB)
MAX_Q_FILE_BYTES = 64 << 20


def load_q_file(path: str | Path) -> np.ndarray:
    """A Q-table from ``roughnav train``'s q_table.npz or a reproduce run file (key
    ``q_table``). A (256, 5) table (five actions only) gets a zero back-move column.

    Safe on any file: a zip archive is opened, the ``.npy`` header of ``q_table`` is read and
    checked (dtype, shape) before any data are, so object arrays (pickles) are never loaded,
    and a header claiming a huge array allocates nothing; the data are then read with
    ``allow_pickle=False`` and checked by :func:`check_q_table`. InputError naming the file
    for anything else."""
    import zipfile

    from roughnav.fileio import read_bytes

    where = str(path)
    # read whole and bounded: a zip reader given /dev/zero or a pipe reads forever
    raw = read_bytes(path, MAX_Q_FILE_BYTES, ".npz file")
    try:
        zf = zipfile.ZipFile(io.BytesIO(raw))
    except Exception:  # BadZipFile, OSError, EOFError, ValueError, ...: all "not a zip"
        raise InputError("not an .npz file (a zip of .npy arrays, like the q_table.npz "
                         "of roughnav train)", where=where) from None
    with zf:
        names = zf.namelist()
        member = f"{Q_KEY}.npy"
        if member not in names:
            held = ", ".join(repr(n.removesuffix(".npy")) for n in sorted(names)[:5])
            raise InputError(f"no {Q_KEY!r} array in the file (it holds: {held or 'nothing'})",
                             where=where)
        try:
            with zf.open(member) as fh:
                version = np.lib.format.read_magic(fh)
                if version == (1, 0):
                    shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
                elif version == (2, 0):
                    shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
                else:
                    raise ValueError(f"unsupported .npy format version {version}")
        except Exception as err:  # zip and npy errors have many types
            raise InputError(f"{Q_KEY!r} is not a readable .npy array (bad header: "
                             f"{err.__class__.__name__})", where=where) from None
        if dtype.hasobject:
            raise InputError(f"{Q_KEY!r} holds Python objects; pickled data are refused",
                             where=where)
        if dtype.kind not in "fiu":
            raise InputError(f"{Q_KEY!r} must hold numbers (got dtype {dtype})", where=where)
        if shape not in ((N_STATES, N_MOVES), (N_STATES, N_ACTIONS)):
            raise InputError(
                f"{Q_KEY!r} has shape {shape}, but this environment's Q-table is ({N_STATES}, "
                f"{N_MOVES}): {N_STATES} states x ({N_ACTIONS} actions + the back move)",
                where=where)
        try:
            with zf.open(member) as fh:
                q = np.lib.format.read_array(fh, allow_pickle=False)
        except Exception as err:  # truncated, bad CRC, bad compression, ...
            raise InputError(f"{Q_KEY!r} is truncated or corrupt ({_brief(err)})",
                             where=where) from None
    if q.shape == (N_STATES, N_ACTIONS):
        q = np.concatenate([q.astype(np.float64), np.zeros((N_STATES, 1))], axis=1)
    try:
        return check_q_table(q, where=where)
    except RoughnavError as err:
        raise InputError(err.message, where=where) from None


def _brief(err: BaseException, limit: int = 80) -> str:
    text = " ".join(f"{err.__class__.__name__}: {err}".split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
