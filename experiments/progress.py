"""Progress bars on stderr (tqdm), for trials and for runs; off with ``--quiet``."""

from __future__ import annotations

import sys
from collections.abc import Callable

__all__ = ["trial_bar"]


def trial_bar(total: int, desc: str, show: bool = True,
              ) -> tuple[Callable[[int], None] | None, Callable[[], None]]:
    """An ``(update, close)`` pair for a bar over ``total`` trials; ``(None, no-op)`` when
    not shown."""
    if not show:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="trial", file=sys.stderr, leave=False,
               dynamic_ncols=True)
    return bar.update, bar.close
