"""A finished reproduce folder, made once, for the tests that spoil a copy of it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

#: the command line that makes the finished folder (``--out`` apart)
FINISHED_ARGS = ["reproduce", "--seeds", "2", "--methods", "qlearning", "--simple-cycles", "3",
                 "--complex-cycles", "3", "--workers", "1", "--quiet"]


@pytest.fixture(scope="session")
def finished(tmp_path_factory) -> Path:  # type: ignore[no-untyped-def]
    """A finished folder of FINISHED_ARGS' configuration (do not change it: copy it)."""
    from roughnav.experiments.config import ExperimentConfig
    from roughnav.experiments.reproduce import reproduce

    out = tmp_path_factory.mktemp("finished") / "out"
    reproduce(ExperimentConfig(seeds=2, methods=("qlearning",), simple_cycles=3,
                               complex_cycles=3), out, workers=1, progress=False)
    return out


@pytest.fixture
def folder(finished: Path, tmp_path: Path) -> Path:
    """A copy of the finished folder, to spoil."""
    out = tmp_path / "out"
    shutil.copytree(finished, out, symlinks=True)
    return out
