"""Speed of the rough-set engine: whole `roughnav reduce` commands and library calls.

Whole commands run as a user runs them — a subprocess on a CSV file on disk, start-up included —
with their peak resident memory (RUSAGE_CHILDREN of a one-command wrapper); each figure is the
median of the repeats. Library calls are timed in this process beside their peers, run in the
same process: a plain numpy greedy, an exhaustive subset search, and the previous (pure Python)
rule induction kept in tests/roughsets/reference_rules.py.

Tables (seeded): random values 0..3 and a decision 0..2 — 5,000 × 15, 100,000 × 20,
1,000,000 × 20 (21 columns with the decision), 10,000,000 × 4 (5 columns); and a table shaped
like UCI mushroom (8,124 × 22, its attributes' numbers of values, 2 classes), made from 23
random "species" profiles the way the real file was made from a field guide. The real mushroom
file ships in no package installed here, so only the synthetic one is measured.

Goals (issue 10; whole commands on 2 cores): greedy reduct + rules of 5,000 × 15 ≤ 1.0 s; all
reducts + core + rules of the same ≤ 1.5 s; greedy reduct of 1,000,000 × 20 (rules skipped)
≤ 8 s and ≤ 2 GB; greedy reduct + rules of 100,000 × 20 ≤ 15 s; reading 1,000,000 × 21 integers
≤ 2 s and ≤ 1 GB. Library: rules of 5,000 × 15 ≤ 0.3 s, of 100,000 × 20 ≤ 10 s, of mushroom on
all attributes ≤ 2 s (issue 2: greedy 5,000 × 15 ≤ 10 ms, all reducts + core ≤ 5 s, greedy
1,000,000 × 20 ≤ 5 s and ≤ 2 GB).

    python benchmarks/bench_roughsets.py [--quick] [--repeat N] [--keep DIR] [--peer-src DIR]
                                         [--only-commands]
"""

from __future__ import annotations

import argparse
import compileall
import itertools
import json
import os
import pty
import resource
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

import roughnav
from roughnav.errors import SearchLimitError
from roughnav.roughsets import (
    DecisionTable,
    all_reducts,
    core,
    greedy_reduct,
    induce_rules,
    is_reduct,
)

ROOT = Path(__file__).resolve().parents[1]
ROUGHNAV = [sys.executable, "-m", "roughnav"]
# UCI mushroom: numbers of values per attribute in the data ("?" of stalk-root counted)
MUSHROOM_CARDS = (6, 4, 10, 2, 9, 2, 2, 2, 12, 2, 5, 4, 4, 9, 9, 1, 4, 3, 5, 9, 6, 7)


