"""Coding columns of values into the integer codes of :class:`bayes.DiscreteData`: each
column's states (declared, or its sorted distinct values), the policy for missing cells, and
the rules a column's names and states follow, shared by every way a table is built.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from typing import Any, Literal

import numpy as np

from bayes._checks import check_choice

__all__ = [
    "MISSING_POLICIES",
    "Missing",
    "check_column_states",
    "check_max_states",
    "check_names",
    "code_columns",
    "is_missing",
]

#: What to do with a missing cell: refuse it, drop its row, or keep it as the state None.
Missing = Literal["error", "drop", "state"]
MISSING_POLICIES: tuple[str, ...] = ("error", "drop", "state")

# Types whose values are never missing: the common case is checked in one pass over the types.
_NEVER_MISSING = frozenset({str, int, bool})


def is_missing(value: object) -> bool:
    """True for None, a float NaN, numpy's NaT, and pandas' ``NA`` and ``NaT`` (by type name,
    so pandas need not be imported)."""
    if value is None:
        return True
    if isinstance(value, float | np.floating):
        return math.isnan(value)
    if isinstance(value, np.datetime64 | np.timedelta64):
        return bool(np.isnat(value))
    return type(value).__name__ in ("NAType", "NaTType")


def _sorted_distinct(values: Sequence[Hashable]) -> tuple[Hashable, ...]:
    """Return the distinct values sorted; by ``str`` (then type name) when not comparable."""
    distinct = list(dict.fromkeys(values))
    try:
        return tuple(sorted(distinct))  # type: ignore[type-var]
    except TypeError:
        # Mixed types (e.g. None and str): fall back to a key that is always comparable and
        # does not depend on the order of the rows, so the coding stays deterministic.
        return tuple(sorted(distinct, key=lambda v: (str(v), type(v).__name__)))


def _code_dtype(max_cardinality: int) -> type[np.signedinteger]:
    if max_cardinality <= np.iinfo(np.int8).max:
        return np.int8
    if max_cardinality <= np.iinfo(np.int16).max:
        return np.int16
    return np.int32


def check_names(names: object) -> tuple[str, ...]:
    """The column names as a tuple, after checking they are distinct non-empty strings."""
    if isinstance(names, str) or not isinstance(names, Sequence):
        raise ValueError(f"names = {names!r}: must be a sequence of column names")
    result = tuple(names)
    for name in result:
        if not isinstance(name, str) or name == "":
            raise ValueError(f"column names must be non-empty strings, got {name!r}")
    if len(set(result)) != len(result):
        raise ValueError(f"names = {result!r}: must be distinct")
    return result


def check_column_states(name: str, states: object) -> tuple[Hashable, ...]:
    """One column's states as a tuple, after checking they are non-empty, hashable and
    distinct."""
    if isinstance(states, str) or not isinstance(states, Sequence):
        raise ValueError(f"states of column {name!r} must be a sequence, got {states!r}")
    result = tuple(states)
    if len(result) == 0:
        raise ValueError(f"states of column {name!r} must not be empty")
    try:
        distinct = len(set(result)) == len(result)
    except TypeError:
        raise ValueError(f"states of column {name!r} must be hashable, got {result!r}") from None
    if not distinct:
        raise ValueError(f"states of column {name!r} must be distinct, got {result!r}")
    return result


def _apply_missing(
    columns: dict[str, list[Any]], missing: str, row_name: Callable[[int], str]
) -> dict[str, list[Any]]:
    """Refuse, drop or recode (as None) the missing cells, by the policy ``missing``."""
    missing_rows: dict[str, list[int]] = {}
    for name, values in columns.items():
        if set(map(type, values)) <= _NEVER_MISSING:
            continue
        rows = [i for i, value in enumerate(values) if is_missing(value)]
        if rows:
            missing_rows[name] = rows
    if not missing_rows:
        return columns
    if missing == "error":
        name, rows = next(iter(missing_rows.items()))
        raise ValueError(
            f"column {name!r} has a missing value ({columns[name][rows[0]]!r}) at "
            f'{row_name(rows[0])}; pass missing="drop" to drop the rows with one, or '
            'missing="state" to keep them as the state None'
        )
    if missing == "drop":
        dropped = {i for rows in missing_rows.values() for i in rows}
        return {
            name: [v for i, v in enumerate(values) if i not in dropped]
            for name, values in columns.items()
        }
    recoded = dict(columns)
    for name, rows in missing_rows.items():
        values = list(columns[name])
        for i in rows:
            values[i] = None
        recoded[name] = values
    return recoded


def _column_states(
    name: str, values: Sequence[Hashable], declared: Mapping[str, Sequence[Hashable]]
) -> tuple[Hashable, ...]:
    if name in declared:
        return check_column_states(name, declared[name])
    try:
        column_states = _sorted_distinct(values)
    except TypeError as error:
        raise ValueError(f"column {name!r} holds an unhashable value: {error}") from None
    if len(column_states) == 0:
        raise ValueError(
            f"column {name!r} has no rows and no declared states; declare its "
            "states to use an empty table"
        )
    return column_states


def _refuse_strings(columns: Mapping[str, Any], declared: Mapping[str, Any]) -> None:
    """A column or its states given as one string would be iterated as its characters."""
    for name, values in columns.items():
        if isinstance(values, str | bytes):
            raise ValueError(f"column {name!r} = {values!r}: must be a sequence of values, one "
                             "per row, not a string")
    for name, values in declared.items():
        if isinstance(values, str | bytes):
            raise ValueError(f"states of {name!r} = {values!r}: must be a sequence of values, "
                             "not a string")


def code_columns(
    columns: Mapping[str, Sequence[Hashable]],
    states: Mapping[str, Sequence[Hashable]] | None,
    missing: str,
    row_name: Callable[[int], str],
) -> tuple[tuple[str, ...], tuple[tuple[Hashable, ...], ...], np.ndarray]:
    """The work of ``DiscreteData.from_columns``: the names, the states and the read-only
    codes. ``row_name(i)`` names row ``i`` in messages (a row of a mapping, a line of a
    file)."""
    if not isinstance(columns, Mapping):
        raise ValueError(f"columns must be a mapping name -> values, got {type(columns)!r}")
    if len(columns) == 0:
        raise ValueError("columns must hold at least one column, got none")
    declared: Mapping[str, Sequence[Hashable]] = {} if states is None else states
    if not isinstance(declared, Mapping):
        raise ValueError(f"states must be a mapping name -> values, got {type(states)!r}")
    check_choice("missing", missing, MISSING_POLICIES)
    check_names(tuple(columns))
    unknown = [name for name in declared if name not in columns]
    if unknown:
        raise ValueError(
            f"states given for unknown columns {unknown!r}; columns are {list(columns)!r}"
        )
    _refuse_strings(columns, declared)
    lengths = {name: len(values) for name, values in columns.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"columns must all have the same length, got lengths {lengths!r}")

    lists = _apply_missing({name: list(values) for name, values in columns.items()}, missing,
                           row_name)
    names = tuple(lists)
    all_states = [_column_states(name, lists[name], declared) for name in names]
    n_rows = len(lists[names[0]])
    codes = np.empty((n_rows, len(names)), dtype=_code_dtype(max(len(s) for s in all_states)))
    for j, name in enumerate(names):
        lookup = {value: k for k, value in enumerate(all_states[j])}
        try:
            codes[:, j] = [lookup[value] for value in lists[name]]
        except KeyError as error:
            raise ValueError(
                f"column {name!r} holds value {error.args[0]!r}, which is not among its "
                f"declared states {all_states[j]!r}"
            ) from None
        except TypeError as error:
            raise ValueError(f"column {name!r} holds an unhashable value: {error}") from None
    codes.setflags(write=False)
    return names, tuple(all_states), codes


def check_max_states(
    names: Sequence[str],
    states: Sequence[Sequence[Hashable]],
    declared: Mapping[str, Sequence[Hashable]] | None,
    max_states: int | None,
) -> None:
    """Refuse a column (whose states were not declared) with more than ``max_states`` values."""
    if max_states is None:
        return
    for name, column_states in zip(names, states, strict=True):
        if len(column_states) > max_states and (declared is None or name not in declared):
            raise ValueError(
                f"column {name!r} has {len(column_states)} distinct values, more than "
                f"max_states = {max_states}: it looks continuous; discretise it first (e.g. "
                "into bins), or raise max_states"
            )
