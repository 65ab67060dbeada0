"""A discrete data table stored as small integer codes, the input of every `bayes` algorithm.

Each column keeps its full, ordered list of declared values (states), so a node can have more
values than the data happens to show; the scores and CPTs use the declared cardinalities.
Tables come in as columns (:meth:`DiscreteData.from_columns`), a pandas DataFrame or a CSV
file, each with the same explicit policy for missing cells.
"""

from __future__ import annotations

import os
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bayes._checks import check_optional_int
from bayes.coding import (
    Missing,
    check_column_states,
    check_max_states,
    check_names,
    code_columns,
)
from bayes.tables import NA_VALUES, pandas_columns, read_csv

__all__ = ["DiscreteData"]


def _check_states(states: object, names: tuple[str, ...]) -> tuple[tuple[Hashable, ...], ...]:
    if isinstance(states, str) or not isinstance(states, Sequence) or len(states) != len(names):
        raise ValueError(
            f"states must hold one sequence of values per column ({len(names)}), got {states!r}"
        )
    return tuple(
        check_column_states(name, column_states)
        for name, column_states in zip(names, states, strict=True)
    )


def _check_codes(
    codes: object, names: tuple[str, ...], states: tuple[tuple[Hashable, ...], ...]
) -> np.ndarray:
    """The codes as a read-only integer array, each column within 0..cardinality-1."""
    array = np.asarray(codes)
    if array.dtype.kind not in "iu":
        raise ValueError(f"codes must hold integers, got an array of dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] != len(names):
        raise ValueError(f"codes must have shape (n_rows, {len(names)}), got {array.shape}")
    if array.shape[0] > 0:
        low, high = array.min(axis=0), array.max(axis=0)
        for j, name in enumerate(names):
            card = len(states[j])
            if low[j] < 0 or high[j] >= card:
                bad = int(low[j]) if low[j] < 0 else int(high[j])
                raise ValueError(
                    f"codes[:, {j}] (column {name!r}) holds {bad}, outside 0..{card - 1} "
                    f"(the column has {card} states)"
                )
    if array.flags.writeable:
        # A private copy: the caller's array cannot change the table after it was checked.
        array = array.copy()
        array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class DiscreteData:
    """A table of discrete values, one integer code per cell.

    Build it with :meth:`from_columns`, :meth:`from_pandas` or :meth:`from_csv`, or directly
    from codes: ``codes[row, j]`` is the index of the cell's value in ``states[j]``. Built
    directly, every argument is checked (distinct non-empty names, one non-empty list of
    distinct states per column, integer codes within ``0..cardinality-1``) and ``codes`` is
    kept as a read-only copy.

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
    >>> DiscreteData(names=("A",), states=(("x", "y"),), codes=np.array([[0], [2]]))
    Traceback (most recent call last):
    ...
    ValueError: codes[:, 0] (column 'A') holds 2, outside 0..1 (the column has 2 states)
    """

    names: tuple[str, ...]
    states: tuple[tuple[Hashable, ...], ...]
    codes: np.ndarray
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = check_names(self.names)
        states = _check_states(self.states, names)
        codes = _check_codes(self.codes, names, states)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "codes", codes)
        object.__setattr__(self, "_index", {name: j for j, name in enumerate(names)})

    @classmethod
    def from_columns(
        cls,
        columns: Mapping[str, Sequence[Hashable]],
        states: Mapping[str, Sequence[Hashable]] | None = None,
        *,
        missing: Missing = "error",
    ) -> DiscreteData:
        """Code a mapping of columns into a :class:`DiscreteData`.

        Parameters
        ----------
        columns : mapping of str to sequence of hashable
            Column name -> the column's values, one per row; all columns of equal length.
        states : mapping of str to sequence of hashable, optional
            Column name -> its full ordered list of possible values. A column not given here
            takes its sorted distinct values (sorted by ``str`` if they are not comparable).
        missing : {"error", "drop", "state"}, optional
            What to do with a missing cell (None, a float NaN, ``pandas.NA`` or ``NaT``):
            ``"error"`` (the default) refuses it, naming the column and the row; ``"drop"``
            drops every row that has one; ``"state"`` keeps it as the value None, one state
            for all the missing cells of a column (declare None among the column's
            ``states`` if you declare them).

        Returns
        -------
        DiscreteData

        Raises
        ------
        ValueError
            No columns, an empty or non-string name, columns of unequal length, states for an
            unknown column, duplicate or empty declared states, a value not among the
            declared states of its column, or a missing cell under ``missing="error"``.

        Examples
        --------
        >>> d = DiscreteData.from_columns({"X": ["a1", "none"]}, states={"X": ["a0", "a1", "none"]})
        >>> d.cardinalities, d.codes[:, 0].tolist()
        ((3,), [1, 2])
        >>> DiscreteData.from_columns({"X": ["a", None]})
        Traceback (most recent call last):
        ...
        ValueError: column 'X' has a missing value (None) at row 1; pass missing="drop" to drop \
the rows with one, or missing="state" to keep them as the state None
        >>> DiscreteData.from_columns({"X": ["a", None, "b"]}, missing="drop").n_rows
        2
        >>> DiscreteData.from_columns({"X": ["a", float("nan")]}, missing="state").states
        ((None, 'a'),)
        """
        names, all_states, codes = code_columns(columns, states, missing, lambda i: f"row {i}")
        return cls(names=names, states=all_states, codes=codes)

    @classmethod
    def from_pandas(
        cls,
        df: Any,
        states: Mapping[str, Sequence[Hashable]] | None = None,
        *,
        missing: Missing = "error",
        max_states: int | None = 100,
    ) -> DiscreteData:
        """Code a pandas DataFrame, one column per node (pandas is imported only here).

        Values are taken as Python scalars (``Series.tolist()``); a categorical column
        declares its categories, in order, as its states (unless ``states`` gives them).

        Parameters
        ----------
        df : pandas.DataFrame
            Its column labels must be distinct non-empty strings.
        states : mapping of str to sequence of hashable, optional
            As in :meth:`from_columns`.
        missing : {"error", "drop", "state"}, optional
            As in :meth:`from_columns`; a missing cell is named by its row position and index
            label. Under ``"state"``, a categorical column with missing cells gets the state
            None after its categories.
        max_states : int or None, optional
            Refuse a column whose states were not declared and that has more distinct values
            than this (default 100): it is most likely continuous. None for no limit.

        Returns
        -------
        DiscreteData

        Raises
        ------
        ValueError
            ``df`` is not a DataFrame, a column label is not a non-empty string or repeats,
            a column has too many values, or any error of :meth:`from_columns`.

        Examples
        --------
        >>> import pandas as pd
        >>> df = pd.DataFrame({"A": ["x", "y", None], "B": pd.Categorical(["lo", "hi", "lo"],
        ...                                                             ["lo", "hi"])})
        >>> d = DiscreteData.from_pandas(df, missing="drop")
        >>> d.states, d.codes.tolist()
        ((('x', 'y'), ('lo', 'hi')), [[0, 0], [1, 1]])
        """
        check_optional_int("max_states", max_states, low=1)
        columns, categories, row_name = pandas_columns(df, missing)
        declared: Any = states
        if states is None or isinstance(states, Mapping):
            declared = {**categories, **(states or {})}
        names, all_states, codes = code_columns(columns, declared, missing, row_name)
        check_max_states(names, all_states, declared, max_states)
        return cls(names=names, states=all_states, codes=codes)

    @classmethod
    def from_csv(
        cls,
        path: str | os.PathLike[str],
        states: Mapping[str, Sequence[Hashable]] | None = None,
        *,
        missing: Missing = "error",
        na_values: Sequence[str] = NA_VALUES,
        delimiter: str = ",",
        max_states: int | None = 100,
    ) -> DiscreteData:
        """Read a CSV file with a header line, one column per node, every value a string.

        Cells are stripped of surrounding whitespace; blank lines are skipped. A cell equal
        to one of ``na_values`` (after stripping) is missing and handled by ``missing``. The
        default ``na_values`` holds the usual spellings (``""``, ``NA``, ``NaN``, ``null``,
        ...): with the default ``missing="error"`` a value that only looks missing is
        refused with its line, never silently made a state; pass ``na_values=("",)`` to keep
        such strings as states.

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file (UTF-8, a byte-order mark is allowed).
        states : mapping of str to sequence of str, optional
            As in :meth:`from_columns` (the values are strings).
        missing : {"error", "drop", "state"}, optional
            As in :meth:`from_columns`; a missing cell is named by its line in the file.
        na_values : sequence of str, optional
            The cell texts that mean "missing".
        delimiter : str, optional
            The field separator, one character (default ``","``).
        max_states : int or None, optional
            Refuse a column whose states were not declared and that has more distinct values
            than this (default 100): it is most likely continuous. None for no limit.

        Returns
        -------
        DiscreteData

        Raises
        ------
        ValueError
            One message naming the file for: a file that cannot be read or is not UTF-8, no
            header, an empty or repeated column name, a single column (often a wrong
            ``delimiter``), a line with another number of fields than the header, no data
            lines, a column with more than ``max_states`` values, or any error of
            :meth:`from_columns` (a missing cell names its line).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
        >>> _ = path.write_text("smoker,cancer\\nyes,no\\nno,no\\nyes,\\n")
        >>> d = DiscreteData.from_csv(path, missing="drop")
        >>> d.names, d.states, d.n_rows
        (('smoker', 'cancer'), (('no', 'yes'), ('no',)), 2)
        >>> DiscreteData.from_csv(path)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: ...t.csv: column 'cancer' has a missing value (None) at line 4; ...
        """
        check_optional_int("max_states", max_states, low=1)
        columns, lines = read_csv(path, delimiter=delimiter, na_values=na_values)
        try:
            names, all_states, codes = code_columns(
                columns, states, missing, lambda i: f"line {lines[i]}"
            )
            check_max_states(names, all_states, states, max_states)
        except ValueError as error:
            raise ValueError(f"{os.fspath(path)}: {error}") from None
        return cls(names=names, states=all_states, codes=codes)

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
