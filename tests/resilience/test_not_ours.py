"""Nothing that is not roughnav's is deleted, followed or trusted (issue 12, point 4): files that
merely look like temporaries, symbolic links planted in an output folder, run files of another
run or with impossible values, the git repository roughnav happens to be installed in, an
unreadable provenance.json; and every output reaches the disk before it replaces the old one."""

from __future__ import annotations

import os
import shlex
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from roughnav.errors import InputError
from tests.resilience.conftest import FINISHED_ARGS
from tests.resilience.sandbox import ROOT, run
from tests.resilience.test_refuse import run as run_cli

ARGS = FINISHED_ARGS  # the finished folder's command (tests/resilience/conftest.py)
RUN0 = Path("runs/simple/scratch/qlearning/seed000.npz")
RUN1 = Path("runs/simple/scratch/qlearning/seed001.npz")


def cli(argv: list[str], capsys) -> tuple[int, str]:  # type: ignore[no-untyped-def]
    code, _, err = run_cli(argv, capsys)
    return code, err


def refused(out: Path, capsys, *fragments: str) -> str:  # type: ignore[no-untyped-def]
    code, err = cli([*ARGS, "--out", str(out)], capsys)
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("roughnav: error: "), err
    for f in fragments:
        assert f in err, err
    return err


