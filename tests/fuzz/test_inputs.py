"""Named bad inputs for the config file (``--config``) and saved Q-tables (``--q-init``): each
kind of damage the fuzzing generates at random, once on purpose, with the message it must give.
Every one ends as a RoughnavError with a one-line message naming the file; at the command line,
exit 2, one line, and nothing written in --out."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roughnav.errors import ConfigError, RoughnavError
from tests.fuzz.targets import (
    BILLION_LAUGHS,
    EVIL_PICKLE,
    GOOD_CONFIG,
    RAW_PICKLE,
    _load_config,
    _load_q_table,
    _npy,
    _npy_of,
    _savez,
    _zip,
)

# a warning would be a second line on the command line's stderr: make it an error
pytestmark = pytest.mark.filterwarnings("error")

GOOD_Q = _savez({"q_table": np.linspace(-2, 2, 256 * 6).reshape(256, 6)}, compressed=True)


def _garbled(data: bytes) -> bytes:
    mid = len(data) // 2
    return data[:mid] + bytes(b ^ 0xFF for b in data[mid: mid + 16]) + data[mid + 16:]


def _huge_header(shape: str, descr: str = "<f8") -> bytes:
    return _zip({"q_table.npy": _npy(f"{{'descr': '{descr}', 'fortran_order': False, "
                                     f"'shape': {shape}, }}")})


Q_BAD: dict[str, tuple[bytes, str]] = {
    "empty file": (b"", "not an .npz file"),
    "truncated": (GOOD_Q[: len(GOOD_Q) // 2], "not an .npz file"),
    "truncated data": (_zip({"q_table.npy": _npy_of(np.zeros((256, 6)))[:500]}),
                       "truncated or corrupt"),
    "garbled": (_garbled(GOOD_Q), "q_table"),
    "random bytes": (bytes(range(256)) * 3, "not an .npz file"),
    "object array (a pickle inside the npz)": (
        _savez({"q_table": np.full((256, 6), 0.5, dtype=object)}, compressed=False),
        "holds Python objects"),
    "strings": (_savez({"q_table": np.full((256, 6), "1.0")}, compressed=True), "must hold numbers"),
    "bytes": (_savez({"q_table": np.full((256, 6), b"1")}, compressed=True), "must hold numbers"),
    "complex": (_savez({"q_table": np.zeros((256, 6), complex)}, compressed=True),
                "must hold numbers"),
    "bool": (_savez({"q_table": np.zeros((256, 6), bool)}, compressed=True), "must hold numbers"),
    "datetime": (_savez({"q_table": np.zeros((256, 6), "M8[s]")}, compressed=True),
                 "must hold numbers"),
    "structured": (_savez({"q_table": np.zeros((256, 6), [("a", "f8"), ("b", "i4")])},
                          compressed=True), "must hold numbers"),
    "wrong shape (10, 6)": (_savez({"q_table": np.zeros((10, 6))}, compressed=True),
                            "has shape (10, 6), but this environment's Q-table is (256, 6)"),
    "transposed": (_savez({"q_table": np.zeros((6, 256))}, compressed=True), "has shape (6, 256)"),
    "one dimension": (_savez({"q_table": np.zeros(1536)}, compressed=True), "has shape (1536,)"),
    "a scalar": (_savez({"q_table": np.float64(1.0)}, compressed=True), "has shape ()"),
    "NaN": (_savez({"q_table": np.where(np.eye(256, 6) > 0, np.nan, 0.0)}, compressed=True),
            "holds 6 NaN or infinite values"),
    "inf": (_savez({"q_table": np.full((256, 6), -np.inf)}, compressed=True),
            "NaN or infinite"),
    # finite in extended precision (where the platform has it), infinite as float64
    "too large for float64": (_savez({"q_table": np.full((256, 6), np.longdouble("1e4000"))},
                                     compressed=True), "NaN or infinite"),
    "header claims a huge array": (_huge_header("(1000000000000, 6)"), "has shape (1000000000000, 6)"),
    "header claims a huge table of objects": (_huge_header("(1000000000000, 6)", "|O"),
                                              "holds Python objects"),
    "header with an expression": (_zip({"q_table.npy": _npy("__import__('os').system('true')")}),
                                  "bad header"),
    "header promises more data than there is": (
        _zip({"q_table.npy": _npy("{'descr': '<f8', 'fortran_order': False, 'shape': (256, 6), }",
                                  b"\0" * 100)}), "truncated or corrupt"),
    "a raw pickle": (RAW_PICKLE, "not an .npz file"),
    "a malicious raw pickle": (EVIL_PICKLE, "not an .npz file"),
    "a pickle as the q_table member": (_zip({"q_table.npy": EVIL_PICKLE}), "bad header"),
    "a zip that is not an npz": (_zip({"notes.txt": b"hello"}), "no 'q_table' array in the file "
                                                                "(it holds: 'notes.txt')"),
    "an empty zip": (_zip({}), "(it holds: nothing)"),
    "missing key": (_savez({"Q": np.zeros((256, 6))}, compressed=True),
                    "no 'q_table' array in the file (it holds: 'Q')"),
    "a .npy, not an .npz": (_npy_of(np.zeros((256, 6))), "not an .npz file"),
}


@pytest.mark.parametrize("case", list(Q_BAD))
def test_bad_q_table_is_refused_naming_the_file(case: str, tmp_path: Path) -> None:
    data, fragment = Q_BAD[case]
    path = tmp_path / "q.npz"
    path.write_bytes(data)
    with pytest.raises(RoughnavError) as exc:
        _load_q_table(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: ") and "\n" not in msg, msg
    assert fragment in msg, msg


def test_q_table_file_that_is_a_folder_or_missing(tmp_path: Path) -> None:
    with pytest.raises(RoughnavError, match="is a folder"):
        _load_q_table(tmp_path)
    with pytest.raises(RoughnavError, match="file not found"):
        _load_q_table(tmp_path / "nope.npz")


@pytest.mark.parametrize("table", [
    np.linspace(-2, 2, 256 * 6).reshape(256, 6),
    np.arange(256 * 6, dtype=">f8").reshape(256, 6),  # big-endian
    np.ones((256, 6), np.float32),
    np.ones((256, 5), np.int8),  # five actions only: a zero back-move column is added
    np.asfortranarray(np.ones((256, 6))),
], ids=["float64", "big-endian", "float32", "five columns", "fortran order"])
def test_good_q_tables_load(table: np.ndarray, tmp_path: Path) -> None:
    from roughnav.experiments.runs import load_q_file

    path = tmp_path / "q.npz"
    np.savez(path, q_table=table, columns=np.array(["a", "b"]))
    q = load_q_file(path)
    assert q.shape == (256, 6) and q.dtype == np.float64
    np.testing.assert_array_equal(q[:, : table.shape[1]], table)
    if table.shape[1] == 5:
        assert not q[:, 5].any()


def test_learner_refuses_a_q_table_of_another_shape() -> None:
    from roughnav.agents.qlearning import QLearner
    from roughnav.sim.world import load_world

    for bad, fragment in ((np.zeros((64, 5)), "has shape (64, 5), but this environment's "
                                              "Q-table is (256, 6)"),
                          ([[1.0], [1.0, 2.0]], "not a numeric table"),
                          (np.zeros((256, 6), object), "must hold numbers"),
                          (np.full((256, 6), np.nan), "NaN")):
        with pytest.raises(ConfigError, match=r"^Q-table: ") as exc:
            QLearner().fit(load_world("simple"), 1, np.random.default_rng(0), q_init=bad)
        assert fragment in str(exc.value)


CONFIG_BAD: dict[str, tuple[bytes, str]] = {
    "truncated": (GOOD_CONFIG[: GOOD_CONFIG.index("gamma") + 3].encode(), "not valid YAML"),
    "garbled bytes": (b"seeds: \xff\xfe\x00", "cannot read as UTF-8"),
    "NUL": (b"seeds: 3\x00\n", "not valid YAML"),
    "not a mapping": (b"- 1\n- 2\n", "must be a mapping"),
    "a string": (b"just text\n", "must be a mapping"),
    "seeds as text": (b"seeds: three\n", "seeds: must be an integer"),
    "seeds a float": (b"seeds: 2.5\n", "seeds: must be an integer"),
    "seeds a bool": (b"seeds: yes\n", "seeds: must be an integer"),
    "seeds a date": (b"seeds: 2001-12-14\n", "seeds: must be an integer"),
    "too many seeds": (b"seeds: 100000000\n", "seeds: must be an integer from 1 to 10_000"),
    "a huge integer": (b"seeds: " + b"9" * 400 + b"\n", "integer too large"),
    "a huge q_init": (b"learner: {q_init: -" + b"9" * 400 + b"}\n", "integer too large"),
    "too many steps": (b"sim: {max_steps: 100000000}\n", "sim.max_steps: must be at most"),
    "methods a string": (b"methods: qlearning\n", "methods: must be a list"),
    "unknown method": (b"methods: [sarsa]\n", "methods: must be distinct names"),
    "learner not a mapping": (b"learner: 5\n", "learner: must be a mapping"),
    "unknown learner key": (b"learner: {alhpa: 0.5}\n", "unknown key 'alhpa'"),
    "alpha out of range": (b"learner: {alpha: 7}\n", "learner.alpha: must be a number in [0, 1]"),
    "alpha as bytes": (b"learner: {alpha: !!binary aGVsbG8=}\n", "learner.alpha"),
    "NaN": (b"learner: {alpha: .nan}\n", "non-finite number nan"),
    "inf": (b"sim: {d_s: .inf}\n", "non-finite number inf"),
    "NaN in a list": (b"sim: {sonar_angles_deg: [0, .nan]}\n", "non-finite"),
    "sonar angles a number": (b"sim: {sonar_angles_deg: 5}\n", "bad value"),
    "negative d_s": (b"sim: {d_s: -1}\n", "d_s"),
    "unknown key": (b"bogus: 1\n", "unknown key 'bogus'"),
    "a Python tag": (b"seeds: !!python/object/apply:os.system ['true']\n", "not valid YAML"),
    "billion laughs": (BILLION_LAUGHS.encode(), "too large or too deeply nested"),
    "an alias that contains itself": (b"seeds: &x [*x]\n", "too large or too deeply nested"),
    "deeply nested": (b"seeds: " + b"[" * 5000 + b"]" * 5000 + b"\n", "nested too deeply"),
    "two documents": (b"--- {seeds: 1}\n--- {seeds: 2}\n", "not valid YAML"),
    "huge file": (b"# " + b"x" * (2 << 20) + b"\n", "larger than 1 MiB"),
}


@pytest.mark.parametrize("case", list(CONFIG_BAD))
def test_bad_config_is_refused_naming_the_file(case: str, tmp_path: Path) -> None:
    data, fragment = CONFIG_BAD[case]
    path = tmp_path / "c.yaml"
    path.write_bytes(data)
    with pytest.raises(RoughnavError) as exc:
        _load_config(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: ") and "\n" not in msg, msg
    assert fragment in msg, msg


def test_config_file_that_is_a_folder_or_missing(tmp_path: Path) -> None:
    with pytest.raises(RoughnavError, match="is a folder"):
        _load_config(tmp_path)
    with pytest.raises(RoughnavError, match="file not found"):
        _load_config(tmp_path / "nope.yaml")


def test_a_bad_option_is_not_blamed_on_a_good_config_file(tmp_path: Path) -> None:
    from roughnav.cli.reproduce import experiment_config

    path = tmp_path / "c.yaml"
    path.write_text(GOOD_CONFIG, encoding="utf-8")
    assert experiment_config(str(path)).seeds == 3
    with pytest.raises(RoughnavError) as exc:
        experiment_config(str(path), methods=["sarsa"])
    assert str(path) not in str(exc.value) and "methods" in str(exc.value)


# ------------------------------------------------------------------------------------------------
# the command line: exit 2, one line naming the file, nothing written
# ------------------------------------------------------------------------------------------------
def _cli(argv: list[str], capsys) -> tuple[int, str]:  # type: ignore[no-untyped-def]
    from roughnav.cli import main

    with pytest.raises(SystemExit) as exc:
        main(argv)
    return int(exc.value.code or 0), capsys.readouterr().err


@pytest.mark.parametrize("option, cases, name", [
    ("--q-init", Q_BAD, "q.npz"),
    ("--config", CONFIG_BAD, "c.yaml"),
], ids=["q-init", "config"])
def test_train_with_a_bad_file_exits_2_and_writes_nothing(option, cases, name, tmp_path: Path,
                                                          capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / name
    for case, (data, _) in cases.items():
        path.write_bytes(data)
        out = tmp_path / "out"
        code, err = _cli(["train", option, str(path), "--cycles", "1", "--out", str(out)], capsys)
        assert code == 2, (case, err)
        assert err.count("\n") == 1 and err.startswith(f"roughnav: error: {path}: "), (case, err)
        assert not out.exists(), case


def test_reproduce_with_a_bad_config_exits_2_and_writes_nothing(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "c.yaml"
    for case, (data, _) in CONFIG_BAD.items():
        path.write_bytes(data)
        out = tmp_path / "out"
        code, err = _cli(["reproduce", "--config", str(path), "--quiet", "--out", str(out)], capsys)
        assert code == 2, (case, err)
        assert err.count("\n") == 1 and err.startswith(f"roughnav: error: {path}: "), (case, err)
        assert not out.exists(), case


WORLD_TAIL = (
    "arena: {width: 10, height: 10}\nstart: {x: 1, y: 1, heading: 0}\n"
    "goal: {x: 9, y: 9, half_size: 0.3}\n"
)
BAD_WORLDS = {
    "huge integer": ("arena: {width: " + "9" * 400 + ", height: 10}\n" + WORLD_TAIL.split("\n", 1)[1],
                     "arena.width: must be a finite number"),
    "deep nesting": ("name: " + "[" * 3000 + "]" * 3000 + "\n" + WORLD_TAIL, "nested too deeply"),
    "self-referencing alias": ("name: &a [*a]\n" + WORLD_TAIL, "name: must be a string"),
    "nan": (WORLD_TAIL.replace("x: 1,", "x: .nan,"), "start.x: must be a finite number"),
}


@pytest.mark.parametrize("case", list(BAD_WORLDS))
def test_bad_world_is_refused_naming_the_file(case: str, tmp_path: Path) -> None:
    from roughnav.errors import InputError
    from roughnav.sim.world import load_world

    text, needle = BAD_WORLDS[case]
    path = tmp_path / "w.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_world(path)
    msg = str(err.value)
    assert needle in msg and str(path) in msg and "\n" not in msg and len(msg) < 300
