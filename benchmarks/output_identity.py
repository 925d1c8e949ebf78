"""Byte-identity of the rough-set commands across a refactor (issue 20): run the same command
lines on the code of a base revision and on the working tree, and `cmp` every byte they print or
write (standard output, standard error, exit status, rule/cut/prediction files); only elapsed
seconds ("0.01 s") are masked.

    python benchmarks/output_identity.py                 # base: main
    python benchmarks/output_identity.py --base 87ef2b4  # any revision
    python benchmarks/output_identity.py --keep DIR      # keep both sides' outputs in DIR

The tables are made here (a fixed seed) beside the packaged paper tables and the tests' iris:
consistent and inconsistent label tables, missing values, a count column, integer and string
labels, numeric columns to discretise. Each side runs every case in one interpreter (the
command's `main`, standard streams captured) in its own copy of the tables, so paths match.
Prints the number of cases and files compared and each difference; exit status 1 on any.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAPER = [ROOT / "src" / "roughnav" / "data" / f"paper_table{i}.csv" for i in (1, 2, 3)]
IRIS = ROOT / "tests" / "roughsets" / "data" / "iris.csv"


def make_tables(folder: Path) -> list[str]:
    """The label tables of the comparison, written into `folder`; returns their file names."""
    import numpy as np

    rng = np.random.default_rng(20)
    names = []
    for p in [*PAPER, IRIS]:
        shutil.copy(p, folder / p.name)
        names.append(p.name)
    for i, (rows, cols, levels) in enumerate([(12, 4, 2), (30, 5, 3), (60, 6, 3), (200, 8, 2),
                                              (40, 10, 2), (25, 3, 4)]):
        values = rng.integers(0, levels, size=(rows, cols))
        decision = (values[:, 0] + values[:, 1] * (i % 2) + rng.integers(0, 2, size=rows)) % 3
        name = f"random{i}.csv"
        with open(folder / name, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([f"a{j}" for j in range(cols)] + ["D"])
            for r, d in zip(values, decision, strict=True):
                w.writerow([*map(str, r), f"c{d}"])
        names.append(name)
    # string labels, a missing-value token and a count column
    with open(folder / "missing.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["colour", "size", "shape", "weight", "class"])
        for _ in range(30):
            row = [str(rng.choice(["red", "green", "blue"])), str(rng.choice(["s", "m", "l"])),
                   str(rng.choice(["round", "flat"])), str(rng.integers(1, 4)), ""]
            row[4] = "yes" if row[0] == "red" or row[1] == "l" else "no"
            if rng.random() < 0.3:
                row[int(rng.integers(0, 4))] = "?"
            w.writerow(row)
    names.append("missing.csv")
    with open(folder / "counted.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["x", "y", "z", "n", "D"])
        for _ in range(20):
            x, y, z = rng.integers(0, 3, size=3)
            w.writerow([x, y, z, int(rng.integers(0, 5)), int((x + y * z) % 2)])
    names.append("counted.csv")
    return names


def cases(tables: list[str]) -> list[tuple[str, list[str]]]:
    out: list[tuple[str, list[str]]] = [
        ("paper", ["reduce", "--paper", "--quiet"]),
        ("paper-json", ["reduce", "--paper", "--json", "--quiet"]),
    ]
    label_tables = [t for t in tables if t not in ("iris.csv", "missing.csv", "counted.csv")]
    for t in label_tables:
        stem = t.removesuffix(".csv")
        # the packaged paper tables carry comment lines
        t_opts = [t, "--comment", "#"] if t.startswith("paper_") else [t]
        out.append((f"{stem}-text", ["reduce", *t_opts, "--quiet"]))
        for method in ("pos", "gd", "skowron"):
            out.append((f"{stem}-{method}-json", ["reduce", *t_opts, "--json", "--method", method,
                                                  "--quiet"]))
        for kind in ("possible", "certain", "generalized"):
            out.append((f"{stem}-{kind}-rules", ["reduce", *t_opts, "--json", "--rules", kind, "--quiet",
                                                 "--out", f"{stem}-{kind}.rules.json"]))
        out.append((f"{stem}-all-cover", ["reduce", *t_opts, "--json", "--cover", "all", "--quiet"]))
        for quality in ("dependency", "gini", "entropy"):
            out.append((f"{stem}-greedy-{quality}", ["reduce", *t_opts, "--json", "--search", "greedy",
                                                     "--quality", quality, "--quiet"]))
        out.append((f"{stem}-eps", ["reduce", *t_opts, "--json", "--search", "greedy", "--epsilon", "0.1",
                                    "--quiet"]))
        out.append((f"{stem}-predict", ["predict", f"{stem}-possible.rules.json", *t_opts, "--quiet"]))
        out.append((f"{stem}-predict-certain", ["predict", f"{stem}-certain.rules.json", *t_opts, "--quiet",
                                                "--voting", "laplace", "--proba", "--out",
                                                f"{stem}-pred.csv"]))
    for t in ("random1.csv", "random2.csv", "random4.csv", "paper_table2.csv"):
        stem = t.removesuffix(".csv")
        t_opts = [t, "--comment", "#"] if t.startswith("paper_") else [t]
        for inducer in ("lem2", "minimal", "exhaustive", "cn2", "lookup"):
            out.append((f"{stem}-classify-{inducer}",
                        ["classify", *t_opts, "--test", t, "--inducer", inducer, "--quiet",
                         "--out", f"{stem}-{inducer}.pred.csv"]))
        out.append((f"{stem}-classify-auto", ["classify", *t_opts, "--test", t, "--quiet", "--seed", "3",
                                              "--proba", "--out", f"{stem}-auto.pred.csv"]))
    out += [
        ("iris-md", ["reduce", "iris.csv", "-d", "species", "--discretize", "md", "--json", "--quiet"]),
        ("iris-md-text", ["reduce", "iris.csv", "-d", "species", "--discretize", "md", "--quiet"]),
        ("iris-ew", ["reduce", "iris.csv", "-d", "species", "--discretize", "equal_width", "--json",
                     "--quiet"]),
        ("iris-q", ["reduce", "iris.csv", "-d", "species", "--discretize", "quantiles", "--bins", "3",
                    "--json", "--quiet"]),
        ("iris-local", ["reduce", "iris.csv", "-d", "species", "--discretize", "md_local", "--json",
                        "--quiet"]),
        ("iris-cuts", ["discretize", "iris.csv", "-d", "species", "--out", "iris.cuts.json"]),
        ("iris-cuts-json", ["discretize", "iris.csv", "-d", "species", "--json", "--method",
                            "equal_width"]),
        ("iris-reapply", ["reduce", "iris.csv", "-d", "species", "--cuts", "iris.cuts.json", "--json",
                          "--quiet", "--out", "iris.rules.json"]),
        ("iris-classify", ["classify", "iris.csv", "-d", "species", "--test", "iris.csv", "--quiet",
                           "--out", "iris.pred.csv", "--proba"]),
        ("iris-classify-ew", ["classify", "iris.csv", "-d", "species", "--test", "iris.csv", "--quiet",
                              "--discretizer", "equal_width", "--inducer", "lem2",
                              "--voting", "strength"]),
        ("iris-frnn", ["classify", "iris.csv", "-d", "species", "--test", "iris.csv", "--quiet",
                       "--method", "frnn"]),
        ("iris-fuzzy", ["reduce", "iris.csv", "-d", "species", "--fuzzy", "quickreduct", "--quiet"]),
        ("missing-refused", ["reduce", "missing.csv", "--na", "?", "--quiet"]),
        ("missing-keep", ["reduce", "missing.csv", "--quiet"]),
        ("counted", ["reduce", "counted.csv", "--count", "n", "--quiet"]),
        ("counted-json", ["reduce", "counted.csv", "--count", "n", "--json", "--quiet"]),
        ("bad-option", ["reduce", "random0.csv", "--method", "nope"]),
        ("bad-column", ["reduce", "random0.csv", "-d", "nope", "--quiet"]),
        ("no-file", ["reduce", "nope.csv", "--quiet"]),
    ]
    for strategy in ("delete", "most_common", "concept_most_common", "global_closest_fit",
                     "concept_closest_fit", "keep"):
        out.append((f"missing-{strategy}", ["reduce", "missing.csv", "--na", "?", "--missing", strategy,
                                            "--json", "--quiet"]))
        out.append((f"missing-{strategy}-classify", ["classify", "missing.csv", "--na", "?",
                                                     "--test", "missing.csv", "--quiet"]))
    return out


def run_side(folder: Path) -> None:
    """Run every case here (the code is whatever PYTHONPATH names), in `folder`."""
    from roughnav.cli import main

    os.chdir(folder)
    tables = json.loads((folder / "tables.json").read_text())
    results = {}
    for name, argv in cases(tables):
        real = sys.stdout, sys.stderr
        out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", newline="")
        err = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", newline="")
        code: object = 0
        sys.stdout, sys.stderr = out, err
        try:
            main(argv)
        except SystemExit as e:
            code = e.code
        finally:
            sys.stdout, sys.stderr = real
        out.flush()
        err.flush()
        (folder / f"{name}.stdout").write_bytes(out.buffer.getvalue())  # type: ignore[attr-defined]
        (folder / f"{name}.stderr").write_bytes(err.buffer.getvalue())  # type: ignore[attr-defined]
        results[name] = code
    (folder / "status.json").write_text(json.dumps(results, indent=1, sort_keys=True))


def side(src: Path, folder: Path, tables: Path) -> None:
    shutil.copytree(tables, folder)
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    subprocess.run([sys.executable, __file__, "--side", str(folder)], env=env, check=True)


# the only figure that may differ: elapsed seconds (the fuzzy reduct's "0.00 s")
SECONDS = re.compile(rb"\b\d+\.\d+ s\b")


def compare(a: Path, b: Path) -> list[str]:
    names = sorted({p.name for p in a.iterdir()} | {p.name for p in b.iterdir()})
    diffs = []
    for n in names:
        pa, pb = a / n, b / n
        if not pa.exists() or not pb.exists():
            diffs.append(f"{n}: only in {'after' if pb.exists() else 'before'}")
        elif SECONDS.sub(b"_ s", pa.read_bytes()) != SECONDS.sub(b"_ s", pb.read_bytes()):
            diffs.append(f"{n}: differs")
    return diffs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="main", help="git revision to compare with (default: main)")
    ap.add_argument("--keep", type=Path, help="keep both sides' outputs in this folder")
    ap.add_argument("--side", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.side:
        run_side(args.side)
        return 0
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(args.keep) if args.keep else Path(tmp_name)
        tmp.mkdir(parents=True, exist_ok=True)
        tables = tmp / "tables"
        tables.mkdir()
        (tables / "tables.json").write_text(json.dumps(make_tables(tables)))
        base = tmp / "base"
        base.mkdir()
        # the base revision's sources, without a worktree (git archive of src/)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.base, "src"],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        side(base / "src", tmp / "before", tables)
        side(ROOT / "src", tmp / "after", tables)
        diffs = compare(tmp / "before", tmp / "after")
        n_files = len(list((tmp / "before").iterdir()))
        n_cases = len(cases(json.loads((tables / "tables.json").read_text())))
        print(f"{n_cases} command lines, {n_files} files compared (base {args.base} vs working tree): "
              f"{len(diffs)} differ")
        for d in diffs:
            print("  " + d)
        return 1 if diffs else 0


if __name__ == "__main__":
    with contextlib.suppress(BrokenPipeError):
        sys.exit(main())
