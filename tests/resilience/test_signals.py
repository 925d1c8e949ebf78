"""Signals (issue 12, point 2): SIGTERM and SIGHUP end a command like SIGINT, with one line and
exit status 143 / 129, local workers and Ray alike; the workers (and multiprocessing's resource
tracker) die with the driver however it dies, SIGKILL included; a Ctrl-C that lands while the
workers start prints no traceback.

Each case runs the real command under tests/resilience/harness.py, which signals it at the
chosen moment and reports every process the command started that outlived it (the harness is
their subreaper, so nothing escapes to the machine's init unseen). The runs are long (10^6
cycles in the complex world): a worker left behind would still be computing when the harness
looks.
"""

from __future__ import annotations

import json
import random
import signal
import subprocess
import sys
import time
import types
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from roughnav import signals
from roughnav.fileio import atomic_path
from tests.resilience.sandbox import ROOT, WAIT

LONG = ["reproduce", "--seeds", "1", "--methods", "qlearning", "--simple-cycles", "3",
        "--complex-cycles", "1000000", "--quiet"]
RESUME = "run the same command again to resume"


def signalled(sig: str, when: str, target: str, out: Path, args: list[str]) -> dict:  # type: ignore[type-arg]
    res = subprocess.run([sys.executable, "-m", "tests.resilience.harness", sig, when, target,
                          str(out), "--", *args], cwd=ROOT, capture_output=True, text=True,
                         timeout=3 * WAIT, check=False)
    assert res.returncode == 0, res.stderr[-3000:]
    report = json.loads(res.stdout)
    assert "error" not in report, report
    return report  # type: ignore[no-any-return]


def assert_one_line(report: dict, code: int, *fragments: str) -> None:  # type: ignore[type-arg]
    err = report["stderr"]
    assert report["code"] == code, report
    assert err.count("\n") == 1 and err.startswith("roughnav: ") and "Traceback" not in err, err
    for f in fragments:
        assert f in err, err


@pytest.mark.parametrize("sig, code, word", [("SIGTERM", 143, "terminated by SIGTERM"),
                                             ("SIGHUP", 129, "terminated by SIGHUP")])
def test_sigterm_and_sighup_end_like_sigint(sig: str, code: int, word: str,
                                            tmp_path: Path) -> None:
    """Sent to the driver only (as ``kill PID`` does): the driver stops its workers itself."""
    out = tmp_path / "out"
    report = signalled(sig, "runfile", "driver", out, [*LONG, "--workers", "2"])
    assert report["started"] >= 3, report  # two workers and the resource tracker
    assert_one_line(report, code, f"roughnav: {word}; finished runs are kept in {out}", RESUME)
    assert report["left"] == {}, report


def test_workers_die_with_a_killed_driver(tmp_path: Path) -> None:
    """SIGKILL gives the driver no chance to stop anything: the workers go by themselves."""
    report = signalled("SIGKILL", "runfile", "driver", tmp_path / "out",
                       [*LONG, "--workers", "2"])
    assert report["code"] == -9 and report["started"] >= 3, report
    assert report["left"] == {}, report


def test_sigterm_with_ray(tmp_path: Path) -> None:
    """Once a C++ stack dump: ray.init's handlers are replaced by roughnav's again. --quiet
    hides Ray's start-up line too, so the one line is all there is."""
    out = tmp_path / "out"
    report = signalled("SIGTERM", "runfile", "driver", out,
                       [*LONG, "--workers", "2", "--backend", "ray"])
    assert_one_line(report, 143, f"roughnav: terminated by SIGTERM; finished runs are kept in "
                                 f"{out}", RESUME)
    assert report["left"] == {}, report


def test_train_ends_on_sigterm_in_one_line(tmp_path: Path) -> None:
    out = tmp_path / "out"
    report = signalled("SIGTERM", "config", "driver", out,
                       ["train", "--world", "complex", "--method", "qlearning", "--cycles", "5000"])
    assert_one_line(report, 143, "roughnav: terminated by SIGTERM; the run was not finished")
    assert not (out / "q_table.npz").exists()


def test_ctrl_c_while_the_workers_start(tmp_path: Path) -> None:
    """Once a KeyboardInterrupt traceback from a worker still importing, 2 times in 10: now the
    workers are born with the stop signals blocked. Ctrl-C reaches the whole process group; it
    lands at a random moment of the workers' start (their imports take a second or two)."""
    rng = random.Random(12)
    for i in range(5):
        delay = rng.uniform(0.0, 1.2)
        report = signalled("SIGINT", f"workers+{delay:.3f}", "group", tmp_path / f"out{i}",
                           [*LONG, "--workers", "2"])
        assert_one_line(report, 130, "roughnav: interrupted")
        assert report["left"] == {}, (delay, report)


