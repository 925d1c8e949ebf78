"""Accuracy of roughnav's rule classifier on held-out rows, beside scikit-learn's
DecisionTreeClassifier in the same run, and the speed of fit + predict on mushroom.

Ours is ``RoughSetClassifier()`` with its DEFAULT parameters (LEM2 certain rules on all
attributes, Laplace voting with partial matching, continuous columns cut by the local MD
heuristic); the peer is ``DecisionTreeClassifier(random_state=0)`` — on one-hot columns for the
label data sets, on the raw features for the continuous ones. "R's best" is the best of R
RoughSets 1.3's four rule classifiers as issue 11 measured it (on its own splits).

Protocols:
* MONK-1, -2, -3: trained on the official training set (``monks-N.train`` in ``--data-dir``) or,
  without it, on a drawn stand-in (see benchmarks/classify_data.py); tested on all 432 examples
  (the official test sets).
* tic-tac-toe (made here), car, zoo, voting, mushroom (UCI files in ``--data-dir``): 70/30 splits,
  shuffled by ``numpy.random.default_rng(seed)`` for seeds 0..S-1 (``--splits``): the mean, the
  lowest and the highest accuracy, and the first split's.
* iris, wine, breast_cancer (scikit-learn): 10-fold stratified cross-validation (shuffled,
  random_state=0), with ``cross_val_score`` for both.
* Speed: ``RoughSetClassifier().fit`` on all 8,124 mushroom rows then ``predict`` on them (wall
  and CPU time, the median of 5 runs; the machine is shared), and the whole command
  ``roughnav predict rules.json mushroom.csv --out p.csv`` on files on disk.

The UCI files are not in this repository and are never written to it; the data folder is only
read. Without ``--data-dir`` the rows that need them say so.

A variant of the classifier is measured with ``--param NAME=VALUE`` (repeatable; the value is
read as JSON when it parses, else as text), e.g. ``--param inducer=exhaustive --param
voting=support``: every row then uses ``RoughSetClassifier(**params)``; ``--sets`` limits the run to
some data sets.

    python benchmarks/bench_classify.py [--data-dir DIR] [--splits S] [--param NAME=VALUE ...]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import classify_data as cd
from roughnav.roughsets.sklearn import RoughSetClassifier

R_BEST = {"MONK-1": 100.0, "MONK-2": 81.9, "MONK-3": 94.4, "car": 97.7, "tic-tac-toe": 99.7,
          "zoo": 96.7, "voting": 93.9, "mushroom": 100.0}


PARAMS: dict[str, object] = {}  # --param: the variant measured (empty: the defaults)
SETS = ("MONK-1", "MONK-2", "MONK-3", "tic-tac-toe", "car", "zoo", "voting", "mushroom", "iris",
        "wine", "breast_cancer")


def ours() -> RoughSetClassifier:
    return RoughSetClassifier(**PARAMS)  # type: ignore[arg-type]


def param(text: str) -> tuple[str, object]:
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"--param wants NAME=VALUE, got {text!r}")
    try:
        return name, json.loads(value)
    except json.JSONDecodeError:
        return name, value


def tree(categorical: bool):  # type: ignore[no-untyped-def]
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import OneHotEncoder
    from sklearn.tree import DecisionTreeClassifier

    dt = DecisionTreeClassifier(random_state=0)
    return make_pipeline(OneHotEncoder(handle_unknown="ignore"), dt) if categorical else dt


def accuracy(model, xtr, ytr, xte, yte) -> float:  # type: ignore[no-untyped-def]
    return float(np.mean(model.fit(xtr, ytr).predict(xte) == yte)) * 100


def split(d: cd.Data, seed: int) -> tuple[np.ndarray, ...]:
    idx = np.random.default_rng(seed).permutation(len(d.y))
    n = round(0.7 * len(d.y))
    return d.x[idx[:n]], d.y[idx[:n]], d.x[idx[n:]], d.y[idx[n:]]


def row(name: str, mine: str, peer: str, r_best: str, verdict: str) -> None:
    print(f"{name:<16}{mine:>28}{peer:>28}{r_best:>10}  {verdict}")


def judge(mine: float, goal: float | None) -> str:
    if goal is None:
        return ""
    return "PASS" if mine >= goal - 1e-9 else f"FAIL ({mine - goal:+.1f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data-dir", type=Path, help="folder holding UCI files (only read)")
    ap.add_argument("--splits", type=int, default=10, help="70/30 splits per data set (seeds 0..S-1)")
    ap.add_argument("--param", type=param, action="append", default=[], metavar="NAME=VALUE",
                    help="a RoughSetClassifier parameter of the variant measured (repeatable)")
    ap.add_argument("--sets", nargs="+", choices=SETS, default=list(SETS),
                    help="the data sets measured (default: all)")
    ap.add_argument("--no-speed", action="store_true", help="skip the speed rows")
    args = ap.parse_args()
    PARAMS.update(dict(args.param))
    warnings.filterwarnings("ignore", category=UserWarning)
    print(f"roughnav classification benchmark ({os.cpu_count()} cores, load "
          f"{os.getloadavg()[0]:.1f}); accuracy on held-out rows, %")
    label = ", ".join(f"{k}={v!r}" for k, v in PARAMS.items())
    row("data set", f"RoughSetClassifier({label})", "DecisionTree", "R best", "goal: >= R best")

    for p in (1, 2, 3):
        if f"MONK-{p}" not in args.sets:
            continue
        train, test, where = cd.monk(p, args.data_dir)
        mine = accuracy(ours(), train.x, train.y, test.x, test.y)
        peer = accuracy(tree(True), train.x, train.y, test.x, test.y)
        row(train.name, f"{mine:.1f}", f"{peer:.1f}", f"{R_BEST[train.name]:.1f}",
            f"{judge(mine, R_BEST[train.name])}  [train: {where}, test: all 432]")

    for name in ("tic-tac-toe", "car", "zoo", "voting", "mushroom"):
        if name not in args.sets:
            continue
        d = cd.tic_tac_toe() if name == "tic-tac-toe" else cd.uci(name, args.data_dir)
        if d is None:
            row(name, "-", "-", f"{R_BEST[name]:.1f}",
                f"not measured: {cd.UCI[name][0]} not in --data-dir")
            continue
        acc, peer = [], []
        for s in range(args.splits):
            parts = split(d, s)
            acc.append(accuracy(ours(), *parts))
            peer.append(accuracy(tree(True), *parts))
        fmt = lambda a: f"{np.mean(a):.1f} [{min(a):.1f}-{max(a):.1f}] s0 {a[0]:.1f}"  # noqa: E731
        row(name, fmt(acc), fmt(peer), f"{R_BEST[name]:.1f}",
            f"{judge(float(np.mean(acc)), R_BEST[name])} (mean of {args.splits} 70/30 splits)")

    from sklearn.model_selection import StratifiedKFold, cross_val_score

    cv = StratifiedKFold(10, shuffle=True, random_state=0)
    for name in ("iris", "wine", "breast_cancer"):
        if name not in args.sets:
            continue
        d = cd.sklearn_data(name)
        ours_cv = 100 * cross_val_score(ours(), d.x, d.y, cv=cv).mean()
        peer_cv = 100 * cross_val_score(tree(False), d.x, d.y, cv=cv).mean()
        row(name, f"{ours_cv:.1f}", f"{peer_cv:.1f}", "-",
            f"{'PASS' if ours_cv >= peer_cv - 2 else 'FAIL'} (goal: >= DecisionTree - 2; 10-fold CV)")

    if args.no_speed:
        return
    print("speed (goal: fit + predict on mushroom <= 2 s)")
    m = cd.uci("mushroom", args.data_dir)
    if m is None:
        print("  mushroom: not measured (agaricus-lepiota.data not in --data-dir)")
        return
    ours().fit(m.x[:200], m.y[:200])  # load the compiled kernels
    walls, cpus = [], []
    for _ in range(5):
        t, c = time.perf_counter(), time.process_time()
        est = ours().fit(m.x, m.y)
        est.predict(m.x)
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    w = statistics.median(walls)
    print(f"  fit + predict, 8,124 rows x 22, library: {w:.2f} s ({statistics.median(cpus):.2f} cpu), "
          f"{len(est.rules_)} rules  {'PASS' if w <= 2 else 'FAIL'}")
    peer_t = []
    for _ in range(5):
        t = time.perf_counter()
        tree(True).fit(m.x, m.y).predict(m.x)
        peer_t.append(time.perf_counter() - t)
    print(f"  DecisionTree (one-hot) fit + predict, same rows: {statistics.median(peer_t):.2f} s")
    from roughnav.roughsets import DecisionTable
    from roughnav.roughsets.classify import fit_rules

    with tempfile.TemporaryDirectory(prefix="bench_classify_") as tmp:
        data = Path(tmp) / "mushroom.csv"
        with data.open("w") as fh:
            fh.write(",".join([*m.names, "class"]) + "\n")
            for xi, yi in zip(m.x.tolist(), m.y.tolist(), strict=True):
                fh.write(",".join([*xi, yi]) + "\n")
        rules_file = Path(tmp) / "rules.json"
        fit_rules(DecisionTable.from_file(data, decision="class")).to_json(rules_file)
        cmd = [sys.executable, "-m", "roughnav", "predict", str(rules_file), str(data), "--out",
               str(Path(tmp) / "p.csv")]
        times = []
        for _ in range(3):
            t = time.perf_counter()
            res = subprocess.run(cmd, capture_output=True, text=True)
            times.append(time.perf_counter() - t)
        status = "" if res.returncode == 0 else f"  exit {res.returncode}: {res.stderr.strip()[-200:]}"
        print(f"  roughnav predict rules.json mushroom.csv --out p.csv (whole command, start-up "
              f"included): {statistics.median(times):.2f} s{status}")
        print(f"  {res.stdout.strip().splitlines()[-1] if res.stdout.strip() else ''}")


if __name__ == "__main__":
    main()
