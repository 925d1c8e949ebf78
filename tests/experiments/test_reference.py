"""The published numbers do not move: small ``reproduce`` runs compared with references stored
before the simulator's controller was refactored (issue 8).

Each case stores the whole ``summary.json`` and a SHA-256 per run file of its arrays (Q-table,
collision table, per-cycle metrics, recorded paths), so a change in the last bit of any run
shows. Regenerate (only for a change of the numbers that is meant and explained) with
``python -m tests.experiments.test_reference --write``.

History: stored before issue 8's refactor; rewritten for issue 9 (summary.json by method, run
files with visit tables and shield audits), after checking that every condition, claim, goal,
diagnosis and stall and every earlier run array were identical to the stored ones; rewritten
for issue 24 (summary.json's navigation metrics, run files with the minimum clearance per
cycle), after checking that the summaries without ``navigation`` and every run's other arrays
were identical to the stored ones, in all four cases.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.reproduce import reproduce

REFERENCE = Path(__file__).resolve().parent.parent / "reference"

#: the methods of the first cases (the defaults before the method with learned rules came)
FIRST_METHODS = ["qlearning", "hybrid", "oracle"]

CASES: dict[str, dict[str, Any]] = {
    # the defaults of issue 8, shortened
    "default": {"seeds": 2, "simple_cycles": 20, "complex_cycles": 30,
                "methods": FIRST_METHODS, "walk_cycles": 0},
    # sensor noise and drop-outs on, the back move also a sixth choice
    "noisy_choice": {"seeds": 2, "simple_cycles": 10, "complex_cycles": 15,
                     "methods": FIRST_METHODS, "walk_cycles": 0,
                     "sim": {"noise_std": 0.05, "dropout": 0.05},
                     "learner": {"back_move": "choice"}},
    # no collision reflex, epsilon-greedy, eq. (7)'s bootstrap as printed, the values domain,
    # and the random floor
    "variants": {"seeds": 2, "simple_cycles": 10, "complex_cycles": 15,
                 "methods": [*FIRST_METHODS, "random"], "walk_cycles": 0,
                 "shield_domain": "values",
                 "learner": {"on_collision": "continue", "exploration": "epsilon",
                             "bootstrap": "all"}},
    # today's defaults, shortened: rules learned from experience (a small practice), the
    # random walks under each shield
    "learned": {"seeds": 2, "simple_cycles": 10, "complex_cycles": 15, "walk_cycles": 3,
                "learned_rules": {"worlds": 4, "cycles": 20}},
}


#: a run file's bookkeeping (its format and which run of which folder it holds), not numbers
BOOKKEEPING = frozenset({"format", "run", "cycles", "schedule_offset", "folder"})


def run_digests(out: Path) -> dict[str, str]:
    """SHA-256 of every run file's numeric arrays, by run key (``world/start/method/seedNNN``)."""
    digests = {}
    for path in sorted(out.glob("runs/*/*/*/*.npz")):
        h = hashlib.sha256()
        with np.load(path, allow_pickle=False) as z:
            for name in sorted(set(z.files) - BOOKKEEPING):
                a = z[name]
                h.update(name.encode() + str(a.dtype).encode() + str(a.shape).encode())
                h.update(np.ascontiguousarray(a).tobytes())
        digests[path.relative_to(out / "runs").with_suffix("").as_posix()] = h.hexdigest()
    return digests


def run_case(name: str, out: Path) -> dict[str, Any]:
    cfg = ExperimentConfig.from_dict(CASES[name])
    reproduce(cfg, out, workers=1, progress=False)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    return {"case": CASES[name], "summary": summary, "runs": run_digests(out)}


@pytest.mark.parametrize("name", sorted(CASES))
def test_numbers_equal_the_stored_reference(name: str, tmp_path: Path) -> None:
    ref = json.loads((REFERENCE / f"{name}.json").read_text(encoding="utf-8"))
    assert ref["case"] == CASES[name]
    got = run_case(name, tmp_path / name)
    assert got["summary"] == ref["summary"]
    assert got["runs"] == ref["runs"]


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python -m tests.experiments.test_reference --write")
    import tempfile

    REFERENCE.mkdir(exist_ok=True)
    for case in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            data = run_case(case, Path(tmp) / case)
        (REFERENCE / f"{case}.json").write_text(json.dumps(data, indent=1, sort_keys=True) + "\n",
                                               encoding="utf-8")
        print(f"wrote {REFERENCE / case}.json")
