"""A bad argument of a library function, named as the function names it; the command line
spells the same error with its option (``as_option``), so the library never speaks of flags."""

from __future__ import annotations

from typing import Any

__all__ = ["ArgumentError"]


class ArgumentError(ValueError):
    """``name = value: problem`` (or ``name problem`` when no value is shown).

    >>> error = ArgumentError("scheduler", "tcp://h:8786", "cannot connect (timed out)")
    >>> str(error)
    "scheduler = 'tcp://h:8786': cannot connect (timed out)"
    >>> error.as_option()
    '--scheduler tcp://h:8786: cannot connect (timed out)'
    """

    def __init__(self, name: str, value: Any, problem: str, *, show_value: bool = True) -> None:
        self.name, self.value, self.problem, self.show_value = name, value, problem, show_value
        super().__init__(f"{name} = {value!r}: {problem}" if show_value else f"{name} {problem}")

    def as_option(self, spelling: str | None = None) -> str:
        """The same error as the command line's option ``--name`` spells it (or as
        ``spelling``, e.g. a positional's ``DIR``).

        >>> ArgumentError("folder", "a.csv", "is a file", show_value=True).as_option("DIR")
        'DIR a.csv: is a file'
        """
        option = spelling or "--" + self.name.replace("_", "-")
        return f"{option} {self.value}: {self.problem}" if self.show_value else (
            f"{option} {self.problem}")
