"""What the operating system refuses ends in one line and exit status 2 (issue 12, point 3): a
full disk, a file-size limit, a read-only folder, an output path that cannot be a folder, a run
file replaced by a folder, memory, Ray addresses that are malformed or answer as something
else, a negative seed, an arena too large to grid, a lock that fails for another reason than
"in use". Real conditions in real subprocesses where they can be made (tests/resilience/
sandbox.py); the rest through ``roughnav.cli.main`` in this process."""

from __future__ import annotations

import errno
import resource
import socket
import threading
from pathlib import Path

import pytest

from tests.resilience.conftest import FINISHED_ARGS
from tests.resilience.sandbox import (
    assert_one_line,
    command,
    full_disk,
    read_only,
    roughnav,
    run,
)
from tests.resilience.test_refuse import run as run_cli

TINY = ["reproduce", "--seeds", "1", "--methods", "qlearning", "--simple-cycles", "3",
        "--complex-cycles", "3", "--workers", "1", "--quiet"]


def cli(argv: list[str], capsys) -> tuple[int, str]:  # type: ignore[no-untyped-def]
    code, _, err = run_cli(argv, capsys)
    return code, err


def assert_cli_refuses(argv: list[str], capsys, *fragments: str) -> str:  # type: ignore[no-untyped-def]
    code, err = cli(argv, capsys)
    assert code == 2, (argv, err)
    assert err.count("\n") == 1 and err.startswith("roughnav: error: "), err
    for f in fragments:
        assert f in err, err
    return err


def test_a_full_disk(tmp_path: Path) -> None:
    """A 48 KiB file system: config.json and a run file or two fit, then the disk is full."""
    disk = tmp_path / "disk"
    disk.mkdir()
    out = disk / "out"
    args = ["reproduce", "--seeds", "2", "--methods", "qlearning", "--simple-cycles", "30",
            "--complex-cycles", "30", "--workers", "1", "--quiet", "--out", str(out)]
    res = run(full_disk(disk, 48, args))
    err = assert_one_line(res, "No space left on device", "(the disk is full)", str(out))
    if "config.json" not in err:  # once the folder is roughnav's, it says what was kept
        assert "the finished runs are kept" in err and "run the same command again" in err


def test_a_file_size_limit(tmp_path: Path) -> None:
    """ulimit -f: the world file is larger than the limit; nothing is left, not even a
    temporary."""
    out = tmp_path / "w.yaml"

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (1024, resource.RLIM_INFINITY))

    res = roughnav(["world", "random", "--seed", "1", "--circles", "60", "--out", str(out)],
                   preexec_fn=limit)
    assert_one_line(res, f"{out}: cannot write: File too large", "ulimit -f")
    assert list(tmp_path.iterdir()) == []


def test_a_read_only_folder(tmp_path: Path) -> None:
    """A new output folder in a read-only folder, and an existing (empty) output folder that is
    read-only, where the lock file cannot be made."""
    ro = tmp_path / "ro"
    (ro / "empty").mkdir(parents=True)
    with read_only([ro], ["sh", "-c", '"$@" --out "$0/new" 2>&1; "$@" --out "$0/empty" 2>&1',
                          str(ro), *command(TINY)]) as cmd:
        res = run(cmd)
    lines = res.stdout.splitlines()
    assert len(lines) == 2, res.stdout
    assert lines[0].startswith(f"roughnav: error: {ro}/new: cannot create the output folder: ")
    assert lines[1].startswith(f"roughnav: error: {ro}/empty/.roughnav.lock: cannot create the "
                               "lock file: ")
    for line in lines:
        assert "Read-only file system" in line or "Permission denied" in line
    assert list(ro.iterdir()) == [ro / "empty"] and not any((ro / "empty").iterdir())