def contents(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


# ------------------------------------------------------------------------------------------------
# deleting
# ------------------------------------------------------------------------------------------------
def test_files_that_look_like_temporaries_are_not_deleted(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once taken for an empty roughnav folder and emptied."""
    out = tmp_path / "dotfiles"
    out.mkdir()
    for name in (".bashrc.original", ".env.template.txt", ".vimrc.settings"):
        (out / name).write_text(f"the user's {name}")
    before = contents(out)
    refused(out, capsys, "is not a roughnav output folder")
    assert contents(out) == before


def test_temporaries_are_cleaned_only_in_a_folder_of_this_configuration(folder: Path,
                                                                        capsys) -> None:  # type: ignore[no-untyped-def]
    ours = folder / "runs" / ".roughnav-tmp-seed000.npz.abcd1234.npz"
    ours.write_bytes(b"left by a killed write")
    mine = folder / ".vimrc.settings"
    mine.write_text("the user's")
    assert cli([*ARGS, "--out", str(folder)], capsys)[0] == 0
    assert not ours.exists() and mine.read_text() == "the user's"
    # the same temporary in a folder of another configuration is left alone
    ours.write_bytes(b"left by a killed write")
    code, _ = cli([*ARGS[:-1], "--domain", "values", "--quiet", "--out", str(folder)], capsys)
    assert code == 2 and ours.exists()


# ------------------------------------------------------------------------------------------------
# following
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("planted", [".roughnav.lock", "config.json", "figures", "runs/complex",
                                     str(RUN0)])
def test_symbolic_links_planted_in_a_folder_are_refused(planted: str, folder: Path,
                                                        tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once followed: the lock's target was created, the figures and run files written into
    the link's target."""
    outside = tmp_path / "outside"
    link = folder / planted
    if planted == ".roughnav.lock":
        link.unlink()  # pointing nowhere: following it would create the target
    else:
        if link.is_dir():
            shutil.copytree(link, outside)
            shutil.rmtree(link)
        else:
            shutil.copy(link, outside)
            link.unlink()
        (folder / "summary.json").unlink()  # so that the command has work to do
    link.symlink_to(outside)
    before_outside = contents(outside) if outside.is_dir() else outside.exists()
    before = contents(folder)
    refused(folder, capsys, "symbolic link", planted.rsplit("/", 1)[-1])
    assert contents(folder) == before  # refused before anything was written
    if planted == ".roughnav.lock":
        assert not outside.exists()
    elif outside.is_dir():
        assert contents(outside) == before_outside
    else:
        assert outside.exists() == before_outside


def test_a_lock_that_is_a_link_in_a_new_folder(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "new"
    out.mkdir()
    (out / ".roughnav.lock").symlink_to(tmp_path / "elsewhere")
    refused(out, capsys, "is not a roughnav output folder")
    assert not (tmp_path / "elsewhere").exists()


# ------------------------------------------------------------------------------------------------
# trusting: run files
# ------------------------------------------------------------------------------------------------
def test_another_runs_file_is_refused(folder: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once used silently: a valid file of another seed copied over seed000.npz."""
    shutil.copy(folder / RUN1, folder / RUN0)
    refused(folder, capsys, str(folder / RUN0),
            "holds the run 'simple/scratch/qlearning/seed001', not "
            "'simple/scratch/qlearning/seed000'")


def test_a_run_file_of_another_folder_is_refused(folder: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    other = tmp_path / "other"
    config = tmp_path / "c.yaml"
    config.write_text("learner: {alpha: 0.25}\n")
    assert cli([*ARGS, "--config", str(config), "--out", str(other)], capsys)[0] == 0
    shutil.copy(other / RUN0, folder / RUN0)
    refused(folder, capsys, "belongs to an output folder of another configuration")


def _spoil(path: Path, **changes: np.ndarray) -> None:
    with np.load(path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    data.update(changes)
    np.savez_compressed(path, **data)  # type: ignore[arg-type]


@pytest.mark.parametrize("change, why", [
    ({"m_steps": np.array([-5, 3, 3])}, "steps outside"),
    ({"m_collisions": np.array([10**12, 0, 0])}, "collisions: outside 0 .. steps"),
    ({"m_return": np.array([np.nan, 0.0, 0.0])}, "return: not finite"),
    ({"m_reached": np.array([2, 0, 0])}, "reached: not booleans"),
    ({"m_path_length": np.array([-1.0, 0.0, 0.0])}, "path_length: negative"),
    ({"collision_table": np.full((256, 6), 7)}, "collision_table does not add up"),
    ({"q_table": np.full((256, 6), np.inf)}, "q_table"),
], ids=["negative steps", "absurd collisions", "NaN return", "reached 2", "negative path",
        "collision table", "infinite Q"])
def test_impossible_values_in_a_run_file_are_refused(change, why: str, finished: Path,
                                                     tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from roughnav.experiments.runs import RunSpec, load_result

    path = tmp_path / "seed000.npz"
    shutil.copy(finished / RUN0, path)
    spec = RunSpec("simple", "scratch", "qlearning", 0, 3)
    load_result(path, spec, max_steps=500)  # the untouched file loads
    _spoil(path, **change)
    with pytest.raises(InputError, match="malformed result file") as err:
        load_result(path, spec, max_steps=500)
    assert why in str(err.value) and str(path) in str(err.value)


def test_impossible_values_never_reach_the_summary(folder: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    summary = (folder / "summary.json").read_bytes()
    _spoil(folder / RUN0, m_steps=np.array([-5, 3, 3]))
    refused(folder, capsys, str(folder / RUN0), "steps outside 0 .. 500")
    assert (folder / "summary.json").read_bytes() == summary


# ------------------------------------------------------------------------------------------------
# trusting: provenance
# ------------------------------------------------------------------------------------------------
def _git(repo: Path, *args: str) -> None:
    subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t",
                    *args], check=True, capture_output=True)


def _repository_with_roughnav(tmp_path: Path, where: str) -> tuple[Path, Path]:
    """A git work tree holding a copy of the package at ``where``, whose configuration makes
    ``git status`` run a command (core.fsmonitor) that leaves a marker file."""
    repo = tmp_path / "repo"
    shutil.copytree(ROOT / "src" / "roughnav", repo / where / "roughnav",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (repo / "README").write_text("someone else's project\n")
    marker = tmp_path / "fsmonitor-ran"
    _git(repo, "init", "-q")
    _git(repo, "add", "-A")
    _git(repo, "commit", "-q", "-m", "init")
    hook = tmp_path / "hook.sh"
    hook.write_text(f"#!/bin/sh\ntouch {shlex.quote(str(marker))}\n")
    hook.chmod(0o755)
    _git(repo, "config", "core.fsmonitor", str(hook))
    return repo, marker


def _recorded_revision(repo: Path, where: str) -> str:
    code = "from roughnav.experiments.store import provenance; print(provenance([0])['git_revision'])"
    env = {k: v for k, v in os.environ.items() if not k.startswith("GIT_")}
    res = run([sys.executable, "-c", code], cwd=repo,
              env={**env, "PYTHONPATH": str(repo / where)})
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


def test_provenance_ignores_an_enclosing_repository(tmp_path: Path) -> None:
    """Installed inside someone else's work tree: no revision, and none of its hooks run."""
    repo, marker = _repository_with_roughnav(tmp_path, "vendor")
    assert _recorded_revision(repo, "vendor") == "None"
    assert not marker.exists()
    # the hook is real: git status of that repository runs it
    _git(repo, "status", "--porcelain")
    assert marker.exists()


def test_provenance_of_roughnavs_own_checkout_runs_no_hook(tmp_path: Path) -> None:
    repo, marker = _repository_with_roughnav(tmp_path, "src")
    head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()
    assert _recorded_revision(repo, "src") == head
    assert not marker.exists()


def test_the_recorded_command_is_shell_quoted(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from roughnav.experiments.store import provenance

    argv = ["/usr/bin/roughnav", "reproduce", "--out", "my results; rm -rf ~", "--config", "a'b"]
    monkeypatch.setattr(sys, "argv", argv)
    assert shlex.split(provenance([0])["command"]) == ["roughnav", *argv[1:]]


def test_an_unreadable_provenance_is_reported_not_replaced(folder: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    (folder / "provenance.json").write_text("{ not json")
    before = contents(folder)
    refused(folder, capsys, f"{folder / 'provenance.json'}: is unreadable", "left as it is")
    assert contents(folder) == before


# ------------------------------------------------------------------------------------------------
# durability
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("how", ["atomic_write_text", "atomic_path"])
def test_files_reach_the_disk_before_the_rename_and_the_folder_after(how: str, tmp_path: Path,
                                                                    monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """So a power loss cannot leave an empty file under the final name."""
    from roughnav import fileio

    events: list[tuple[str, str]] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        kind = "folder" if stat.S_ISDIR(os.fstat(fd).st_mode) else "file"
        events.append(("fsync", kind))
        real_fsync(fd)

    def replace(a, b) -> None:  # type: ignore[no-untyped-def]
        events.append(("replace", Path(b).name))
        real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    target = tmp_path / "out.txt"
    if how == "atomic_write_text":
        fileio.atomic_write_text(target, "hello")
    else:
        with fileio.atomic_path(target) as tmp:
            tmp.write_text("hello")
    assert events == [("fsync", "file"), ("replace", "out.txt"), ("fsync", "folder")]
    assert target.read_text() == "hello"
