"""Hardened edges, round two (issue 25): devices and links as outputs, numbers that cannot be
labels, the domain key, tables built by hand, a fully read-only system, Parquet at exit, and
``--out -`` / ``--out ''``.

Devices are made only inside a private mount namespace with a throwaway ``/dev`` (``unshare -m``
as root); the real ``/dev`` is never written to."""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from roughnav.errors import InputError
from tests.resilience.sandbox import ROOT, assert_one_line, roughnav, run
from tests.resilience.test_refuse import run as cli

TABLE = "a,b,d\n1,x,0\n2,y,1\n1,y,1\n"


@pytest.fixture
def table(tmp_path: Path) -> Path:
    path = tmp_path / "t.csv"
    path.write_text(TABLE)
    return path


def _root_namespace() -> bool:
    """Can this process make a private mount namespace with a throwaway /dev (root only)?"""
    if os.geteuid() != 0 or shutil.which("unshare") is None:
        return False
    try:
        res = subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs tmpfs /dev"],
                             capture_output=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):
        return False
    return res.returncode == 0


# the throwaway /dev: the devices of the issue, /dev/stdout as on Linux, and a link to a file
_DEV = """
mount -t tmpfs tmpfs /dev
mknod -m 666 /dev/null c 1 3; mknod -m 666 /dev/full c 1 7
mknod -m 666 /dev/zero c 1 5; mknod -m 666 /dev/urandom c 1 9
ln -s /proc/self/fd /dev/fd; ln -s /proc/self/fd/1 /dev/stdout
"""


def _in_private_dev(script: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    if not _root_namespace():
        pytest.skip("needs root and unshare -m (a private mount namespace for a throwaway /dev)")
    return run(["unshare", "-m", "sh", "-c", _DEV + script], env=env, cwd=ROOT)


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT / "src"), "MPLBACKEND": "Agg"}


# ------------------------------------------------------------------------------------------------
# 1. devices and links as --out
# ------------------------------------------------------------------------------------------------
def test_devices_as_out_are_written_through_never_replaced(table: Path, tmp_path: Path) -> None:
    """Once each device was replaced by a regular 0644 file, exit 0."""
    rules = tmp_path / "r.json"
    assert roughnav(["reduce", str(table), "-d", "d", "--out", str(rules)]).returncode == 0
    t, r = str(table), str(rules)
    commands = {
        "predict": ["predict", r, t],
        "classify": ["classify", t, "-d", "d", "--test", t, "--inducer", "lem2"],
        "reduce": ["reduce", t, "-d", "d"],
        "discretize": ["discretize", t, "-d", "d", "--conditions", "a"],
        "world": ["world", "show", "simple"],
    }
    # the commands run in one process (each as the command line runs it), inside the namespace
    script = textwrap.dedent(f"""
        import contextlib, io, sys
        from roughnav.cli import main
        for name, args in {commands!r}.items():
            for dev in ("/dev/null", "/dev/full", "/dev/zero", "/dev/urandom", "/dev/stdout"):
                err = io.StringIO()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                    try:
                        main([*args, "--out", dev])
                    except SystemExit as e:
                        code = e.code
                print(name, dev, code, err.getvalue().strip(), file=sys.__stderr__)
    """)
    lines = [f"{shlex.quote(sys.executable)} -c {shlex.quote(script)} >/dev/null 2>&1 "
             f"2>\"$T/report\"; cat \"$T/report\"",
             "stat -c '%F %n' /dev/null /dev/full /dev/zero /dev/urandom"]
    env = {**_env(), "T": str(tmp_path)}
    res = _in_private_dev("\n".join(lines), env=env)
    out = res.stdout.splitlines()
    report, kinds = out[:-4], out[-4:]
    assert len(report) == 25, res.stdout + res.stderr
    for line in report:
        _, dev, code, *err = line.rstrip().split(" ", 3)
        if dev == "/dev/full":
            assert code == "2" and err == [f"roughnav: error: {dev}: cannot write: No space left "
                                           "on device (the disk is full)"], line
        else:
            assert code == "0" and not err, line
    assert kinds == [f"character special file /dev/{d}" for d in ("null", "full", "zero",
                                                                   "urandom")]  # not replaced


