"""Speed of the rough-set engine against simple baselines run in the same process.

Random tables, values 0..3 and a decision 0..2 (seeded): 5,000 × 15, 100,000 × 20, 1,000,000 × 20.

* one greedy reduct (roughnav) vs a plain numpy greedy (forward selection on γ with np.unique,
  then backward elimination: the "~100-line numpy greedy" of issue 2);
* all reducts and the core of 5,000 × 15 vs exhaustive subset search (every subset checked with
  numpy for POS preservation, minimal ones kept);
* peak memory of the 1,000,000 × 20 greedy reduct, measured in a child process.

Goals (issue 2): greedy 5,000 × 15 ≤ 10 ms; greedy 1,000,000 × 20 ≤ 5 s with peak memory ≤ 2 GB;
all reducts + core of 5,000 × 15 ≤ 5 s. R RoughSets 1.3-8 measured on 5,000 × 15 (issue 2): greedy
0.74–1.0 s, the discernibility matrix alone 117 s and 4.3 GB.

    python benchmarks/bench_roughsets.py [--quick]
"""

from __future__ import annotations

import argparse
import itertools
import json
import resource
import subprocess
import sys
import time

import numpy as np

from roughnav.roughsets import DecisionTable, all_reducts, core, greedy_reduct, is_reduct


def random_table(n: int, m: int, seed: int = 0) -> DecisionTable:
    rng = np.random.default_rng(seed)
    return DecisionTable.from_arrays(rng.integers(0, 4, size=(n, m)), rng.integers(0, 3, size=n))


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
def best_of(fn, repeat: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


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
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--quick", action="store_true", help="skip the slow baselines of the large tables"
    )
    args = ap.parse_args()

    greedy_reduct(random_table(200, 5))  # compile / load the numba cache first
    print("roughnav rough-set engine benchmark (best of repeats; single process)")
    print(f"{'case':<34}{'roughnav':>12}{'baseline':>12}{'ratio':>9}  goal")

    t5 = random_table(5000, 15)
    x5, d5 = np.asarray(t5.codes), np.asarray(t5.dcodes)
    g_ours, red = best_of(lambda: greedy_reduct(t5), 7)
    g_base, _ = best_of(lambda: numpy_greedy(x5, d5), 3)
    assert is_reduct(t5, red)  # type: ignore[arg-type]
    print(
        f"{'greedy reduct 5,000 x 15':<34}{g_ours * 1e3:>10.1f}ms{g_base * 1e3:>10.1f}ms"
        f"{g_base / g_ours:>8.1f}x  <= 10 ms: {verdict(g_ours <= 0.010)} (R: 740-1000 ms)"
    )

    a_ours, reds = best_of(lambda: (all_reducts(t5), core(t5)), 3)
    t0 = time.perf_counter()
    base = exhaustive_reducts(x5, d5)
    a_base = time.perf_counter() - t0
    ours_set = {tuple(sorted(int(n[1:]) for n in r)) for r in reds[0]}  # type: ignore[index]
    assert ours_set == set(base), "all_reducts disagrees with the exhaustive baseline"
    print(
        f"{'all reducts + core 5,000 x 15':<34}{a_ours:>11.3f}s{a_base:>11.3f}s{a_base / a_ours:>8.1f}x"
        f"  <= 5 s: {verdict(a_ours <= 5)} ({len(ours_set)} reducts, equal to baseline)"
    )

    t100 = random_table(100_000, 20)
    g100, _ = best_of(lambda: greedy_reduct(t100), 3)
    if args.quick:
        print(f"{'greedy reduct 100,000 x 20':<34}{g100:>11.3f}s{'-':>12}{'-':>9}")
    else:
        b100, _ = best_of(lambda: numpy_greedy(np.asarray(t100.codes), np.asarray(t100.dcodes)), 1)
        print(f"{'greedy reduct 100,000 x 20':<34}{g100:>11.3f}s{b100:>11.3f}s{b100 / g100:>8.1f}x")

    big = child_peak(1_000_000, 20)
    line = f"{'greedy reduct 1,000,000 x 20':<34}{big['seconds']:>11.3f}s"
    if args.quick:
        line += f"{'-':>12}{'-':>9}"
    else:
        t1m = random_table(1_000_000, 20)
        b1m, _ = best_of(lambda: numpy_greedy(np.asarray(t1m.codes), np.asarray(t1m.dcodes)), 1)
        line += f"{b1m:>11.3f}s{b1m / big['seconds']:>8.1f}x"
    print(line + f"  <= 5 s: {verdict(big['seconds'] <= 5)}")
    print(
        f"{'  peak memory (child process)':<34}{big['peak_mb']:>10.0f}MB{'':>21}"
        f"  <= 2048 MB: {verdict(big['peak_mb'] <= 2048)}"
    )
    print(
        f"(this process peak: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB)"
    )


if __name__ == "__main__":
    main()
