"""The shield's former import path: the table and its building moved to
:mod:`roughnav.sim.shield`, beside the simulator's state and controller that use it."""

from roughnav.sim.shield import (
    DOMAINS,
    Domain,
    Shield,
    domain_mask,
    forbidden_table,
    load_rules,
    state_codes,
)

__all__ = ["DOMAINS", "Domain", "Shield", "domain_mask", "forbidden_table", "load_rules",
           "state_codes"]
