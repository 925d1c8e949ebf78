"""Start a roughnav command, signal it at a chosen moment, and report what is left running.

Run as ``python -m tests.resilience.harness SIGNAL WHEN TARGET OUT -- ARGS...`` (from the
repository's root); prints one JSON object: the command's exit status and stderr, and the
processes it started that were still alive (not zombies) after it ended and a grace time.

The harness makes itself a *child subreaper* (Linux ``PR_SET_CHILD_SUBREAPER``), so processes the
command leaves behind are re-parented to the harness instead of the machine's init: they are seen,
reaped (as an init would) and killed at the end, whatever init the machine runs.

WHEN: ``runfile`` (once the first run file is on disk: runs are in flight), ``workers`` (once
the local worker processes exist, i.e. while they import), ``config`` (once config.json is
written) ; followed by ``+SECONDS`` for a further delay (``workers+0.7``).
TARGET: ``driver`` (the command's own process only) or ``group`` (its whole process group, as a
terminal's Ctrl-C or ``kill -- -PGID``).
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

PR_SET_CHILD_SUBREAPER = 36
WAIT = 120  # s: a guard against a hang, never reached by a working program


def descendants() -> dict[int, str]:
    """Every process below this one (pid -> command line), zombies excluded."""
    parent: dict[int, int] = {}
    info: dict[int, tuple[str, str]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        parent[int(entry.name)] = int(fields[1])
        info[int(entry.name)] = (fields[0], cmd.strip())
    me, found = os.getpid(), {}
    for pid in parent:
        p = pid
        while p in parent and p not in (me, 0, 1):
            p = parent[p]
        if p == me and pid != me and info[pid][0] != "Z":
            found[pid] = info[pid][1]
    return found


def reap() -> None:
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


def ready(when: str, out: Path) -> bool:
    if when == "runfile":
        return any(out.glob("runs/*/*/*/seed*.npz"))
    if when == "config":
        return (out / "config.json").is_file()
    if when == "workers":
        return sum("spawn_main" in c for c in descendants().values()) >= 2
    raise SystemExit(f"unknown WHEN {when!r}")


def main() -> None:
    sig, when, target, out, sep, *args = sys.argv[1:]
    assert sep == "--"
    signum = getattr(signal, sig)
    when, _, delay = when.partition("+")
    out_path = Path(out)
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    # stderr to a file, not a pipe: processes left behind would hold a pipe open
    err_file = out_path.with_name(out_path.name + ".stderr")
    with open(err_file, "wb") as err:
        proc = subprocess.Popen([sys.executable, "-m", "roughnav", *args, "--out", out],
                                stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
    try:
        report = _signal(proc, signum, when, float(delay or 0), target, out_path)
    finally:
        for pid in descendants():  # whatever is left: the harness is their init
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        time.sleep(0.2)
        reap()
    report["stderr"] = err_file.read_text(errors="replace")
    print(json.dumps(report))


def _signal(proc: subprocess.Popen[bytes], signum: int, when: str, delay: float, target: str,
            out: Path) -> dict[str, object]:
    deadline = time.monotonic() + WAIT
    while not ready(when, out):
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            return {"error": "ended or hung before the moment to signal it", "code": proc.wait()}
        time.sleep(0.005)
    time.sleep(delay)
    started = descendants()
    if target == "group":
        os.killpg(proc.pid, signum)
    else:
        proc.send_signal(signum)
    code = proc.wait(timeout=WAIT)
    # what it started must end with it; a process left behind would compute for minutes (the
    # runs are long), so this wait is only a guard for the moment processes take to exit
    grace = time.monotonic() + 15
    left = descendants()
    while left and time.monotonic() < grace:
        time.sleep(0.05)
        reap()
        left = descendants()
    return {"code": code, "started": len(started), "left": left}


if __name__ == "__main__":
    main()
