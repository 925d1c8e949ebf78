"""``roughnav train`` and ``roughnav reproduce`` from the command line: outputs, and user errors as
one line with exit status 2 and nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from roughnav.cli import main


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out, err = capsys.readouterr()
    return int(exc.value.code or 0), out, err


def test_train_writes_its_outputs(tmp_path: Path, capsys) -> None:
    out = tmp_path / "t"
    code, stdout, _ = run(["train", "--world", "simple", "--method", "hybrid", "--cycles", "6",
                           "--seed", "1", "--out", str(out)], capsys)
    assert code == 0
    assert "hybrid in simple, 6 cycles" in stdout
    for name in ("q_table.npz", "metrics.csv", "config.json", "provenance.json",
                 "trajectories.png"):
        assert (out / name).is_file()
    with np.load(out / "q_table.npz", allow_pickle=False) as z:
        assert z["q_table"].shape == (256, 6)
    assert len((out / "metrics.csv").read_text().splitlines()) == 7
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["kind"] == "train" and cfg["config"]["rules"] == "paper"
    # the same command again: nothing to do; another configuration: refused
    code, stdout, _ = run(["train", "--world", "simple", "--method", "hybrid", "--cycles", "6",
                           "--seed", "1", "--out", str(out)], capsys)
    assert code == 0 and "already finished" in stdout
    code, _, err = run(["train", "--world", "simple", "--cycles", "7", "--seed", "1",
                        "--out", str(out)], capsys)
    assert code == 2 and "different configuration" in err
    # continue in the complex world from the saved table
    code, _, _ = run(["train", "--world", "complex", "--method", "qlearning", "--cycles", "3",
                      "--q-init", str(out / "q_table.npz"), "--out", str(tmp_path / "t2")],
                     capsys)
    assert code == 0


@pytest.mark.parametrize("method", ["qlearning", "hybrid", "oracle"])
def test_train_engines_write_identical_files(tmp_path: Path, capsys, method: str) -> None:
    """--engine python (plain Python over gym.make) and --engine compiled (numba) give
    byte-identical metrics.csv and q_table.npz; noise on, in the complex world."""
    cfg = tmp_path / "noisy.yaml"
    cfg.write_text("sim: {noise_std: 0.05, dropout: 0.05, max_steps: 200}\n", encoding="utf-8")
    outs = []
    for engine in ("compiled", "python"):
        out = tmp_path / engine
        code, _, err = run(["train", "--world", "complex", "--method", method, "--cycles", "3",
                            "--seed", "4", "--config", str(cfg), "--engine", engine,
                            "--out", str(out)], capsys)
        assert code == 0, err
        outs.append(out)
    for name in ("metrics.csv", "q_table.npz"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name
    # the engine is not part of the configuration: the other engine finds the run finished
    code, stdout, _ = run(["train", "--world", "complex", "--method", method, "--cycles", "3",
                           "--seed", "4", "--config", str(cfg), "--out", str(outs[1])], capsys)
    assert code == 0 and "already finished" in stdout


def test_train_equals_the_reproduce_run(tmp_path: Path, capsys) -> None:
    from roughnav.experiments.config import ExperimentConfig
    from roughnav.experiments.reproduce import reproduce

    reproduce(ExperimentConfig(seeds=1, simple_cycles=5, complex_cycles=1, methods=("oracle",)),
              tmp_path / "r", workers=1, progress=False)
    run(["train", "--method", "oracle", "--cycles", "5", "--seed", "0", "--out",
         str(tmp_path / "t")], capsys)
    with np.load(tmp_path / "t/q_table.npz") as a, \
            np.load(tmp_path / "r/runs/simple/scratch/oracle/seed000.npz") as b:
        np.testing.assert_array_equal(a["q_table"], b["q_table"])


def _bad_inputs(tmp: Path) -> list[list[str]]:
    (tmp / "bad_world.yaml").write_text("arena: {width: -1, height: 3}\n")
    (tmp / "bad_rules.json").write_text("{\"rules\": 3}")
    (tmp / "bad_table.csv").write_text("Disleft,D\n1,9\n")
    (tmp / "bad_q.npz").write_bytes(b"PK\x03\x04garbage")
    np.savez(tmp / "wrong_q.npz", q_table=np.zeros((10, 6)))
    (tmp / "bad.yaml").write_text("learner: {alpha: 7}\n")
    return [
        ["train", "--method", "dqn"],
        ["train", "--cycles", "-3"],
        ["train", "--world", str(tmp / "missing.yaml")],
        ["train", "--world", str(tmp / "bad_world.yaml")],
        ["train", "--rules", str(tmp / "bad_rules.json")],
        ["train", "--rules", str(tmp / "bad_table.csv")],
        ["train", "--q-init", str(tmp / "bad_q.npz")],
        ["train", "--q-init", str(tmp / "wrong_q.npz")],
        ["train", "--config", str(tmp / "bad.yaml")],
        ["reproduce", "--backend", "spark"],
        ["reproduce", "--methods", "qlearning,sarsa"],
        ["reproduce", "--config", str(tmp / "bad.yaml")],
        ["reproduce", "--rules", str(tmp / "bad_rules.json")],
    ]


def test_user_errors_are_one_line_exit_2_nothing_written(tmp_path: Path, capsys) -> None:
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for argv in _bad_inputs(inputs):
        out = tmp_path / "out"
        code, _, err = run([*argv, "--out", str(out)], capsys)
        assert code == 2, argv
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("roughnav: error: "), (argv, err)
        assert not out.exists(), argv


def test_reproduce_help_states_the_code_defaults(capsys) -> None:  # type: ignore[no-untyped-def]
    """The [default: ...] of `roughnav reproduce --help` are the configuration's defaults."""
    import re

    from roughnav.cli import main
    from roughnav.experiments.config import ExperimentConfig

    with pytest.raises(SystemExit):
        main(["reproduce", "--help"])
    text = " ".join(capsys.readouterr().out.split()).replace("- ", "-")  # wrapped at hyphens
    d = ExperimentConfig()
    expected = {"--seeds": d.seeds, "--simple-cycles": d.simple_cycles,
                "--complex-cycles": d.complex_cycles, "--walk-cycles": d.walk_cycles,
                "--methods": ",".join(d.methods)}
    for option, value in expected.items():
        m = re.search(re.escape(option) + r" .*?\[default: ([^\]]+)\]", text)
        assert m is not None and m.group(1) == str(value), (option, m and m.group(1))
