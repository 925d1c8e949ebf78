"""Killed runs resume to the same outputs (issue 5, "Resume").

Each test starts the real command in a subprocess of its own session (so that the whole process
group, local workers included, can be signalled), kills it with SIGKILL or interrupts it with
SIGINT once some work is on disk, runs the same command again to completion, and compares the
folder with one made by an uninterrupted run: summary.json, report.md, config.json and metrics
byte for byte, every run file array by array, every figure by its pixels. provenance.json is
the only file that legitimately differs: it lists every session that wrote into the folder.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

# small enough to take a few seconds, large enough that there is time to stop it half-way
REPRODUCE = ["reproduce", "--seeds", "3", "--simple-cycles", "40", "--complex-cycles", "60",
             "--methods", "qlearning,hybrid,oracle", "--walk-cycles", "0", "--quiet"]
N_RUNS = 3 * 3 * 3  # seeds x methods x (simple, complex, transfer)
TRAIN = ["train", "--world", "complex", "--method", "qlearning", "--cycles", "400", "--seed", "3"]
RUN_SPECIFIC = {"provenance.json", ".roughnav.lock"}  # sessions; the (empty) lock file
WAIT = 120  # s; only a guard against a hang, never reached by a working program


def _start(args: list[str], out: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "roughnav", *args, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)


def _run(args: list[str], out: Path) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "roughnav", *args, "--out", str(out)],
                          capture_output=True, timeout=WAIT, check=False)


def _wait_for(proc: subprocess.Popen[bytes], ready) -> None:  # type: ignore[no-untyped-def]
    """Poll until ``ready()``; fail if the process ends first."""
    deadline = time.monotonic() + WAIT
    while not ready():
        if proc.poll() is not None:
            _, err = proc.communicate()
            pytest.fail(f"the command ended (exit {proc.returncode}) before it could be "
                        f"stopped half-way: {err.decode()[-500:]}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail("nothing appeared on disk")
        time.sleep(0.002)


def _group_alive(pgid: int) -> list[int]:
    """Processes of the group that are still running (zombies excluded)."""
    alive = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()  # state ppid pgrp ...
        if int(fields[2]) == pgid and fields[0] != "Z":
            alive.append(int(entry.name))
    return alive


def _signal_group(proc: subprocess.Popen[bytes], sig: int) -> tuple[int, str]:
    os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=WAIT)
    deadline = time.monotonic() + 30
    while _group_alive(proc.pid):  # the workers are gone too
        assert time.monotonic() < deadline, f"left running: {_group_alive(proc.pid)}"
        time.sleep(0.05)
    return proc.returncode, err.decode()


def _run_files(out: Path) -> list[Path]:
    return sorted(p.relative_to(out) for p in out.glob("runs/*/*/*/seed*.npz"))


def _files(out: Path) -> set[str]:
    return {str(p.relative_to(out)) for p in out.rglob("*")
            if p.is_file() and p.name not in RUN_SPECIFIC}


def _npz(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _pixels(path: Path) -> np.ndarray:
    from matplotlib.image import imread

    return imread(path)


def assert_same_outputs(got: Path, ref: Path) -> None:
    """Every output equal: text files byte for byte, arrays exactly, figures by their pixels;
    no temporary of a killed write is left."""
    assert _files(got) == _files(ref)
    for rel in sorted(_files(ref)):
        a, b = got / rel, ref / rel
        if rel.endswith(".npz"):
            x, y = _npz(a), _npz(b)
            assert x.keys() == y.keys(), rel
            for k in x:
                assert x[k].dtype == y[k].dtype, (rel, k)
                np.testing.assert_array_equal(x[k], y[k], err_msg=f"{rel}: {k}")
        elif rel.endswith(".png"):
            np.testing.assert_array_equal(_pixels(a), _pixels(b), err_msg=rel)
        else:
            assert a.read_bytes() == b.read_bytes(), rel


def _sessions(out: Path) -> int:
    return len(json.loads((out / "provenance.json").read_text())["sessions"])


# ------------------------------------------------------------------------------------------------
# reproduce
# ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted run of the same command."""
    out = tmp_path_factory.mktemp("reference") / "out"
    res = _run([*REPRODUCE, "--workers", "1"], out)
    assert res.returncode == 0, res.stderr.decode()
    assert len(_run_files(out)) == N_RUNS
    return out


def test_reproduce_killed_with_sigkill_resumes_to_identical_outputs(reference: Path,
                                                                    tmp_path: Path) -> None:
    out = tmp_path / "out"
    args = [*REPRODUCE, "--workers", "2"]
    proc = _start(args, out)
    _wait_for(proc, lambda: _run_files(out))
    code, _ = _signal_group(proc, signal.SIGKILL)
    assert code == -signal.SIGKILL
    kept = _run_files(out)
    assert 1 <= len(kept) < N_RUNS, "killed half-way"
    assert not (out / "summary.json").exists()
    before = {p: (out / p).read_bytes() for p in kept}

    res = _run(args, out)  # the same command again
    assert res.returncode == 0, res.stderr.decode()
    for p, data in before.items():  # finished runs were kept, not run again
        assert (out / p).read_bytes() == data, p
    assert_same_outputs(out, reference)
    assert _sessions(out) == 2


