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
import signal
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.connection import wait as mp_wait
from typing import Any, Protocol

import numpy as np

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


def _worker_main(conn: Connection, ctx: RunContext) -> None:
    """A local worker: receive ``(job id, spec, q_init)``, send back ``(job id, ok, result or
    exception)``, until told to stop (None) or the driver is gone (the pipe closes)."""
    # one thread per worker process: the parallelism is across processes
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    # Ctrl-C reaches the whole process group; the driver handles it and stops the workers
    signal.signal(signal.SIGINT, signal.SIG_IGN)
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
    each worker has its own pipe, and stopping means terminating the workers and dropping
    their pipes: Ctrl-C stops at once, and the runs in flight are simply run again on resume.
    The context (worlds, configs, shield) goes to each worker once, at start."""

    def __init__(self, ctx: RunContext, workers: int) -> None:
        mp = multiprocessing.get_context("spawn")
        self._procs: list[Any] = []
        self._conns: list[Connection] = []
        self._busy: dict[int, _Job] = {}  # worker index -> its job
        self._queue: list[_Job] = []
        self._jobs = 0
        # SIGINT blocked while the workers start: they inherit the mask, so a Ctrl-C that
        # reaches the process group while a worker is still importing cannot print its
        # traceback; here it is delivered (as KeyboardInterrupt) once the mask is restored
        masked = hasattr(signal, "pthread_sigmask")
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if masked else None
        try:
            for _ in range(workers):
                parent, child = mp.Pipe()
                proc = mp.Process(target=_worker_main, args=(child, ctx), daemon=True,
                                  name="roughnav-worker")
                proc.start()
                child.close()
                self._procs.append(proc)
                self._conns.append(parent)
        except BaseException:
            self.abort()
            raise
        finally:
            if old is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, old)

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
                i = busy.get(ready) if ready in busy else sentinels[ready]  # type: ignore[index]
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
        return handle.value  # type: ignore[no-any-return]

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
        ones are on disk already."""
        for proc in self._procs:
            if proc.is_alive():
                proc.terminate()
        for proc in self._procs:
            proc.join(timeout=10)
        for conn in self._conns:
            conn.close()
        self._procs, self._conns, self._busy, self._queue = [], [], {}, []


class RayBackend:
    """Ray tasks on a local Ray (started here) or an existing cluster (``address``)."""

    def __init__(self, ctx: RunContext, address: str | None = None,
                 workers: int | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError("--backend ray needs Ray: pip install 'roughnav[distributed]'") \
                from None
        self.ray = ray
        self._started = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
            if address:
                _check_reachable(address)
                kwargs["address"] = address
            elif workers:
                kwargs["num_cpus"] = workers
            try:
                ray.init(**kwargs)
            except ConnectionError as err:
                raise ConfigError(f"cannot connect to Ray at {address!r}: {err}") from None
            self._started = True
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
        for h in handles:
            self.ray.cancel(h, force=True)

    def close(self) -> None:
        if self._started:
            self.ray.shutdown()

    def abort(self) -> None:
        self.close()  # run_all has cancelled the tasks in flight (force=True)


def _check_reachable(address: str, timeout: float = 5.0) -> None:
    """Fail fast with one line when a host:port address does not answer (Ray itself retries
    for minutes). ``auto`` and addresses without a port are left to Ray."""
    import socket

    hostport = address.split("://", 1)[-1]
    host, sep, port = hostport.rpartition(":")
    if not sep or not port.isdigit():
        return
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as err:
        raise ConfigError(f"cannot reach a Ray cluster at {address!r} "
                          f"({err.strerror or err.__class__.__name__})") from None


def make_backend(name: str, ctx: RunContext, workers: int | None = None,
                 address: str | None = None) -> Backend:
    if name == "ray":
        return RayBackend(ctx, address, workers)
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
