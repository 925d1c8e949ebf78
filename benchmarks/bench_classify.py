"""Accuracy of roughnav's rule classifier on held-out rows, beside scikit-learn's
DecisionTreeClassifier and R RoughSets' four rule classifiers on the same splits in the same run,
and the speed of fit + predict on mushroom.

Ours is ``RoughSetClassifier()`` with its DEFAULT parameters; the peers, on every split ours sees:
* ``DecisionTreeClassifier(random_state=0)`` — on one-hot columns for the label data sets, on the
  raw features for the continuous ones;
* R RoughSets' indiscernibility, LEM2, AQ and CN2 classifiers at their documented defaults
  (benchmarks/r_classify.R, which says how each is called; continuous columns are cut there by R's
  local discernibility heuristic): each split is written as train/test CSV files to a temporary
  folder and one ``Rscript`` per data set fits and predicts them all. "R best" is the best of the
  four by mean accuracy over the splits; "ours-R" our mean minus it. ``--r`` / ``--no-r``
  (default: on when ``Rscript`` is on PATH and RoughSets loads), ``--r-lib DIR`` (searched before
  R's own library paths; R_LIBS works as usual), ``--r-time-limit`` (seconds per classifier and
  split; a classifier out of time is not run on the later splits). A classifier that fails or
  runs out of time shows that in its cell and the reason below the table.
"issue R" is the best of R's four as issue 11 quoted it, each on one split of R's own.

Protocols:
* MONK-1, -2, -3: trained on the official training set (``monks-N.train`` in ``--data-dir``) or,
  without it, on a drawn stand-in (see benchmarks/classify_data.py); tested on all 432 examples
  (the official test sets).
* tic-tac-toe (made here), car, zoo, voting, mushroom (UCI files in ``--data-dir``), and the
  unseen label sets: 70/30 splits, shuffled by ``numpy.random.default_rng(seed)`` for seeds
  0..S-1 (``--splits``).
* iris, wine, breast_cancer (scikit-learn) and the unseen continuous sets: 10-fold stratified
  cross-validation (shuffled, random_state=0).
* "unseen" (balance-scale, LED-7, synthetic-cat, titanic, biopsy: 70/30 splits; digits,
  synthetic-num, glass, pima: 10-fold CV; made here, shipped with scikit-learn or with R, see
  benchmarks/classify_data.py): data sets no default was chosen on.
* Speed: ``RoughSetClassifier().fit`` on all 8,124 mushroom rows then ``predict`` on them (wall
  and CPU time, the median of 5 runs; the machine is shared); then what a user runs, from
  mushroom.csv on disk, start-up included (median of 3 each): the whole command ``roughnav
  classify mushroom.csv -d class --test mushroom.csv --out p.csv``; its peers in the same run, a
  pandas script with DecisionTreeClassifier on one-hot columns and (with R) ``Rscript
  r_classify.R --classifiers LEM2`` on the same file; and a fresh ``python -c`` that imports
  pandas and scikit-learn, reads the CSV with pandas, fits and predicts RoughSetClassifier.

Below the table: per data set with several splits the lowest and highest accuracy of ours, the
tree and R's best classifier, and ours minus R's best split by split (mean, and on how many
splits ours is ahead / level / behind); and which candidate ours chose (``chosen_``) how often.

The UCI files are not in this repository and are never written to it; the data folder is only
read. Without ``--data-dir`` the rows that need them say so.

A variant of the classifier is measured with ``--param NAME=VALUE`` (repeatable; the value is
read as JSON when it parses, else as text), e.g. ``--param select=none``: every row then uses
``RoughSetClassifier(**params)``; ``--sets`` limits the run to some data sets.

    python benchmarks/bench_classify.py [--data-dir DIR] [--splits S] [--param NAME=VALUE ...]
                                        [--sets NAME ...] [--no-r | --r-lib DIR]
"""

from __future__ import annotations

import argparse
import collections
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import NamedTuple

import click
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import classify_data as cd
from roughnav.roughsets.classify.sklearn import RoughSetClassifier

R_SCRIPT = Path(__file__).resolve().parent / "r_classify.R"
R_CLASSIFIERS = ("indiscernibility", "LEM2", "AQ", "CN2")
R_ISSUE = {"MONK-1": 100.0, "MONK-2": 81.9, "MONK-3": 94.4, "car": 97.7, "tic-tac-toe": 99.7,
           "zoo": 96.7, "voting": 93.9, "mushroom": 100.0}