def test_reproduce_interrupted_with_sigint_says_how_to_resume(reference: Path,
                                                              tmp_path: Path) -> None:
    out = tmp_path / "out"
    args = [*REPRODUCE, "--workers", "1"]
    proc = _start(args, out)
    _wait_for(proc, lambda: _run_files(out))
    code, err = _signal_group(proc, signal.SIGINT)  # Ctrl-C reaches the whole group
    assert code == 130, err
    assert err.count("\n") == 1 and err.startswith("roughnav: interrupted"), err
    assert str(out) in err and "run the same command again to resume" in err
    kept = _run_files(out)
    assert 1 <= len(kept) < N_RUNS

    res = _run(args, out)
    assert res.returncode == 0, res.stderr.decode()
    assert_same_outputs(out, reference)


def test_reproduce_sigint_with_worker_processes_stops_at_once(reference: Path,
                                                              tmp_path: Path) -> None:
    """Ctrl-C with a pool of workers: one line, exit 130, no worker left, no traceback, and
    the runs in flight are simply run again."""
    out = tmp_path / "out"
    args = [*REPRODUCE, "--workers", "2"]
    proc = _start(args, out)
    _wait_for(proc, lambda: len(_run_files(out)) >= 2)
    code, err = _signal_group(proc, signal.SIGINT)
    assert code == 130, err
    assert err.count("\n") == 1 and "run the same command again to resume" in err, err
    res = _run(args, out)
    assert res.returncode == 0, res.stderr.decode()
    assert_same_outputs(out, reference)


def _workers_of(pid: int) -> list[int]:
    """The local worker processes (spawned by multiprocessing) of process ``pid``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmdline = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        if ppid == pid and b"spawn_main" in cmdline:
            found.append(int(entry.name))
    return found


def test_reproduce_with_a_worker_killed_fails_in_one_line_and_resumes(reference: Path,
                                                                      tmp_path: Path) -> None:
    """A worker killed under the driver (the out-of-memory killer, an operator): one line,
    exit 2, the finished runs kept; the same command finishes the folder."""
    out = tmp_path / "out"
    args = [*REPRODUCE, "--workers", "2"]
    proc = _start(args, out)
    _wait_for(proc, lambda: _run_files(out) and _workers_of(proc.pid))
    os.kill(_workers_of(proc.pid)[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == 2, err.decode()
    msg = err.decode()
    assert msg.count("\n") == 1 and "a worker process was killed by signal 9" in msg, msg
    assert "run the same command again to resume" in msg
    res = _run(args, out)
    assert res.returncode == 0, res.stderr.decode()
    assert_same_outputs(out, reference)


# ------------------------------------------------------------------------------------------------
# train: one run, saved whole (q_table.npz last, as the record that it finished) or not at all;
# a killed train run is run again from its first cycle by the same command
# ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def train_reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("train_reference") / "out"
    res = _run(TRAIN, out)
    assert res.returncode == 0, res.stderr.decode()
    return out


def _learning(out: Path):  # type: ignore[no-untyped-def]
    # config.json is written just before learning starts, q_table.npz last
    return lambda: (out / "config.json").is_file()


def test_train_killed_with_sigkill_reruns_to_identical_outputs(train_reference: Path,
                                                               tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = _start(TRAIN, out)
    _wait_for(proc, _learning(out))
    code, _ = _signal_group(proc, signal.SIGKILL)
    assert code == -signal.SIGKILL
    assert not (out / "q_table.npz").exists(), "killed before the end"
    res = _run(TRAIN, out)
    assert res.returncode == 0, res.stderr.decode()
    assert "already finished" not in res.stdout.decode()
    assert_same_outputs(out, train_reference)
    # and once finished, the same command has nothing to do
    res = _run(TRAIN, out)
    assert res.returncode == 0 and "already finished" in res.stdout.decode()
    assert_same_outputs(out, train_reference)


def test_train_killed_while_saving_reruns_to_identical_outputs(train_reference: Path,
                                                               tmp_path: Path) -> None:
    """The state a kill between metrics.csv and q_table.npz leaves (too short a moment to hit
    with a signal): some outputs written, q_table.npz not, a temporary of it left behind."""
    import shutil

    out = tmp_path / "out"
    shutil.copytree(train_reference, out)
    (out / "q_table.npz").unlink()
    (out / "metrics.csv").write_text("half a file\n")  # even a file that is not what it was
    (out / ".roughnav-tmp-q_table.npz.k3j9x0ab.npz").write_bytes(b"PK\x03\x04 half written")
    res = _run(TRAIN, out)
    assert res.returncode == 0, res.stderr.decode()
    assert_same_outputs(out, train_reference)


def test_train_interrupted_with_sigint_says_how_to_finish(train_reference: Path,
                                                          tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = _start(TRAIN, out)
    _wait_for(proc, _learning(out))
    code, err = _signal_group(proc, signal.SIGINT)
    assert code == 130, err
    assert err.count("\n") == 1 and err.startswith("roughnav: interrupted"), err
    assert str(out) in err and "run the same command again" in err
    assert not (out / "q_table.npz").exists()
    res = _run(TRAIN, out)
    assert res.returncode == 0, res.stderr.decode()
    assert_same_outputs(out, train_reference)
