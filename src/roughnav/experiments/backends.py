"""Where runs execute: in this process, in local worker processes, or as Ray tasks.

A backend only submits a call and reports finished calls; the scheduler (:func:`run_all`) keeps
the dependency order (a complex-world "transfer" run starts from its simple-world run's Q-table,
so it is submitted when that one finishes) and hands every finished result to a callback in the
driver, which writes it. Because :func:`roughnav.experiments.runs.execute_run` is pure, results do
not depend on the backend, the worker count or the order of completion.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.connection import wait as mp_wait
from typing import Any, Protocol

import numpy as np

from roughnav import signals
from roughnav.errors import ConfigError, RoughnavError
from roughnav.experiments.runs import RunContext, RunResult, RunSpec, execute_run

BACKENDS: tuple[str, ...] = ("local", "ray")


@dataclass(frozen=True)
class Task:
    spec: RunSpec
    after: str | None = None  # key of the run whose Q-table this one starts from


class Backend(Protocol):
    def submit(self, spec: RunSpec, q_init: np.ndarray | None) -> Any: ...
    def wait_any(self, handles: list[Any]) -> list[Any]: ...
    def result(self, handle: Any) -> RunResult: ...
    def cancel(self, handles: list[Any]) -> None: ...
    def close(self) -> None: ...
    def abort(self) -> None: ...


class _Call:
    """A deferred call (hashable by identity, unlike a tuple holding an array)."""

    def __init__(self, spec: RunSpec, q_init: np.ndarray | None) -> None:
        self.spec = spec
        self.q_init = q_init


class SerialBackend:
    """Runs the calls one by one in this process (``--workers 1``), each when it is collected,
    so every result is written before the next run starts."""

    def __init__(self, ctx: RunContext) -> None:
        self.ctx = ctx

    def submit(self, spec: RunSpec, q_init: np.ndarray | None) -> _Call:
        return _Call(spec, q_init)

    def wait_any(self, handles: list[Any]) -> list[Any]:
        return handles[:1]

    def result(self, handle: _Call) -> RunResult:
        return execute_run(handle.spec, self.ctx, handle.q_init)

    def cancel(self, handles: list[Any]) -> None:
        pass

    def close(self) -> None:
        pass

    def abort(self) -> None:
        pass


def _worker_main(conn: Connection, ctx: RunContext, driver: int) -> None:
    """A local worker: receive ``(job id, spec, q_init)``, send back ``(job id, ok, result or
    exception)``, until told to stop (None) or the driver is gone (the pipe closes, or the
    process ``driver`` dies: then the worker ends at once, even in the middle of a run)."""
    # Ctrl-C reaches the whole process group; the driver handles it and stops the workers
    signals.worker_signals()
    signals.die_with_parent(driver)
    # one thread per worker process: the parallelism is across processes
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        job_id, spec, q_init = msg
        try:
            reply: tuple[int, bool, Any] = (job_id, True, execute_run(spec, ctx, q_init))
        except Exception as err:  # handed to the driver, which raises it
            reply = (job_id, False, err)
        try:
            try:
                conn.send(reply)
            except (TypeError, AttributeError, ValueError):  # an exception that does not pickle
                conn.send((job_id, False, RuntimeError(f"{type(reply[2]).__name__}: {reply[2]}")))
        except OSError:  # the driver is gone
            return


def _died(spec: RunSpec, proc: Any) -> RoughnavError:
    """A worker that died (killed, out of memory): one line, with what to do."""
    proc.join(timeout=5)  # its pipe may close a moment before it can be reaped
    code = proc.exitcode
    how = f"was killed by signal {-code}" if code is not None and code < 0 else \
        f"exited (code {code})"
    return RoughnavError(f"a worker process {how} while running {spec.key}; the finished runs "
                         "are kept: run the same command again to resume")


class _Job:
    def __init__(self, job_id: int, spec: RunSpec, q_init: np.ndarray | None) -> None:
        self.id = job_id
        self.spec = spec
        self.q_init = q_init
        self.done = False
        self.ok = False
        self.value: Any = None


class LocalBackend:
    """Worker processes started with ``spawn`` (safe with numba and threads; the compiled
    kernels load from numba's on-disk cache, warmed by the driver), one pipe each.

    Not a ``ProcessPoolExecutor``: that one's result queue is read by a background thread, and a
    worker stopped in the middle of sending a result (Ctrl-C, terminate) leaves that thread
    blocked for ever, so the program hangs at exit. Here the driver does all the reading itself,
    each worker has its own pipe, and stopping means killing the workers and dropping their
    pipes: Ctrl-C (SIGTERM, SIGHUP) stops at once, and the runs in flight are simply run again on
    resume. A worker also ends by itself when the driver dies, however it dies
    (:func:`roughnav.signals.die_with_parent`): no orphan keeps computing. The context (worlds,
    configs, shield) goes to each worker once, at start."""

    def __init__(self, ctx: RunContext, workers: int) -> None:
        mp = multiprocessing.get_context("spawn")
        self._procs: list[Any] = []
        self._conns: list[Connection] = []
        self._busy: dict[int, _Job] = {}  # worker index -> its job
        self._queue: list[_Job] = []
        self._jobs = 0
        # a Ctrl-C (or SIGTERM, SIGHUP) that arrives while the workers start is delivered here
        # when they all have started (so that abort() knows every one of them), and never in a
        # worker that is still importing (it would print a traceback)
        try:
            with signals.starting_workers():
                for _ in range(workers):
                    parent, child = mp.Pipe()
                    proc = mp.Process(target=_worker_main, args=(child, ctx, os.getpid()),
                                      daemon=True, name="roughnav-worker")
                    proc.start()
                    child.close()
                    self._procs.append(proc)
                    self._conns.append(parent)
        except BaseException:
            self.abort()
            raise

    def _dispatch(self) -> None:
        for i in range(len(self._procs)):
            if not self._queue:
                return
            if i not in self._busy:
                job = self._queue.pop(0)
                try:
                    self._conns[i].send((job.id, job.spec, job.q_init))
                except OSError:  # the worker is gone
                    raise _died(job.spec, self._procs[i]) from None
                self._busy[i] = job

    def submit(self, spec: RunSpec, q_init: np.ndarray | None) -> _Job:
        self._jobs += 1
        job = _Job(self._jobs, spec, q_init)
        self._queue.append(job)
        self._dispatch()
        return job

    def wait_any(self, handles: list[_Job]) -> list[_Job]:
        while not any(h.done for h in handles):
            busy = {self._conns[i]: i for i in self._busy}
            if not busy:
                raise RuntimeError("waiting for a run that was never started")
            sentinels = {self._procs[i].sentinel: i for i in self._busy}
            for ready in mp_wait([*busy, *sentinels]):
                i = busy.get(ready) if ready in busy else sentinels[ready]
                if i not in self._busy:  # its result was read in this round already
                    continue
                if ready not in busy and not self._conns[i].poll():
                    # the worker exited (a result it sent first would still be readable)
                    raise _died(self._busy[i].spec, self._procs[i])
                try:
                    job_id, ok, value = self._conns[i].recv()
                except (EOFError, OSError):
                    raise _died(self._busy[i].spec, self._procs[i]) from None
                job = self._busy.pop(i)
                assert job_id == job.id
                job.done, job.ok, job.value = True, ok, value
            self._dispatch()
        return [h for h in handles if h.done]  # submission order: deterministic

    def result(self, handle: _Job) -> RunResult:
        if not handle.ok:
            raise handle.value
        return handle.value

    def cancel(self, handles: list[_Job]) -> None:
        drop = {id(h) for h in handles}
        self._queue = [j for j in self._queue if id(j) not in drop]

    def close(self) -> None:
        """Stop the workers when all is done."""
        for conn in self._conns:
            with contextlib.suppress(OSError):
                conn.send(None)
        for proc in self._procs:
            proc.join(timeout=10)
        self.abort()

    def abort(self) -> None:
        """Stop at once (after Ctrl-C or an error): the runs in flight are lost, the finished
        ones are on disk already. SIGKILL: a worker holds nothing to save, and one still
        starting has SIGTERM blocked."""
        for proc in self._procs:
            if proc.is_alive():
                proc.kill()
        for proc in self._procs:
            proc.join(timeout=10)
        for conn in self._conns:
            conn.close()
        self._procs, self._conns, self._busy, self._queue = [], [], {}, []


class RayBackend:
    """Ray tasks on a local Ray (started here) or an existing cluster (``address``)."""

    def __init__(self, ctx: RunContext, address: str | None = None,
                 workers: int | None = None, quiet: bool = False) -> None:
        import logging

        if address:
            hostport = parse_address(address)
            if hostport is not None:
                check_reachable(address, *hostport)
        try:
            import ray
        except ImportError:
            raise ConfigError("--backend ray needs Ray: pip install 'roughnav[distributed]'") \
                from None
        self.ray = ray
        self._started = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                      "logging_level": logging.WARNING if quiet else logging.INFO}
            if address:
                kwargs["address"] = address
            elif workers:
                kwargs["num_cpus"] = workers
            try:
                ray.init(**kwargs)
            except Exception as err:  # ConnectionError, ValueError, RuntimeError, ...
                text = " ".join(str(err).split())[:200] or err.__class__.__name__
                what = f"connect to Ray at {address!r}" if address else "start a local Ray"
                raise ConfigError(f"cannot {what}: {text}") from None
            finally:
                # ray.init replaces the SIGTERM handler (and its C++ core prints a stack dump)
                signals.reinstall()
            self._started = True
        # a Ray started here ends with its workers at shutdown, so abort needs no cancel
        self._own_cluster = self._started and not address
        self._ctx_ref = ray.put(ctx)
        self._remote = ray.remote(num_cpus=1)(execute_run)

    def submit(self, spec: RunSpec, q_init: np.ndarray | None) -> Any:
        return self._remote.remote(spec, self._ctx_ref, q_init)

    def wait_any(self, handles: list[Any]) -> list[Any]:
        done, _ = self.ray.wait(handles, num_returns=1)
        return [h for h in handles if h in done]

    def result(self, handle: Any) -> RunResult:
        return self.ray.get(handle)

    def cancel(self, handles: list[Any]) -> None:
        if self._own_cluster:
            # ray.shutdown() (abort) stops every worker of a Ray started here; force-cancelling
            # tasks as they are pushed to workers can instead crash the driver inside Ray
            # (RAY_CHECK "Tried to complete task that was not pending", seen once in CI with
            # Ray 2.61; ray-project/ray#54846)
            return
        for h in handles:
            self.ray.cancel(h, force=True)

    def close(self) -> None:
        if self._started:
            self.ray.shutdown()

    def abort(self) -> None:
        self.close()  # on a cluster not started here run_all has cancelled the tasks


def parse_address(address: str) -> tuple[str, int] | None:
    """(host, port) of ``HOST:PORT`` or ``ray://HOST:PORT``; None for ``auto`` and ``local``
    (Ray's own). ConfigError for anything else."""
    a = address.strip()
    if a in ("auto", "local"):
        return None
    rest = a.removeprefix("ray://")
    host, sep, port = rest.rpartition(":")
    host = host.removeprefix("[").removesuffix("]")  # [::1]:6379
    if not sep or not host or "/" in host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError(f"must be auto, HOST:PORT or ray://HOST:PORT, with a port from 1 to "
                          f"65535 (got {address!r})", where="--address")
    return host, int(port)


# an HTTP/2 client's first bytes (the connection preface and an empty SETTINGS frame): Ray's
# servers speak gRPC, over HTTP/2, and answer with a SETTINGS frame of their own and an
# acknowledgement of ours (a SETTINGS frame with the ACK flag), which the client acknowledges too
_H2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])
_H2_SETTINGS = 4
_H2_ACK = 1
_H2_SETTINGS_ACK = bytes([0, 0, 0, _H2_SETTINGS, _H2_ACK, 0, 0, 0, 0])
_H2_MAX_FRAME = 1 << 14  # the default largest frame a peer may send before settings say more