PARAMS: dict[str, object] = {}  # --param: the variant measured (empty: the defaults)
MONK = ("MONK-1", "MONK-2", "MONK-3")
SPLIT_SETS = ("tic-tac-toe", "car", "zoo", "voting", "mushroom")
CV_SETS = ("iris", "wine", "breast_cancer")
UNSEEN_SPLIT = ("balance-scale", "LED-7", "synthetic-cat", "titanic", "biopsy")
UNSEEN_CV = ("digits", "synthetic-num", "glass", "pima")
SETS = (*MONK, *SPLIT_SETS, *CV_SETS, *UNSEEN_SPLIT, *UNSEEN_CV)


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


Split = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # x train, y train, x test, y test


def accuracy(model, xtr, ytr, xte, yte) -> float:  # type: ignore[no-untyped-def]
    return float(np.mean(model.fit(xtr, ytr).predict(xte) == yte)) * 100


def as_text(x: np.ndarray) -> np.ndarray:
    """Label cells as text for the one-hot tree, a missing cell (None) as its own label "?"."""
    return np.array([["?" if v is None else str(v) for v in r] for r in x.tolist()], dtype=object)


def split(d: cd.Data, seed: int) -> Split:
    idx = np.random.default_rng(seed).permutation(len(d.y))
    n = round(0.7 * len(d.y))
    return d.x[idx[:n]], d.y[idx[:n]], d.x[idx[n:]], d.y[idx[n:]]


def folds(d: cd.Data) -> list[Split]:
    from sklearn.model_selection import StratifiedKFold

    cv = StratifiedKFold(10, shuffle=True, random_state=0)
    return [(d.x[a], d.y[a], d.x[b], d.y[b]) for a, b in cv.split(d.x, d.y)]


# ---------------------------------------------------------------------- R, the peer
class RJob(NamedTuple):
    proc: subprocess.Popen[str] | None
    folder: tempfile.TemporaryDirectory[str] | None
    n: int
    deadline: float
    note: str  # why there is no process


