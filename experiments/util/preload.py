"""Imports in a background thread: a command that needs heavy libraries only after a long wait
(its report's scipy and matplotlib, after the runs) imports them while it waits, so the
report starts at once (about 1.2 s of imports moved off the command's serial path; the runs
pay part of it back in the CPU the thread takes from the workers: docs/segments.md)."""

from __future__ import annotations

import importlib
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

__all__ = ["REPORT_LIBRARIES", "preloaded"]

#: What the reports import that costs most: their statistics and their figures.
REPORT_LIBRARIES = ("scipy.stats", "scipy.integrate", "matplotlib.figure",
                    "matplotlib.backends.backend_agg")


@contextmanager
def preloaded(modules: Sequence[str]) -> Iterator[None]:
    """Import ``modules`` in a thread while the block runs, and wait for it when the block
    ends (so no import is left half done at exit). Only for a block that waits on other
    processes: a thread of this process would take the CPU from the block itself.

    >>> import sys
    >>> with preloaded(["json"]):
    ...     pass
    >>> "json" in sys.modules
    True
    """
    if not modules:
        yield
        return
    thread = threading.Thread(target=_import_all, args=(tuple(modules),), name="preload")
    thread.start()
    try:
        yield
    finally:
        thread.join()


def _import_all(modules: tuple[str, ...]) -> None:
    for name in modules:
        try:
            importlib.import_module(name)
        except Exception:  # left to the import where the module is needed, to report
            continue
