"""An output folder is never mixed (issue 5, "Provenance"): reusing it with a different
configuration, or while another roughnav process writes into it, is refused at the command
line with exit 2 and one line, and the folder is left exactly as it was."""

from __future__ import annotations

from pathlib import Path

import pytest

from roughnav.cli import main

SMALL = ["reproduce", "--seeds", "1", "--simple-cycles", "3", "--complex-cycles", "3",
         "--methods", "qlearning", "--workers", "1", "--quiet"]
TRAIN = ["train", "--world", "simple", "--method", "qlearning", "--cycles", "3"]


def run(argv: list[str], capsys) -> tuple[int, str, str]:  # type: ignore[no-untyped-def]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out, err = capsys.readouterr()
    return int(exc.value.code or 0), out, err


def snapshot(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file with its bytes and modification time."""
    return {str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def assert_refused(argv: list[str], folder: Path, capsys, text: str) -> None:  # type: ignore[no-untyped-def]
    before = snapshot(folder)
    code, stdout, err = run([*argv, "--out", str(folder)], capsys)
    assert code == 2, (argv, err)
    assert err.count("\n") == 1 and err.startswith("roughnav: error: "), err
    assert text in err and str(folder) in err, err
    assert stdout == ""
    assert snapshot(folder) == before


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("refuse") / "r"
    with pytest.raises(SystemExit) as exc:
        main([*SMALL, "--out", str(out)])
    assert exc.value.code == 0
    return out


@pytest.mark.parametrize("change", [
    ["--complex-cycles", "4"],
    ["--methods", "qlearning,random"],
    ["--domain", "values"],
])
def test_reproduce_refuses_a_folder_of_another_configuration(reproduced: Path, change, capsys) -> None:  # type: ignore[no-untyped-def]
    argv = list(SMALL)
    for opt, value in zip(change[::2], change[1::2], strict=True):
        if opt in argv:
            argv[argv.index(opt) + 1] = value
        else:
            argv += [opt, value]
    assert_refused(argv, reproduced, capsys, "different configuration")


def test_reproduce_refuses_a_changed_config_file(reproduced: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    cfg = tmp_path / "c.yaml"
    cfg.write_text("learner: {alpha: 0.25}\n", encoding="utf-8")
    assert_refused([*SMALL, "--config", str(cfg)], reproduced, capsys, "learner.alpha")


def test_train_refuses_a_folder_of_another_configuration(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "t"
    assert run([*TRAIN, "--seed", "1", "--out", str(out)], capsys)[0] == 0
    assert_refused([*TRAIN, "--seed", "2"], out, capsys, "different configuration")
    assert_refused([*TRAIN[:-1], "4", "--seed", "1"], out, capsys, "different configuration")
    # and a reproduce folder is not a train folder
    assert_refused([*SMALL], out, capsys, "different configuration")


def test_a_folder_that_is_not_roughnav_output_is_refused(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("do not overwrite")
    assert_refused([*TRAIN, "--seed", "1"], out, capsys, "not a roughnav output folder")
    assert_refused(SMALL, out, capsys, "not a roughnav output folder")


def test_a_folder_in_use_by_another_process_is_refused(reproduced: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    fcntl = pytest.importorskip("fcntl")
    train_out = tmp_path / "t"
    assert run([*TRAIN, "--seed", "1", "--out", str(train_out)], capsys)[0] == 0
    for argv, folder in ((SMALL, reproduced), ([*TRAIN, "--seed", "1"], train_out)):
        with open(folder / ".roughnav.lock", "a") as fh:  # what a running roughnav holds
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            assert_refused(argv, folder, capsys, "in use by another roughnav process")
    # the lock is gone with its holder: the same command works again
    assert run([*SMALL, "--out", str(reproduced)], capsys)[0] == 0
