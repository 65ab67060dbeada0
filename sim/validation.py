"""Small checks shared by the parameter dataclasses: each raises a ValueError naming the field,
the value and what is allowed, so a user knows exactly what to fix."""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "check_bool",
    "check_choice",
    "check_int",
    "check_number",
    "check_point",
    "check_weights",
]


def _describe(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {high:g}")
    return " and ".join(parts) if parts else "any finite number"


def check_number(
    field: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as a float after checking it is a finite number in the given range."""
    allowed = _describe(low, high, low_open, high_open)
    # numpy's numbers are numbers too (float32, int64: numbers.Real); its bool is not.
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{field} = {value!r}: must be a number ({allowed})")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{field} = {value!r}: must be a finite number ({allowed})")
    if low is not None and (value < low or (low_open and value == low)):
        raise ValueError(f"{field} = {value:g}: must be {allowed}")
    if high is not None and (value > high or (high_open and value == high)):
        raise ValueError(f"{field} = {value:g}: must be {allowed}")
    return value


def check_int(field: str, value: Any, *, low: int | None = None, high: int | None = None) -> int:
    """Return ``value`` after checking it is an integer (not a bool) in [low, high]."""
    allowed = _describe(low, high, False, False)
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{field} = {value!r}: must be an integer ({allowed})")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{field} = {value}: must be an integer {allowed}")
    return value


def check_bool(field: str, value: Any) -> bool:
    """Return ``value`` after checking it is a bool."""
    if not isinstance(value, bool):
        raise ValueError(f"{field} = {value!r}: must be true or false")
    return value


def check_choice(field: str, value: Any, choices: Sequence[str]) -> str:
    """Return ``value`` after checking it is one of the strings ``choices``.

    >>> check_choice("sim.flee_mode", "all17", ("away3", "all17"))
    'all17'
    """
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{field} = {value!r}: must be one of {', '.join(choices)}")
    return value


def check_point(field: str, value: Any, *, low: float, high: float) -> tuple[float, float]:
    """Return ``value`` as an (x, y) tuple of floats, each within [low, high]."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != 2:
        raise ValueError(f"{field} = {value!r}: must be a pair [x, y]")
    x = check_number(f"{field}[0]", value[0], low=low, high=high)
    y = check_number(f"{field}[1]", value[1], low=low, high=high)
    return (x, y)


def check_weights(field: str, value: Any, *, length: int) -> tuple[float, ...]:
    """Return ``value`` as a tuple of ``length`` non-negative floats with a positive sum."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) or len(value) != length:
        raise ValueError(f"{field} = {value!r}: must be a list of {length} non-negative numbers")
    weights = tuple(check_number(f"{field}[{i}]", w, low=0.0) for i, w in enumerate(value))
    if sum(weights) <= 0:
        raise ValueError(f"{field} = {list(value)!r}: the weights must not all be 0")
    return weights
