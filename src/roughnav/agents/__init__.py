"""Learning agents: tabular Q-learning with an optional rough-set or oracle shield.

``roughnav.agents.qlearning`` (the algorithm, numba-compiled on the simulator's fast path) and
``roughnav.agents.shield`` (the (256, 5) forbidden-action table built from a RuleSet).
"""
