"""Rule induction (R's RI.*): the rule model (:mod:`.rule`, :mod:`.model`), its JSON file
(:mod:`.rulefile`), minimal rules (:mod:`.minimal`), LEM2 (:mod:`.lem2`), CN2 (:mod:`.cn2`),
checks (:mod:`.check`), quality measures (:mod:`.measures`, :mod:`.quality`) and prediction by
voting (:mod:`.voting`)."""

from roughnav.roughsets.rules.check import (
    RuleCheck,
    check_rules,
    rules_from_rows,
    subsumes,
)
from roughnav.roughsets.rules.minimal import (
    ESTIMATE_MIN_FACTS,
    ESTIMATE_SAMPLE,
    MAX_CANDIDATES,
    MAX_PATTERNS,
    induce_rules,
    sort_rules,
    table_domain,
)
from roughnav.roughsets.rules.model import (
    RuleSet,
)
from roughnav.roughsets.rules.rule import (
    KINDS,
    Rule,
)
from roughnav.roughsets.rules.rulefile import (
    FORMAT,
    MAX_RULE_FILE_BYTES,
    write_json_list,
)

__all__ = [
    "ESTIMATE_MIN_FACTS",
    "ESTIMATE_SAMPLE",
    "FORMAT",
    "KINDS",
    "MAX_CANDIDATES",
    "MAX_PATTERNS",
    "MAX_RULE_FILE_BYTES",
    "Rule",
    "RuleCheck",
    "RuleSet",
    "check_rules",
    "induce_rules",
    "rules_from_rows",
    "sort_rules",
    "subsumes",
    "table_domain",
    "write_json_list",
]
