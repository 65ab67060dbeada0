"""Tables as text: one Markdown writer and one CSV writer, and the formatting of a cell, used
by every command, report and run file. A missing value (None) is an empty cell, never 0."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Sequence
from typing import Any

__all__ = ["cell", "csv_text", "markdown_table"]


def cell(value: Any) -> str:
    """A value as CSV text: None empty, booleans ``true``/``false``, floats in full
    (``repr``), lists as JSON.

    >>> [cell(v) for v in (None, True, 0.1, 3, [150.0, 250.0], "b")]
    ['', 'true', '0.1', '3', '[150.0, 250.0]', 'b']
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list | tuple):
        return json.dumps(list(value))
    return str(value)


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A CSV document (quoted where needed, ``\\n`` line ends), every value through ``cell``.

    >>> print(csv_text(["a", "b"], [[1, None], ["x,y", 0.5]]), end="")
    a,b
    1,
    "x,y",0.5
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows([cell(v) for v in row] for row in rows)
    return buffer.getvalue()


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """A Markdown table as lines (``|`` inside a cell is escaped).

    >>> print("\\n".join(markdown_table(["x", "y"], [[1, "a|b"]])))
    | x | y |
    |---|---|
    | 1 | a\\|b |
    """
    def line(values: Sequence[Any]) -> str:
        return "| " + " | ".join(str(v).replace("|", "\\|") for v in values) + " |"

    return [line(header), "|" + "---|" * len(header), *(line(row) for row in rows)]
