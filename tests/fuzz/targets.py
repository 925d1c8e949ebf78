"""Fuzz targets: every user-file loader, fed truncated, garbled, wrongly typed, huge and
NaN-laden inputs. Each target must either load or raise the project's own error (a
RoughnavError with a one-line message naming the file); anything else is a bug.

Shared by tests/fuzz/test_fuzz.py (a few hundred inputs per run) and
benchmarks/fuzz_report.py (many more, with a count of the inputs each target survived).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from hypothesis import strategies as st

from roughnav.errors import RoughnavError

GOOD_CSV = "U,Disgoal,Disleft,Disright,D\n1,0,1,1,0\n2,0,1,2,0\n3,3,2,1,4\n4,a,b,c,x\n"
GOOD_RULES = json.dumps(
    {
        "format": "roughnav-rules",
        "version": 1,
        "kind": "possible",
        "decision": "D",
        "attributes": ["Disleft", "Disright"],
        "domain": {"attributes": ["Disleft", "Disright"], "values": [[1, 1], [1, 2]]},
        "rules": [{"if": {"Disleft": 1}, "then": [1, 2], "support": 3}, {"if": {}, "then": [0]}],
    }
)
GOOD_WORLD = """name: w
arena: {width: 10.0, height: 8.0}
start: {x: 1.0, y: 1.0, heading: 45.0}
goal: {x: 9.0, y: 7.0, half_size: 0.3}
circles:
  - {x: 4.0, y: 4.0, r: 0.5}
walls:
  - {x1: 6.0, y1: 2.0, x2: 7.0, y2: 3.0}
"""

NASTY = [
    "",
    "nan",
    "NaN",
    "-nan",
    ".nan",
    "inf",
    "-inf",
    ".inf",
    "1e309",
    "-0",
    "0.5",
    "1.0",
    "9" * 400,
    "null",
    "~",
    "true",
    "[]",
    "{}",
    "\x00",
    "\ufeff",
    "é",
    "'",
    '"',
    ",",
    ";",
    "\t",
    "\n",
    "-1",
    "1e-320",
    "0x10",
    "1_000",
    "  7  ",
    "#",
    "&a",
    "*a",
    "!!python/object/apply:os.system ['true']",
]


def _mutations(good: str) -> st.SearchStrategy[str]:
    """Truncations, splices of nasty tokens, duplicated and dropped lines of a valid file."""
    lines = good.splitlines(keepends=True)
    truncated = st.integers(0, len(good)).map(lambda k: good[:k])
    spliced = st.tuples(st.integers(0, len(good)), st.integers(0, 12), st.sampled_from(NASTY)).map(
        lambda t: good[: t[0]] + t[2] + good[t[0] + t[1] :]
    )
    shuffled = st.lists(st.sampled_from(lines), max_size=2 * len(lines)).map("".join)
    garbage = st.text(max_size=300)
    return st.one_of(truncated, spliced, shuffled, garbage, st.just(good))


def csv_inputs() -> st.SearchStrategy[bytes]:
    text = st.one_of(
        _mutations(GOOD_CSV),
        st.lists(
            st.lists(st.sampled_from([*NASTY, "0", "1", "2", "x"]), min_size=1, max_size=5).map(",".join),
            min_size=1,
            max_size=8,
        ).map("\n".join),
    )
    raw = st.binary(max_size=200)
    return st.one_of(text.map(lambda s: s.encode("utf-8", "surrogatepass")), raw)


def _json_values() -> st.SearchStrategy[object]:
    leaves = st.one_of(
        st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True), st.text(max_size=8)
    )
    return st.recursive(
        leaves,
        lambda kids: st.one_of(
            st.lists(kids, max_size=4), st.dictionaries(st.text(max_size=8), kids, max_size=4)
        ),
        max_leaves=20,
    )


def rules_inputs() -> st.SearchStrategy[bytes]:
    good = json.loads(GOOD_RULES)
    keys = list(good)
    wrong_typed = st.tuples(st.sampled_from(keys), _json_values()).map(
        lambda kv: json.dumps({**good, kv[0]: kv[1]})
    )
    rule_typed = st.tuples(st.sampled_from(["if", "then", "support"]), _json_values()).map(
        lambda kv: json.dumps({**good, "rules": [{**good["rules"][0], kv[0]: kv[1]}]})
    )
    random_json = _json_values().map(json.dumps)
    text = st.one_of(_mutations(GOOD_RULES), wrong_typed, rule_typed, random_json)
    return st.one_of(text.map(lambda s: s.encode("utf-8", "surrogatepass")), st.binary(max_size=200))


def world_inputs() -> st.SearchStrategy[bytes]:
    fields = ["arena", "start", "goal", "circles", "walls", "name", "x", "y", "r", "width", "half_size"]
    yaml_value = st.one_of(
        st.sampled_from(NASTY),
        st.floats(allow_nan=True).map(repr),
        st.integers().map(str),
        st.just("[1, 2]"),
        st.just("{a: 1}"),
        st.just("-5"),
        st.just("1e308"),
    )
    retyped = st.tuples(st.sampled_from(fields), yaml_value).map(
        lambda kv: (
            "\n".join(
                (ln.split(":")[0] + ": " + kv[1]) if ln.strip().startswith(kv[0] + ":") else ln
                for ln in GOOD_WORLD.splitlines()
            )
            + "\n"
        )
    )
    field_swap = st.tuples(st.sampled_from(fields), yaml_value).map(
        lambda kv: GOOD_WORLD.replace(f"{kv[0]}: ", f"{kv[0]}: {kv[1]} #", 1)
    )
    text = st.one_of(_mutations(GOOD_WORLD), retyped, field_swap)
    return st.one_of(text.map(lambda s: s.encode("utf-8", "surrogatepass")), st.binary(max_size=200))


def _load_csv(path: Path) -> None:
    from roughnav.roughsets import DecisionTable

    DecisionTable.from_csv(path, decision="D")


def _load_rules(path: Path) -> None:
    from roughnav.roughsets import RuleSet

    RuleSet.from_json(path)


def _load_world(path: Path) -> None:
    from roughnav.sim.world import load_world

    load_world(path)


TARGETS: dict[str, tuple[Callable[[], st.SearchStrategy[bytes]], Callable[[Path], None], str]] = {
    "decision-table CSV": (csv_inputs, _load_csv, "t.csv"),
    "rule file (JSON)": (rules_inputs, _load_rules, "r.json"),
    "world file (YAML)": (world_inputs, _load_world, "w.yaml"),
}


def check_one(loader: Callable[[Path], None], path: Path, data: bytes) -> str:
    """Write ``data`` to ``path`` and load it: 'ok' or 'refused'; any other exception propagates."""
    path.write_bytes(data)
    try:
        loader(path)
    except RoughnavError as err:
        msg = str(err)
        assert "\n" not in msg, f"multi-line message: {msg!r}"
        assert str(path) in msg or path.name in msg, f"message does not name the file: {msg!r}"
        return "refused"
    return "ok"
