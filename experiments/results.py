"""Run folders read back for tables and plots: per-run metrics split at ``improve_at``,
and the flat table of every run x set (one CSV that loads straight into pandas)."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.run import TrialRecord, set_summary
from experiments.store import is_complete, load_run_json, load_trials

__all__ = [
    "SET_COLUMNS",
    "RunData",
    "base_config_key",
    "check_one_config",
    "flat_csv",
    "load_runs",
    "mean_steps_success",
    "set_rows",
    "success_rate",
]

#: Columns of the flat table, in order (sweep adds its parameters after ``seed``).
SET_COLUMNS = ("run", "task", "method", "seed", "set", "trials", "success_rate",
               "mean_steps_success", "mean_steps_all", "edges_at_r")


@dataclass(frozen=True)
class RunData:
    """One complete run folder: its run.json and trials.csv."""

    name: str
    info: dict[str, Any]
    records: list[TrialRecord]

    @property
    def config(self) -> dict[str, dict[str, Any]]:
        config: dict[str, dict[str, Any]] = self.info["config"]
        return config

    @property
    def task(self) -> str:
        return str(self.config["experiment"]["task"])

    @property
    def method(self) -> str:
        return str(self.config["experiment"]["method"])

    @property
    def seed(self) -> int:
        return int(self.info["seed"])

    @property
    def trials(self) -> int:
        return int(self.config["experiment"]["trials"])

    @property
    def split(self) -> int:
        return int(self.info["improve_at"])

    @property
    def edges_at_r(self) -> int | None:
        bn = self.info.get("bn")
        return None if bn is None else int(bn["edges_at_r"])

    @property
    def edges(self) -> list[tuple[str, str]]:
        bn = self.info.get("bn")
        return [] if bn is None else [(str(u), str(v)) for u, v in bn["edges"]]

    def before(self) -> list[TrialRecord]:
        """Trials 1..improve_at (the paper's sets 1-10)."""
        return [r for r in self.records if r.trial <= self.split]

    def after(self) -> list[TrialRecord]:
        """Trials improve_at+1..trials (the paper's sets 11-20)."""
        return [r for r in self.records if r.trial > self.split]


def load_runs(out: Path, names: Iterable[str] | None = None) -> list[RunData]:
    """The complete run folders in ``out`` (all, or those named), sorted by task, method,
    seed. Hidden and ``.tmp`` folders (an interrupted write) are never read."""
    if names is None:
        folders = [p for p in sorted(out.iterdir()) if p.is_dir()
                   and not p.name.startswith(".") and is_complete(p)] if out.is_dir() else []
    else:
        folders = [out / n for n in names]
        missing = [f.name for f in folders if not is_complete(f)]
        if missing:
            raise ValueError(f"incomplete run folders in {out}: {', '.join(missing)}")
    runs = [RunData(f.name, load_run_json(f), load_trials(f)) for f in folders]
    return sorted(runs, key=lambda r: (r.task, r.method, r.seed, r.name))


def base_config_key(config: Mapping[str, Mapping[str, Any]]) -> str:
    """The config without task and method (what the runs of one report share)."""
    plain = {s: dict(v) for s, v in config.items()}
    plain["experiment"] = {k: v for k, v in plain["experiment"].items()
                           if k not in ("task", "method")}
    return json.dumps(plain, sort_keys=True)


def check_one_config(runs: Sequence[RunData], out: Path) -> None:
    """ValueError when the runs differ in anything but task, method and seed, or when two
    runs share task, method and seed (e.g. folders left by older code)."""
    keys = {base_config_key(r.config) for r in runs}
    if len(keys) > 1:
        first = runs[0].config
        differ = sorted({
            f"{section}.{key}"
            for r in runs for section, table in r.config.items()
            for key, value in table.items()
            if key not in ("task", "method") and first[section].get(key) != value
        })
        raise ValueError(f"{out} holds runs of {len(keys)} different configs (they differ "
                         f"in {', '.join(differ)}); give each config its own --out folder")
    seen: dict[tuple[str, str, int], str] = {}
    for r in runs:
        twin = seen.setdefault((r.task, r.method, r.seed), r.name)
        if twin != r.name:
            raise ValueError(f"{out} holds two runs of task {r.task}, {r.method}, seed "
                             f"{r.seed}: {twin} and {r.name} (from different code "
                             "versions?); give each its own --out folder")


def success_rate(records: Sequence[TrialRecord]) -> float | None:
    """Fraction of successful trials; None for no trials."""
    return sum(r.success for r in records) / len(records) if records else None


def mean_steps_success(records: Sequence[TrialRecord]) -> float | None:
    """Mean steps of the successful trials (the paper's "average number of time steps");
    None when none succeeded (an empty cell, never 0)."""
    wins = [r.steps for r in records if r.success]
    return sum(wins) / len(wins) if wins else None


def set_rows(runs: Iterable[RunData],
             extra: Mapping[str, Mapping[str, Any]] | None = None) -> list[dict[str, Any]]:
    """One row per run x set (``extra[run name]`` adds columns after ``seed``)."""
    rows = []
    for run in runs:
        for s in set_summary(run.records):
            row: dict[str, Any] = {"run": run.name, "task": run.task, "method": run.method,
                                   "seed": run.seed}
            row.update((extra or {}).get(run.name, {}))
            row.update({k: s[k] for k in ("set", "trials", "success_rate",
                                          "mean_steps_success", "mean_steps_all")})
            row["edges_at_r"] = run.edges_at_r
            rows.append(row)
    return rows


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list | tuple):
        return json.dumps(list(value))
    return str(value)


def flat_csv(rows: Sequence[Mapping[str, Any]]) -> str:
    """Rows as CSV text; None is an empty cell (pandas reads it as NaN)."""
    buffer = io.StringIO()
    header = list(rows[0]) if rows else list(SET_COLUMNS)
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_cell(row.get(k)) for k in header])
    return buffer.getvalue()
