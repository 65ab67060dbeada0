"""Local worker processes end with the process that started them, whatever ends it (a
SIGKILL included): on Linux the kernel kills a worker when its parent dies (prctl
PR_SET_PDEATHSIG), and everywhere a thread in the worker watches its parent's pid and ends the
worker at once when it changes. Workers ignore SIGINT: Ctrl-C reaches the whole process group,
and the parent, not each worker, decides what to do (it stops them). A worker is started with
SIGINT blocked, so one that is still importing when Ctrl-C comes does not print a traceback."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from multiprocessing.context import SpawnContext, SpawnProcess

__all__ = ["POLL_SECONDS", "WorkerContext", "die_with_parent", "worker_init"]

#: How often a worker's watcher thread looks at its parent.
POLL_SECONDS = 0.25
_PR_SET_PDEATHSIG = 1


def _kill_self() -> None:
    os.kill(os.getpid(), signal.SIGKILL)  # no clean-up: nothing more is written


def _watch(parent: int) -> None:
    while True:
        time.sleep(POLL_SECONDS)
        if os.getppid() != parent:
            _kill_self()


def die_with_parent(parent: int, *, kernel: bool = True) -> None:
    """End this process as soon as ``parent`` (its parent's pid) is gone. ``kernel`` asks
    Linux to send SIGKILL at the parent's death too; use it only when the parent's thread
    that starts this process lives as long as the parent (Linux signals when that thread
    ends)."""
    if kernel and sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass  # the watcher below still works
    if os.getppid() != parent:  # the parent died before we could ask
        _kill_self()
    threading.Thread(target=_watch, args=(parent,), name="pursuit-bn-lifeline",
                     daemon=True).start()


@contextmanager
def _sigint_blocked() -> Iterator[None]:
    """SIGINT held back in this thread (a process started meanwhile inherits the mask); one
    that arrives meanwhile is delivered after."""
    if not hasattr(signal, "pthread_sigmask"):  # Windows: no masks
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class WorkerProcess(SpawnProcess):
    """A spawned process that starts with SIGINT blocked (``worker_init`` then ignores it)."""

    def start(self) -> None:
        with _sigint_blocked():
            super().start()


class WorkerContext(SpawnContext):
    """The "spawn" start method with ``WorkerProcess``: the pool's ``mp_context``."""

    Process = WorkerProcess


def worker_init(parent: int, kernel: bool) -> None:
    """The initializer of every local worker process: ignore SIGINT (then let go of a
    Ctrl-C held back since the start), die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    die_with_parent(parent, kernel=kernel)
