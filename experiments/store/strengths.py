"""The strength-table file (``strengths*.csv``): one row per state of the run's sensor layout,
one column per action; written by a run, read back for evaluation."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from experiments.util.text_tables import csv_text
from sim import ACTION_NAMES

__all__ = ["load_strengths", "strengths_csv"]


def strengths_csv(strengths: np.ndarray, names: Sequence[str]) -> str:
    """The strength table: one row per state (``names``: the run's sensor layout's), one
    column per action."""
    rows = [[state, *(float(v) for v in row)]
            for state, row in zip(names, strengths, strict=True)]
    return csv_text(["state", *ACTION_NAMES], rows)


def load_strengths(path: Path, names: Sequence[str]) -> list[list[float]]:
    """A strength table as ``strengths_csv`` writes it (rows = the states ``names``, the
    run's sensor layout's; columns = actions, in sim's order); ValueError naming the file
    when it is not one."""
    try:
        with open(path, newline="") as handle:
            rows = list(csv.reader(handle))
        if not rows or rows[0] != ["state", *ACTION_NAMES] or \
                [r[0] for r in rows[1:]] != list(names) or \
                any(len(r) != len(rows[0]) for r in rows):
            raise ValueError("its states or actions are not those of the run's sensor layout")
        return [[float(v) for v in row[1:]] for row in rows[1:]]
    except (OSError, ValueError, IndexError) as exc:
        raise ValueError(f"{path} is not a strength table: {exc}") from None
