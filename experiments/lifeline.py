"""Local worker processes end with the process that started them, whatever ends it (a
SIGKILL included): on Linux the kernel kills a worker when its parent dies (prctl
PR_SET_PDEATHSIG), and everywhere a thread in the worker watches its parent's pid and ends the
worker at once when it changes. Workers ignore SIGINT: Ctrl-C reaches the whole process group,
and the parent, not each worker, decides what to do (it stops them)."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

__all__ = ["POLL_SECONDS", "die_with_parent", "worker_init"]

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


def worker_init(parent: int, kernel: bool) -> None:
    """The initializer of every local worker process: ignore SIGINT, die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent, kernel=kernel)
