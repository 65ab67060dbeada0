"""The structure search's parameters, as one frozen, validated dataclass."""

from __future__ import annotations

from dataclasses import dataclass

from bayes._checks import check_search_settings, param

__all__ = ["SearchParams"]


@dataclass(frozen=True)
class SearchParams:
    """How ``learn_structure`` searches (docs/design.md §4); the ``bayes`` section of a config.

    Every field is checked when built, by the same rules as ``learn_structure``'s arguments.
    ``max_parents = 0``, the spelling of "no limit" in older config files, is still accepted
    and becomes None, as do the strings "unset" and "" (TOML has no null).

    Examples
    --------
    >>> SearchParams().max_parents is None, SearchParams(max_parents=0).max_parents
    (True, None)
    >>> SearchParams(max_parents="unset").max_parents is None
    True
    >>> SearchParams(max_parents=-1)
    Traceback (most recent call last):
    ...
    ValueError: bayes.max_parents = -1: must be None or an integer >= 0
    """

    max_parents: int | None = param(
        None,
        "most parents a node may have; unset = no limit (0, the older spelling, also means no "
        "limit)",
        'integer >= 1, or unset ("unset" or "" in a file or --set)',
    )
    tabu_length: int = param(100, "length of the tabu list of recent moves", "integer >= 0")
    max_iter: int = param(1000000, "most hill-climbing moves", "integer >= 0")

    def __post_init__(self) -> None:
        given = self.max_parents
        if isinstance(given, str) and given.strip().lower() in ("unset", ""):
            given = None  # TOML has no null: --set bayes.max_parents="unset" says it
        max_parents, tabu_length, max_iter = check_search_settings(
            given, self.tabu_length, self.max_iter, prefix="bayes."
        )
        object.__setattr__(self, "max_parents", max_parents or None)
        object.__setattr__(self, "tabu_length", tabu_length)
        object.__setattr__(self, "max_iter", max_iter)
