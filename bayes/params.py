"""The structure search's parameters, as one frozen, validated dataclass."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["SearchParams"]


def _param(default: Any, doc: str, allowed: str) -> Any:
    return field(default=default, metadata={"doc": doc, "allowed": allowed})


@dataclass(frozen=True)
class SearchParams:
    """How ``learn_structure`` searches (DESIGN §4)."""

    max_parents: int = _param(0, "most parents a node may have; 0 = no limit", "integer >= 0")
    tabu_length: int = _param(100, "length of the tabu list of recent moves", "integer >= 0")
    max_iter: int = _param(1000000, "most hill-climbing moves", "integer >= 1")

    def __post_init__(self) -> None:
        for name, low in (("max_parents", 0), ("tabu_length", 0), ("max_iter", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"bayes.{name} = {value!r}: must be an integer >= {low}")
