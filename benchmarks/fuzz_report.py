"""How many generated inputs each user-file loader survived (issue 5, "every input fuzzed").

Each target gets N hypothesis-generated inputs (truncated, garbled, wrongly typed, huge and
NaN-laden variants of a valid file, and random bytes). Surviving means: the file either loads or
is refused with the project's own one-line error naming the file; any other exception fails.
Then the command line that reads each kind of file gets N // 5 inputs (``--cli-examples``):
surviving means exit 0, or exit 2 with one line on stderr and nothing written.

    python benchmarks/fuzz_report.py [--examples 2000] [--cli-examples 400]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
from collections import Counter
from pathlib import Path

from hypothesis import HealthCheck, given, settings

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.fuzz.targets import CLI, TARGETS, check_cli, check_one


def survive(strategy, check, examples: int) -> tuple[Counter[str], str | None]:  # type: ignore[no-untyped-def]
    """Feed ``examples`` inputs to ``check(data) -> 'ok' | 'refused'``; count the outcomes."""
    counts: Counter[str] = Counter()

    @settings(
        max_examples=examples, suppress_health_check=list(HealthCheck), database=None, deadline=None
    )
    @given(strategy())
    def run(data: bytes) -> None:
        try:
            counts[check(data)] += 1
        except Exception:
            counts["crashed"] += 1
            raise

    try:
        run()
    except Exception as err:  # report, keep going
        return counts, " ".join(f"{type(err).__name__}: {err}".split())[:300]
    return counts, None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--examples", type=int, default=2000)
    ap.add_argument("--cli-examples", type=int, default=None, help="default: examples // 5")
    args = ap.parse_args()
    warnings.simplefilter("error")  # a warning is a second line on stderr: count it as a crash
    cli_examples = args.cli_examples if args.cli_examples is not None else max(1, args.examples // 5)
    failed = False
    header = f"| {'target':<34} | {'inputs':>6} | {'loaded':>6} | {'refused':>7} | {'crashed':>7} |"
    print(header)
    print("|" + "|".join("-" * (len(c) + 0) for c in header.split("|")[1:-1]) + "|")
    rows: list[tuple[str, Counter[str], str | None]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, (strategy, loader, filename) in TARGETS.items():
            path = Path(tmp) / filename
            counts, error = survive(strategy, lambda d, lo=loader, p=path: check_one(lo, p, d),
                                    args.examples)
            rows.append((f"loader: {name}", counts, error))
            _row(*rows[-1])
        for name in CLI:
            folder = Path(tmp) / f"cli-{len(rows)}"
            folder.mkdir()
            strategy = TARGETS[name][0]
            counts, error = survive(strategy, lambda d, n=name, f=folder: check_cli(n, f, d),
                                    cli_examples)
            rows.append((f"CLI: {CLI[name](Path('FILE'), Path('OUT'))[0]} <- {name}", counts, error))
            _row(*rows[-1])
    for label, _, error in rows:
        if error:
            failed = True
            print(f"  {label}: {error}")
    sys.exit(1 if failed else 0)


def _row(label: str, counts: Counter[str], error: str | None) -> None:
    total = sum(counts.values())
    print(f"| {label:<34} | {total:>6} | {counts['ok']:>6} | {counts['refused']:>7} | "
          f"{counts['crashed']:>7} |", flush=True)


if __name__ == "__main__":
    main()
