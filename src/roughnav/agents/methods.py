"""The learning methods by name: what each is called, which use a table of rules, which run by
default. A light module (no numba), so the command line can name them in ``--help``."""

from __future__ import annotations

from typing import Literal

METHODS: tuple[str, ...] = ("qlearning", "hybrid", "hybrid-learned", "oracle", "random")
Method = Literal["qlearning", "hybrid", "hybrid-learned", "oracle", "random"]
#: the methods whose shield is a table of rules (the others: none, or the oracle)
RULE_METHODS: tuple[str, ...] = ("hybrid", "hybrid-learned")
#: what ``roughnav reproduce`` runs unless told otherwise
DEFAULT_METHODS: tuple[str, ...] = ("qlearning", "hybrid", "hybrid-learned", "oracle")
#: how each method is called in tables and figures
METHOD_LABELS: dict[str, str] = {
    "qlearning": "tabular Q-learning",
    "hybrid": "hybrid (the paper's rough-set rules)",
    "hybrid-learned": "hybrid-learned (rough-set rules learned from experience)",
    "oracle": "oracle one-step shield",
    "random": "random policy",
}
#: the fallback of the method that uses learned rules when its shield names none (issue 9: one
#: retreat, then the shield yields if the robot is in an all-forbidden state again within the
#: retreat window); the learned shields name theirs (``RuleLearningConfig.fallback``)
LEARNED_FALLBACK = "retreat_yield"
