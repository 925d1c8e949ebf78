"""The experiment's configuration: everything a run's numbers depend on, in one dataclass.

The defaults are the paper's protocol (section 5) plus the choices documented in
docs/experiments.md. ``ExperimentConfig.to_dict()`` is what an output folder's ``config.json``
records and compares, so two folders with equal configs hold comparable numbers.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import yaml

from roughnav.agents.qlearning import METHODS, QLearningConfig
from roughnav.agents.shield import DOMAINS
from roughnav.errors import ConfigError, InputError

STARTS: tuple[str, ...] = ("scratch", "transfer")

def default_sim() -> dict[str, Any]:
    from roughnav.sim.config import SimConfig

    return SimConfig().to_dict()


@dataclass(frozen=True)
class ExperimentConfig:
    """The paper's protocol as parameters.

    Attributes:
        seeds: number of seeds; runs use seeds 0 .. seeds-1.
        simple_world, complex_world: built-in world names or YAML world files.
        simple_cycles, complex_cycles: learning cycles per run (paper: 150 and 300).
        methods: which of ``qlearning``, ``hybrid``, ``oracle``, ``random`` to run.
        rules: the hybrid's rule source: ``paper``, ``table3``, a rule JSON or a table CSV.
        shield_domain: where the rules apply: ``rules``, ``values`` or ``rows``
            (:mod:`roughnav.agents.shield`).
        transfer_schedule: in the complex world continued from the simple-world Q-table, the
            exploration schedule ``restart``s at cycle 0 or ``continue``s where it stopped.
        last: the final window (cycles) for "steps per cycle" and "success rate" (paper: 20).
        learner: :class:`roughnav.agents.qlearning.QLearningConfig` fields.
        sim: :class:`roughnav.sim.config.SimConfig` fields.
    """

    seeds: int = 20
    simple_world: str = "simple"
    complex_world: str = "complex"
    simple_cycles: int = 150
    complex_cycles: int = 300
    methods: tuple[str, ...] = ("qlearning", "hybrid", "oracle")
    rules: str = "paper"
    shield_domain: str = "rules"
    transfer_schedule: str = "restart"
    last: int = 20
    learner: QLearningConfig = field(default_factory=QLearningConfig)
    sim: dict[str, Any] = field(default_factory=default_sim)

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> ConfigError:
            return ConfigError(f"{why} (got {getattr(self, name)!r})", where=name)

        for name in ("seeds", "simple_cycles", "complex_cycles", "last"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise bad(name, "must be an integer >= 1")
        methods = tuple(self.methods)
        if not methods or any(m not in METHODS for m in methods) or len(set(methods)) != len(methods):
            raise bad("methods", f"must be distinct names from {', '.join(METHODS)}")
        object.__setattr__(self, "methods", methods)
        if self.shield_domain not in DOMAINS:
            raise bad("shield_domain", f"must be one of {', '.join(DOMAINS)}")
        if self.transfer_schedule not in ("restart", "continue"):
            raise bad("transfer_schedule", "must be 'restart' or 'continue'")
        for name in ("rules", "simple_world", "complex_world"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name):
                raise bad(name, "must be a non-empty string")
        if not isinstance(self.learner, QLearningConfig):
            raise bad("learner", "must be a QLearningConfig")
        self.sim_config()  # validates

    def sim_config(self) -> Any:
        from roughnav.sim.config import SimConfig

        if not isinstance(self.sim, dict):
            raise ConfigError(f"must be a mapping (got {self.sim!r})", where="sim")
        return SimConfig.from_dict(self.sim, where="sim")

    def replace(self, **changes: Any) -> ExperimentConfig:
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "learner":
                v = v.to_dict()
            elif f.name == "sim":
                v = self.sim_config().to_dict()
            elif f.name == "methods":
                v = list(v)
            d[f.name] = v
        return d

    @classmethod
    def from_dict(cls, data: Any, *, where: str = "config") -> ExperimentConfig:
        if not isinstance(data, dict):
            raise ConfigError("must be a mapping of configuration keys", where=where)
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise ConfigError(f"unknown key {key!r} (known: {', '.join(sorted(known))})",
                                  where=where)
        d = dict(data)
        if "learner" in d:
            if not isinstance(d["learner"], dict):
                raise ConfigError("learner: must be a mapping", where=where)
            d["learner"] = QLearningConfig.from_dict(d["learner"], where=f"{where}: learner")
        if "sim" in d:
            if not isinstance(d["sim"], dict):
                raise ConfigError("sim: must be a mapping", where=where)
            d["sim"] = {**default_sim(), **d["sim"]}
        if "methods" in d:
            if not isinstance(d["methods"], list | tuple):
                raise ConfigError("methods: must be a list", where=where)
            d["methods"] = tuple(d["methods"])
        try:
            return cls(**d)
        except TypeError as err:  # a wrongly typed value deep inside a dataclass
            raise ConfigError(f"bad value ({err})", where=where) from None


def load_config_file(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A YAML (or JSON) mapping of configuration overrides, read with the safe loader."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", where=str(path)) from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"cannot read as UTF-8 text ({err.__class__.__name__})",
                         where=str(path)) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"not valid YAML{at}", where=str(path)) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise InputError("must be a mapping of configuration keys", where=str(path))
    _reject_nonfinite(data, str(path))
    return data


def _reject_nonfinite(obj: Any, where: str) -> None:
    if isinstance(obj, float) and not math.isfinite(obj):
        raise InputError(f"non-finite number {obj!r}", where=where)
    if isinstance(obj, dict):
        for v in obj.values():
            _reject_nonfinite(v, where)
    elif isinstance(obj, list):
        for v in obj:
            _reject_nonfinite(v, where)
