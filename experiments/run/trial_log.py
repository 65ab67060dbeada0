"""A run's trials as they are made: each row goes at once to an anonymous temporary file (the
bytes of ``trials.csv``), and only the per-set sums the summaries need stay in memory, so a
run's memory does not grow with its trials (issue 11, item 13). The file has no name (it
vanishes with the process, even on a kill) and travels with the log when a run is forked or
sent to another process."""

from __future__ import annotations

import csv
import dataclasses
import shutil
import tempfile
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from experiments.run.records import SET_SIZE, SetSummary, TrialRecord
from experiments.util.text_tables import cell, csv_text

__all__ = ["START_FIELDS", "TrialLog", "TrialRecord", "read_record", "trials_csv"]


FIELDS = tuple(f.name for f in dataclasses.fields(TrialRecord) if f.name != "starts")
#: The columns trials.csv adds when the starts are random (and only then: the paper's runs
#: keep their bytes).
START_FIELDS = ("ca_start_x", "ca_start_y", "ea_start_x", "ea_start_y")


def _row(record: TrialRecord) -> list[str]:
    values = [getattr(record, name) for name in FIELDS]
    if record.starts is not None:
        values += [*record.starts[0], *record.starts[1]]
    return [cell(int(v) if isinstance(v, bool) else v) for v in values]


def read_record(row: Mapping[str, str]) -> TrialRecord:
    """A trials.csv row (``csv.DictReader``'s) as a record, its starts if it has them."""
    starts = None
    if START_FIELDS[0] in row:
        x0, y0, x1, y1 = (float(row[name]) for name in START_FIELDS)
        starts = ((x0, y0), (x1, y1))
    return TrialRecord(trial=int(row["trial"]), success=row["success"] == "1",
                       steps=int(row["steps"]), energy_left=float(row["energy_left"]),
                       wall_touches=int(row["wall_touches"]),
                       positive_rewards=int(row["positive_rewards"]),
                       negative_rewards=int(row["negative_rewards"]), starts=starts)


def trials_csv(records: Sequence[TrialRecord]) -> str:
    """Rows as trials.csv holds them (success as 0/1), from records in memory.

    >>> print(trials_csv([TrialRecord(1, True, 12, 3.0, 0, 1, 0)]), end="")
    trial,success,steps,energy_left,wall_touches,positive_rewards,negative_rewards
    1,1,12,3.0,0,1,0
    """
    starts = bool(records) and records[0].starts is not None
    return csv_text(FIELDS + START_FIELDS if starts else FIELDS, [_row(r) for r in records])


@dataclass
class _SetSums:
    """The integer sums of one set (exact, so its means equal those from the rows)."""

    trials: int = 0
    successes: int = 0
    steps_success: int = 0
    steps_all: int = 0

    def summary(self, number: int) -> SetSummary:
        return SetSummary(
            set=number, trials=self.trials, success_rate=self.successes / self.trials,
            mean_steps_success=(self.steps_success / self.successes if self.successes
                                else None),
            mean_steps_all=self.steps_all / self.trials)


class TrialLog:
    """Trial rows written as they come (``append``), read back on demand (``records``,
    ``copy_to``), summarised per set of ``SET_SIZE`` trials (``summaries``).

    >>> log = TrialLog()
    >>> log.append(TrialRecord(1, True, 12, 3.0, 0, 1, 0))
    >>> log.append(TrialRecord(2, False, 30, 0.0, 1, 0, 1))
    >>> len(log), log.summaries()[0].mean_steps_success, log.records()[1].steps
    (2, 12.0, 30)
    """

    def __init__(self, *, starts: bool = False) -> None:
        """``starts``: the rows carry random starts (the ``START_FIELDS`` columns)."""
        self._file = self._open()
        self._writer = csv.writer(self._file, lineterminator="\n")
        self._writer.writerow(FIELDS + START_FIELDS if starts else FIELDS)
        self._count = 0
        self._sets: list[_SetSums] = []
        self.last: TrialRecord | None = None  # the newest row, without reading the file

    @staticmethod
    def _open() -> IO[str]:
        return tempfile.TemporaryFile("w+", encoding="utf-8", newline="")

    def __len__(self) -> int:
        return self._count

    def append(self, record: TrialRecord) -> None:
        """Write one trial's row (trials in order: ``record.trial`` must be the next one)."""
        if record.trial != self._count + 1:
            raise ValueError(f"record.trial = {record.trial}: expected trial {self._count + 1}")
        self._writer.writerow(_row(record))
        if self._count % SET_SIZE == 0:
            self._sets.append(_SetSums())
        sums = self._sets[-1]
        sums.trials += 1
        sums.steps_all += record.steps
        if record.success:
            sums.successes += 1
            sums.steps_success += record.steps
        self._count += 1
        self.last = record

    def summaries(self) -> list[SetSummary]:
        """The summary of each set so far (equal to ``metrics.set_summary`` of the rows)."""
        return [sums.summary(i + 1) for i, sums in enumerate(self._sets)]

    def _rows(self) -> Iterator[dict[str, str]]:
        self._file.flush()
        self._file.seek(0)
        try:
            yield from csv.DictReader(self._file)
        finally:
            self._file.seek(0, 2)  # appends go on at the end

    def records(self) -> list[TrialRecord]:
        """Every trial so far, read back from the file."""
        return [read_record(r) for r in self._rows()]

    def copy_to(self, path: Path, first_column: str = FIELDS[0]) -> None:
        """Write the rows so far as ``path`` (the bytes of trials.csv), streamed; the first
        column named ``first_column`` (an evaluation's rows are episodes)."""
        self._file.flush()
        self._file.seek(0)
        try:
            with open(path, "w", encoding="utf-8", newline="") as target:
                header = self._file.readline()
                target.write(first_column + header[len(FIELDS[0]):])
                shutil.copyfileobj(self._file, target)
        finally:
            self._file.seek(0, 2)

    def __getstate__(self) -> dict[str, Any]:
        # A fork or a pickle carries the rows (compressed), not the open file.
        self._file.flush()
        self._file.seek(0)
        text = self._file.read()
        self._file.seek(0, 2)
        return {"rows": zlib.compress(text.encode("utf-8")), "count": self._count,
                "sets": [dataclasses.astuple(s) for s in self._sets], "last": self.last}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._file = self._open()
        self._file.write(zlib.decompress(state["rows"]).decode("utf-8"))
        self._writer = csv.writer(self._file, lineterminator="\n")
        self._count = state["count"]
        self._sets = [_SetSums(*sums) for sums in state["sets"]]
        self.last = state["last"]

    def close(self) -> None:
        """Drop the file (the log cannot be used after)."""
        self._file.close()
