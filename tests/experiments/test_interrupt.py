"""Ctrl-C stops a long compiled run at once (issue 12, point 2): the learning loop runs in
chunks of cycles, so Python sees the interrupt between two chunks (a fraction of a second)
instead of after the whole run (minutes here)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

GUARD = 60  # s; a guard against a run that does not stop, far above a chunk's length


def _interrupt_after_start(args: list[str], out: Path) -> tuple[int, str, float]:
    proc = subprocess.Popen([sys.executable, "-m", "roughnav", *args, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.monotonic() + GUARD
    while not (out / "config.json").is_file():  # written just before the run starts
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            _, err = proc.communicate()
            pytest.fail(f"the run did not start: {err.decode()[-500:]}")
        time.sleep(0.01)
    time.sleep(1.0)  # well inside the compiled loop
    sent = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=GUARD)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"still running {GUARD} s after Ctrl-C")
    return proc.returncode, err.decode(), time.monotonic() - sent


@pytest.mark.parametrize("args", [
    ["train", "--world", "complex", "--method", "hybrid", "--cycles", "1000000"],
    ["reproduce", "--workers", "1", "--seeds", "1", "--methods", "hybrid",
     "--simple-cycles", "1000000", "--quiet"],
], ids=["train", "reproduce-workers-1"])
def test_ctrl_c_stops_a_million_cycles(tmp_path: Path, args: list[str]) -> None:
    code, err, took = _interrupt_after_start(args, tmp_path / "out")
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err, err
    assert err.count("\n") == 1, err
    print(f"{args[0]}: stopped {took:.2f} s after SIGINT")
