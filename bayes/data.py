"""A discrete data table stored as small integer codes, the input of every `bayes` algorithm.

Each column keeps its full, ordered list of declared values (states), so a node can have more
values than the data happens to show; the scores and CPTs use the declared cardinalities.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = ["DiscreteData"]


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


@dataclass(frozen=True, eq=False)
class DiscreteData:
    """A table of discrete values, one integer code per cell.

    Build it with :meth:`from_columns`. ``codes[row, j]`` is the index of the cell's value in
    ``states[j]``.

    Attributes
    ----------
    names : tuple of str
        Column names, in column order.
    states : tuple of tuple
        Per column, its declared values in order; code ``k`` means ``states[j][k]``.
    codes : numpy.ndarray
        Read-only integer array of shape ``(n_rows, n_columns)``.

    Examples
    --------
    >>> d = DiscreteData.from_columns({"A": ["x", "y", "x"], "R": [1, 0, 1]})
    >>> d.names, d.states, d.cardinalities, d.n_rows
    (('A', 'R'), (('x', 'y'), (0, 1)), (2, 2), 3)
    >>> d.codes.tolist()
    [[0, 1], [1, 0], [0, 1]]
    """

    names: tuple[str, ...]
    states: tuple[tuple[Hashable, ...], ...]
    codes: np.ndarray
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.names) != len(self.states):
            raise ValueError(
                f"names and states must have the same length, got {len(self.names)} names "
                f"and {len(self.states)} state lists"
            )
        if self.codes.ndim != 2 or self.codes.shape[1] != len(self.names):
            raise ValueError(
                f"codes must have shape (n_rows, {len(self.names)}), got {self.codes.shape}"
            )
        object.__setattr__(self, "_index", {name: j for j, name in enumerate(self.names)})

    @classmethod
    def from_columns(
        cls,
        columns: Mapping[str, Sequence[Hashable]],
        states: Mapping[str, Sequence[Hashable]] | None = None,
    ) -> DiscreteData:
        """Code a mapping of columns into a :class:`DiscreteData`.

        Parameters
        ----------
        columns : mapping of str to sequence of hashable
            Column name -> the column's values, one per row; all columns of equal length.
        states : mapping of str to sequence of hashable, optional
            Column name -> its full ordered list of possible values. A column not given here
            takes its sorted distinct values (sorted by ``str`` if they are not comparable).

        Returns
        -------
        DiscreteData

        Raises
        ------
        ValueError
            No columns, an empty or non-string name, columns of unequal length, states for an
            unknown column, duplicate or empty declared states, or a value not among the
            declared states of its column.

        Examples
        --------
        >>> d = DiscreteData.from_columns({"X": ["a1", "none"]}, states={"X": ["a0", "a1", "none"]})
        >>> d.cardinalities, d.codes[:, 0].tolist()
        ((3,), [1, 2])
        """
        if not isinstance(columns, Mapping):
            raise ValueError(f"columns must be a mapping name -> values, got {type(columns)!r}")
        if len(columns) == 0:
            raise ValueError("columns must hold at least one column, got none")
        declared: Mapping[str, Sequence[Hashable]] = {} if states is None else states
        if not isinstance(declared, Mapping):
            raise ValueError(f"states must be a mapping name -> values, got {type(states)!r}")
        for name in columns:
            if not isinstance(name, str) or name == "":
                raise ValueError(f"column names must be non-empty strings, got {name!r}")
        unknown = [name for name in declared if name not in columns]
        if unknown:
            raise ValueError(
                f"states given for unknown columns {unknown!r}; columns are {list(columns)!r}"
            )
        lengths = {name: len(values) for name, values in columns.items()}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"columns must all have the same length, got lengths {lengths!r}")

        names = tuple(columns)
        all_states: list[tuple[Hashable, ...]] = []
        for name in names:
            if name in declared:
                column_states = tuple(declared[name])
                if len(column_states) == 0:
                    raise ValueError(f"states of column {name!r} must not be empty")
                if len(set(column_states)) != len(column_states):
                    raise ValueError(
                        f"states of column {name!r} must be distinct, got {column_states!r}"
                    )
            else:
                try:
                    column_states = _sorted_distinct(columns[name])
                except TypeError as error:
                    raise ValueError(
                        f"column {name!r} holds an unhashable value: {error}"
                    ) from None
                if len(column_states) == 0:
                    raise ValueError(
                        f"column {name!r} has no rows and no declared states; declare its "
                        "states to use an empty table"
                    )
            all_states.append(column_states)

        n_rows = next(iter(lengths.values()))
        dtype = _code_dtype(max(len(s) for s in all_states))
        codes = np.empty((n_rows, len(names)), dtype=dtype)
        for j, name in enumerate(names):
            lookup = {value: k for k, value in enumerate(all_states[j])}
            try:
                codes[:, j] = [lookup[value] for value in columns[name]]
            except KeyError as error:
                raise ValueError(
                    f"column {name!r} holds value {error.args[0]!r}, which is not among its "
                    f"declared states {all_states[j]!r}"
                ) from None
            except TypeError as error:
                raise ValueError(f"column {name!r} holds an unhashable value: {error}") from None
        codes.setflags(write=False)
        return cls(names=names, states=tuple(all_states), codes=codes)

    @property
    def cardinalities(self) -> tuple[int, ...]:
        """Per column, the number of declared states."""
        return tuple(len(s) for s in self.states)

    @property
    def n_rows(self) -> int:
        """The number of rows (samples)."""
        return int(self.codes.shape[0])

    def index(self, name: str) -> int:
        """Return the column index of ``name``.

        Raises
        ------
        ValueError
            If ``name`` is not a column.

        Examples
        --------
        >>> DiscreteData.from_columns({"A": [0], "B": [1]}).index("B")
        1
        """
        try:
            return self._index[name]
        except (KeyError, TypeError):
            raise ValueError(
                f"unknown node {name!r}; the columns are {list(self.names)!r}"
            ) from None

    def code(self, name: str, value: Hashable) -> int:
        """Return the code of ``value`` in column ``name``.

        Raises
        ------
        ValueError
            If ``name`` is not a column or ``value`` not among its declared states.

        Examples
        --------
        >>> DiscreteData.from_columns({"A": ["p", "q"]}).code("A", "q")
        1
        """
        column_states = self.states[self.index(name)]
        try:
            return column_states.index(value)
        except ValueError:
            raise ValueError(
                f"value {value!r} is not a state of node {name!r}; its states are {column_states!r}"
            ) from None

    def column(self, name: str) -> np.ndarray:
        """Return the (read-only) codes of column ``name``.

        Examples
        --------
        >>> DiscreteData.from_columns({"A": ["p", "q", "p"]}).column("A").tolist()
        [0, 1, 0]
        """
        return self.codes[:, self.index(name)]
