"""The argument checks of `bayes`, in one place: each raises a ValueError naming the setting, the
value and what is allowed, in the form of the project's ``sim.validation``
(``{field} = {value!r}: must be ...``).

`bayes` keeps these few checks of its own instead of using ``sim.validation`` and
``sim.params.param`` because it must import nothing of the project (docs/design.md §1: it works on
any discrete table, for any user); the messages and the field metadata have the same form.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import field
from typing import Any

import numpy as np

__all__ = ["check_choice", "check_int", "check_optional_int", "check_search_settings", "param"]


def param(default: Any, doc: str, allowed: str) -> Any:
    """A dataclass field carrying its one-line meaning and allowed range (the metadata keys of
    ``sim.params.param``, which ``pursuit-bn config`` shows)."""
    return field(default=default, metadata={"doc": doc, "allowed": allowed})


def _describe(low: int | None, high: int | None) -> str:
    parts = []
    if low is not None:
        parts.append(f">= {low}")
    if high is not None:
        parts.append(f"<= {high}")
    return " and ".join(parts) if parts else "any integer"


def check_int(field: str, value: Any, *, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` as an int after checking it is an integer (not a bool; numpy integers
    count) within [low, high].

    >>> check_int("max_iter", -1, low=0)
    Traceback (most recent call last):
    ...
    ValueError: max_iter = -1: must be an integer >= 0
    """
    allowed = _describe(low, high)
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"{field} = {value!r}: must be an integer ({allowed})")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{field} = {value}: must be an integer {allowed}")
    return value


def check_optional_int(field: str, value: Any, *, low: int) -> int | None:
    """Return ``value`` as an int, or None (which passes), after checking it is an integer
    >= ``low``.

    >>> check_optional_int("max_parents", 1.5, low=0)
    Traceback (most recent call last):
    ...
    ValueError: max_parents = 1.5: must be None or an integer >= 0
    """
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise ValueError(f"{field} = {value!r}: must be None or an integer >= {low}")
    return int(value)


def check_choice(field: str, value: Any, choices: Collection[str]) -> str:
    """Return ``value`` after checking it is one of ``choices``.

    >>> check_choice("missing", "skip", ("error", "drop", "state"))
    Traceback (most recent call last):
    ...
    ValueError: missing = 'skip': must be one of 'error', 'drop', 'state'
    """
    if not isinstance(value, str) or value not in choices:
        names = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{field} = {value!r}: must be one of {names}")
    return value


def check_search_settings(
    max_parents: Any, tabu_length: Any, max_iter: Any, *, prefix: str = ""
) -> tuple[int | None, int, int]:
    """The rules of the structure search's settings, written once for ``learn_structure`` and
    ``SearchParams`` (``prefix`` names the config section in the messages, e.g. ``"bayes."``).

    Returns ``(max_parents, tabu_length, max_iter)``; ``max_parents`` is None for no limit.
    """
    return (
        check_optional_int(f"{prefix}max_parents", max_parents, low=0),
        check_int(f"{prefix}tabu_length", tabu_length, low=0),
        check_int(f"{prefix}max_iter", max_iter, low=0),
    )
