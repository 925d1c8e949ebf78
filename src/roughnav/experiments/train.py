"""``roughnav train``: one learning run, saved as q_table.npz, metrics.csv, config.json,
provenance.json and trajectories.png.

A run of world ``simple``/``complex`` from scratch draws the same random numbers as the
corresponding run of ``roughnav reproduce`` (same seed, same run name), so with the same
configuration its numbers are identical to that run's.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from roughnav.agents.qlearning import CycleMetrics
from roughnav.errors import InputError
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.context import LEARNED_FOLDER, RECORDED_CYCLES, shield_info
from roughnav.experiments.runs import RunContext, RunSpec, execute_run, load_q_file
from roughnav.experiments.store import check_folder, folder_lock, prepare_folder
from roughnav.fileio import atomic_path, atomic_write_text, make_folders
from roughnav.sim.config import MOVE_LABELS
from roughnav.sim.shield import Shield


@dataclass(frozen=True)
class TrainOutcome:
    out: Path
    metrics: CycleMetrics
    resumed: bool  # the folder already held this finished run


def train(world: str, method: str, cycles: int, seed: int, out: str | Path, *,
          cfg: ExperimentConfig | None = None, q_init: str | None = None,
          engine: str = "compiled", progress: Callable[[int], None] | None = None,
          ) -> TrainOutcome:
    """Resolve every input first (nothing is written if one is bad), then run and save.
    ``engine``: the compiled loop or the plain-Python reference learner over the Gymnasium env;
    they give the same files, so the engine is not part of the recorded configuration."""
    from roughnav.sim.world import BUILTIN_WORLDS, load_world

    cfg = cfg or ExperimentConfig()
    out = Path(out)
    sim = cfg.sim_config()
    w = load_world(world, robot_radius=sim.robot_radius)
    learned = None
    shield = None
    if method == "hybrid":
        # (shield_domain is checked in ExperimentConfig: one of DOMAINS)
        shield = Shield.from_source(cfg.rules, cfg.shield_domain)  # type: ignore[arg-type]
    elif method == "hybrid-learned":  # learned here, from the configuration's seed
        from roughnav.agents.rule_learning import learn_rules

        learned = learn_rules(cfg.learned_rules, cfg.learner, sim)
        shield = learned.shield()
    q0 = load_q_file(q_init) if q_init is not None else None
    key = world if world in BUILTIN_WORLDS and not Path(world).exists() else w.name
    spec = RunSpec(key, "scratch" if q0 is None else "transfer", method, seed, cycles)
    record = {
        "world": w.to_dict(), "method": method, "cycles": cycles, "seed": seed,
        "rules": cfg.rules if method == "hybrid" else None,
        "shield_domain": cfg.shield_domain if method == "hybrid" else None,
        "learned_rules": cfg.learned_rules.to_dict() if learned is not None else None,
        "shield": shield_info(shield), "learner": cfg.learner.to_dict(), "sim": sim.to_dict(),
        "q_init_sha256": None if q0 is None else hashlib.sha256(q0.tobytes()).hexdigest(),
        "run": spec.key,
    }
    check_folder(out, "train", record)  # refuse another configuration before writing anything
    with folder_lock(out):
        resumed = prepare_folder(out, "train", record, [seed])
        if resumed and (out / "metrics.csv").is_file() and (out / "q_table.npz").is_file():
            return TrainOutcome(out, _read_metrics(out / "metrics.csv"), True)
        # not finished (new, or killed before q_table.npz was written): the run starts again
        # from its first cycle; it is deterministic, so the outputs equal an uninterrupted run's
        if learned is not None:
            learned.save(make_folders(out, LEARNED_FOLDER))
        ctx = RunContext({key: w}, cfg.learner, sim, {method: shield} if shield else {},
                         RECORDED_CYCLES, engine)
        result = execute_run(spec, ctx, q0, progress)
        from roughnav.experiments.figures import trajectory_figure

        # q_table.npz last: its presence marks the run as finished
        trajectory_figure(w, result, f"{method}, {w.name}, seed {seed}: cycles "
                          + ", ".join(str(c + 1) for c in sorted(result.trajectories)),
                          sim.robot_radius, out / "trajectories.png")
        atomic_write_text(out / "metrics.csv", result.metrics.to_csv())
        with atomic_path(out / "q_table.npz") as tmp:
            np.savez_compressed(tmp, q_table=result.q_table, columns=np.array(MOVE_LABELS))
    return TrainOutcome(out, result.metrics, False)


def _read_metrics(path: Path) -> CycleMetrics:
    try:
        return CycleMetrics.from_csv(path)
    except (ValueError, IndexError, OSError) as err:
        raise InputError(f"not a metrics file of roughnav train ({err.__class__.__name__}); "
                         "delete it to run again", where=str(path)) from None