def _h2_handshake(sock: Any, deadline: float) -> bool:
    """Send the client preface and read frames until the peer has sent its SETTINGS and
    acknowledged ours: a completed HTTP/2 handshake. False when ``deadline`` (monotonic) passes
    first, the peer closes, or it sends anything but HTTP/2 frames. A peer that sends one
    SETTINGS frame and then stays silent once passed a check of the first frame alone, and
    ray.init then waited for it for minutes."""
    import time

    def read(n: int) -> bytes | None:
        data = b""
        while len(data) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            sock.settimeout(left)
            chunk = sock.recv(n - len(data))
            if not chunk:
                return None
            data += chunk
        return data

    try:
        sock.sendall(_H2_PREFACE)
        theirs = acked = False
        while not (theirs and acked):
            head = read(9)
            if head is None:
                return False
            length, kind, flags = int.from_bytes(head[:3], "big"), head[3], head[4]
            if length > _H2_MAX_FRAME or (not theirs and kind != _H2_SETTINGS):
                return False  # the server's first frame must be its SETTINGS (RFC 9113 3.4)
            if length and read(length) is None:
                return False
            if kind == _H2_SETTINGS:
                if flags & _H2_ACK:
                    acked = True
                else:
                    theirs = True
                    sock.sendall(_H2_SETTINGS_ACK)
    except OSError:  # a timeout, or the connection reset
        return False
    return True


