"""How many generated inputs each user-file loader survived (issue 5, "every input fuzzed").

Each target gets N hypothesis-generated inputs (truncated, garbled, wrongly typed, huge and
NaN-laden variants of a valid file, and random bytes). Surviving means: the file either loads or
is refused with the project's own one-line error naming the file; any other exception fails.

    python benchmarks/fuzz_report.py [--examples 2000]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections import Counter
from pathlib import Path

from hypothesis import HealthCheck, given, settings

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.fuzz.targets import TARGETS, check_one


def survive(strategy, loader, filename: str, examples: int) -> tuple[Counter[str], str | None]:  # type: ignore[no-untyped-def]
    counts: Counter[str] = Counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / filename

        @settings(
            max_examples=examples, suppress_health_check=list(HealthCheck), database=None, deadline=None
        )
        @given(strategy())
        def run(data: bytes) -> None:
            try:
                counts[check_one(loader, path, data)] += 1
            except Exception:
                counts["crashed"] += 1
                raise

        try:
            run()
        except Exception as err:  # report, keep going
            return counts, f"{type(err).__name__}: {err}"
    return counts, None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--examples", type=int, default=2000)
    args = ap.parse_args()
    print(f"{'target':<26}{'inputs':>8}{'loaded':>8}{'refused':>9}{'crashed':>9}")
    failed = False
    for name, (strategy, loader, filename) in TARGETS.items():
        counts, error = survive(strategy, loader, filename, args.examples)
        if error:
            failed = True
            print(f"  {name}: {error}")
        total = sum(counts.values())
        print(f"{name:<26}{total:>8}{counts['ok']:>8}{counts['refused']:>9}{counts['crashed']:>9}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
