"""Reading foreign tables (a CSV file, a pandas DataFrame) into plain columns for
:class:`bayes.DiscreteData`; pandas is imported only when a DataFrame is read.

Missing cells come out as None (CSV) or as pandas' own markers; the caller applies its
missing-value policy to them.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Hashable, Sequence
from typing import Any

__all__ = ["NA_VALUES", "pandas_columns", "read_csv"]

#: The cell texts a CSV reader takes as missing by default (pandas' and R's usual spellings).
NA_VALUES: tuple[str, ...] = ("", "NA", "N/A", "NaN", "nan", "NULL", "null", "None")


def _check_text_options(delimiter: object, na_values: object) -> tuple[str, frozenset[str]]:
    if not isinstance(delimiter, str) or len(delimiter) != 1 or delimiter in "\r\n\"":
        raise ValueError(f"delimiter = {delimiter!r}: must be one character (not a quote)")
    if isinstance(na_values, str) or not isinstance(na_values, Sequence):
        raise ValueError(f"na_values = {na_values!r}: must be a sequence of strings")
    if not all(isinstance(v, str) for v in na_values):
        raise ValueError(f"na_values = {na_values!r}: must be a sequence of strings")
    return delimiter, frozenset(v.strip() for v in na_values)


def _header(path: str, header: list[str], delimiter: str) -> list[str]:
    names = [name.strip() for name in header]
    for position, name in enumerate(names, start=1):
        if name == "":
            raise ValueError(f"{path}: column {position} of the header has no name")
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise ValueError(f"{path}: the header repeats the column names {repeated!r}")
    if len(names) < 2:
        raise ValueError(
            f"{path}: the header has a single column {names[0]!r}; a network needs at least "
            f"two (is the delimiter {delimiter!r} right?)"
        )
    return names


def read_csv(
    path: str | os.PathLike[str], *, delimiter: str = ",", na_values: Sequence[str] = NA_VALUES
) -> tuple[dict[str, list[str | None]], list[int]]:
    """Read a CSV file with a header into columns of stripped strings (None where missing).

    Returns the columns and, per data row, its line number in the file (1 is the header),
    for messages. Every error is a ValueError naming the file.
    """
    delimiter, missing_texts = _check_text_options(delimiter, na_values)
    name = os.fspath(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle, delimiter=delimiter, strict=True)
            rows = []
            lines = []
            header: list[str] | None = None
            for row in reader:
                if not row or (len(row) == 1 and row[0].strip() == ""):
                    continue  # a blank line
                if header is None:
                    header = _header(name, row, delimiter)
                    continue
                if len(row) != len(header):
                    raise ValueError(
                        f"{name}: line {reader.line_num} has {len(row)} fields, the header "
                        f"has {len(header)}"
                    )
                rows.append(row)
                lines.append(reader.line_num)
    except OSError as error:
        raise ValueError(f"cannot read {name}: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise ValueError(
            f"{name} is not UTF-8 text ({error.reason} at byte {error.start})"
        ) from None
    except csv.Error as error:
        raise ValueError(f"{name}: not a valid CSV file: {error}") from None
    if header is None:
        raise ValueError(f"{name} is empty; expected a header line with the column names")
    if not rows:
        raise ValueError(f"{name} has a header but no data lines")
    columns: dict[str, list[str | None]] = {}
    for j, column in enumerate(header):
        cells = (row[j].strip() for row in rows)
        columns[column] = [None if cell in missing_texts else cell for cell in cells]
    return columns, lines


def pandas_columns(
    df: Any, missing: str
) -> tuple[dict[str, list[Any]], dict[str, list[Hashable]], Callable[[int], str]]:
    """The columns of a DataFrame as lists of Python scalars, the categories of its
    categorical columns (with None appended under ``missing="state"`` when a cell is
    missing), and a function naming a row by position and index label."""
    import pandas as pd  # lazily: pandas is an optional extra (pursuit-bn[bn])

    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"df must be a pandas.DataFrame, got {type(df)!r}")
    labels = list(df.columns)
    for label in labels:
        if not isinstance(label, str) or label == "":
            raise ValueError(
                f"df's column labels must be non-empty strings, got {label!r}; rename them "
                "(e.g. df.rename(columns=str))"
            )
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise ValueError(f"df repeats the column labels {repeated!r}")
    columns: dict[str, list[Any]] = {}
    categories: dict[str, list[Hashable]] = {}
    for label in labels:
        series = df[label]
        columns[label] = series.tolist()
        if isinstance(series.dtype, pd.CategoricalDtype):
            declared = series.cat.categories.tolist()
            if missing == "state" and bool(series.isna().any()):
                declared.append(None)
            categories[label] = declared
    index = df.index

    def row_name(i: int) -> str:
        return f"row {i} (index {index[i]!r})"

    return columns, categories, row_name
