"""Random decision tables against the project's invariants (issue 25: a fuzz of >= 5,000 tables
with missing cells and mixed label types, through CSV and Parquet round trips).

Each table (1-20 rows, 1-5 condition attributes) draws every column's kind: integers, text,
integers and text mixed, integer-looking text (``01``, ``+1``), text needing quotes (``a,b``,
``q"r``), padded or non-ASCII text, the missing-value label ``?``; condition cells are missing
with some probability. The table is written as CSV (missing = the empty cell) and as Parquet
(missing = null; integer columns as int64) and read back with ``missing="keep"``. Checked:

* both files read to the table ``DecisionTable.from_rows`` makes of the same cells (labels,
  codes), or all three refuse it with the same one-line error;
* all_reducts equals a brute-force search over every attribute subset (method pos), the core is
  the reducts' intersection, greedy_reduct is a reduct;
* induced rules (certain and possible) are sound and cover the table; the rule file round trip
  keeps them; predicting the table's own rows with its certain rules gives every object of the
  positive region its decision;
* ``to_csv`` -> ``from_file`` keeps every single-typed table;
* any exception that is not a RoughnavError is a crash.

    python benchmarks/fuzz_tables.py [--tables 5000] [--seed 0]
"""

from __future__ import annotations

import argparse
import csv
import sys
import tempfile
import time
import traceback
from collections import Counter
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

KINDS = ("ints", "text", "mixed", "intlike", "quoted", "padded", "unicode", "missing_label")
_TEXT = {
    "ints": ["0", "1", "2", "-3", "10"],
    "text": ["a", "b", "c", "none", "na"],
    "mixed": ["0", "1", "x", "y", "7"],
    "intlike": ["01", "1", "+1", "1.0", "001"],
    "quoted": ["a,b", 'q"r', "s;t", "u\tv", "w"],
    "padded": [" x", "x", "y ", " z "],
    "unicode": ["é", "日本", "ü", "e"],
    "missing_label": ["?", "a", "b"],
}


def draw_table(rng: np.random.Generator) -> tuple[list[str], list[list[str | None]], list[str]]:
    m = int(rng.integers(1, 6))
    n = int(rng.integers(1, 21))
    kinds = [str(rng.choice(KINDS)) for _ in range(m + 1)]
    if kinds[-1] == "missing_label":
        kinds[-1] = "mixed"
    p_missing = float(rng.choice([0.0, 0.0, 0.1, 0.3]))
    cols: list[list[str | None]] = []
    for j, kind in enumerate(kinds):
        values = _TEXT[kind][: int(rng.integers(1, len(_TEXT[kind]) + 1))]
        col: list[str | None] = [str(rng.choice(values)) for _ in range(n)]
        if j < m and p_missing:
            col = [None if rng.random() < p_missing else v for v in col]
        cols.append(col)
    names = [f"a{j}" for j in range(m)] + ["d"]
    rows = [list(r) for r in zip(*cols, strict=True)]
    return names, rows, kinds


