"""``reproduce`` in a small configuration: artefacts, summary schema, resume, refusal,
and identical numbers across backends."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from roughnav.agents.rule_learning import RuleLearningConfig
from roughnav.errors import ConfigError, InputError
from roughnav.experiments.config import ExperimentConfig, load_config_file
from roughnav.experiments.reproduce import LEARNED_FOLDER, plan, reproduce

# every default method (the rules of hybrid-learned learned from a small practice), and the
# random walks under each shield
SMALL = ExperimentConfig(seeds=2, simple_cycles=6, complex_cycles=8, walk_cycles=2,
                         learned_rules=RuleLearningConfig(worlds=3, cycles=10))


@pytest.fixture(scope="module")
def small_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("repro") / "out"
    reproduce(SMALL, out, workers=1, progress=False)
    return out


def _npz_arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def test_writes_every_artefact(small_run: Path) -> None:
    for name in ("summary.json", "report.md", "config.json", "provenance.json"):
        assert (small_run / name).is_file(), name
    runs = sorted(small_run.glob("runs/*/*/*/*.npz"))
    methods = len(SMALL.methods)
    assert len(runs) == len(plan(SMALL)) == 2 * methods * 3 + 2 * methods  # + the walks
    # the default learned shield is over the sonars: one table per action
    for name in ("table_0.csv", "table_4.csv", "rules.json", "experience.npz", "learned.json"):
        assert (small_run / LEARNED_FOLDER / name).is_file(), name
    figs = {p.name for p in (small_run / "figures").iterdir()}
    for ws in ("simple_scratch", "complex_scratch", "complex_transfer"):
        assert f"learning_{ws}.png" in figs and f"collisions_{ws}.png" in figs
        for m in SMALL.methods:
            assert f"trajectories_{ws}_{m}.png" in figs
    report = (small_run / "report.md").read_text(encoding="utf-8")
    for text in ("| world / start / method |", "hybrid (a) learns faster", "## Goals: hybrid\n",
                 "## Goals: hybrid-learned", "## False alarms", "## The random walk",
                 "price of a collision", "## Stalled runs"):
        assert text in report, text
    prov = json.loads((small_run / "provenance.json").read_text())["sessions"][0]
    for key in ("roughnav", "git_revision", "numpy", "numba", "gymnasium", "seeds"):
        assert key in prov
    assert not list(small_run.rglob("*.tmp"))  # atomic writes leave no temporaries


def test_summary_schema(small_run: Path) -> None:
    s = json.loads((small_run / "summary.json").read_text(encoding="utf-8"))
    assert s["seeds"] == 2
    expected = {f"{w}/{st}/{m}" for w, st in (("simple", "scratch"), ("complex", "scratch"),
                                              ("complex", "transfer")) for m in SMALL.methods}
    assert set(s["conditions"]) == expected  # the walks are not learning conditions
    assert set(s["random_walk"]) == set(SMALL.methods)
    for c in s["conditions"].values():
        for key in ("collisions_total_mean", "steps_last20_mean", "success_rate",
                    "interventions_mean"):
            assert isinstance(c[key], float) and math.isfinite(c[key])
        lo, hi = c["collisions_total_ci"]
        assert lo <= c["collisions_total_mean"] <= hi
        assert 0.0 <= c["success_rate"] <= 1.0
    assert s["conditions"]["simple/scratch/qlearning"]["interventions_mean"] == 0.0
    assert s["conditions"]["complex/scratch/oracle"]["collisions_total_mean"] == 0.0
    assert set(s["claims"]) == set(s["goals"]) == {"hybrid", "hybrid-learned"}
    for claims in s["claims"].values():
        assert set(claims) == {"simple_faster", "complex_faster", "fewer_collisions"}
        for c in claims.values():
            assert isinstance(c["holds"], bool)
            assert 0.0 <= c["p_value"] <= 1.0
            assert -1.0 <= c["effect"] <= 1.0
    assert set(s["goals"]["hybrid-learned"]) == {
        f"complex/{st}/{g}" for st in ("scratch", "transfer")
        for g in ("collisions", "steps_all", "steps_last")} | {"success"}
    for by in s["false_alarms"].values():
        for a in by.values():
            assert 0 <= a["all_forbidden_decisions"] <= a["decisions"]
            for share in ("all_forbidden_with_free_share", "forbidden_free_share"):
                assert a[share] is None or 0.0 <= a[share] <= 1.0
    for by in s["collision_price"].values():
        for per in by.values():
            assert [float(k) for k in per] == [0, 2, 5, 10]


def test_resume_finishes_only_what_is_missing(small_run: Path, tmp_path: Path) -> None:
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(small_run, copy)
    summary = (copy / "summary.json").read_bytes()
    victim = copy / "runs/complex/transfer/hybrid/seed001.npz"
    victim.unlink()
    (copy / "summary.json").unlink()
    seen: list[str] = []
    reproduce(SMALL, copy, workers=1, progress=False, on_run=lambda r: seen.append(r.spec.key))
    assert seen == ["complex/transfer/hybrid/seed001"]
    assert (copy / "summary.json").read_bytes() == summary
    a = _npz_arrays(victim)
    b = _npz_arrays(small_run / "runs/complex/transfer/hybrid/seed001.npz")
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert len(json.loads((copy / "provenance.json").read_text())["sessions"]) == 2


def test_refuses_a_folder_of_another_configuration(small_run: Path, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="different configuration"):
        reproduce(SMALL.replace(complex_cycles=9), small_run, workers=1, progress=False)
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match="not a roughnav output folder"):
        reproduce(SMALL, foreign, workers=1, progress=False)


def test_corrupt_run_file_is_reported(small_run: Path, tmp_path: Path) -> None:
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(small_run, copy)
    (copy / "runs/simple/scratch/oracle/seed000.npz").write_bytes(b"garbage")
    with pytest.raises(InputError, match=r"seed000\.npz"):
        reproduce(SMALL, copy, workers=1, progress=False)


def test_identical_numbers_serial_processes_and_ray(small_run: Path, tmp_path: Path) -> None:
    """Same seeds, same numbers: serial (the fixture), 2 local processes, and a local Ray."""
    ray = pytest.importorskip("ray")
    reproduce(SMALL, tmp_path / "procs", workers=2, progress=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        reproduce(SMALL, tmp_path / "ray", backend="ray", progress=False)
    finally:
        ray.shutdown()
    ref = (small_run / "summary.json").read_bytes()
    for other in ("procs", "ray"):
        assert (tmp_path / other / "summary.json").read_bytes() == ref
        for run in small_run.glob("runs/*/*/*/*.npz"):
            a = _npz_arrays(run)
            b = _npz_arrays(tmp_path / other / run.relative_to(small_run))
            for k in a:
                np.testing.assert_array_equal(a[k], b[k])


def test_config_file_overrides(tmp_path: Path) -> None:
    p = tmp_path / "c.yaml"
    p.write_text("seeds: 3\nlearner: {temperature: 2.0}\nsim: {d_s: 0.3}\n", encoding="utf-8")
    cfg = ExperimentConfig.from_dict(load_config_file(p))
    assert cfg.seeds == 3 and cfg.learner.temperature == 2.0 and cfg.sim_config().d_s == 0.3
    for text in ("seeds: [1", "- 1\n- 2\n", "learner: {alpha: .nan}\n", "bogus: 1\n",
                 "learner: 5\n", "methods: [sarsa]\n", "sim: {d_s: -1}\n", "seeds: yes\n"):
        p.write_text(text, encoding="utf-8")
        with pytest.raises((InputError, ConfigError)):
            ExperimentConfig.from_dict(load_config_file(p), where=str(p))


@pytest.mark.parametrize("own_cluster, cancelled", [(True, []), (False, ["a", "b"])])
def test_ray_cancels_tasks_only_on_a_cluster_it_did_not_start(own_cluster: bool,
                                                              cancelled: list[str]) -> None:
    """A Ray started here is shut down with its workers, so its tasks are not force-cancelled
    one by one: that raced inside Ray (a RAY_CHECK crash of the driver, seen once in CI)."""
    from roughnav.experiments.backends import RayBackend

    class FakeRay:
        def __init__(self) -> None:
            self.cancelled: list[str] = []

        def cancel(self, handle: str, force: bool) -> None:
            assert force
            self.cancelled.append(handle)

    backend = RayBackend.__new__(RayBackend)  # no Ray started: only cancel() is under test
    backend.ray, backend._own_cluster = FakeRay(), own_cluster
    backend.cancel(["a", "b"])
    assert backend.ray.cancelled == cancelled
