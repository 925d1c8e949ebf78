"""The plain-Python reference learner over gym.make gives the compiled learner's numbers to the
last bit; the compiled loop gives the same numbers however it is cut into chunks."""

from __future__ import annotations

import numpy as np
import pytest

from roughnav.agents.qlearning import QLearner, QLearningConfig
from roughnav.sim.config import SimConfig
from roughnav.sim.shield import Shield
from roughnav.sim.world import load_world

NOISY = {"noise_std": 0.05, "dropout": 0.05}
PAPER = Shield.from_source("paper")


def _same(a: QLearner, b: QLearner) -> None:
    assert a.metrics_.to_csv() == b.metrics_.to_csv()
    assert a.q_table_.tobytes() == b.q_table_.tobytes()
    assert a.collision_table_.tobytes() == b.collision_table_.tobytes()
    assert a.visit_table_.tobytes() == b.visit_table_.tobytes()
    assert a.audit_.tobytes() == b.audit_.tobytes()
    assert sorted(a.trajectories_) == sorted(b.trajectories_)
    for c in a.trajectories_:
        assert a.trajectories_[c].tobytes() == b.trajectories_[c].tobytes()


@pytest.mark.parametrize("method", ["qlearning", "hybrid", "oracle"])
@pytest.mark.parametrize("sim", [{}, NOISY], ids=["noise-off", "noise-on"])
def test_python_engine_equals_compiled(method, sim):
    world = load_world("complex")
    cfg = SimConfig(max_steps=150, **sim)
    runs = [QLearner(QLearningConfig(), method, PAPER, cfg, engine).fit(
        world, 4, np.random.default_rng(11), record=(0, 3)) for engine in ("compiled", "python")]
    _same(*runs)
    m = runs[0].metrics_
    assert m.steps.sum() > 300  # the cycles did something
    if method != "qlearning":
        assert m.interventions.sum() > 0
    if method == "hybrid":  # the audit counts the table's verdicts against the geometry
        assert 0 < runs[0].audit_[3] <= runs[0].audit_[2]
    assert runs[0].visit_table_.sum() == m.steps.sum()


@pytest.mark.parametrize(("method", "learner"), [
    ("hybrid", {"back_move": "choice", "on_collision": "continue", "bootstrap": "all"}),
    ("hybrid", {"on_all_forbidden": "retreat_yield", "exploration": "epsilon"}),
    ("hybrid", {"on_all_forbidden": "yield"}),
    ("hybrid-learned", {}),  # the paper's table here, with the method's retreat_yield
    ("oracle", {"back_move": "choice"}),
    ("random", {}),
])
def test_python_engine_equals_compiled_in_every_controller_mode(method, learner):
    world = load_world("complex")
    cfg = SimConfig(max_steps=120, **NOISY)
    q0 = np.random.default_rng(0).normal(size=(256, 6))  # from a learned-looking table
    runs = [QLearner(QLearningConfig(**learner), method, PAPER, cfg, engine).fit(
        world, 3, np.random.default_rng(5), q_init=q0, record=(1,), schedule_offset=4)
        for engine in ("compiled", "python")]
    _same(*runs)


@pytest.mark.parametrize("chunk", [1, 2, 5])
def test_chunks_of_cycles_change_nothing(chunk):
    world = load_world("simple")
    cfg = SimConfig(**NOISY)
    whole = QLearner(QLearningConfig(), "hybrid", PAPER, cfg).fit(
        world, 7, np.random.default_rng(3), record=(0, 4, 6))
    seen = []
    cut = QLearner(QLearningConfig(), "hybrid", PAPER, cfg).fit(
        world, 7, np.random.default_rng(3), record=(0, 4, 6), chunk_cycles=chunk,
        progress=seen.append)
    _same(whole, cut)
    assert seen == [min(7, c) for c in range(chunk, 7 + chunk, chunk)]