def write_csv(path: Path, names: list[str], rows: list[list[str | None]]) -> None:
    with open(path, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(names)
        for r in rows:
            w.writerow(["" if v is None else v for v in r])


def write_parquet(path: Path, names: list[str], rows: list[list[str | None]],
                  kinds: list[str]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = []
    for j, kind in enumerate(kinds):
        col = [r[j] for r in rows]
        if kind == "ints":
            arrays.append(pa.array([None if v is None else int(v) for v in col], pa.int64()))
        else:
            arrays.append(pa.array(col, pa.string()))
    pq.write_table(pa.table(dict(zip(names, arrays, strict=True))), path)


def brute_reducts(t: Any) -> list[list[str]]:
    from roughnav.roughsets.basic.concepts import positive_region_mask

    m = len(t.conditions)
    full = positive_region_mask(t, list(range(m))).sum()
    keeps = {cols for k in range(m + 1) for cols in combinations(range(m), k)
             if positive_region_mask(t, list(cols)).sum() == full}
    minimal = [c for c in keeps if not any(set(o) < set(c) for o in keeps)]
    return sorted(sorted(t.conditions[j] for j in c) for c in minimal)


def same_table(a: Any, b: Any) -> bool:
    return (a.conditions == b.conditions and a.labels == b.labels and a.dlabels == b.dlabels
            and np.array_equal(a.codes, b.codes) and np.array_equal(a.dcodes, b.dcodes))


def check(rng: np.random.Generator, folder: Path) -> tuple[str, str]:
    """One random table: ('ok' | 'refused' | 'violation', detail)."""
    from roughnav.errors import RoughnavError
    from roughnav.roughsets import (
        DecisionTable,
        RuleSet,
        all_reducts,
        check_rules,
        core,
        greedy_reduct,
        induce_rules,
        is_reduct,
        positive_region,
    )
    from roughnav.roughsets.rules.voting import normalize_label, predict

    names, rows, kinds = draw_table(rng)
    csv_path, pq_path = folder / "t.csv", folder / "t.parquet"
    write_csv(csv_path, names, rows)
    write_parquet(pq_path, names, rows, kinds)
    outcomes = []
    for make in (lambda: DecisionTable.from_rows(rows, names, missing="keep"),
                 lambda: DecisionTable.from_file(csv_path, missing="keep"),
                 lambda: DecisionTable.from_file(pq_path, missing="keep")):
        try:
            outcomes.append(make())
        except RoughnavError as err:
            # the message without the file's name
            outcomes.append(str(err).replace(f"{csv_path}: ", "").replace(f"{pq_path}: ", ""))
    if any(isinstance(o, str) for o in outcomes):
        if all(isinstance(o, str) for o in outcomes) and len(set(outcomes)) == 1:
            return "refused", outcomes[0]  # type: ignore[return-value]
        return "violation", f"refused by some readers only: {outcomes!r} {kinds} {rows!r}"
    t, t_csv, t_pq = outcomes
    if not same_table(t, t_csv):
        return "violation", f"CSV round trip: {t_csv.labels} vs {t.labels}; {kinds} {rows!r}"
    if not same_table(t, t_pq):
        return "violation", f"Parquet round trip: {t_pq.labels} vs {t.labels}; {kinds} {rows!r}"
    reds = sorted(sorted(r) for r in all_reducts(t, "pos"))
    if reds != brute_reducts(t):
        return "violation", f"reducts {reds} vs brute force {brute_reducts(t)}; {rows!r}"
    inter = set.intersection(*map(set, reds)) if reds else set()
    if set(core(t, "pos")) != inter:
        return "violation", f"core {core(t, 'pos')} vs the reducts' intersection {inter}"
    if not is_reduct(t, greedy_reduct(t, "pos"), "pos"):
        return "violation", f"greedy reduct {greedy_reduct(t, 'pos')} is no reduct"
    for kind in ("certain", "possible"):
        rules = induce_rules(t, kind)
        verdict = check_rules(rules, t)
        if not (verdict.sound and verdict.complete):
            return "violation", f"{kind} rules: sound {verdict.sound}, complete {verdict.complete}"
        path = folder / f"{kind}.json"
        rules.to_json(path)
        back = RuleSet.from_json(path)
        if [(r.conditions, r.decisions, r.support) for r in back.rules] != \
                [(r.conditions, r.decisions, r.support) for r in rules.rules]:
            return "violation", f"{kind} rule file round trip changed the rules"
    certain = induce_rules(t, "certain")
    pos = positive_region(t)
    if pos.size:
        got = predict(certain, t)
        want = [t.dlabels[c] for c in t.dcodes[pos]]
        if [normalize_label(v) for v in got[pos].tolist()] != [normalize_label(v) for v in want]:
            return "violation", f"certain rules mispredict the positive region; {rows!r}"
    if all(k in ("ints", "text", "unicode") for k in kinds) and not any(
            v is None for r in rows for v in r):
        t.to_csv(folder / "back.csv")
        if not same_table(t, DecisionTable.from_file(folder / "back.csv")):
            return "violation", "to_csv -> from_file changed a single-typed table"
    return "ok", ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tables", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    counts: Counter[str] = Counter()
    refusals: Counter[str] = Counter()
    problems: list[str] = []
    start = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.tables):
            try:
                outcome, detail = check(rng, Path(tmp))
            except Exception:  # not the project's own error: a crash
                outcome, detail = "crashed", traceback.format_exc(limit=4)
            counts[outcome] += 1
            if outcome == "refused":
                refusals[detail] += 1
            elif outcome in ("violation", "crashed") and len(problems) < 10:
                problems.append(detail)
    print(f"{args.tables} tables (seed {args.seed}) in {time.monotonic() - start:.0f} s: "
          f"{counts['ok']} checked, {counts['refused']} refused alike by every reader, "
          f"{counts['violation']} invariant violations, {counts['crashed']} crashes")
    for why, k in refusals.most_common(5):
        print(f"  refused {k}x: {why}")
    for p in problems:
        print("  PROBLEM:", p)
    sys.exit(1 if counts["violation"] or counts["crashed"] else 0)


if __name__ == "__main__":
    main()
