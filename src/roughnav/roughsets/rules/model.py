"""Value reduction into minimal decision rules, and the :class:`RuleSet` a controller uses.

Three kinds of rule, each ``if φ then ...`` with φ a conjunction of attribute = value:

``certain``
    ``φ ⇒ d = v`` for objects in POS_C(D) (Pawlak's value reducts): every object matching φ has
    decision v.
``generalized``
    ``φ ⇒ d ∈ ∂_C(x)``: φ is a minimal part of x's description that keeps its generalized decision
    (every object matching φ has the same ∂_C as x).
``possible`` (the set-valued reading this method needs)
    ``φ ⇒ a ∈ ∂`` for every state matching φ. With the paper's table, whose decision is a
    *forbidden action*, it reads "in every state matching φ, action a is forbidden". Valid iff
    a ∈ ∂_C(y) for every object y matching φ, so a rule never asserts what the table contradicts.

Each rule's φ is a local reduct: a minimal hitting set of the attributes that discern the object
from the objects that would violate the rule, found with the same exact machinery as the
reducts. Rules are searched on the attributes of a reduct first (the paper's Table 2), falling
back to all condition attributes for an object the reduct cannot separate. A greedy set cover
then keeps a small subset that still covers every fact of the table (``cover="all"`` keeps every
minimal rule). ``possible`` rules with the same φ are merged into one rule with a set of decisions.

Where rules apply. The paper consults the table only "if the current state belongs to the
condition attributes of the decision table". A RuleSet therefore carries a *domain*: the value
combinations, on its attributes, that the table actually describes. Outside it no rule fires,
even one with omitted attributes whose remaining conditions match; ``domain=None`` (open world)
lets rules fire wherever their conditions match.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

# the modules themselves, not the package (whose __init__ imports this one)
import roughnav.roughsets.rules.rulefile as rulefile
import roughnav.roughsets.rules.voting as voting
from roughnav.errors import ConfigError, InputError
from roughnav.fileio import atomic_open
from roughnav.roughsets.labels import Label, label_key
from roughnav.roughsets.rules.rule import KINDS, Rule


@dataclass
class RuleSet:
    """Rules with their domain of applicability; what a controller (the shield) consults.

    ``decisions(state)`` (alias ``forbidden``) is the union of the decisions of the rules that
    match ``state`` — with the paper's table, the forbidden actions — and is empty outside the
    domain.

    As a classifier (:meth:`predict`, :meth:`predict_proba`, see
    :mod:`roughnav.roughsets.predict`) the rules vote and the domain is ignored unless asked for.
    ``classes`` (the training decision labels with their object counts, in label order) and
    ``default`` (the class predicted where no rule fires) are set when the rules are measured on
    their training table (:func:`roughnav.roughsets.quality.measure_rules`).

    ``ordered``: the rules are a decision list (CN2's, :mod:`roughnav.roughsets.cn2`): only the
    first rule matching a state applies, and a rule's counts are those of the training objects
    it decides (matching it and no earlier rule).
    """

    rules: list[Rule]
    attributes: tuple[str, ...]
    decision: str = "D"
    kind: str = "possible"
    domain: frozenset[tuple[Label, ...]] | None = None
    domain_attributes: tuple[str, ...] = field(default=())
    classes: tuple[tuple[Label, int], ...] | None = None
    default: Label | None = None
    ordered: bool = False

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f"unknown rule kind {self.kind!r} (choose from: {', '.join(KINDS)})")
        if self.domain is not None and not self.domain_attributes:
            self.domain_attributes = self.attributes

    def __len__(self) -> int:
        return len(self.rules)

    def __iter__(self) -> Iterator[Rule]:
        return iter(self.rules)

    def _check_state(self, state: Mapping[str, Any]) -> None:
        needed = set(self.domain_attributes if self.domain is not None else ()) | {
            a for r in self.rules for a, _ in r.conditions
        }
        missing = sorted(a for a in needed if a not in state)
        if missing:
            raise InputError(f"state lacks attribute {missing[0]!r} needed by the rules")

    def applies(self, state: Mapping[str, Any]) -> bool:
        """Is the state inside the domain the table describes (always True for domain=None)?"""
        self._check_state(state)
        if self.domain is None:
            return True
        return tuple(state[a] for a in self.domain_attributes) in self.domain

    def matching(self, state: Mapping[str, Any]) -> list[Rule]:
        if not self.applies(state):
            return []
        if self.ordered:
            return next(([r] for r in self.rules if r.matches(state)), [])
        return [r for r in self.rules if r.matches(state)]

    def decisions(self, state: Mapping[str, Any]) -> frozenset[Label]:
        out: set[Label] = set()
        for r in self.matching(state):
            out |= r.decisions
        return frozenset(out)

    forbidden = decisions

    # ------------------------------------------------------------------ prediction
    @property
    def class_labels(self) -> tuple[Label, ...]:
        """The classes a prediction can give, in label order: the training classes when known,
        else the decisions the rules name (and the default)."""
        if self.classes is not None:
            return tuple(v for v, _ in self.classes)
        found = {v for r in self.rules for v in r.decisions}
        if self.default is not None:
            found.add(self.default)
        return tuple(sorted(found, key=label_key))

    @property
    def measured(self) -> bool:
        """Do the rules carry their quality measures (counts and the training class sizes)?"""
        return self.classes is not None and all(r.counts is not None for r in self.rules)

    def predict(self, rows: Any, **options: Any) -> np.ndarray:
        """The class of each row by rule voting; see :func:`roughnav.roughsets.predict.predict`
        (``voting``, ``default``, ``within_domain``, ``columns``)."""
        return voting.predict(self, rows, **options)

    def predict_proba(self, rows: Any, **options: Any) -> np.ndarray:
        """(n, len(class_labels)) class probabilities from the votes; see
        :func:`roughnav.roughsets.predict.predict_proba`."""
        return voting.predict_proba(self, rows, **options)

    # ------------------------------------------------------------------ files (rulefile.py)
    def rule_dicts(self) -> Iterable[dict[str, Any]]:
        """The rules as the JSON file lists them, one at a time."""
        return rulefile.rule_dicts(self)

    def to_dict(self) -> dict[str, Any]:
        return rulefile.to_dict(self)

    def write_json(self, fh: Any) -> None:
        """Write the rule file to an open text file piece by piece (a large rule set is never
        held as one string)."""
        rulefile.write_json(self, fh)

    def to_json(self, path: str | os.PathLike[str]) -> None:
        with atomic_open(path, "w", encoding="utf-8") as fh:
            self.write_json(fh)

    @classmethod
    def from_dict(cls, data: Any, *, source: str = "rules") -> RuleSet:
        return cls(**rulefile.parse_ruleset(data, source))

    @classmethod
    def from_json(cls, path: str | os.PathLike[str]) -> RuleSet:
        return cls(**rulefile.read_json(path))
