"""Run ``roughnav discretize`` on a Parquet file, and the same through the API, again and again in
fresh processes, and count the runs that did not exit 0 (issue 25, item 9: Arrow's dataset
scanner aborted a few finished runs in a hundred at exit, "terminate called without an active
exception", exit 134).

    python benchmarks/parquet_exit_loop.py [RUNS]     (default 500; half CLI, half API)
"""

from __future__ import annotations

import collections
import subprocess
import sys
import tempfile
from pathlib import Path

API = """
import sys
from roughnav.roughsets import DecisionTable, Discretizer
t = DecisionTable.from_file(sys.argv[1], decision="D", discretizer=Discretizer("md_global"))
print(t)
"""


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 500
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "ok.parquet"
        rng = np.random.default_rng(0)
        n = 5000
        pq.write_table(pa.table({"a": rng.normal(size=n), "b": rng.choice(["x", "y", "z"], n),
                                 "c": rng.normal(size=n), "D": rng.choice(["p", "q"], n)}),
                       path, row_group_size=500)
        codes: collections.Counter[int] = collections.Counter()
        aborts = []
        for i in range(runs):
            cmd = ([sys.executable, "-m", "roughnav", "discretize", str(path), "-d", "D"]
                   if i % 2 == 0 else [sys.executable, "-c", API, str(path)])
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
            codes[res.returncode] += 1
            if res.returncode != 0:
                aborts.append(res.stderr.strip().splitlines()[-1:] or [""])
        print(f"{runs} runs ({(runs + 1) // 2} CLI, {runs // 2} API): exit codes "
              f"{dict(sorted(codes.items()))}")
        for a in aborts[:5]:
            print("  ", a[0])


if __name__ == "__main__":
    main()
