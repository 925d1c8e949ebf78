"""Fuzz targets: every user-file loader, fed truncated, garbled, wrongly typed, huge and
NaN-laden inputs. Each target must either load or raise the project's own error (a
RoughnavError with a one-line message naming the file); anything else is a bug.

Shared by tests/fuzz/test_fuzz.py (a few hundred inputs per run) and
benchmarks/fuzz_report.py (many more, with a count of the inputs each target survived).
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import zipfile
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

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


GOOD_CONFIG = """seeds: 3
simple_cycles: 20
complex_cycles: 30
methods: [qlearning, hybrid]
rules: paper
shield_domain: values
transfer_schedule: continue
last: 10
learner: {alpha: 0.4, gamma: 0.9, temperature: 4.0, temperature_decay: 0.98, bootstrap: all}
sim: {d_s: 0.3, noise_std: 0.02, max_steps: 400}
"""

#: YAML scalars and structures that are wrong for some key: nasty tokens, every kind of number,
#: tags of the full loader (refused by the safe one), binary and timestamps (accepted by it),
#: anchors and aliases, huge and deep values
YAML_VALUES = [
    *NASTY,
    "-1", "0", "3", "2.5", "1.0e309", "-1.0e309", "9" * 30, "-" + "9" * 400, "1e3", "0o17",
    "[]", "[1, 2]", "[qlearning, qlearning]", "[sarsa]", "{}", "{alpha: 1}", "yes", "no", "on",
    "2001-12-14", "2001-12-14t21:59:43.10-05:00", "!!binary aGVsbG8=", "!!set {a, b}",
    "!!python/object/apply:os.system ['true']", "!!python/name:os.system", "!!float 'nan'",
    "!!int '0x1F'", "!!str 5", "&x [*x]", "&x {a: *x}", "'" + "a" * 5000 + "'",
    "[" * 300 + "]" * 300, "{a: " * 200 + "1" + "}" * 200,
]


def _yaml_map(mapping: dict[str, str]) -> str:
    return "{" + ", ".join(f"{k}: {v}" for k, v in mapping.items()) + "}"


BILLION_LAUGHS = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{b}: &{b} [*{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}, *{a}]\n"
    for a, b in zip("abcdefgh", "bcdefghi", strict=True)) + "seeds: *i\n"


def config_inputs() -> st.SearchStrategy[bytes]:
    from roughnav.agents.qlearning import QLearningConfig
    from roughnav.experiments.config import ExperimentConfig
    from roughnav.sim.config import SimConfig

    good = [ln.split(":", 1) for ln in GOOD_CONFIG.splitlines()]
    top = [f.name for f in fields(ExperimentConfig)]
    value = st.one_of(st.sampled_from(YAML_VALUES), st.floats(allow_nan=True).map(repr),
                      st.integers().map(str), _json_values().map(json.dumps))
    # one top-level key set to a wrong value, the others as in the valid file
    retyped = st.tuples(st.sampled_from(top), value).map(
        lambda kv: "".join(f"{k}:{v}\n" for k, v in good if k != kv[0]) + f"{kv[0]}: {kv[1]}\n")
    # one field of learner: or sim: set to a wrong value
    nested = st.one_of(
        st.tuples(st.just("learner"), st.sampled_from([f.name for f in fields(QLearningConfig)]),
                  value),
        st.tuples(st.just("sim"), st.sampled_from([f.name for f in fields(SimConfig)]), value),
        st.tuples(st.sampled_from(["learner", "sim"]), st.sampled_from(["bogus", "1", "''"]),
                  value),
    ).map(lambda t: f"seeds: 2\n{t[0]}: {_yaml_map({t[1]: t[2]})}\n")
    shapes = st.sampled_from([
        BILLION_LAUGHS, "[1, 2, 3]\n", "just text\n", "--- {seeds: 1}\n--- {seeds: 2}\n",
        "? [1, 2]\n: 3\n", "seeds: 1\nseeds: 2\n", "{" * 5000 + "}" * 5000, "[" * 20000,
        "x: " + "[" * 3000 + "]" * 3000 + "\n", "# only a comment\n", "~\n", "",
        "seeds: &s 3\nlast: *s\n", "\ufeffseeds: 3\n", "seeds: 3\x00\n",
    ])
    text = st.one_of(_mutations(GOOD_CONFIG), retyped, nested, shapes,
                     _json_values().map(json.dumps))
    return st.one_of(text.map(lambda s: s.encode("utf-8", "surrogatepass")), st.binary(max_size=200))


# ------------------------------------------------------------------------------------------------
# saved Q-tables (.npz)
# ------------------------------------------------------------------------------------------------
Q_SHAPES = [(256, 6), (256, 5), (256, 6), (10, 6), (6, 256), (256, 7), (256, 6, 1), (1, 256, 6),
            (), (0,), (256,), (0, 6), (1536,)]
Q_DTYPES = ["<f8", "<f8", ">f8", "<f4", "<f2", "<i8", "<u1", "|b1", "<c16", "<U3", "|S2",
            "<M8[s]", "<m8[s]", [("a", "<f8"), ("b", "<i4")]]
#: a pickle stream, written out by hand (nothing here imports pickle): the int 1
RAW_PICKLE = b"\x80\x04K\x01."
#: the classic malicious pickle (would run ``os.system('true')`` if unpickled)
EVIL_PICKLE = b"cos\nsystem\n(S'true'\ntR."


def _npy(header: str, data: bytes = b"") -> bytes:
    """A .npy file with a hand-written header (version 1.0)."""
    h = header.encode("latin1")
    h += b" " * (63 - (10 + len(h)) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(h).to_bytes(2, "little") + h + data


def _zip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return buf.getvalue()


def _savez(arrays: dict[str, np.ndarray], compressed: bool) -> bytes:
    buf = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buf, **arrays)  # type: ignore[operator]
    return buf.getvalue()


def _q_arrays() -> st.SearchStrategy[np.ndarray]:
    def elements(dtype: object) -> st.SearchStrategy[object] | None:
        kind = np.dtype(dtype).kind  # type: ignore[call-overload]
        if kind == "f":
            return st.floats(allow_nan=True, allow_infinity=True,
                             width=8 * np.dtype(dtype).itemsize)  # type: ignore[call-overload]
        return None  # hypothesis' default for the dtype

    typed = st.tuples(st.sampled_from(Q_DTYPES), st.sampled_from(Q_SHAPES)).flatmap(
        lambda t: hnp.arrays(np.dtype(t[0]), t[1], elements=elements(t[0])))  # type: ignore[call-overload]
    finite = st.sampled_from([(256, 6), (256, 5)]).flatmap(
        lambda shape: hnp.arrays(np.float64, shape, elements=st.floats(-1e308, 1e308)))
    objects = st.sampled_from([(256, 6), (3,)]).map(
        lambda shape: np.full(shape, 0.5, dtype=object))  # saved as a pickle inside the npz
    return st.one_of(typed, finite, objects)


def q_table_inputs() -> st.SearchStrategy[bytes]:
    key = st.sampled_from(["q_table", "q_table", "q_table", "Q", "table", "q_table.npy"])
    extra = st.dictionaries(st.sampled_from(["columns", "other"]), _q_arrays(), max_size=1)
    saved = st.tuples(key, _q_arrays(), extra, st.booleans()).map(
        lambda t: _savez({**t[2], t[0]: t[1]}, t[3]))
    plain_npy = _q_arrays().map(lambda a: _npy_of(a))  # a .npy, not an .npz
    headers = st.sampled_from([
        "{'descr': '<f8', 'fortran_order': False, 'shape': (10**12, 6), }",
        "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000, 6), }",
        "{'descr': '<f8', 'fortran_order': False, 'shape': (256, 6), }",
        "{'descr': '|O', 'fortran_order': False, 'shape': (256, 6), }",
        "{'descr': '<f8', 'fortran_order': False, 'shape': (-1, 6), }",
        "{'descr': 'nonsense', 'fortran_order': False, 'shape': (256, 6), }",
        "{'descr': '<f8', 'shape': (256, 6), }", "{'descr': '<f8', 'fortran_order': 3, 'shape': 7}",
        "__import__('os').system('true')", "", "{",
    ])
    tampered = st.tuples(headers, st.binary(max_size=64)).map(
        lambda t: _zip({"q_table.npy": _npy(t[0], t[1])}))
    not_npz = st.one_of(
        st.binary(max_size=300).map(lambda b: _zip({"q_table.npy": b})),
        st.text(max_size=50).map(lambda t: _zip({"q_table.txt": t.encode("utf-8", "surrogatepass")})),
        st.just(_zip({})),
        st.just(_zip({"q_table.npy": RAW_PICKLE})),
        st.just(_zip({"q_table.npy": EVIL_PICKLE})),
        st.sampled_from([RAW_PICKLE, EVIL_PICKLE, b"", b"PK\x03\x04", b"PK\x05\x06" + bytes(18),
                         b"\x93NUMPY"]),
        st.binary(max_size=300),
    )
    whole = st.one_of(saved, plain_npy, tampered, not_npz)

    def damage(t: tuple[bytes, int, int, int]) -> bytes:
        data, how, at, byte = t
        if not data or how == 0:
            return data
        at %= len(data)
        if how == 1:  # truncated
            return data[:at]
        if how == 2:  # one byte changed
            return data[:at] + bytes([byte]) + data[at + 1:]
        return data + bytes([byte]) * at  # garbage appended

    return st.tuples(whole, st.integers(0, 3), st.integers(0, 2**31), st.integers(0, 255)).map(damage)


def _npy_of(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=True)  # object arrays: a pickle inside the .npy
    return buf.getvalue()


def _load_config(path: Path) -> None:
    from roughnav.cli.reproduce import experiment_config

    experiment_config(str(path))


def _load_q_table(path: Path) -> None:
    from roughnav.experiments.runs import load_q_file

    q = load_q_file(path)
    assert q.shape == (256, 6) and q.dtype == np.float64 and np.isfinite(q).all()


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
    "config file (YAML)": (config_inputs, _load_config, "c.yaml"),
    "saved Q-table (.npz)": (q_table_inputs, _load_q_table, "q.npz"),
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


#: the command lines that read each kind of file (``f``: the file, ``out``: where to write)
CLI: dict[str, Callable[[Path, Path], list[str]]] = {
    "decision-table CSV": lambda f, out: ["reduce", str(f), "--decision", "D", "--out", str(out)],
    "world file (YAML)": lambda f, out: ["world", "show", str(f), "--out", str(out)],
    # train's --out is a folder; one cycle, so that an input that is valid is quick to run
    "config file (YAML)": lambda f, out: ["train", "--config", str(f), "--cycles", "1",
                                          "--out", str(out)],
    "saved Q-table (.npz)": lambda f, out: ["train", "--q-init", str(f), "--cycles", "1",
                                            "--out", str(out)],
}

#: output names other than "out.file" (``world show --out`` takes only .png, .svg or .pdf)
CLI_OUT = {"world file (YAML)": "out.png"}


def check_cli(name: str, folder: Path, data: bytes) -> str:
    """Run the command line of target ``name`` on ``data``: 'ok' (exit 0) or 'refused' (exit 2,
    one line ``roughnav: error: ...`` on stderr, nothing written: no output, no temporary).
    Anything else fails an assertion or propagates."""
    from roughnav.cli import main

    _, _, filename = TARGETS[name]
    path, out = folder / filename, folder / CLI_OUT.get(name, "out.file")
    path.write_bytes(data)
    if out.is_dir():
        shutil.rmtree(out)
    elif out.exists():
        out.unlink()
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            main(CLI[name](path, out))
            code: object = 0
        except SystemExit as exc:
            code = exc.code
    err = stderr.getvalue()
    if code in (0, None):
        return "ok"
    assert code == 2, f"exit {code}: {err}"
    assert err.startswith("roughnav: error: ") and err.count("\n") == 1, err
    assert not out.exists(), "wrote its output after an error"
    assert not [p for p in folder.iterdir() if p.name.startswith(".out")], "left a temporary"
    return "refused"
