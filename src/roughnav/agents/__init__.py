"""Learning agents: tabular Q-learning with an optional rough-set or oracle shield.

``roughnav.agents.qlearning`` (the algorithm, numba-compiled on the simulator's fast path) and
``roughnav.agents.gym_qlearning`` (the same algorithm in plain Python over the Gymnasium env, the
reference learner). The shield's table is built by ``roughnav.sim.shield``.
"""
