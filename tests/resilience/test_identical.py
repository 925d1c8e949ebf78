"""Same seeds, same numbers, whatever runs them (issue 5, "Identical results").

tests/experiments/test_reproduce.py compares serial, 2 local processes and a local Ray. Here:
more workers than cores (3 on a 2-core machine, so runs finish in a different order), and a
folder started serially, interrupted, and finished by 3 workers: every output equals the serial
run's (summary.json and report.md byte for byte, run files array by array, figures by pixels).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.reproduce import plan, reproduce
from tests.resilience.test_resume import assert_same_outputs

SMALL = ExperimentConfig(seeds=3, simple_cycles=8, complex_cycles=10)


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial") / "out"
    reproduce(SMALL, out, workers=1, progress=False)
    return out


def test_three_workers_give_the_serial_numbers(serial: Path, tmp_path: Path) -> None:
    reproduce(SMALL, tmp_path / "w3", workers=3, progress=False)
    assert_same_outputs(tmp_path / "w3", serial)


def test_interrupted_serial_run_finished_by_three_workers(serial: Path, tmp_path: Path) -> None:
    out = tmp_path / "mixed"
    done: list[str] = []

    def stop_after_five(result) -> None:  # type: ignore[no-untyped-def]
        done.append(result.spec.key)
        if len(done) == 5:
            raise KeyboardInterrupt  # what Ctrl-C does at this point

    with pytest.raises(KeyboardInterrupt):
        reproduce(SMALL, out, workers=1, progress=False, on_run=stop_after_five)
    assert len(list(out.glob("runs/*/*/*/*.npz"))) == 5
    rest: list[str] = []
    reproduce(SMALL, out, workers=3, progress=False, on_run=lambda r: rest.append(r.spec.key))
    assert sorted(done + rest) == sorted(t.spec.key for t in plan(SMALL))  # each run once
    assert_same_outputs(out, serial)
