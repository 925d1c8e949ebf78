"""The experiment's configuration: everything a run's numbers depend on, in one dataclass.

The defaults are the paper's protocol (section 5) plus the choices documented in
docs/experiments.md. ``ExperimentConfig.to_dict()`` is what an output folder's ``config.json``
records and compares, so two folders with equal configs hold comparable numbers.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields, replace
from typing import Any

from roughnav.agents.methods import DEFAULT_METHODS, METHODS
from roughnav.agents.qlearning import QLearningConfig
from roughnav.agents.rule_learning import RuleLearningConfig
from roughnav.errors import ConfigError, InputError, check_keys
from roughnav.fileio import parse_yaml, read_text
from roughnav.sim.shield import DOMAINS

STARTS: tuple[str, ...] = ("scratch", "transfer")

#: Upper bounds (the command line's): a configuration beyond them is a typo, and would only fail
#: later, out of memory. Each recorded cycle keeps max_steps + 1 positions.
MAX_SEEDS = 10_000
MAX_CYCLES = 1_000_000
MAX_STEPS = 1_000_000
#: a configuration file is a few lines; anything much larger is not one
MAX_CONFIG_BYTES = 1 << 20
#: YAML values (anchors and aliases expanded) a configuration file may hold
MAX_CONFIG_NODES = 100_000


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
        methods: which of ``qlearning``, ``hybrid``, ``hybrid-learned``, ``oracle``, ``random``
            to run.
        rules: the hybrid's rule source: ``paper``, ``table3``, a rule JSON or a table CSV.
        learned_rules: how ``hybrid-learned`` learns its rules from experience
            (:class:`roughnav.agents.rule_learning.RuleLearningConfig`), once per experiment,
            before the runs.
        shield_domain: where the rules apply: ``rules``, ``values`` or ``rows``
            (:mod:`roughnav.sim.shield`).
        transfer_schedule: in the complex world continued from the simple-world Q-table, the
            exploration schedule ``restart``s at cycle 0 or ``continue``s where it stopped.
        last: the final window (cycles) for "steps per cycle" and "success rate" (paper: 20).
        walk_cycles: cycles of the random-walk baseline of each method's shield (uniform actions
            among the allowed ones, no learning) in the complex world; 0: none.
        learner: :class:`roughnav.agents.qlearning.QLearningConfig` fields.
        sim: :class:`roughnav.sim.config.SimConfig` fields.
    """

    seeds: int = 20
    simple_world: str = "simple"
    complex_world: str = "complex"
    simple_cycles: int = 150
    complex_cycles: int = 300
    methods: tuple[str, ...] = DEFAULT_METHODS
    rules: str = "paper"
    learned_rules: RuleLearningConfig = field(default_factory=RuleLearningConfig)
    shield_domain: str = "rules"
    transfer_schedule: str = "restart"
    last: int = 20
    walk_cycles: int = 20
    learner: QLearningConfig = field(default_factory=QLearningConfig)
    sim: dict[str, Any] = field(default_factory=default_sim)

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> ConfigError:
            return ConfigError(f"{why} (got {getattr(self, name)!r})", where=name)

        limits = {"seeds": MAX_SEEDS, "simple_cycles": MAX_CYCLES, "complex_cycles": MAX_CYCLES,
                  "last": MAX_CYCLES}
        for name in (*limits, "walk_cycles"):  # YAML's 1.0e6 is a float: a whole one counts
            v = getattr(self, name)
            if isinstance(v, float) and v.is_integer():
                object.__setattr__(self, name, int(v))
        for name, limit in limits.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= limit:
                raise bad(name, f"must be an integer from 1 to {limit:_}")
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
        w = self.walk_cycles
        if isinstance(w, bool) or not isinstance(w, int) or not 0 <= w <= MAX_CYCLES:
            raise bad("walk_cycles", f"must be an integer from 0 to {MAX_CYCLES:_}")
        if not isinstance(self.learner, QLearningConfig):
            raise bad("learner", "must be a QLearningConfig")
        if not isinstance(self.learned_rules, RuleLearningConfig):
            raise bad("learned_rules", "must be a RuleLearningConfig")
        if self.sim_config().max_steps > MAX_STEPS:  # validates
            raise ConfigError(f"must be at most {MAX_STEPS:_} (got {self.sim['max_steps']!r})",
                              where="sim.max_steps")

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
            if f.name in ("learner", "learned_rules"):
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
        check_keys(cls, data, where)
        try:
            d = dict(data)
            if "learner" in d:
                if not isinstance(d["learner"], dict):
                    raise ConfigError("learner: must be a mapping")
                d["learner"] = QLearningConfig.from_dict(d["learner"], where="learner")
            if "learned_rules" in d:
                d["learned_rules"] = RuleLearningConfig.from_dict(d["learned_rules"])
            if "sim" in d:
                if not isinstance(d["sim"], dict):
                    raise ConfigError("sim: must be a mapping")
                d["sim"] = {**default_sim(), **d["sim"]}
            if "methods" in d:
                if not isinstance(d["methods"], list | tuple):
                    raise ConfigError("methods: must be a list")
                d["methods"] = tuple(d["methods"])
            return cls(**d)
        except ConfigError as err:  # the field's own message, prefixed with where it came from
            raise ConfigError(str(err), where=where) from None
        except (TypeError, ValueError, ArithmeticError) as err:
            # a wrongly typed value deep inside a dataclass; a number too large for a float
            raise ConfigError(f"bad value ({_short(err)})", where=where) from None


def _short(err: BaseException, limit: int = 120) -> str:
    text = " ".join(f"{err.__class__.__name__}: {err}".split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def load_config_file(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A YAML (or JSON) mapping of configuration overrides, read with the safe loader.
    InputError naming the file for anything that is not one: unreadable, not UTF-8, not YAML,
    not a mapping, NaN or infinite numbers, too large, too deeply nested or aliased."""
    where = str(path)
    text = read_text(path, MAX_CONFIG_BYTES, "configuration file")
    data = parse_yaml(text, where)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise InputError("must be a mapping of configuration keys", where=where)
    _check_values(data, where)
    return data


def _check_values(data: Any, where: str) -> None:
    """No NaN or infinity anywhere, and a bounded number of values with aliases expanded (YAML
    aliases can make a few lines stand for billions of values, or for a value that contains
    itself). Iterative: no recursion limit to hit."""
    stack = [(data, 0)]
    seen = 0
    while stack:
        obj, depth = stack.pop()
        seen += 1
        if seen > MAX_CONFIG_NODES or depth > 100:
            raise InputError("too large or too deeply nested for a configuration (are YAML "
                             "aliases expanding?)", where=where)
        if isinstance(obj, float) and not math.isfinite(obj):
            raise InputError(f"non-finite number {obj!r}", where=where)
        if isinstance(obj, int) and abs(obj) > 2**63:
            text = str(obj) if len(str(obj)) < 24 else f"{str(obj)[:12]}... ({len(str(obj))} digits)"
            raise InputError(f"integer too large: {text}", where=where)
        if isinstance(obj, dict):
            stack.extend((v, depth + 1) for v in obj.values())
            stack.extend((k, depth + 1) for k in obj)
        elif isinstance(obj, list | tuple | set):
            stack.extend((v, depth + 1) for v in obj)
