"""Progress on stderr, for trials and for runs; off with ``--quiet``. On a terminal a tqdm
bar; written to a file or a pipe (a log, CI), a plain line at most every ``LINE_SECONDS``
and one at the end, never the thousands of redraws a bar would leave there."""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from typing import Any, Protocol

__all__ = ["LINE_SECONDS", "Bar", "LineBar", "progress_bar", "tqdm_class", "trial_bar"]

#: Seconds between two progress lines when stderr is not a terminal.
LINE_SECONDS = 10.0


class Bar(Protocol):
    """What a progress display does."""

    def update(self, n: int = 1) -> Any: ...

    def close(self) -> None: ...


class LineBar:
    """Progress as plain lines: ``desc: done/total unit (pct%), elapsed`` at most every
    ``interval`` seconds, and (with ``leave``) a last line at ``close``."""

    def __init__(self, total: int, desc: str, unit: str, *, leave: bool = True,
                 interval: float | None = None, file: Any = None) -> None:
        self.total, self.desc, self.unit, self.leave = total, desc, unit, leave
        self.interval = LINE_SECONDS if interval is None else interval
        self.file = file
        self.done = self.shown = 0
        self.start = self.last = time.monotonic()
        self.closed = False

    def _line(self) -> None:
        self.shown = self.done
        pct = f" ({100 * self.done / self.total:.0f}%)" if self.total else ""
        print(f"{self.desc}: {self.done}/{self.total} {self.unit}s{pct}, "
              f"{time.monotonic() - self.start:.0f} s", file=self.file or sys.stderr,
              flush=True)

    def update(self, n: int = 1) -> None:
        self.done += n
        now = time.monotonic()
        if now - self.last >= self.interval:
            self.last = now
            self._line()

    def close(self) -> None:
        if not self.closed and self.leave and self.done != self.shown:
            self._line()
        self.closed = True


class _Off:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def tqdm_class() -> Any:
    """tqdm, its write lock a thread lock. Our bars live in one process (workers draw none),
    and tqdm's default lock holds a multiprocessing semaphore: under the forkserver or spawn
    start method (Python 3.14's default on Linux) a named one, registered with
    multiprocessing's resource tracker, which after a SIGKILL removes it and warns of a
    "leaked semaphore"."""
    from tqdm import tqdm

    global _LOCKED
    if not _LOCKED:
        tqdm.set_lock(threading.RLock())
        _LOCKED = True
    return tqdm


_LOCKED = False


def progress_bar(total: int, desc: str, unit: str, *, show: bool = True,
                 leave: bool = True) -> Bar:
    """A progress display over ``total`` units on stderr (see the module's docstring)."""
    if not show:
        return _Off()
    if not sys.stderr.isatty():
        return LineBar(total, desc, unit, leave=leave)
    bar: Bar = tqdm_class()(total=total, desc=desc, unit=unit, file=sys.stderr, leave=leave,
                            dynamic_ncols=True)
    return bar


def trial_bar(total: int, desc: str, show: bool = True,
              ) -> tuple[Callable[[int], None] | None, Callable[[], None]]:
    """An ``(update, close)`` pair for a display over ``total`` trials; ``(None, no-op)``
    when not shown."""
    if not show:
        return None, lambda: None
    bar = progress_bar(total, desc, "trial", leave=False)
    return bar.update, bar.close
