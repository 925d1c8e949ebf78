"""A decision rule: ``if conditions then decisions`` with its support and per-decision counts."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from roughnav.roughsets.labels import Label, label_key

KINDS = ("possible", "certain", "generalized")


@dataclass(frozen=True)
class Rule:
    """``if conditions then decisions``; ``decisions`` is a set (one value for certain rules).

    ``support``: the training objects matching the conditions. ``counts`` (None until measured,
    see :mod:`roughnav.roughsets.quality`): per decision, in label order, those of them with that
    decision.
    """

    conditions: tuple[tuple[str, Label], ...]
    decisions: frozenset[Label]
    support: int = 0
    counts: tuple[int, ...] | None = None

    def matches(self, state: Mapping[str, Any]) -> bool:
        return all(state[a] == v for a, v in self.conditions)

    @property
    def sorted_decisions(self) -> tuple[Label, ...]:
        return tuple(sorted(self.decisions, key=label_key))

    @property
    def condition_dict(self) -> dict[str, Label]:
        return dict(self.conditions)

    def describe(self, decision: str = "D", kind: str = "certain") -> str:
        """``Disleft=1 ⇒ D=1`` (certain), ``⇒ D ∈ {…}`` (generalized), ``⇒ ∂(D) ⊇ {…}`` (possible)."""
        lhs = " ∧ ".join(f"{a}={v}" for a, v in self.conditions) or "TRUE"
        ds = ", ".join(map(str, sorted(self.decisions, key=label_key)))
        if kind == "possible":
            rhs = f"∂({decision}) ⊇ {{{ds}}}"
        elif kind == "generalized":
            rhs = f"{decision} ∈ {{{ds}}}"
        else:
            rhs = f"{decision}={ds}"
        return f"{lhs} ⇒ {rhs}"


class RuleSetFields(Protocol):
    """What the rule file, the voting and the quality measures read of a
    :class:`roughnav.roughsets.rules.RuleSet`. They name these fields rather than the class,
    because the class's module imports them (``RuleSet.predict``, ``to_json``, ...)."""

    @property
    def rules(self) -> list[Rule]: ...
    @property
    def attributes(self) -> tuple[str, ...]: ...
    @property
    def decision(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def domain(self) -> frozenset[tuple[Label, ...]] | None: ...
    @property
    def domain_attributes(self) -> tuple[str, ...]: ...
    @property
    def classes(self) -> tuple[tuple[Label, int], ...] | None: ...
    @property
    def default(self) -> Label | None: ...
    @property
    def ordered(self) -> bool: ...
    @property
    def class_labels(self) -> tuple[Label, ...]: ...
    @property
    def measured(self) -> bool: ...