def check_reachable(address: str, host: str, port: int, timeout: float = 5.0) -> None:
    """Fail fast, in one line, when nothing answers at ``host:port`` or what answers does not
    complete an HTTP/2 handshake as a gRPC server does (Ray itself retries for minutes either
    way): connecting and the handshake together take at most ``timeout`` seconds. With TLS
    (``RAY_USE_TLS``) only the connection is checked."""
    import socket
    import time

    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except OSError as err:
        raise ConfigError(f"cannot reach a Ray cluster at {address!r} "
                          f"({err.strerror or err.__class__.__name__})") from None
    with sock:
        if os.environ.get("RAY_USE_TLS", "0").lower() not in ("0", "", "false"):
            return
        if not _h2_handshake(sock, deadline):
            raise ConfigError(f"{address!r} answers, but not as a Ray cluster (no gRPC handshake "
                              f"within {timeout:g} s); check the address and port")


def make_backend(name: str, ctx: RunContext, workers: int | None = None,
                 address: str | None = None, quiet: bool = False) -> Backend:
    if name == "ray":
        return RayBackend(ctx, address, workers, quiet)
    if name != "local":
        raise ConfigError(f"unknown backend {name!r} (choose from: {', '.join(BACKENDS)})")
    n = workers or os.cpu_count() or 1
    return SerialBackend(ctx) if n <= 1 else LocalBackend(ctx, n)


def run_all(backend: Backend, tasks: Iterable[Task], done: dict[str, np.ndarray],
            on_result: Callable[[RunResult], None]) -> None:
    """Run ``tasks`` on ``backend``. ``done`` maps finished run keys to their Q-tables (from
    earlier, resumed work); a task whose ``after`` run is not finished waits for it. Each result
    goes to ``on_result`` in the driver as soon as it arrives."""
    waiting = list(tasks)
    running: dict[Any, Task] = {}
    known = dict(done)

    def launch() -> None:
        still = []
        for t in waiting:
            if t.after is None or t.after in known:
                q0 = known[t.after] if t.after is not None else None
                running[backend.submit(t.spec, q0)] = t
            else:
                still.append(t)
        waiting[:] = still

    try:
        launch()
        while running:
            for h in backend.wait_any(list(running)):
                running.pop(h)
                result = backend.result(h)
                known[result.spec.key] = result.q_table
                on_result(result)
            launch()
        if waiting:  # a dependency that was never scheduled: a bug in the plan
            raise RuntimeError(f"unscheduled dependency for {waiting[0].spec.key}")
    except BaseException:
        backend.cancel(list(running))
        raise
