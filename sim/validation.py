"""Small checks shared by the parameter dataclasses: each raises a ValueError naming the field,
the value and what is allowed, so a user knows exactly what to fix. A constraint object
(``Interval``, ``Choice``, ``Flag``) declares one parameter's rule once: both its check and
its ``allowed`` text (which ``pursuit-bn config`` prints) come from it; ``sim.params.param``
takes one in place of the text, and ``check_declared`` applies every field's."""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "Choice",
    "Constraint",
    "Flag",
    "Interval",
    "check_bool",
    "check_choice",
    "check_declared",
    "check_int",
    "check_number",
    "check_point",
    "check_weights",
]


def _describe(low: float | None, high: float | None, low_open: bool, high_open: bool) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {_bound(low)}")
    if high is not None:
        parts.append(f"{'<' if high_open else '<='} {_bound(high)}")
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


def _bound(value: float) -> str:
    """A bound as the allowed texts write it: 1, 0.5, 1e300."""
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return f"{value:g}".replace("e+", "e")


@dataclass(frozen=True)
class Interval:
    """A number (an integer with ``integer=True``) within ``low`` .. ``high`` (None: no
    bound); ``low_open`` / ``high_open`` exclude the bound.

    >>> gamma = Interval(0.0, 1.0, low_open=True)
    >>> gamma.allowed, gamma.check("learning.gamma", 1)
    ('> 0, <= 1', 1.0)
    >>> Interval(1, integer=True).allowed
    'integer >= 1'
    """

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False

    @property
    def allowed(self) -> str:
        """What ``pursuit-bn config`` shows as allowed."""
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {_bound(self.low)}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {_bound(self.high)}")
        text = ", ".join(parts) or "any finite number"
        return f"integer {text}" if self.integer else text

    def check(self, field: str, value: Any) -> Any:
        """``value`` as a float (an int with ``integer``), or ValueError naming ``field``."""
        if self.integer:
            low = None if self.low is None else int(self.low) + int(self.low_open)
            high = None if self.high is None else int(self.high) - int(self.high_open)
            return check_int(field, value, low=low, high=high)
        return check_number(field, value, low=self.low, high=self.high,
                            low_open=self.low_open, high_open=self.high_open)


@dataclass(frozen=True)
class Choice:
    """One of the strings ``options``."""

    options: tuple[str, ...]

    @property
    def allowed(self) -> str:
        """What ``pursuit-bn config`` shows as allowed."""
        return ", ".join(self.options)

    def check(self, field: str, value: Any) -> str:
        """``value``, or ValueError naming ``field`` and the options."""
        return check_choice(field, value, self.options)


@dataclass(frozen=True)
class Flag:
    """True or false."""

    @property
    def allowed(self) -> str:
        """What ``pursuit-bn config`` shows as allowed."""
        return "true/false"

    def check(self, field: str, value: Any) -> bool:
        """``value``, or ValueError naming ``field``."""
        return check_bool(field, value)


#: A parameter's declared rule.
Constraint = Interval | Choice | Flag


def check_declared(params: Any, section: str) -> None:
    """Check every field of the frozen dataclass ``params`` whose ``param`` declared a
    constraint, storing the checked value (a float for an int given to a float field);
    ValueError names ``section.field``."""
    for f in dataclasses.fields(params):
        rule = f.metadata.get("constraint")
        if rule is not None:
            object.__setattr__(params, f.name,
                               rule.check(f"{section}.{f.name}", getattr(params, f.name)))
