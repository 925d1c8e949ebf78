"""Long runs behave (issue 12, point 7): the summary and the report before the figures, long
curves downsampled before plotting, progress while drawing, more seeds extend a finished folder,
YAML's ``1.0e6`` is a number. (``--quiet`` hiding Ray's start-up line: test_signals.py.)"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from roughnav.cli import main
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.reproduce import reproduce
from tests.resilience.test_resume import assert_same_outputs

SMALL = ExperimentConfig(seeds=2, methods=("qlearning", "oracle"), simple_cycles=4,
                         complex_cycles=4, walk_cycles=0)


def test_summary_and_report_come_before_the_figures_drawn_with_progress(
        tmp_path: Path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    import roughnav.experiments.reproduce as rep

    out = tmp_path / "o"
    seen: list[bool] = []
    real = rep.trajectory_figure

    def first_look(*args, **kwargs):  # type: ignore[no-untyped-def]
        seen.append((out / "summary.json").is_file() and (out / "report.md").is_file())
        return real(*args, **kwargs)

    monkeypatch.setattr(rep, "trajectory_figure", first_look)
    with pytest.raises(SystemExit):
        main(["reproduce", "--seeds", "1", "--methods", "qlearning", "--simple-cycles", "2",
              "--complex-cycles", "2", "--workers", "1", "--out", str(out)])
    assert seen and all(seen)
    err = capsys.readouterr().err
    assert "runs" in err and "figures" in err, err  # the progress bars' labels


def _result(seed: int, cycles: int):  # type: ignore[no-untyped-def]
    from roughnav.agents.qlearning import CycleMetrics
    from roughnav.experiments.runs import RunResult, RunSpec

    rng = np.random.default_rng(seed)
    m = CycleMetrics.zeros(cycles)
    m.steps[:] = rng.integers(40, 500, cycles)
    m.collisions[:] = rng.integers(0, 3, cycles)
    return RunResult(RunSpec("simple", "scratch", "qlearning", seed, cycles), np.zeros((256, 6)),
                     m, {}, np.zeros((256, 6), dtype=np.int64), np.zeros((256, 6), dtype=np.int64),
                     np.zeros(4, dtype=np.int64))


@pytest.mark.filterwarnings("error")  # matplotlib's "Creating legend with loc='best' can be slow"
def test_long_curves_are_downsampled_before_plotting(tmp_path: Path) -> None:
    """--simple-cycles 300000 once drew its figures for 6.5 minutes."""
    from roughnav.experiments.figures import curve_figure, downsample

    curves = np.arange(10.0)[None, :].repeat(2, axis=0)
    x, same = downsample(curves, 20)
    assert (x == np.arange(1, 11)).all() and (same == curves).all()
    x, means = downsample(curves, 4)  # groups of 2 or 3 cycles, their means
    assert len(x) == 4 and means.shape == (2, 4)
    assert np.allclose(means[0], [np.mean(g) for g in np.split(curves[0], [2, 5, 8])])
    assert np.allclose(x, [1.5, 4.0, 7.0, 9.5])  # the groups' centres, cycles from 1
    runs = {"qlearning": [_result(s, 300_000) for s in range(3)]}
    for metric in ("steps", "accumulated_collisions"):
        curve_figure(runs, metric, metric, "t", tmp_path / f"{metric}.png")
        assert (tmp_path / f"{metric}.png").stat().st_size > 0


def test_more_seeds_extend_a_finished_folder(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """--seeds 3 on a 2-seed folder runs only the third seed; the folder then equals one made
    with 3 seeds at once (provenance.json apart: it lists both sessions' seeds)."""
    two = SMALL.replace(methods=("qlearning",))
    out = tmp_path / "grown"
    reproduce(two, out, workers=1, progress=False)
    ran: list[str] = []
    reproduce(two.replace(seeds=3), out, workers=1, progress=False,
              on_run=lambda r: ran.append(r.spec.key))
    assert sorted(ran) == ["complex/scratch/qlearning/seed002",
                           "complex/transfer/qlearning/seed002",
                           "simple/scratch/qlearning/seed002"]
    reference = tmp_path / "three"
    reproduce(two.replace(seeds=3), reference, workers=1, progress=False)
    assert_same_outputs(out, reference)
    sessions = json.loads((out / "provenance.json").read_text())["sessions"]
    assert [s["seeds"] for s in sessions] == [[0, 1], [0, 1, 2]]


def test_yaml_floats_with_an_exponent_are_numbers(tmp_path: Path) -> None:
    """PyYAML's YAML 1.1 resolver reads 1.0e6 (no sign in the exponent) and 1e6 (no dot) as
    strings; YAML 1.2 and every user read them as numbers."""
    from roughnav.experiments.config import load_config_file
    from roughnav.fileio import parse_yaml
    from roughnav.sim.world import load_world

    assert parse_yaml("[1.0e6, 1e6, -2.5E-3, .5e3, 1_000, 1e, 0x10, .nan]", "x")[:7] == \
        [1e6, 1e6, -2.5e-3, 500.0, 1000, "1e", 16]
    cfg = tmp_path / "c.yaml"
    cfg.write_text("learner: {temperature: 1.0e6}\n")
    assert ExperimentConfig.from_dict(load_config_file(cfg)).learner.temperature == 1e6
    cfg.write_text("simple_cycles: 1.0e6\n")  # a whole number, written as a float
    assert ExperimentConfig.from_dict(load_config_file(cfg)).simple_cycles == 1_000_000
    assert type(ExperimentConfig.from_dict(load_config_file(cfg)).simple_cycles) is int
    cfg.write_text("simple_cycles: 2.5e0\n")  # a number, but not an integer
    with pytest.raises(Exception, match=r"simple_cycles: must be an integer .*\(got 2\.5\)"):
        ExperimentConfig.from_dict(load_config_file(cfg))
    world = tmp_path / "w.yaml"
    world.write_text("arena: {width: 1.0e1, height: 1e1}\nstart: {x: 1, y: 1, heading: 0}\n"
                     "goal: {x: 9, y: 9, half_size: 3e-1}\n")
    w = load_world(world)
    assert (w.width, w.height, w.goal[2]) == (10.0, 10.0, 0.3)