@pytest.fixture
def stop_handlers() -> Iterator[None]:
    """roughnav's stop-signal handlers in this (pytest's) process, as the command line installs
    them; pytest's own SIGINT handler is put back afterwards."""
    old = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        signals.install()
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _compile_like_numba() -> str:
    """Stands for numba's compiler called back by LLVM: a signal lands inside it."""
    signal.raise_signal(signal.SIGINT)
    until = time.monotonic() + 0.2
    while time.monotonic() < until:  # Python code still running inside "the compiler"
        pass
    return "compiled"


@pytest.mark.parametrize("module", ["numba.fake", "ctypes"])
def test_a_signal_inside_the_compiler_is_raised_after_it(stop_handlers: None, module: str) -> None:
    """Once a Ctrl-C swallowed in a ctypes callback of numba's compiler (the run went on, or
    crashed): now the interruption waits until the compiler has returned. Likewise in ctypes
    code: numba's unboxing of a Generator calls ctypes.cast without checking for an error, and a
    Ctrl-C raised there left a null function pointer that the learner's first draw jumped to
    (SIGSEGV, CI)."""
    inside = types.FunctionType(_compile_like_numba.__code__,
                                {**_compile_like_numba.__globals__, "__name__": module})
    result = None
    with pytest.raises(KeyboardInterrupt):
        result = inside()
        time.sleep(10 * signals.RETRY_S)
    assert result == "compiled"
    with pytest.raises(KeyboardInterrupt):  # outside: at once, as before
        _compile_like_numba()


@pytest.mark.parametrize("stop", [KeyboardInterrupt(), signals.Interrupted(signal.SIGHUP)])
def test_a_stop_inside_a_file_write_stays_the_stop(stop: KeyboardInterrupt, tmp_path: Path) -> None:
    """Once a traceback (CI, SIGHUP to `reproduce`): the signal landed in numpy's savez, whose
    zip file then refused to close, and that ValueError hid the interruption. Now the writer
    raises the interruption itself, and leaves no file."""
    target = tmp_path / "run.npz"
    with pytest.raises(KeyboardInterrupt) as caught, atomic_path(target) as tmp, \
            zipfile.ZipFile(tmp, "w") as archive:
        handle = archive.open("q_table.npy", "w")  # open when the signal lands
        handle.write(b"half")
        raise stop
    assert caught.value is stop
    assert list(tmp_path.iterdir()) == []


def test_a_stop_signal_after_the_ending_line_is_passed_over(stop_handlers: None) -> None:
    """Once exit -2 after the one line (CI): a later stop signal ended the exit itself. Once the
    command is ending on a stop signal, another one changes nothing; a new install() re-arms."""
    signals.ending()
    signal.raise_signal(signal.SIGINT)  # passed over
    time.sleep(2 * signals.RETRY_S)
    signals.install()
    with pytest.raises(KeyboardInterrupt):
        signal.raise_signal(signal.SIGINT)


LEARNER_UNDER_A_STOP_IN_CAST = """
import ctypes, sys
import numpy as np
from roughnav.agents.qlearning import QLearner
from roughnav.sim.world import load_world

world = load_world("simple")
QLearner().fit(world, 2, np.random.default_rng(0))  # compiled (or loaded) first
real, calls = ctypes.cast, [0]

def cast(obj, typ):  # a Ctrl-C that lands in the Nth cast
    calls[0] += 1
    if calls[0] == int(sys.argv[1]):
        raise KeyboardInterrupt
    return real(obj, typ)

ctypes.cast = cast
try:
    QLearner().fit(world, 2, np.random.default_rng(0))
except KeyboardInterrupt:
    sys.exit(42)
"""


@pytest.mark.parametrize("nth", [1, 3])
def test_the_learner_survives_a_stop_inside_ctypes_cast(nth: int) -> None:
    """The compiled learner takes its Generator by address, so no unboxing of a Generator (and
    no ctypes.cast) happens inside a compiled call: an exception in ctypes.cast is an ordinary
    Python exception wherever it lands. Before: SIGSEGV (exit -11)."""
    res = subprocess.run([sys.executable, "-c", LEARNER_UNDER_A_STOP_IN_CAST, str(nth)],
                         capture_output=True, timeout=WAIT, check=False, cwd=ROOT)
    assert res.returncode in (0, 42), (res.returncode, res.stderr.decode()[-2000:])


def test_a_stop_signal_waits_for_a_file_written_by_name(stop_handlers: None,
                                                       tmp_path: Path) -> None:
    """A Ctrl-C inside numpy's savez left a ZipFile whose finaliser printed "Exception ignored
    ... Can't close the ZIP file" after the one line (seen in a loop of serial `reproduce`
    interrupts). Files written by name (atomic_path) are now completed first; the stop is raised
    when the write is done."""
    import numpy as np

    target = tmp_path / "run.npz"
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as tmp:
        signal.raise_signal(signal.SIGINT)  # lands inside the write
        np.savez_compressed(tmp, q=np.arange(5))
    assert np.load(target)["q"].tolist() == [0, 1, 2, 3, 4]
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]
    with pytest.raises(KeyboardInterrupt):  # outside a write: at once, as before
        signal.raise_signal(signal.SIGINT)