class RPeer:
    """Runs benchmarks/r_classify.R on the splits of one data set (in the background, while
    ours and the tree are measured) and reads its accuracies."""

    def __init__(self, lib: Path | None, time_limit: float) -> None:
        self.lib = lib
        self.time_limit = time_limit
        self.version = ""

    def command(self, *args: str) -> list[str]:
        lib = ["--lib", str(self.lib)] if self.lib is not None else []
        return ["Rscript", str(R_SCRIPT), *lib, *args]

    def check(self) -> str | None:
        """None when Rscript runs and RoughSets loads (the version is kept), else why not."""
        if shutil.which("Rscript") is None:
            return "Rscript is not on PATH"
        try:
            res = subprocess.run(self.command("--check"), capture_output=True, text=True,
                                 timeout=120)
        except subprocess.TimeoutExpired:
            return "Rscript --check took over 120 s"
        if res.returncode != 0:
            return (res.stderr.strip().splitlines() or [f"exit {res.returncode}"])[-1]
        self.version = res.stdout.strip().replace("version\t", "").replace("\t", ", ")
        return None

    def start(self, splits: list[Split], numeric: bool) -> RJob:
        folder = tempfile.TemporaryDirectory(prefix="bench_classify_r_")
        files = []
        for k, (xtr, ytr, xte, yte) in enumerate(splits):
            for part, x, y in (("train", xtr, ytr), ("test", xte, yte)):
                path = Path(folder.name) / f"{k}_{part}.csv"
                with path.open("w", newline="", encoding="utf-8") as fh:
                    w = csv.writer(fh)
                    w.writerow([*(f"a{j + 1}" for j in range(x.shape[1])), "class"])
                    for xi, yi in zip(x.tolist(), y.tolist(), strict=True):
                        cells = [repr(float(v)) for v in xi] if numeric else [str(v) for v in xi]
                        w.writerow([*cells, str(yi)])
                files.append(str(path))
        opts = ["--time-limit", str(self.time_limit)]
        if numeric:
            opts += ["--numeric", ",".join(str(j + 1) for j in range(splits[0][0].shape[1]))]
        proc = subprocess.Popen(self.command(*opts, *files), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        # every fit may take the whole limit; R stops each one at it, this is the last resort
        deadline = time.monotonic() + 60 + self.time_limit * len(R_CLASSIFIERS) * len(splits)
        return RJob(proc, folder, len(splits), deadline, "")

    @staticmethod
    def off(note: str, n: int) -> RJob:
        return RJob(None, None, n, 0.0, note)

    @staticmethod
    def results(job: RJob) -> tuple[dict[str, list[float | str]], float]:
        """Per classifier its accuracy on each split, or the text of what went wrong; and the
        seconds R's fits and predictions took in all."""
        out: dict[str, list[float | str]] = {c: [f"not run: {job.note}"] * job.n
                                             for c in R_CLASSIFIERS}
        if job.proc is None:
            return out, 0.0
        try:
            stdout, stderr = job.proc.communicate(timeout=max(1.0, job.deadline - time.monotonic()))
            why = (stderr.strip().splitlines() or [f"Rscript exit {job.proc.returncode}"])[-1]
        except subprocess.TimeoutExpired:
            job.proc.kill()
            stdout, _ = job.proc.communicate()
            why = "timeout: Rscript killed at the benchmark's deadline"
        finally:
            assert job.folder is not None
            job.folder.cleanup()
        for c in R_CLASSIFIERS:
            out[c] = [f"error: {why}"] * job.n
        seconds = 0.0
        for line in stdout.splitlines():
            f = line.split("\t")
            if len(f) < 5 or f[0] != "result" or f[2] not in out:
                continue
            k = int(f[1]) - 1
            seconds += float(f[4])
            if f[3] in ("error", "timeout"):
                out[f[2]][k] = f"{f[3]}: {f[5] if len(f) > 5 else ''}".strip()
            else:
                out[f[2]][k] = float(f[3])
        return out, seconds


# ---------------------------------------------------------------------- measuring one data set
class Measured(NamedTuple):
    name: str
    protocol: str
    ours: list[float]
    tree: list[float]
    r: dict[str, list[float | str]]
    r_seconds: float
    chosen: collections.Counter[str]


def measure(name: str, protocol: str, splits: list[Split], categorical: bool,
            peer: RPeer | None, note: str) -> Measured:
    job = peer.start(splits, not categorical) if peer is not None else RPeer.off(note, len(splits))
    acc, ref, chosen = [], [], collections.Counter[str]()
    with click.progressbar(length=len(splits), label=f"{name:<14}", file=sys.stderr,
                           show_pos=True) as bar:
        for s in splits:
            est = ours()
            acc.append(accuracy(est, *s))
            chosen[str(getattr(est, "chosen_", "-"))] += 1
            xtr, ytr, xte, yte = s
            ref.append(accuracy(tree(categorical), as_text(xtr), ytr, as_text(xte), yte)
                       if categorical else accuracy(tree(False), *s))
            bar.update(1)
    return Measured(name, protocol, acc, ref, *RPeer.results(job), chosen)


SHORT = {"error": "err", "timeout": "t/o", "not run": "-"}


def r_mean(values: list[float | str]) -> float | str:
    """The mean accuracy, or the first failure's kind, short (and on how many splits, when not
    on all: "err 2/10")."""
    bad = [v for v in values if isinstance(v, str)]
    if not bad:
        return float(np.mean(values))
    kind = SHORT.get(bad[0].split(":")[0], "?")
    return kind if len(bad) == len(values) else f"{kind}{len(bad)}/{len(values)}"


def r_best(m: Measured) -> tuple[str, float] | None:
    means = {c: r_mean(v) for c, v in m.r.items()}
    ok = [(v, c) for c, v in means.items() if isinstance(v, float)]
    if not ok:
        return None
    v, c = max(ok, key=lambda t: (t[0], -R_CLASSIFIERS.index(t[1])))
    return c, v


def cell(v: float | str | None, width: int = 7, sign: bool = False) -> str:
    if v is None:
        return f"{'-':>{width}}"
    if isinstance(v, str):
        return f"{v[:width - 1]:>{width}}"
    return f"{v:>+{width}.1f}" if sign else f"{v:>{width}.1f}"


HEAD = (f"{'data set':<14}{'protocol':<12}{'ours':>7}{'tree':>7}{'R ind':>7}{'R LEM2':>7}"
        f"{'R AQ':>7}{'R CN2':>7}{'R best':>7}{'ours-R':>7}{'issue R':>8}  verdict")


def table_row(m: Measured) -> str:
    mine = float(np.mean(m.ours))
    best = r_best(m)
    line = (f"{m.name:<14}{m.protocol:<12}{cell(mine)}{cell(float(np.mean(m.tree)))}"
            + "".join(cell(r_mean(m.r[c])) for c in R_CLASSIFIERS)
            + cell(best[1] if best else None) + cell(mine - best[1] if best else None, sign=True)
            + cell(R_ISSUE.get(m.name), 8))
    verdict = []
    if best is not None:
        verdict.append("PASS" if mine >= best[1] - 1e-9 else f"FAIL {mine - best[1]:+.1f} vs R")
    if m.protocol == "10-fold CV":
        tree_mean = float(np.mean(m.tree))
        verdict.append("tree-2: " + ("PASS" if mine >= tree_mean - 2 else "FAIL"))
    return f"{line}  {'; '.join(verdict)}"


def details(m: Measured) -> list[str]:
    out = []
    for c in R_CLASSIFIERS:
        bad = [v for v in m.r[c] if isinstance(v, str)]
        if bad and not bad[0].startswith("not run"):
            out.append(f"  {m.name}: R {c}: {bad[0]} ({len(bad)} of {len(m.r[c])} splits)")
    return out


def spread(m: Measured) -> str:
    def rng(a: list[float]) -> str:
        return f"[{min(a):.1f}-{max(a):.1f}]"

    text = f"  {m.name:<14} ours {rng(m.ours)}  tree {rng(m.tree)}"
    best = r_best(m)
    if best is not None and all(isinstance(v, float) for v in m.r[best[0]]):
        theirs = [float(v) for v in m.r[best[0]]]
        diff = [a - b for a, b in zip(m.ours, theirs, strict=True)]
        ahead = sum(d > 1e-9 for d in diff)
        behind = sum(d < -1e-9 for d in diff)
        text += (f"  R {best[0]} {rng(theirs)}  ours-R per split {np.mean(diff):+.1f} "
                 f"(ahead {ahead}, level {len(diff) - ahead - behind}, behind {behind})")
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data-dir", type=Path, help="folder holding UCI files (only read)")
    ap.add_argument("--splits", type=int, default=10, help="70/30 splits per data set (seeds 0..S-1)")
    ap.add_argument("--param", type=param, action="append", default=[], metavar="NAME=VALUE",
                    help="a RoughSetClassifier parameter of the variant measured (repeatable)")
    ap.add_argument("--sets", nargs="+", choices=SETS, default=list(SETS),
                    help="the data sets measured (default: all)")
    ap.add_argument("--r", action=argparse.BooleanOptionalAction, default=None,
                    help="run R RoughSets' four rule classifiers on the same splits (default: "
                    "when Rscript is on PATH and RoughSets loads)")
    ap.add_argument("--r-lib", type=Path, metavar="DIR",
                    help="an R library folder holding RoughSets (default: R's own; R_LIBS works too)")
    ap.add_argument("--r-time-limit", type=float, default=120.0, metavar="SEC",
                    help="seconds per R classifier and split (default 120)")
    ap.add_argument("--no-speed", action="store_true", help="skip the speed rows")
    args = ap.parse_args()
    if args.splits < 1 or args.r_time_limit <= 0:
        ap.error("--splits and --r-time-limit must be positive")
    PARAMS.update(dict(args.param))
    warnings.filterwarnings("ignore", category=UserWarning)

    peer: RPeer | None = RPeer(args.r_lib, args.r_time_limit)
    why = "--no-r" if args.r is False else peer.check()
    if why is not None:
        if args.r:
            print(f"bench_classify.py: --r: {why}", file=sys.stderr)
            sys.exit(2)
        peer = None
    label = ", ".join(f"{k}={v!r}" for k, v in PARAMS.items())
    print(f"roughnav classification benchmark ({os.cpu_count()} cores, load "
          f"{os.getloadavg()[0]:.1f}); accuracy on held-out rows, %")
    print(f"ours: RoughSetClassifier({label}); tree: DecisionTreeClassifier(random_state=0); "
          + (f"R: {peer.version}" if peer else f"R not measured ({why})"))

    jobs: list[tuple[str, str, list[Split], bool]] = []  # name, protocol, splits, categorical
    missing: list[str] = []
    for name in args.sets:
        if name in MONK:
            train, test, where = cd.monk(int(name[-1]), args.data_dir)
            protocol = "official" if where == "official" else "drawn"
            jobs.append((name, protocol, [(train.x, train.y, test.x, test.y)], True))
            continue
        made = {"tic-tac-toe": cd.tic_tac_toe, "balance-scale": cd.balance_scale, "LED-7": cd.led7,
                "synthetic-cat": lambda: cd.synthetic(True), "digits": cd.digits,
                "synthetic-num": lambda: cd.synthetic(False)}
        if name in made:
            d = made[name]()
        elif name in CV_SETS:
            d = cd.sklearn_data(name)
        elif name in cd.R_DATA:
            d = cd.r_data(name)
        else:
            d = cd.uci(name, args.data_dir)
        if d is None:
            why = "needs Rscript" if name in cd.R_DATA else f"{cd.UCI[name][0]} not in --data-dir"
            missing.append(f"  {name}: not measured: {why}")
            continue
        if name in (*CV_SETS, *UNSEEN_CV):
            jobs.append((name, "10-fold CV", folds(d), False))
            continue
        jobs.append((name, f"{args.splits}x 70/30", [split(d, s) for s in range(args.splits)], True))

    print(HEAD)
    done = []
    unseen = (*UNSEEN_SPLIT, *UNSEEN_CV)
    for name, protocol, splits, categorical in jobs:
        if name in unseen and not any(m.name in unseen for m in done):
            print("-- unseen: data sets no default was chosen on")
        m = measure(name, protocol, splits, categorical, peer, why or "")
        done.append(m)
        print(table_row(m), flush=True)
    for line in missing:
        print(line)
    notes = [line for m in done for line in details(m)]
    if notes:
        print("R's failures:")
        print("\n".join(notes))
    several = [m for m in done if len(m.ours) > 1]
    if several:
        print("spread over the splits (lowest-highest) and ours - R's best classifier, paired:")
        for m in several:
            print(spread(m))
    print("candidate ours chose (chosen_), per split; R's time for its four classifiers:")
    for m in done:
        print(f"  {m.name:<14} " + ", ".join(f"{c} x{n}" for c, n in m.chosen.most_common())
              + (f"; R {m.r_seconds:.0f} s" if peer is not None else ""))

    if args.no_speed:
        return
    speed(args.data_dir, peer)


def whole_script(data: Path, imports: str, fit: str) -> tuple[float, list[float]]:
    """Wall time of a fresh ``python -c`` that imports pandas and scikit-learn, then ``imports``,
    reads ``data`` with pandas and runs ``fit`` (median of 3), and the median of what the script
    timed itself: (pandas and scikit-learn's import, ``imports``, reading + ``fit``); [] if it
    failed (the reason is printed)."""
    script = ("import time; t0 = time.perf_counter()\n"
              "import pandas as pd, sklearn.base\n"
              f"t1 = time.perf_counter()\n{imports}\nt2 = time.perf_counter()\n"
              f"d = pd.read_csv({str(data)!r}, dtype=str)\ny = d.pop('class')\n{fit}\n"
              "print(t1 - t0, t2 - t1, time.perf_counter() - t2)\n")
    walls, parts = [], []
    for _ in range(3):
        t = time.perf_counter()
        res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
        walls.append(time.perf_counter() - t)
        if res.returncode != 0:
            print(f"  whole script: exit {res.returncode}: {res.stderr.strip()[-200:]}")
            return walls[-1], []
        parts.append([float(v) for v in res.stdout.split()])
    return statistics.median(walls), [statistics.median(v) for v in zip(*parts, strict=True)]


def wall(cmd: list[str], runs: int = 3) -> tuple[float, list[subprocess.CompletedProcess[str]]]:
    """Median wall time of ``runs`` runs of a command, and every run's result."""
    times, results = [], []
    for _ in range(runs):
        t = time.perf_counter()
        results.append(subprocess.run(cmd, capture_output=True, text=True))
        times.append(time.perf_counter() - t)
    return statistics.median(times), results


def speed(data_dir: Path | None, peer: RPeer | None) -> None:
    print("speed (goal: fit + predict on mushroom <= 2 s)")
    m = cd.uci("mushroom", data_dir)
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
          f"{len(est.rules_)} rules, chose {getattr(est, 'chosen_', '-')}  "
          f"{'PASS' if w <= 2 else 'FAIL'}")
    peer_t = []
    for _ in range(5):
        t = time.perf_counter()
        tree(True).fit(m.x, m.y).predict(m.x)
        peer_t.append(time.perf_counter() - t)
    print(f"  DecisionTree (one-hot) fit + predict, same rows: {statistics.median(peer_t):.2f} s")

    with tempfile.TemporaryDirectory(prefix="bench_classify_") as tmp:
        data = Path(tmp) / "mushroom.csv"
        with data.open("w") as fh:
            fh.write(",".join([*m.names, "class"]) + "\n")
            for xi, yi in zip(m.x.tolist(), m.y.tolist(), strict=True):
                fh.write(",".join([*xi, yi]) + "\n")
        print("  what a user runs, from mushroom.csv on disk, start-up included (median of 3):")
        # the command line: fit on the file, predict it, write the predictions
        out = Path(tmp) / "p.csv"
        cli_w, (*_, res) = wall([sys.executable, "-m", "roughnav", "classify", str(data), "-d", "class",
                           "--test", str(data), "--out", str(out), "--quiet"])
        if res.returncode != 0:
            print(f"    roughnav classify: exit {res.returncode}: {res.stderr.strip()[-200:]}")
        else:
            test_line = next((ln for ln in res.stdout.splitlines() if ln.startswith("Test")), "")
            print(f"    roughnav classify mushroom.csv -d class --test mushroom.csv --out p.csv: "
                  f"{cli_w:.2f} s  {'PASS' if cli_w <= 2 else 'FAIL'}  ({test_line.split(': ', 1)[-1]})")
        # a script: a fresh Python imports pandas and scikit-learn, reads the CSV, fits and
        # predicts; it prints how long its imports and its fit + predict took, to tell them apart
        ours_w, ours_t = whole_script(data, "from roughnav.roughsets.sklearn import RoughSetClassifier",
                                      "RoughSetClassifier().fit(d, y).predict(d)")
        tree_w, tree_t = whole_script(data, "from sklearn.tree import DecisionTreeClassifier",
                                      "x = pd.get_dummies(d); "
                                      "DecisionTreeClassifier(random_state=0).fit(x, y).predict(x)")
        if tree_t:
            line = f"    peer: the same with DecisionTree (one-hot) as a pandas script: {tree_w:.2f} s"
            if res.returncode == 0:
                line += f"; roughnav classify / it: {cli_w / tree_w:.2f}"
            print(line)
        if peer is not None:
            # R RoughSets' LEM2 (its best here); the file has the decision last, as R wants
            r_w, r_runs = wall(peer.command("--classifiers", "LEM2", str(data), str(data)))
            # the seconds R's own fit + predict took, per run ("result" lines; see r_classify.R)
            r_in = [[ln.split("\t") for ln in r.stdout.splitlines() if ln.startswith("result")]
                    for r in r_runs]
            if all(r.returncode == 0 and f and f[0][3] not in ("error", "timeout")
                   for r, f in zip(r_runs, r_in, strict=True)):
                inner = statistics.median(float(f[0][4]) for f in r_in)
                print(f"    peer: R RoughSets' LEM2, Rscript reading the CSV, fit, predict: {r_w:.2f} s "
                      f"(of it fit + predict {inner:.2f} s); roughnav classify / it: "
                      f"{cli_w / r_w:.2f}")
            else:
                r_res = r_runs[-1]
                print(f"    peer: R RoughSets' LEM2: failed: {(r_res.stderr or r_res.stdout).strip()[-200:]}")
        if ours_t and tree_t:
            print(f"    a scikit-learn script (python -c: import pandas and scikit-learn, read with "
                  f"pandas, RoughSetClassifier().fit(d, y).predict(d)): {ours_w:.2f} s  "
                  f"{'PASS' if ours_w <= 2 else 'FAIL'}; ratio to the DecisionTree script "
                  f"{ours_w / tree_w:.2f}")
            print(f"      of it, importing pandas and scikit-learn {ours_t[0]:.2f} s (tree's run "
                  f"{tree_t[0]:.2f} s); roughnav's import {ours_t[1]:.2f} s and fit + predict "
                  f"{ours_t[2]:.2f} s (tree: {tree_t[1] + tree_t[2]:.2f} s); the rest (start and "
                  f"exit of Python, reading) {ours_w - sum(ours_t):.2f} s")


if __name__ == "__main__":
    main()