def test_out_that_cannot_be_a_folder(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "afile").write_text("mine")
    assert_cli_refuses([*TINY, "--out", str(tmp_path / "afile" / "sub")], capsys,
                       f"{tmp_path / 'afile'} is a file, not a folder")
    assert_cli_refuses([*TINY, "--out", "/proc/roughnav-test"], capsys,
                       "/proc/roughnav-test: cannot create the output folder")
    assert (tmp_path / "afile").read_text() == "mine"


def test_a_run_file_replaced_by_a_folder(folder: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    run_file = folder / "runs/simple/scratch/qlearning/seed000.npz"
    run_file.unlink()
    run_file.mkdir()
    assert_cli_refuses([*FINISHED_ARGS, "--out", str(folder)], capsys,
                       f"{run_file}: is not a regular file")


def test_out_of_memory(monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    import roughnav.sim.world

    def no_memory(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise MemoryError

    monkeypatch.setattr(roughnav.sim.world, "load_world", no_memory)
    assert_cli_refuses(["world", "show", "simple"], capsys, "out of memory")


def test_a_million_metre_arena(tmp_path: Path) -> None:
    """Once 'Unable to allocate 2.84 PiB': the solvability grid gets coarser cells instead."""
    world = tmp_path / "big.yaml"
    world.write_text("arena: {width: 1000000, height: 1000000}\nstart: {x: 1, y: 1, heading: 0}\n"
                     "goal: {x: 999990, y: 999990, half_size: 0.3}\n")
    res = roughnav(["world", "show", str(world)])
    assert res.returncode == 0 and res.stderr == "", res.stderr
    assert "arena 1e+06 x 1e+06 m" in res.stdout
    assert "solvable for robot radius 0.2: unknown (an arena this large is checked on a" in \
        res.stdout


def test_a_negative_seed(capsys) -> None:  # type: ignore[no-untyped-def]
    assert_cli_refuses(["world", "random", "--seed", "-1"], capsys, "--seed", "-1 is not in the "
                       "range x>=0")


@pytest.mark.parametrize("address", ["127.0.0.1", "127.0.0.1:abc", "ray://host", "h:0",
                                     "127.0.0.1:99999"])
def test_malformed_ray_addresses(address: str, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert_cli_refuses([*TINY, "--address", address, "--out", str(tmp_path / "o")], capsys,
                       "--address: must be auto, HOST:PORT or ray://HOST:PORT", repr(address))
    assert not (tmp_path / "o").exists()


class _Listener:
    """A TCP service that is not Ray: it accepts, then says nothing (or ``reply``, and closes)."""

    def __init__(self, reply: bytes | None) -> None:
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.reply = reply
        self.conns: list[socket.socket] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.reply is not None:
                conn.sendall(self.reply)
                conn.close()

    def close(self) -> None:
        self.sock.close()
        for c in self.conns:
            c.close()


@pytest.mark.parametrize("reply", [None, b"HTTP/1.1 400 Bad Request\r\n\r\n", b""],
                         ids=["silent", "http", "closes"])
def test_a_listener_that_is_not_ray(reply: bytes | None, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once a hang of more than 300 s: now at most the probe's 5 s time limit, and one line."""
    server = _Listener(reply)
    try:
        address = f"127.0.0.1:{server.port}"
        assert_cli_refuses([*TINY, "--address", address, "--out", str(tmp_path / "o")], capsys,
                           f"'{address}' answers, but not as a Ray cluster")
    finally:
        server.close()
    assert not (tmp_path / "o").exists()


def test_a_lock_error_that_is_not_in_use(tmp_path: Path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    """flock can fail for other reasons (no locks on a network file system): say which."""
    import fcntl

    def no_locks(fd: int, op: int) -> None:
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(fcntl, "flock", no_locks)
    out = tmp_path / "out"
    err = assert_cli_refuses([*TINY, "--out", str(out)], capsys,
                             f"{out}/.roughnav.lock: cannot lock the output folder: No locks "
                             "available")
    assert "in use" not in err
