"""Where runs execute: in this process, in local worker processes, or as Ray tasks.

A backend only submits a call and reports finished calls; the scheduler (:func:`run_all`) keeps
the dependency order (a complex-world "transfer" run starts from its simple-world run's Q-table,
so it is submitted when that one finishes) and hands every finished result to a callback in the
driver, which writes it. Because :func:`roughnav.experiments.runs.execute_run` is pure, results do
not depend on the backend, the worker count or the order of completion.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from roughnav.errors import ConfigError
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


def _init_worker() -> None:
    # one thread per worker process: the parallelism is across processes
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")


class LocalBackend:
    """A pool of worker processes started with ``spawn`` (safe with numba and threads; the
    compiled kernels load from numba's on-disk cache, warmed by the driver)."""

    def __init__(self, ctx: RunContext, workers: int) -> None:
        self.ctx = ctx
        self.pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker,
                                        mp_context=multiprocessing.get_context("spawn"))

    def submit(self, spec: RunSpec, q_init: np.ndarray | None) -> Future[RunResult]:
        return self.pool.submit(execute_run, spec, self.ctx, q_init)

    def wait_any(self, handles: list[Future[RunResult]]) -> list[Future[RunResult]]:
        done, _ = wait(handles, return_when=FIRST_COMPLETED)
        return [h for h in handles if h in done]  # keep submission order: deterministic

    def result(self, handle: Future[RunResult]) -> RunResult:
        return handle.result()

    def cancel(self, handles: list[Future[RunResult]]) -> None:
        for h in handles:
            h.cancel()

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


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
