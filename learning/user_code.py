"""A user's code that fails (a learner's method, a tune objective): one ``UserCodeError`` line
naming the function and what it returned or raised, its traceback kept as text (it crosses
process boundaries with the error) for ``--traceback`` or ``PURSUIT_BN_TRACEBACK=1``; and
``CheckedLearner``, a user's learner whose every call is checked so."""

from __future__ import annotations

import numbers
import traceback
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from learning.protocol import Learner, Mode, Pair
from sim import N_ACTIONS, N_STATES, Event

__all__ = ["TRACEBACK_ENV", "CheckedLearner", "UserCodeError", "call_user"]

#: The environment variable that makes the command line print a user error's traceback.
TRACEBACK_ENV = "PURSUIT_BN_TRACEBACK"


class UserCodeError(Exception):
    """A user's function raised or returned what it may not: ``str()`` is one line; ``detail``
    the traceback text (empty when it returned a bad value). Picklable (worker processes)."""

    def __init__(self, message: str, detail: str = "") -> None:
        super().__init__(message, detail)
        self.message, self.detail = message, detail

    def __str__(self) -> str:
        return self.message


def call_user(name: str, fn: Callable[..., Any], *args: Any) -> Any:
    """``fn(*args)``; an exception it raises becomes a ``UserCodeError`` naming ``name``.

    >>> call_user("f", lambda: 1 / 0)
    Traceback (most recent call last):
    ...
    learning.user_code.UserCodeError: f raised ZeroDivisionError: division by zero \
(PURSUIT_BN_TRACEBACK=1 or --traceback shows where)
    """
    try:
        return fn(*args)
    except UserCodeError:
        raise
    except Exception as error:
        raise UserCodeError(f"{name} raised {type(error).__name__}: {error} "
                            f"({TRACEBACK_ENV}=1 or --traceback shows where)",
                            traceback.format_exc()) from None


def _is_int(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


class CheckedLearner:
    """A user's ``learner`` (class ``spec``) as a ``Learner``: each call passed on, an
    exception it raises and an action or ``last_pair`` out of range a ``UserCodeError``."""

    def __init__(self, learner: Learner, spec: str) -> None:
        self.__dict__["learner"], self.__dict__["spec"] = learner, spec

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):  # copy and pickle ask before __init__ ran
            raise AttributeError(name)
        return getattr(self.__dict__["learner"], name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self.learner, name, value)

    def _call(self, method: str, *args: Any) -> Any:
        return call_user(f"{self.spec}.{method}", getattr(self.learner, method), *args)

    @property
    def value_name(self) -> str:
        return str(self.learner.value_name)

    @property
    def last_pair(self) -> Pair:
        return self.learner.last_pair

    @property
    def mode(self) -> Mode:
        return self.learner.mode

    def select(self, inputs: tuple[int, ...]) -> int:
        action = self._call("select", inputs)
        if not _is_int(action) or not 0 <= action < N_ACTIONS:
            raise UserCodeError(f"{self.spec}.select({inputs}) returned {action!r}: must be an "
                                f"action, an integer 0..{N_ACTIONS - 1}")
        pair = getattr(self.learner, "last_pair", None)
        if not (isinstance(pair, tuple | list) and len(pair) == 2 and _is_int(pair[0])
                and pair[0] in inputs and pair[1] == action):
            raise UserCodeError(f"{self.spec}.select({inputs}) set last_pair = {pair!r}: must be "
                                f"(one of the inputs, the action returned {action})")
        return int(action)

    def reward(self, events: tuple[Event, ...]) -> None:
        self._call("reward", events)

    def begin_trial(self) -> None:
        self._call("begin_trial")

    def end_trial(self, success: bool) -> None:
        self._call("end_trial", success)

    def boost(self, pairs: Iterable[Pair]) -> None:
        self._call("boost", pairs)

    def value_table(self) -> np.ndarray:
        table = self._call("value_table")
        shape = getattr(table, "shape", None)
        if shape != (N_STATES, N_ACTIONS):
            shown = f"shape {shape}" if shape is not None else repr(table)[:60]
            raise UserCodeError(f"{self.spec}.value_table() returned {shown}: must be a "
                                f"({N_STATES}, {N_ACTIONS}) float array")
        return np.asarray(table, dtype=float)

    def to_state(self) -> dict[str, Any]:
        return self._call("to_state")

    def from_state(self, state: dict[str, Any]) -> None:
        self._call("from_state", state)

    def set_mode(self, mode: Mode | str) -> None:
        self._call("set_mode", mode)