def test_a_link_as_out_is_refused_with_one_line(table: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    target = tmp_path / "real.json"
    target.write_text("the user's")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    code, _, err = cli(["reduce", str(table), "-d", "d", "--quiet", "--out", str(link)], capsys)
    assert code == 2
    assert err == (f"roughnav: error: {link}: is a symbolic link (to {target}); roughnav does not "
                   "replace links: give the file it points to as the output\n")
    assert link.is_symlink() and target.read_text() == "the user's"
    # naming the target is asking for it
    assert cli(["reduce", str(table), "-d", "d", "--quiet", "--out", str(target)], capsys)[0] == 0
    assert link.is_symlink() and json.loads(target.read_text())["format"] == "roughnav-rules"


def test_a_fifo_as_out_is_written_through(table: Path, tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = subprocess.Popen(["cat", str(fifo)], stdout=subprocess.PIPE, text=True)
    res = roughnav(["reduce", str(table), "-d", "d", "--quiet", "--out", str(fifo)])
    out, _ = reader.communicate(timeout=60)
    assert res.returncode == 0, res.stderr
    assert json.loads(out)["format"] == "roughnav-rules"
    assert fifo.is_fifo()


# ------------------------------------------------------------------------------------------------
# 11. --out - and --out ''
# ------------------------------------------------------------------------------------------------
def test_out_dash_is_standard_output(table: Path, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once a file named '-' was written."""
    monkey = tmp_path / "cwd"
    monkey.mkdir()
    os.chdir(monkey)
    code, out, err = cli(["reduce", str(table), "-d", "d", "--quiet", "--out", "-"], capsys)
    assert code == 0 and json.loads(out)["format"] == "roughnav-rules"
    assert "rules written to standard output" in err and "Decision table" in err
    code, out, err = cli(["discretize", str(table), "-d", "d", "--conditions", "a", "--out", "-"],
                         capsys)
    assert code == 0 and json.loads(out)["format"] == "roughnav-cuts"
    rules = tmp_path / "r.json"
    assert cli(["reduce", str(table), "-d", "d", "--quiet", "--out", str(rules)], capsys)[0] == 0
    code, out, err = cli(["predict", str(rules), str(table), "--quiet", "--out", "-"], capsys)
    assert code == 0 and out.splitlines()[0] == "row,d,by" and "3 rows" in err
    code, out, err = cli(["classify", str(table), "-d", "d", "--test", str(table), "--inducer",
                          "lem2", "--quiet", "--out", "-"], capsys)
    assert code == 0 and out.splitlines()[0] == "row,d" and "Classifier on" in err
    code, out, err = cli(["world", "random", "--seed", "1", "--out", "-"], capsys)
    assert code == 0 and out.startswith("name: random-1")
    assert not list(monkey.iterdir())  # no file named '-'
    code, _, err = cli(["reduce", str(table), "-d", "d", "--json", "--out", "-"], capsys)
    assert code == 2 and "--out - and --json" in err


def test_world_show_out_dash_writes_a_png_to_stdout(tmp_path: Path) -> None:
    res = subprocess.run([sys.executable, "-m", "roughnav", "world", "show", "simple", "--out",
                          "-"], capture_output=True, timeout=120, check=False, cwd=tmp_path,
                         env=_env())
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith(b"\x89PNG") and b"wrote a PNG to standard output" in res.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("args", [["reduce", "T", "-d", "d"], ["predict", "T", "T"],
                                  ["train", "--cycles", "1"], ["rules", "learn"],
                                  ["world", "show", "simple"]])
def test_an_empty_out_is_refused(args: list[str], table: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once "Device or resource busy" (the empty name became '.', the current folder)."""
    argv = [str(table) if a == "T" else a for a in args]
    code, _, err = cli([*argv, "--out", ""], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "Invalid value for '--out': the name is empty" in err, err


def test_predict_with_stdout_closed_is_one_line(table: Path, tmp_path: Path) -> None:
    """Once a TypeError traceback (`predict >&-`)."""
    rules = tmp_path / "r.json"
    assert roughnav(["reduce", str(table), "-d", "d", "--out", str(rules)]).returncode == 0
    res = run(["sh", "-c", '"$0" -m roughnav predict "$1" "$2" --quiet >&-', sys.executable,
               str(rules), str(table)], env=_env())
    assert_one_line(res, "roughnav: error: cannot write to standard output: it is closed")


# ------------------------------------------------------------------------------------------------
# 2. numbers that cannot be labels exactly
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("column, message", [
    ([1e19, 2e19, 1e19], "row 1, column 'D': value 1e+19 is beyond the 64-bit integers"),
    ([2**64 - 1, 1, 2**64 - 1], "row 1, column 'D': value 18446744073709551615 is beyond the "
                                "64-bit signed integers"),
])
def test_parquet_numbers_beyond_int64_are_refused(column: list, message: str, tmp_path: Path,  # type: ignore[type-arg]
                                                  capsys) -> None:  # type: ignore[no-untyped-def]
    """Once 1e19 and 2e19 read as one class, -2^63; 2^64 - 1 as -1."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = tmp_path / "big.parquet"
    arr = pa.array(column, pa.uint64() if isinstance(column[0], int) else pa.float64())
    pq.write_table(pa.table({"a": [1, 2, 3], "D": arr}), path)
    code, _, err = cli(["reduce", str(path), "-d", "D", "--quiet"], capsys)
    assert code == 2 and err.count("\n") == 1 and message in err, err
    # 2^63 - 1 is a label still
    pq.write_table(pa.table({"a": [1, 2, 3], "D": pa.array([2**63 - 1, 1, 2**63 - 1],
                                                           pa.uint64())}), path)
    from roughnav.roughsets import DecisionTable

    assert DecisionTable.from_file(path, decision="D").dlabels == (1, 2**63 - 1)


# ------------------------------------------------------------------------------------------------
# 3. the domain key
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("m", [8, 9, 12])
def test_the_domain_key_cannot_overflow(m: int) -> None:
    """9 attributes of 255 values once overflowed int64: the first attribute dropped out of the
    key, so a row differing from a domain tuple only there was 'inside'."""
    from roughnav.roughsets.rules.voting import _in_domain

    k = 255
    rules = SimpleNamespace(domain=[(i,) * m for i in range(k)])
    rows = np.array([[1] * m, [0] + [1] * (m - 1), [7] * m, [7] * (m - 1) + [8]])
    cols = [(rows[:, j], tuple(range(k))) for j in range(m)]
    assert _in_domain(rules, cols, len(rows)).tolist() == [True, False, True, False]  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------------
# 4. tables built by hand
# ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("codes, dcodes, message", [
    ([[0, 5], [1, 0]], [0, 1], "attribute 'b' has code 5, outside its 2 labels"),
    ([[0, -1], [1, 0]], [0, 1], "attribute 'b' has code -1"),
    ([[0, 1], [1, 0]], [0, 3], "attribute 'd' has code 3"),
    ([[0.0, 1.0], [1.0, 0.0]], [0, 1], "condition codes must be integers (got float64)"),
    ([[0, 1], [1, 0]], [0.0, 1.0], "decision codes must be integers"),
    ([[0, 1]], [0, 1], "one decision code per object"),
])
def test_a_table_built_by_hand_is_checked(codes: list, dcodes: list, message: str) -> None:  # type: ignore[type-arg]
    from roughnav.roughsets import DecisionTable

    with pytest.raises(InputError, match="DecisionTable") as exc:
        DecisionTable(("a", "b"), "d", np.array(codes), np.array(dcodes), ((0, 1), (0, 1)), (0, 1))
    assert message in str(exc.value)


def test_kernels_never_see_a_bad_table_in_a_subprocess() -> None:
    """Once greedy_reduct exited 139 and all_reducts crashed at exit."""
    script = textwrap.dedent("""
        import numpy as np
        from roughnav.errors import InputError
        from roughnav.roughsets import DecisionTable, all_reducts, greedy_reduct
        for f in (greedy_reduct, all_reducts):
            try:
                t = DecisionTable(("a", "b"), "d", np.array([[0, 10**6], [1, 0]]), np.array([0, 1]),
                                  ((0, 1), (0, 1)), (0, 1))
                f(t)
            except InputError as e:
                print("refused:", e)
        t = DecisionTable(("a", "b"), "d", np.array([[0, 1], [1, 0]]), np.array([0, 1]),
                          ((0, 1), (0, 1)), (0, 1))
        print(greedy_reduct(t), all_reducts(t))
    """)
    res = run([sys.executable, "-c", script], env=_env())
    assert res.returncode == 0, res.stderr
    assert res.stdout.count("refused: DecisionTable: attribute 'b' has code 1000000") == 2
    assert res.stdout.splitlines()[-1] == "['a'] [['a'], ['b']]"


def test_missing_value_completion_refuses_float_decisions() -> None:
    from roughnav.roughsets import MissingValues

    with pytest.raises(InputError, match="decisions must be integer codes"):
        MissingValues("concept_most_common").fit_complete(np.array([[0, -1], [1, 0]]),
                                                          np.array([0.5, 1.0]))


# ------------------------------------------------------------------------------------------------
# 8. a read-only system
# ------------------------------------------------------------------------------------------------
def test_help_version_and_import_on_a_read_only_system(tmp_path: Path) -> None:
    """Install, home and every temporary folder read-only (``docker run --read-only``): once
    "No usable temporary directory" for --help, --version and import roughnav."""
    if not _root_namespace():
        pytest.skip("needs root and unshare -m (read-only bind mounts)")
    site, home = tmp_path / "site", tmp_path / "home"
    shutil.copytree(ROOT / "src" / "roughnav", site / "roughnav",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    home.mkdir()
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(home),
           "PYTHONPATH": str(site), "TMPDIR": str(tmp_path), "LANG": "C.UTF-8",
           "PYTHONDONTWRITEBYTECODE": "1"}
    ro = [str(tmp_path), "/tmp", "/var/tmp"]
    setup = " && ".join(f"mount --bind {shlex.quote(f)} {shlex.quote(f)} && "
                        f"mount -o remount,bind,ro {shlex.quote(f)}" for f in ro if Path(f).is_dir())
    script = "; ".join([
        'cd "$HOME"',
        '"$0" -c "import tempfile; tempfile.gettempdir()" 2>/dev/null && echo "a temp dir is writable"',
        '"$0" -c "import roughnav; print(roughnav.__version__)"',
        '"$0" -m roughnav --version',
        '"$0" -m roughnav --help | head -1',
    ])
    res = run(["unshare", "-m", "sh", "-c", f"{setup} && {script} 2>&1", sys.executable], env=env)
    assert res.stdout.splitlines() == ["0.1.0", "roughnav, version 0.1.0",
                                       "Usage: roughnav [OPTIONS] COMMAND [ARGS]..."], res.stdout


# ------------------------------------------------------------------------------------------------
# 9. Parquet at exit
# ------------------------------------------------------------------------------------------------
def test_reading_parquet_leaves_no_arrow_thread_behind(tmp_path: Path) -> None:
    """``discretize ok.parquet`` once aborted at exit in a few runs in a hundred ("terminate
    called without an active exception", exit 134): Arrow's dataset scanner left threads
    running into the interpreter's teardown. Now no thread is started by the read at all
    (benchmarks/parquet_exit_loop.py loops the real command)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = tmp_path / "ok.parquet"
    rng = np.random.default_rng(0)
    pq.write_table(pa.table({"a": rng.normal(size=3000), "b": rng.integers(0, 3, 3000),
                             "D": rng.integers(0, 2, 3000)}), path, row_group_size=300)
    script = textwrap.dedent("""
        import os, sys
        import pyarrow, pyarrow.parquet
        from roughnav.roughsets import DecisionTable, Discretizer
        before = len(os.listdir("/proc/self/task"))
        t = DecisionTable.from_file(sys.argv[1], decision="D", discretizer=Discretizer("md_global"))
        print(t.n_objects, len(os.listdir("/proc/self/task")) - before)
    """)
    res = run([sys.executable, "-c", script, str(path)], env=_env())
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["3000", "0"]


# ------------------------------------------------------------------------------------------------
# 5. long work stays interruptible; worlds beyond the renderer's scale
# ------------------------------------------------------------------------------------------------
def _world(tmp_path: Path, circle: str) -> Path:
    path = tmp_path / "w.yaml"
    path.write_text("arena: {width: 10, height: 10}\nstart: {x: 1, y: 1, heading: 0}\n"
                    f"goal: {{x: 9, y: 9, half_size: 0.3}}\ncircles:\n  - {circle}\n")
    return path


@pytest.mark.parametrize("command, circle, field", [
    (["world", "show"], "{x: 1000000000020, y: 5, r: 1e12}", "circles[0].x: 1e+12"),
    (["train", "--cycles", "1", "--world"], "{x: 1e300, y: 5, r: 1}", "circles[0].x: 1e+300"),
])
def test_a_world_beyond_the_renderers_scale_is_refused(command: list[str], circle: str,
                                                        field: str, tmp_path: Path,
                                                        capsys) -> None:  # type: ignore[no-untyped-def]
    """Once matplotlib drew the 1e12 circle for minutes, holding stop signals back; the 1e300
    circle never let train write its files."""
    path = _world(tmp_path, circle)
    code, _, err = cli([*command, str(path), "--out", str(tmp_path / "o.png")], capsys)
    assert code == 2
    assert err == (f"roughnav: error: {path}: {field} is beyond the scale of a world (at most "
                   "1e+06 in magnitude)\n")


# a render that would never end, to be stopped: savefig announces itself, then waits forever
_ENDLESS_RENDER = """
import sys, time
from matplotlib.figure import Figure
def savefig(self, *args, **kwargs):
    print("drawing", file=sys.stderr, flush=True)
    while True:
        time.sleep(0.01)
Figure.savefig = savefig
from roughnav.cli import main
main(sys.argv[1:])
"""


def test_a_stop_signal_ends_a_render(tmp_path: Path) -> None:
    """Once held back until the picture was written (the whole render ran inside the held
    block of the atomic writer)."""
    out = tmp_path / "w.png"
    proc = subprocess.Popen([sys.executable, "-c", _ENDLESS_RENDER, "world", "show", "simple",
                             "--out", str(out)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert proc.stderr is not None
        assert proc.stderr.readline() == "drawing\n"
        proc.send_signal(15)
        code = proc.wait(timeout=60)
        err = proc.stderr.read()
    finally:
        proc.kill()
    assert code == 143 and err == "roughnav: terminated by SIGTERM\n", err
    assert not out.exists() and not list(tmp_path.glob(".roughnav-tmp-*"))


def test_q_init_is_read_bounded(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`train --q-init /dev/zero` once grew by 1 GB every 1.5 s, deaf to SIGTERM."""
    code, _, err = cli(["train", "--q-init", "/dev/zero", "--cycles", "1", "--out",
                        str(tmp_path / "o")], capsys)
    assert code == 2 and err == "roughnav: error: /dev/zero: larger than 64 MiB; not a .npz file\n"
    assert not (tmp_path / "o").exists()


def test_a_planted_fifo_run_file_is_refused_unread(tmp_path: Path) -> None:
    from roughnav.experiments.runs import load_result

    fifo = tmp_path / "seed000.npz"
    os.mkfifo(fifo)  # no writer: opening it for reading would wait forever
    with pytest.raises(InputError, match="not a regular file"):
        load_result(fifo, None)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------------
# 6. the Ray address probe
# ------------------------------------------------------------------------------------------------
_SETTINGS = bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])
_SETTINGS_ACK = bytes([0, 0, 0, 4, 1, 0, 0, 0, 0])


def _listener(answer: bytes, ack: bool):  # type: ignore[no-untyped-def]
    """A listener on 127.0.0.1 that sends ``answer`` to each connection; with ``ack`` it also
    acknowledges the client's SETTINGS once the client's preface has arrived, as gRPC does."""
    import socket
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    held = []

    def serve() -> None:
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            held.append(conn)
            conn.sendall(answer)
            if ack:
                got = b""
                while len(got) < 24 + 9:
                    chunk = conn.recv(64)
                    if not chunk:
                        break
                    got += chunk
                conn.sendall(_SETTINGS_ACK)

    threading.Thread(target=serve, daemon=True).start()
    return srv, held


def test_a_listener_that_half_speaks_grpc_is_refused_in_seconds() -> None:
    """One SETTINGS frame, then silence, once passed the probe; ray.init then hung > 420 s."""
    from roughnav.errors import ConfigError
    from roughnav.experiments.backends import check_reachable

    srv, held = _listener(_SETTINGS, ack=False)
    port = srv.getsockname()[1]
    try:
        with pytest.raises(ConfigError, match="answers, but not as a Ray cluster"):
            check_reachable(f"127.0.0.1:{port}", "127.0.0.1", port, timeout=1.0)
    finally:
        srv.close()
        for c in held:
            c.close()


def test_a_listener_that_completes_the_handshake_passes() -> None:
    from roughnav.experiments.backends import check_reachable

    srv, held = _listener(_SETTINGS + bytes([0, 0, 4, 8, 0, 0, 0, 0, 0, 0, 0, 255, 255]), ack=True)
    port = srv.getsockname()[1]
    try:
        check_reachable(f"127.0.0.1:{port}", "127.0.0.1", port, timeout=30.0)
    finally:
        srv.close()
        for c in held:
            c.close()


def test_reproduce_checks_the_address_before_any_work(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`reproduce --address 127.0.0.1` once printed its 'learning rules' stage first."""
    out = tmp_path / "r"
    code, stdout, err = cli(["reproduce", "--address", "127.0.0.1", "--methods",
                             "hybrid-learned", "--seeds", "1", "--out", str(out)], capsys)
    assert code == 2 and stdout == ""
    assert err == ("roughnav: error: --address: must be auto, HOST:PORT or ray://HOST:PORT, "
                   "with a port from 1 to 65535 (got '127.0.0.1')\n")
    assert not out.exists()


# ------------------------------------------------------------------------------------------------
# 7. no traceback
# ------------------------------------------------------------------------------------------------
def test_voting_by_coverage_without_class_sizes_is_one_line(table: Path, tmp_path: Path,
                                                            capsys) -> None:  # type: ignore[no-untyped-def]
    """Once a TypeError on a rule file `reduce` had just written."""
    rules = tmp_path / "c.json"
    assert cli(["reduce", str(table), "-d", "d", "--rules", "certain", "--quiet", "--out",
                str(rules)], capsys)[0] == 0
    code, _, err = cli(["predict", str(rules), str(table), "--voting", "coverage", "--quiet"],
                       capsys)
    assert code == 2 and err.count("\n") == 1
    assert "voting by coverage needs the training class sizes" in err


@pytest.mark.parametrize("digits, message", [
    (401, "rules[0].support must be an integer from 0 to 2^53"),
    (5001, "a number with more digits than any rule file needs"),
])
def test_a_support_of_many_digits_is_one_line(digits: int, message: str, table: Path,
                                              tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once OverflowError (401 digits) and ValueError (5,001 digits)."""
    rules = tmp_path / "r.json"
    assert cli(["reduce", str(table), "-d", "d", "--quiet", "--out", str(rules)], capsys)[0] == 0
    text = rules.read_text()
    spoiled = tmp_path / "s.json"
    spoiled.write_text(text.replace('"support": 1', '"support": ' + "9" * digits, 1))
    code, _, err = cli(["predict", str(spoiled), str(table), "--quiet"], capsys)
    assert code == 2 and err == f"roughnav: error: {spoiled}: {message}" + (
        " (over 4300)\n" if digits > 4300 else "\n")


@pytest.mark.parametrize("digits, message", [
    (401, "attributes[0].cuts[0]: must be a finite number, got 10000000000000000000… "
          "(401 digits)"),
    (5001, "a number with more digits than any cut needs (over 4300)"),
])
def test_a_cut_of_many_digits_is_one_line(digits: int, message: str, tmp_path: Path,
                                          capsys) -> None:  # type: ignore[no-untyped-def]
    data = tmp_path / "n.csv"
    data.write_text("x,d\n0.5,0\n1.5,1\n2.5,1\n")
    cuts = tmp_path / "c.json"
    cuts.write_text(json.dumps({"format": "roughnav-cuts", "version": 1, "method": "md_global",
                                "attributes": [{"name": "x", "cuts": [1.0]}]})
                    .replace("1.0", "1" + "0" * (digits - 1)))
    code, _, err = cli(["reduce", str(data), "-d", "d", "--cuts", str(cuts), "--quiet"], capsys)
    assert code == 2
    assert err.count("\n") == 1 and message in err, err


def test_a_class_label_of_10_to_the_30_predicts() -> None:
    """Once OverflowError in the API's predict (the labels as int64)."""
    from roughnav.roughsets import DecisionTable, induce_rules
    from roughnav.roughsets.rules.voting import predict

    t = DecisionTable.from_rows([[1, 10**30], [2, 5], [1, 10**30]], columns=["a", "d"])
    got = predict(induce_rules(t, "certain"), [{"a": 1}, {"a": 2}])
    assert got.tolist() == [10**30, 5]


# ------------------------------------------------------------------------------------------------
# 10. bounds
# ------------------------------------------------------------------------------------------------
def test_a_wide_header_only_file_says_empty(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A header of 10^6 names once took 56 s to say "empty" (10^5 here)."""
    path = tmp_path / "h.csv"
    path.write_text(",".join(f"c{i}" for i in range(100_000)) + "\n")
    code, _, err = cli(["reduce", str(path), "--quiet"], capsys)
    assert code == 2 and err == f"roughnav: error: {path}: the table is empty (no objects)\n"


def test_a_very_wide_csv_reads_as_a_narrow_one(tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Above WIDE_COLUMNS the rows go through Python's csv module: the same table."""
    from roughnav.roughsets import DecisionTable
    from roughnav.roughsets.io import read as tio

    path = tmp_path / "w.csv"
    path.write_text('a,b,"c d",e\n1,x,"q, r",0\n\n2,y,s,1\n1, y ,s,1\n')
    narrow = DecisionTable.from_file(path, decision="e")
    monkeypatch.setattr(tio, "WIDE_COLUMNS", 2)
    wide = DecisionTable.from_file(path, decision="e")
    assert wide.labels == narrow.labels == ((1, 2), ("x", "y"), ("q, r", "s"))
    assert (wide.codes == narrow.codes).all() and (wide.dcodes == narrow.dcodes).all()
    path.write_text("a,b,c,e\n1,x,q,0\n2,y\n")
    with pytest.raises(InputError, match="line 3 has 2 fields, the header has 4"):
        DecisionTable.from_file(path, decision="e")


def test_bins_are_bounded(table: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`--bins 1e9` once tried 7.5 GiB."""
    code, _, err = cli(["discretize", str(table), "-d", "d", "--method", "equal_width", "--bins",
                        "1000000000"], capsys)
    assert code == 2 and "1000000000 is not in the range 1<=x<=1000000" in err
    from roughnav.errors import ConfigError
    from roughnav.roughsets import Discretizer

    with pytest.raises(ConfigError, match=r"bins must be a positive integer \(at most 1,000,000\)"):
        Discretizer("equal_width", bins=10**9).fit(np.zeros((2, 1)), np.zeros(2, dtype=int))


# ------------------------------------------------------------------------------------------------
# 11. smaller
# ------------------------------------------------------------------------------------------------
_ENDLESS_LEARNING = """
import sys, time
from roughnav.agents import rule_learning
def learn_rules(cfg, progress=None):
    print("learning", file=sys.stderr, flush=True)
    while True:
        time.sleep(0.01)
rule_learning.learn_rules = learn_rules
from roughnav.cli import main
main(sys.argv[1:])
"""


def test_rules_learn_ends_143_on_sigterm(tmp_path: Path) -> None:
    """Once 130 for any stop signal (the learning made endless here, to be stopped)."""
    proc = subprocess.Popen([sys.executable, "-c", _ENDLESS_LEARNING, "rules", "learn", "--quiet",
                             "--out", str(tmp_path / "o")], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert proc.stderr is not None
        assert proc.stderr.readline() == "learning\n"
        proc.send_signal(15)
        code = proc.wait(timeout=60)
        err = proc.stderr.read()
    finally:
        proc.kill()
    assert code == 143 and err == "roughnav: terminated by SIGTERM; nothing was written\n", err
    assert not (tmp_path / "o").exists()


def test_a_second_rules_learn_waits_for_the_first_to_save(tmp_path: Path) -> None:
    """Two runs into one folder: the later one once threw away its finished work ("in use by
    another roughnav process"). Here a process holds the folder's lock until the run waits."""
    out = tmp_path / "o"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent("""
        import fcntl, os, sys
        fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)
        fcntl.flock(fd, fcntl.LOCK_EX)
        print("locked", flush=True)
        sys.stdin.read()
    """), str(out / ".roughnav.lock")], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "locked\n"
        learn = subprocess.Popen([sys.executable, "-m", "roughnav", "rules", "learn", "--worlds",
                                  "1", "--cycles", "1", "--quiet", "--out", str(out)],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 env=_env())
        # wait until the run is blocked on the lock (a waiter shows in /proc/locks as "->")
        while learn.poll() is None and not any(
                line.startswith(tuple(f"{i}: ->" for i in range(1, 10000))) and
                f" {learn.pid} " in line for line in Path("/proc/locks").read_text().splitlines()):
            pass
        assert learn.poll() is None, learn.communicate()
        holder.communicate("", timeout=60)  # the first one is done: the lock is released
        stdout, stderr = learn.communicate(timeout=120)
    finally:
        holder.kill()
    assert learn.returncode == 0, stderr
    assert (out / "rules.json").is_file() and "wrote" in stdout


def test_old_mac_line_endings_are_read(tmp_path: Path) -> None:
    """CR alone once read as "table is empty"."""
    from roughnav.roughsets import DecisionTable

    path = tmp_path / "cr.csv"
    path.write_bytes(b"a,b,d\r1,x,0\r2,y,1\r")
    t = DecisionTable.from_file(path)
    assert t.n_objects == 2 and t.labels == ((1, 2), ("x", "y"))


def test_rules_with_the_missing_label_match_missing_cells() -> None:
    """Rules induced with missing="keep" name '?'; a row holding None once never matched them."""
    from roughnav.roughsets import DecisionTable, induce_rules
    from roughnav.roughsets.rules.voting import predict

    t = DecisionTable.from_rows([[None, "x", 1], ["a", "x", 0], [None, "y", 1], ["b", "y", 0]],
                                columns=["p", "q", "d"], missing="keep")
    rules = induce_rules(t, "certain")
    assert any(dict(r.conditions).get("p") == "?" for r in rules.rules)
    assert predict(rules, [{"p": None, "q": "x"}, {"p": "a", "q": "x"},
                           {"p": float("nan"), "q": "y"}]).tolist() == [1, 0, 1]


def test_to_csv_round_trip_keeps_single_type_columns(tmp_path: Path) -> None:
    """to_csv's promise, as its docstring now states it: unchanged but for a column mixing
    integer and text labels (a CSV cell has no type)."""
    from roughnav.roughsets import DecisionTable

    t = DecisionTable.from_rows([[0, "x", 1], [7, "y", 0], [0, "y", 1]], columns=["a", "b", "d"])
    t.to_csv(tmp_path / "t.csv")
    back = DecisionTable.from_file(tmp_path / "t.csv")
    assert back.labels == t.labels and back.dlabels == t.dlabels
    assert (back.codes == t.codes).all()
    mixed = DecisionTable.from_rows([[0, 1], ["x", 0]], columns=["a", "d"])
    mixed.to_csv(tmp_path / "m.csv")
    assert DecisionTable.from_file(tmp_path / "m.csv").labels == (("0", "x"),)