def random_codes(n: int, m: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.integers(0, 4, size=(n, m)), rng.integers(0, 3, size=n)


def random_table(n: int, m: int, seed: int = 0) -> DecisionTable:
    return DecisionTable.from_arrays(*random_codes(n, m, seed))


def mushroom_like(seed: int = 0, n: int = 8124, species: int = 23) -> tuple[np.ndarray, np.ndarray]:
    """Distinct rows drawn from random species profiles (1–3 allowed values per attribute and
    species, one class per species), consistent like the real table."""
    rng = np.random.default_rng(seed)
    allowed = [[rng.choice(c, size=min(c, int(rng.integers(1, 4))), replace=False)
                for c in MUSHROOM_CARDS] for _ in range(species)]
    klass = rng.integers(0, 2, size=species)
    seen: dict[tuple[int, ...], int] = {}
    while len(seen) < n:
        s = int(rng.integers(species))
        row = tuple(int(rng.choice(a)) for a in allowed[s])
        seen.setdefault(row, int(klass[s]))
    return np.array(list(seen)), np.array(list(seen.values()))


def write_csv(path: Path, x: np.ndarray, d: np.ndarray, names: list[str]) -> None:
    """Single-digit codes written as bytes directly (fast for 10^7 rows)."""
    cols = np.column_stack([x, d]).astype(np.uint8)
    if cols.max() > 9:
        np.savetxt(path, cols, fmt="%d", delimiter=",", header=",".join(names), comments="")
        return
    n, k = cols.shape
    buf = np.empty((n, 2 * k), dtype=np.uint8)
    buf[:, 0::2] = cols + ord("0")
    buf[:, 1::2] = ord(",")
    buf[:, -1] = ord("\n")
    with open(path, "wb") as fh:
        fh.write((",".join(names) + "\n").encode())
        buf.tofile(fh)


# ------------------------------------------------------------------ baselines (plain numpy)
def _pos_size(x: np.ndarray, d: np.ndarray, cols: list[int]) -> int:
    if not cols:
        return len(d) if np.unique(d).size == 1 else 0
    key = np.zeros(len(d), dtype=np.int64)
    for c in cols:
        key = key * 4 + x[:, c]
    pair = key * 3 + d
    ukey, inv = np.unique(key, return_inverse=True)
    upair = np.unique(pair)
    per_class = np.bincount(np.searchsorted(ukey, upair // 3), minlength=ukey.size)
    return int(np.sum(per_class[inv] == 1))


def numpy_greedy(x: np.ndarray, d: np.ndarray) -> list[int]:
    m = x.shape[1]
    full = _pos_size(x, d, list(range(m)))
    chosen: list[int] = []
    while _pos_size(x, d, chosen) != full:
        best = max(
            (a for a in range(m) if a not in chosen), key=lambda a: _pos_size(x, d, [*chosen, a])
        )
        chosen.append(best)
    for a in reversed(list(chosen)):
        rest = [c for c in chosen if c != a]
        if _pos_size(x, d, rest) == full:
            chosen = rest
    return sorted(chosen)


def exhaustive_reducts(x: np.ndarray, d: np.ndarray) -> list[tuple[int, ...]]:
    m = x.shape[1]
    full = _pos_size(x, d, list(range(m)))
    keep = []
    for k in range(m + 1):
        for sub in itertools.combinations(range(m), k):
            s = set(sub)
            if any(r <= s for r in keep):
                continue  # a superset of a reduct is no reduct: the baseline may skip it
            if _pos_size(x, d, list(sub)) == full:
                keep.append(s)
    return [tuple(sorted(r)) for r in keep]


# ------------------------------------------------------------------ measurement
_WRAP = (
    "import resource, subprocess, sys, time\n"
    "t = time.perf_counter()\n"
    "r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)\n"
    "e = time.perf_counter() - t\n"
    "u = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
    "print(e, u.ru_maxrss, r.returncode, u.ru_utime + u.ru_stime)\n"
    "sys.stderr.write(r.stderr.decode(errors='replace')[-400:])\n"
)


def command(args: list[str], repeat: int, peer_src: Path | None = None
            ) -> tuple[dict[str, object], dict[str, object] | None]:
    """Median wall and CPU (user + system) time, start-up included, and the largest peak RSS
    over the repeats. On a shared machine the wall time grows with the other jobs' load; the
    CPU time much less (it still grows with contention for caches and memory). With
    ``peer_src`` (another checkout's ``src`` folder) the same command is run from it too,
    interleaved run by run, so both see the same load: (ours, the peer's)."""
    runs: dict[str, list[tuple[float, float, float, int, str]]] = {"ours": [], "peer": []}
    envs = {"ours": None}
    if peer_src is not None:
        envs["peer"] = {**os.environ, "PYTHONPATH": str(peer_src)}
        # one untimed run first: the peer's numba cache may be cold (ours was loaded above)
        subprocess.run(args, capture_output=True, env=envs["peer"])
    for _ in range(repeat):
        for who, env in envs.items():
            res = subprocess.run([sys.executable, "-c", _WRAP, *args], capture_output=True,
                                 text=True, env=env)
            e, rss, code, cpu = res.stdout.split()
            runs[who].append((float(e), float(cpu), int(rss) / 1024, int(code), res.stderr.strip()))

    def summary(rs: list[tuple[float, float, float, int, str]]) -> dict[str, object]:
        return {"seconds": statistics.median(r[0] for r in rs),
                "cpu": statistics.median(r[1] for r in rs), "peak_mb": max(r[2] for r in rs),
                "exit": max(r[3] for r in rs), "stderr": rs[-1][4], "runs": len(rs)}

    return summary(runs["ours"]), summary(runs["peer"]) if runs["peer"] else None


def before(peer: dict[str, object] | None, ours: dict[str, object]) -> str:
    """The peer column for a whole command run from --peer-src: its figures and the ratio."""
    if peer is None:
        return ""
    return f"before {peer['seconds']:.2f} s ({peer['cpu']:.2f} cpu, {peer['cpu'] / ours['cpu']:.2f}x)"  # type: ignore[operator]


def fmt(r: dict[str, object]) -> str:
    return f"{r['seconds']:.2f} s ({r['cpu']:.2f} cpu) {r['peak_mb']:.0f} MB"


def shows_progress(args: list[str]) -> bool:
    """Run a command with a terminal as stderr (as a user would see it): did a bar appear?"""
    master, slave = pty.openpty()
    seen = []

    def drain() -> None:
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                return
            if not chunk:
                return
            seen.append(chunk)

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    subprocess.run(args, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    reader.join(timeout=2)
    os.close(master)
    text = b"".join(seen).decode(errors="replace")
    return ("%" in text and "reading" in text) or "reducts" in text


def best_of(fn, repeat: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def median_of(fn, repeat: int) -> tuple[float, float, object]:  # type: ignore[no-untyped-def]
    """Median wall and CPU time (all threads of this process) of the calls."""
    times, cpus, out = [], [], None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    return statistics.median(times), statistics.median(cpus), out


def child_peak(n: int, m: int) -> dict[str, float]:
    code = (
        "import json, resource, time, sys; sys.path.insert(0, 'benchmarks');"
        "from bench_roughsets import random_table; from roughnav.roughsets import greedy_reduct;"
        f"t = random_table({n}, {m}); greedy_reduct(random_table(200, 5));"
        "s = time.perf_counter(); r = greedy_reduct(t); e = time.perf_counter() - s;"
        "peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024;"
        "print(json.dumps({'seconds': e, 'peak_mb': peak,"
        " 'size': len(r)}))"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT)
    return json.loads(res.stdout.strip().splitlines()[-1])


#: The packages whose import time the start-up line shows ("-": not imported at all).
IMPORTS = ("click", "numpy", "numba", "pyarrow", "pyarrow.csv", "pyarrow.compute",
           "roughnav.roughsets", "gymnasium", "pandas", "matplotlib")


def import_breakdown(argv: list[str]) -> str:
    """Cumulative import time of each of IMPORTS in one run of ``argv`` (a ``python -m`` command)
    under ``python -X importtime``: where the command's start-up goes."""
    res = subprocess.run([argv[0], "-X", "importtime", *argv[1:]], capture_output=True, text=True)
    first: dict[str, int] = {}
    for line in res.stderr.splitlines():
        if line.startswith("import time:") and line.count("|") == 2:
            _, cumulative, name = line.split("|")
            if cumulative.strip().isdigit():
                first.setdefault(name.strip(), int(cumulative))
    return ", ".join(f"{m} {first[m] / 1000:.0f}" if m in first else f"{m} -" for m in IMPORTS)


def byte_compile(peer_src: Path | None) -> str:
    """Byte-compile roughnav's sources (ours and the peer's) as ``pip install`` does, so that a
    whole command is timed as an installed copy runs. An editable checkout compiles them on
    first import, unless PYTHONDONTWRITEBYTECODE is set; then every command would compile its
    ~10,000 lines again (about 0.1 s), which no installed copy does."""
    folders = [Path(roughnav.__file__).parent]
    if peer_src is not None:
        folders.append(peer_src / "roughnav")
    for folder in folders:
        compileall.compile_dir(folder, quiet=1)
    unset = "" if not os.environ.get("PYTHONDONTWRITEBYTECODE") else " (PYTHONDONTWRITEBYTECODE is set here)"
    return f"sources byte-compiled as pip install does{unset}: {', '.join(map(str, folders))}"


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def row(case: str, ours: str, peer: str, goal: str, ok: bool | None) -> None:
    mark = "" if ok is None else verdict(ok)
    print(f"{case:<46}{ours:>30}  {peer:>38}  {goal:<18}{mark}")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--quick", action="store_true",
                    help="skip the slow peers and the 10^7-row table")
    ap.add_argument("--repeat", type=int, default=5, help="runs per whole command (median)")
    ap.add_argument("--keep", type=Path, help="write the tables here and keep them")
    ap.add_argument("--peer-src", type=Path,
                    help="another checkout's src folder (e.g. `git archive main src | tar -x`): "
                    "the start-up, 5,000 x 15, 100,000 x 20 and reading commands also run from it, "
                    "interleaved with ours, as 'before'")
    ap.add_argument("--only-commands", action="store_true",
                    help="whole commands only (no library calls)")
    args = ap.parse_args()
    folder = args.keep or Path(tempfile.mkdtemp(prefix="bench_roughsets_"))
    folder.mkdir(parents=True, exist_ok=True)

    files = {}
    for n, m, name in ((5_000, 15, "t5000x15.csv"), (100_000, 20, "t100kx20.csv"),
                       (1_000_000, 20, "t1Mx20.csv"), (10_000_000, 4, "t10Mx5.csv")):
        if args.quick and n == 10_000_000:
            continue
        p = folder / name
        if not p.exists():
            write_csv(p, *random_codes(n, m), [f"a{j}" for j in range(m)] + ["d"])
        files[name] = p
    mx, md = mushroom_like()
    files["mushroom_like.csv"] = folder / "mushroom_like.csv"
    write_csv(files["mushroom_like.csv"], mx, md, [f"m{j}" for j in range(mx.shape[1])] + ["class"])

    compiled = byte_compile(args.peer_src)
    greedy_reduct(random_table(200, 5))  # compile / load the numba cache first
    induce_rules(random_table(200, 5), "possible")
    subprocess.run([*ROUGHNAV, "reduce", "--paper"], capture_output=True, check=True)
    print(f"roughnav rough-set engine benchmark ({os.cpu_count()} cores; tables in {folder})")
    print(f"load average before: {os.getloadavg()[0]:.1f} (a shared machine inflates wall times)")
    print(compiled)
    print(f"{'case':<46}{'roughnav':>30}  {'peer (same run)':>38}  {'goal':<18}")
    rep = args.repeat

    # ---------------------------------------------------------------- whole commands
    print("whole commands (subprocess, start-up included; median of runs, peak resident memory)")
    peer_src = args.peer_src
    for label, argv in (("reduce --paper", [*ROUGHNAV, "reduce", "--paper"]),
                        ("python -c 'import roughnav'", [sys.executable, "-c", "import roughnav"]),
                        ("roughnav --help", [*ROUGHNAV, "--help"])):
        r, p = command(argv, rep, peer_src)
        row(f"  start-up: {label}", fmt(r), before(p, r), "", None)
    greedy5 = [*ROUGHNAV, "reduce", str(files["t5000x15.csv"]), "-d", "d", "--search", "greedy",
               "--json"]
    print("      imports of the greedy 5,000 x 15 command (python -X importtime, cumulative ms): "
          + import_breakdown(greedy5))
    cases = [
        ("greedy reduct + rules, 5,000 x 15", ["t5000x15.csv", "--search", "greedy"], 1.0, None),
        ("all reducts + core + rules, 5,000 x 15", ["t5000x15.csv", "--search", "exact"], 1.5, None),
        ("greedy reduct, 1,000,000 x 20 (no rules)", ["t1Mx20.csv", "--search", "greedy"], 8.0, 2048),
        ("greedy reduct + rules, 100,000 x 20", ["t100kx20.csv", "--search", "greedy"], 15.0, None),
    ]
    if not args.quick:
        cases.append(("greedy reduct, 10^7 x 5 (no rules)", ["t10Mx5.csv", "--search", "greedy"],
                      None, None))
    for label, (fname, *opts), goal_s, goal_mb in cases:
        argv = [*ROUGHNAV, "reduce", str(files[fname]), "-d", "d", *opts, "--json"]
        beside_peer = "5,000" in label or "100,000" in label  # the quick ones, run from both
        r, p = command(argv, rep if beside_peer else 1, peer_src if beside_peer else None)
        ok = r["exit"] == 0 and (goal_s is None or r["seconds"] <= goal_s) and (
            goal_mb is None or r["peak_mb"] <= goal_mb)
        goal = "" if goal_s is None else f"<= {goal_s:g} s" + (f", {goal_mb / 1024:g} GB" if goal_mb else "")
        peer_col = before(p, r)
        if r["exit"] != 0:
            peer_col = f"exit {r['exit']}" + (f"; {peer_col}" if peer_col else "")
        row("  " + label, fmt(r), peer_col, goal, ok if goal else None)
        if r["exit"] != 0:
            print(f"      {r['stderr'][-200:]}")
    read_code = ("import sys; from roughnav.roughsets import DecisionTable; "
                 "DecisionTable.from_file(sys.argv[1], decision='d')")
    r, p = command([sys.executable, "-c", read_code, str(files["t1Mx20.csv"])], rep, peer_src)
    ok = r["exit"] == 0 and r["seconds"] <= 2 and r["peak_mb"] <= 1024
    row("  read 1,000,000 x 21 integers (python -c)", fmt(r), before(p, r), "<= 2 s, 1 GB", ok)
    if not args.quick:
        argv = [*ROUGHNAV, "reduce", str(files["t10Mx5.csv"]), "-d", "d", "--search", "greedy"]
        row("  progress bar on a terminal, 10^7 x 5", "shown" if shows_progress(argv) else "NOT shown",
            "", "shown", shows_progress(argv))

    if args.only_commands:
        return
    # ---------------------------------------------------------------- library calls
    print("library calls (this process; best or median of repeats)")
    t5 = random_table(5000, 15)
    x5, d5 = np.asarray(t5.codes), np.asarray(t5.dcodes)
    g_ours, red = best_of(lambda: greedy_reduct(t5), 7)
    g_base, _ = best_of(lambda: numpy_greedy(x5, d5), 3)
    assert is_reduct(t5, red)  # type: ignore[arg-type]
    row("  greedy reduct 5,000 x 15", f"{g_ours * 1e3:.1f} ms",
        f"numpy {g_base * 1e3:.0f} ms ({g_base / g_ours:.0f}x)", "<= 10 ms", g_ours <= 0.010)

    a_ours, reds = best_of(lambda: (all_reducts(t5), core(t5)), 3)
    ours_set = {tuple(sorted(int(n[1:]) for n in r)) for r in reds[0]}  # type: ignore[index]
    if args.quick:
        row("  all reducts + core 5,000 x 15", f"{a_ours:.3f} s", "-", "<= 5 s", a_ours <= 5)
    else:
        a_base, base = best_of(lambda: exhaustive_reducts(x5, d5), 1)
        assert ours_set == set(base), "all_reducts disagrees with the exhaustive baseline"  # type: ignore[arg-type]
        row("  all reducts + core 5,000 x 15", f"{a_ours:.3f} s",
            f"exhaustive {a_base:.1f} s ({a_base / a_ours:.0f}x)", "<= 5 s", a_ours <= 5)

    r_ours, r_cpu, rules = median_of(lambda: induce_rules(t5, "possible", red), 5)
    if args.quick:
        peer = "-"
    else:
        sys.path.insert(0, str(ROOT))
        from tests.roughsets.reference_rules import reference_induce_rules

        r_old, old = best_of(lambda: reference_induce_rules(t5, "possible", red), 1)
        assert old.to_dict() == rules.to_dict(), "rules differ from the previous implementation"  # type: ignore[union-attr]
        peer = f"previous {r_old:.1f} s ({r_old / r_ours:.0f}x)"
    row(f"  rules 5,000 x 15 ({len(rules)} rules, greedy reduct)",  # type: ignore[arg-type]
        f"{r_ours:.3f} s ({r_cpu:.2f} cpu)", peer,
        "<= 0.3 s", r_ours <= 0.3)

    t100 = random_table(100_000, 20)
    red100 = greedy_reduct(t100)
    t0 = time.perf_counter()
    try:
        n100 = len(induce_rules(t100, "possible", red100))
        out100 = f"{time.perf_counter() - t0:.2f} s"
        ok100 = time.perf_counter() - t0 <= 10
    except SearchLimitError as err:
        out100 = f"stopped {time.perf_counter() - t0:.2f} s"
        ok100, n100 = False, str(err)  # why, in numbers: benchmarks/rule_cliff.py
    row("  rules 100,000 x 20 (greedy reduct)", out100, "", "<= 10 s", ok100)
    if not ok100:
        print(f"      {n100}")

    tm = DecisionTable.from_arrays(mx, md)
    induce_rules(DecisionTable.from_arrays(mx[:50], md[:50]), "certain")
    m_ours, m_cpu, mrules = median_of(lambda: induce_rules(tm, "certain"), 3)
    row("  rules mushroom-like 8,124 x 22, all attributes", f"{m_ours:.2f} s ({m_cpu:.2f} cpu)",
        f"{len(mrules)} rules", "<= 2 s", m_ours <= 2)  # type: ignore[arg-type]

    big = child_peak(1_000_000, 20)
    peer = "-"
    if not args.quick:
        t1m = random_table(1_000_000, 20)
        b1m, _ = best_of(lambda: numpy_greedy(np.asarray(t1m.codes), np.asarray(t1m.dcodes)), 1)
        peer = f"numpy {b1m:.0f} s ({b1m / big['seconds']:.0f}x)"
        del t1m
    row("  greedy reduct 1,000,000 x 20 (child)", f"{big['seconds']:.2f} s {big['peak_mb']:.0f} MB",
        peer, "<= 5 s, 2 GB", big["seconds"] <= 5 and big["peak_mb"] <= 2048)
    print(f"(this process peak: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
