"""The run context of a configuration and its record: the worlds and shields every run of
``roughnav reproduce`` shares (the learned rules learned here), what the folder records of
them, its fingerprint, and how a path inside the folder is opened -- what reproduce writes and a
replay reads back."""

from __future__ import annotations

import hashlib
import json
import os
import stat
import sys
from pathlib import Path
from typing import Any

from roughnav.errors import InputError
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.runs import RunContext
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


def context_record(cfg: ExperimentConfig, ctx: RunContext) -> dict[str, Any]:
    """The complete configuration record of a folder (config.json's ``config``)."""
    record = cfg.to_dict()
    del record["seeds"]
    record["worlds"] = {k: w.to_dict() for k, w in ctx.worlds.items()}
    record["shields"] = {m: shield_info(sh) for m, sh in ctx.shields.items()}
    return record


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


def _learn_rules(cfg: ExperimentConfig, sim: Any, progress: bool) -> Any:
    from roughnav.agents.rule_learning import learn_rules, practice_runs

    bar = ProgressBar(practice_runs(cfg.learned_rules), 0, progress, "learning rules")
    try:
        return learn_rules(cfg.learned_rules, cfg.learner, sim, progress=bar.update)
    finally:
        bar.close()


class ProgressBar:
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
