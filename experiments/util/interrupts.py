"""Interrupts of a command (SIGINT, SIGTERM) as one exception, ``Interrupted``, raised in the
main thread, so that the same clean-up runs for both (workers stopped, temporaries removed,
the output folder's lock released). A signal is also remembered: Python swallows an exception
raised while it runs a finalizer (a weakref callback, ``__del__``, a cffi ``ffi.gc`` callback:
matplotlib's and pymunk's objects have many), so ``check()``, called before every rename into
place, raises it again and nothing more appears after an interrupt; within the block such a
swallowed ``Interrupted`` is not printed either ("Exception ignored in ... Traceback ...")."""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["Interrupted", "check", "handle_signals"]

_received: list[int] = []


class Interrupted(KeyboardInterrupt):
    """The command was interrupted by signal ``signum`` (exit code 128 + signum)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def _handler(signum: int, frame: FrameType | None) -> None:
    _received.append(signum)
    raise Interrupted(signum)


def _unraisable(previous: Callable[[sys.UnraisableHookArgs], object],
                ) -> Callable[[sys.UnraisableHookArgs], None]:
    """A ``sys.unraisablehook`` that drops an ``Interrupted`` a finalizer swallowed (it is
    remembered: ``check()`` raises it) and gives anything else to ``previous``."""

    def hook(unraisable: sys.UnraisableHookArgs) -> None:
        if not isinstance(unraisable.exc_value, Interrupted):
            previous(unraisable)

    return hook


def check() -> None:
    """Raise ``Interrupted`` when a signal arrived since ``handle_signals`` began (a no-op
    anywhere else, e.g. in worker processes)."""
    if _received:
        raise Interrupted(_received[0])


@contextmanager
def handle_signals() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise ``Interrupted``, and one a finalizer
    swallows is not printed (main thread only; the previous handlers and
    ``sys.unraisablehook`` come back after)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    previous: dict[int, Any] = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        previous[int(sig)] = signal.signal(sig, _handler)
    previous_hook, sys.unraisablehook = sys.unraisablehook, _unraisable(sys.unraisablehook)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        sys.unraisablehook = previous_hook
        _received.clear()
