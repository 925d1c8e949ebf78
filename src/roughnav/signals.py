"""How roughnav stops: SIGINT, SIGTERM and SIGHUP end a command the same way, and worker processes
never outlive the process that started them.

* :func:`install` (called by the command line) makes SIGTERM and SIGHUP raise
  :class:`Interrupted`, a ``KeyboardInterrupt``, so every ``except KeyboardInterrupt`` that ends a
  command cleanly (stop the workers, keep the finished runs) serves all three signals. A signal
  the caller ignores (``nohup``, a background job's SIGINT) stays ignored. A signal that lands
  while numba compiles a kernel is raised when the compiler has returned, and one that lands
  while a file is written (:func:`held`) when the file is complete.
* :func:`starting_workers` wraps the start of worker processes: they are born with SIGINT,
  SIGTERM and SIGHUP blocked (a Ctrl-C reaches the whole process group, and a worker still
  importing would print a traceback); in the driver the signals that arrive meanwhile wait and
  are delivered when the block ends.
* :func:`die_with_parent` (called first thing in a worker) ends the worker when its parent dies,
  however it dies (SIGKILL included): the kernel's parent-death signal on Linux, and a thread that
  watches the parent everywhere.
"""

from __future__ import annotations

import _thread
import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from types import FrameType

#: the signals that end a command, each with its exit status 128 + number
STOP_SIGNALS: tuple[int, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


class Interrupted(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread like Ctrl-C's KeyboardInterrupt."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


_last: int | None = None  # the stop signal received last, by the handlers of install()
_ended = False  # the command is ending on a stop signal (ending())
_held = 0  # depth of held() blocks in the main thread
_pending: int | None = None  # a stop signal that came inside held(), raised when it ends


def signal_of(err: BaseException) -> int:
    """The signal an interruption came from. Some libraries turn any exception a signal handler
    raises into a plain KeyboardInterrupt (Ray's ``wait`` does): then the handlers' record
    says which signal it was; without either, SIGINT."""
    return getattr(err, "signum", None) or _last or signal.SIGINT


def describe(err: BaseException) -> str:
    """``interrupted`` for Ctrl-C, ``terminated by SIGTERM`` and the like for the others."""
    signum = signal_of(err)
    return "interrupted" if signum == signal.SIGINT else \
        f"terminated by {signal.Signals(signum).name}"


def exit_status(err: BaseException) -> int:
    """128 + the signal number, as a shell reports a process ended by that signal."""
    return 128 + int(signal_of(err))


#: packages whose Python code runs called from C that does not expect an exception: numba's
#: compiler is called back by LLVM through ctypes (an exception there is printed and swallowed,
#: "Exception ignored on calling ctypes callback function", so the command would go on as if no
#: signal had come, or crash), and numba's unboxing of a Generator calls ctypes.cast without
#: checking its result (an exception there leaves a null function pointer: SIGSEGV)
_DEFER_IN = ("numba", "llvmlite", "ctypes")
RETRY_S = 0.05  # how soon a deferred signal is tried again


def _in_compiler(frame: FrameType | None) -> bool:
    while frame is not None:
        if frame.f_globals.get("__name__", "").partition(".")[0] in _DEFER_IN:
            return True
        frame = frame.f_back
    return False


def _stop(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Interrupted(signum)


def _raise(signum: int, frame: FrameType | None) -> None:
    global _last, _pending
    if _ended:  # the command is already ending on a stop signal
        return
    _last = signum
    if _held:  # raised when the held() block ends
        _pending = signum
        return
    if _in_compiler(frame):  # raise it once the compiler has returned
        retry = threading.Timer(RETRY_S, _thread.interrupt_main, (signum,))
        retry.daemon = True
        retry.start()
        return
    raise _stop(signum)


@contextlib.contextmanager
def held() -> Iterator[None]:
    """A stop signal that arrives inside the block (with the handlers of :func:`install`) is
    raised when the block ends: a file being written is finished first. A library interrupted
    half-way through a write can leave objects that fail later, out of anyone's ``except``
    (numpy's ``savez`` leaves a ZipFile whose finaliser prints "Exception ignored ... Can't close
    the ZIP file")."""
    global _held, _pending
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _held += 1
    try:
        yield
    finally:
        _held -= 1
        if not _held and _pending is not None:
            signum, _pending = _pending, None
            raise _stop(signum)  # the stop wins over an error of the block (kept as context)


def ending() -> None:
    """The command is ending on a stop signal: from now on the handlers of :func:`install`
    pass over the stop signals, so that a later one — a second Ctrl-C, or the retry of one
    deferred in the compiler — cannot turn the exit into a traceback or a death by signal."""
    global _ended
    _ended = True


_installed: set[int] = set()


def install() -> None:
    """SIGTERM and SIGHUP raise :class:`Interrupted` in the main thread, SIGINT a
    KeyboardInterrupt as usual; a signal the caller ignores stays ignored."""
    global _last, _ended, _pending
    if threading.current_thread() is not threading.main_thread():
        return
    _last = None
    _ended = False
    _pending = None
    for signum in STOP_SIGNALS:
        if signal.getsignal(signum) in (signal.SIG_DFL, signal.default_int_handler, _raise):
            signal.signal(signum, _raise)
            _installed.add(signum)


def reinstall() -> None:
    """After a library replaced the handlers (``ray.init`` installs its own SIGTERM handler, and
    Ray's C++ core one that prints a stack dump), put roughnav's back, if they were installed."""
    if threading.current_thread() is threading.main_thread():
        for signum in _installed:
            signal.signal(signum, _raise)


@contextlib.contextmanager
def starting_workers() -> Iterator[None]:
    """Block the stop signals while worker processes start (they inherit the mask; see the
    module's docstring); the ones that arrive meanwhile are delivered on leaving."""
    if not hasattr(signal, "pthread_sigmask") or \
            threading.current_thread() is not threading.main_thread():
        yield
        return
    # multiprocessing's resource tracker, started by the first worker, unblocks SIGINT and
    # SIGTERM in the calling thread when it has started: start it first, outside the block
    with contextlib.suppress(Exception):
        from multiprocessing import resource_tracker

        resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def worker_signals() -> None:
    """In a worker, first thing: ignore SIGINT (the driver handles Ctrl-C and stops the workers),
    then unblock the signals :func:`starting_workers` blocked (SIGTERM and SIGHUP end the worker at
    once, as by default)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)


_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int, interval: float = 1.0) -> None:
    """End this process when the process ``parent`` is gone: on Linux the kernel sends SIGKILL
    at the parent's death (``prctl(PR_SET_PDEATHSIG)``); everywhere, a daemon thread checks the
    parent every ``interval`` seconds (it runs whenever the compiled loop returns to Python)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # died before the death signal was armed
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(interval)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="roughnav-parent-watch", daemon=True).start()
