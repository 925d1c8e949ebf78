"""Wide tables: the rough-set engine's library calls on short, very wide tables and past 63
attributes, each beside the code path it replaced, run in the same process.

* core and greedy reduct of random 20 × 10,000 and 20 × 100,000 tables (values 0..3, decision
  0..2, seeded): the core from single-attribute discernibility entries vs the core by removal
  (m passes over the table, earlier releases' only way; at 100,000 columns it is not run, only
  extrapolated from 10,000 by its O(m²) cost);
* all reducts of a random one-word table (25 attributes) by MMCS vs earlier releases' Berge;
* a promoters-shaped table (106 × 57, 4 values, 2 classes) and an audiology-shaped one (200 × 69
  sparse binary, 24 classes) under a 5 s time limit: what the partial outcome holds.

Whole-command timings (`roughnav reduce` on a CSV file) come with the command-line wiring.

    python benchmarks/bench_wide.py
"""

from __future__ import annotations

import time

import numpy as np

from roughnav.roughsets import DecisionTable, core, greedy_reduct
from roughnav.roughsets.reducts import discernibility as disc
from roughnav.roughsets.reducts.search import _core_by_removal, search_reducts


def random_table(n: int, m: int, values: int = 4, classes: int = 3, seed: int = 0) -> DecisionTable:
    rng = np.random.default_rng(seed)
    return DecisionTable.from_arrays(
        rng.integers(0, values, size=(n, m)), rng.integers(0, classes, size=n)
    )


def timed(fn):  # type: ignore[no-untyped-def]
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def berge_reducts(t: DecisionTable) -> int:
    _, masks = disc.entry_bitsets(t, "pos")
    return len(disc.minimal_hitting_sets_berge(disc.absorb_masks(masks), max_sets=10**7, deadline=None))


def main() -> None:
    # compile / load the numba cache first
    small = random_table(30, 70)
    core(small), greedy_reduct(small), search_reducts(random_table(30, 25), time_limit=5)
    print("roughnav wide-table benchmark (library calls, single process)")
    print(f"{'case':<44}{'roughnav':>11}{'earlier':>11}{'ratio':>9}")

    t10 = random_table(20, 10_000)
    g10, red10 = timed(lambda: greedy_reduct(t10))
    c10, core10 = timed(lambda: core(t10))
    o10, old10 = timed(lambda: _core_by_removal(t10, "pos"))
    assert core10 == old10
    print(f"{'greedy reduct 20 x 10,000':<44}{g10:>10.3f}s{'':>11}{'':>9}  {red10}")
    print(f"{'core 20 x 10,000':<44}{c10:>10.3f}s{o10:>10.3f}s{o10 / c10:>8.0f}x  {core10 or '∅'}")

    t100 = random_table(20, 100_000)
    g100, red100 = timed(lambda: greedy_reduct(t100))
    c100, core100 = timed(lambda: core(t100))
    o100 = o10 * 100  # O(m²): not run
    print(f"{'greedy reduct 20 x 100,000':<44}{g100:>10.3f}s{'':>11}{'':>9}  {red100}")
    print(
        f"{'core 20 x 100,000':<44}{c100:>10.3f}s{o100:>9.0f}s*{o100 / c100:>8.0f}x  "
        f"{core100 or '∅'}   (* extrapolated, not run)"
    )

    t25 = random_table(30, 25, values=3, classes=2, seed=5)
    a_new, out = timed(lambda: search_reducts(t25, time_limit=None, max_reducts=None))
    a_old, n_old = timed(lambda: berge_reducts(t25))
    assert out.complete and out.n_found == n_old
    print(
        f"{'all reducts 30 x 25 (' + str(n_old) + ' reducts)':<44}{a_new:>10.3f}s{a_old:>10.3f}s"
        f"{a_old / a_new:>8.0f}x"
    )

    rng = np.random.default_rng(11)
    sparse = (rng.random((200, 69)) < 0.04).astype(int)
    sparse[:, :4] = rng.integers(0, 3, size=(200, 4))
    audiology = DecisionTable.from_arrays(
        sparse, (sparse[:, 0] + 3 * sparse[:, 1] + 9 * sparse[:, 2] + sparse[:, 3]) % 24
    )
    for name, t in [
        ("promoters-shaped 106 x 57", random_table(106, 57, values=4, classes=2, seed=3)),
        ("audiology-shaped 200 x 69", audiology),
    ]:
        s, out = timed(lambda t=t: search_reducts(t, time_limit=5.0))
        print(
            f"{name + ', time limit 5 s':<44}{s:>10.3f}s  complete={out.complete} cut={out.cut} "
            f"found={out.n_found} core={out.core or '∅'} greedy={out.greedy}"
        )


if __name__ == "__main__":
    main()
