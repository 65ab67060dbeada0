"""Per-run metrics, the one definition every command, table and figure uses: per set of 100
trials (the paper's unit) the success rate and mean steps; the halves split at
``improve_at``; and the per-seed paired differences of two methods."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Protocol

from experiments.run.records import SET_SIZE, SetSummary, TrialRecord

__all__ = [
    "SET_SIZE",
    "HasTrials",
    "SetSummary",
    "after",
    "before",
    "mean_steps_success",
    "paired_values",
    "set_summary",
    "success_rate",
]

def success_rate(records: Sequence[TrialRecord]) -> float | None:
    """Fraction of successful trials; None for no trials.

    >>> from experiments.run.trial_log import TrialRecord
    >>> success_rate([TrialRecord(1, True, 5, 0.0, 0, 1, 0), TrialRecord(2, False, 9, 0.0,
    ...                                                                    0, 0, 0)])
    0.5
    """
    return sum(r.success for r in records) / len(records) if records else None


def mean_steps_success(records: Sequence[TrialRecord]) -> float | None:
    """Mean steps of the successful trials (the paper's "average number of time steps");
    None when none succeeded (an empty cell, never 0)."""
    wins = [r.steps for r in records if r.success]
    return sum(wins) / len(wins) if wins else None


def set_summary(records: Sequence[TrialRecord], set_size: int = SET_SIZE) -> list[SetSummary]:
    """The summary of each set of ``set_size`` consecutive trials (the last may be short).

    >>> from experiments.run.trial_log import TrialRecord
    >>> rows = [TrialRecord(t, t % 2 == 0, 10 * t, 0.0, 0, 0, 0) for t in (1, 2, 3)]
    >>> set_summary(rows, 2)[0]
    SetSummary(set=1, trials=2, success_rate=0.5, mean_steps_success=20.0, mean_steps_all=15.0)
    """
    rows = list(records)
    sets = []
    for start in range(0, len(rows), set_size):
        chunk = rows[start:start + set_size]
        rate = success_rate(chunk)
        assert rate is not None  # chunks are never empty
        sets.append(SetSummary(
            set=start // set_size + 1,
            trials=len(chunk),
            success_rate=rate,
            mean_steps_success=mean_steps_success(chunk),
            mean_steps_all=sum(r.steps for r in chunk) / len(chunk),
        ))
    return sets


def before(records: Sequence[TrialRecord], split: int) -> list[TrialRecord]:
    """Trials 1..split (the paper's sets 1-10)."""
    return [r for r in records if r.trial <= split]


def after(records: Sequence[TrialRecord], split: int) -> list[TrialRecord]:
    """Trials split+1.. (the paper's sets 11-20)."""
    return [r for r in records if r.trial > split]


class HasTrials(Protocol):
    """Anything with a run's trial records and its split (a loaded run folder)."""

    @property
    def records(self) -> list[TrialRecord]: ...

    @property
    def split(self) -> int: ...


def paired_values(
    first: Mapping[int, HasTrials], second: Mapping[int, HasTrials],
    metric: Callable[[HasTrials], float | None],
) -> tuple[list[int], list[float | None], list[float | None]]:
    """The seeds of either method, and ``metric`` of each method's run per seed (None where a
    seed has no run), for a paired comparison seed by seed."""
    seeds = sorted(set(first) | set(second))
    return (seeds, [metric(first[s]) if s in first else None for s in seeds],
            [metric(second[s]) if s in second else None for s in seeds])
