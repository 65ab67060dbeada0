"""Resuming into an output folder. Of the run folders a command is about to make, those
already complete are skipped (by the jobs); those present but incomplete or altered (their
manifest disagrees) are reported by name, removed and made again; and a command whose report
covers one config refuses, before anything runs, a folder that holds runs of another config or
of other code (its report would mix them)."""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments.config import Config, to_dict
from experiments.config.methods import MethodSpec, Task
from experiments.execute.jobs import Job
from experiments.store.rundata import RunData, RunHead, arm, load_head, run_folders
from experiments.store.rundir import run_dir_name, run_problem
from experiments.util.atomic import remove_folder
from learning import SampleRows

__all__ = ["check_one_config", "planned_runs", "prepare_out"]


def planned_runs(jobs: Sequence[Job]) -> list[RunHead]:
    """The run folders ``jobs`` make (names as this process computes them)."""
    return [RunHead(run_dir_name(config, job.seed), config, job.seed)
            for job in jobs for config in job.configs()]


def _shared_part(config: Config) -> dict[str, dict[str, Any]]:
    """The config without task, method and sample-row definition (what the runs of one
    report share: a family compares definitions beside the same runs without the BN)."""
    plain = to_dict(config)
    plain["experiment"] = {k: v for k, v in plain["experiment"].items()
                           if k not in ("task", "method")}
    plain["learning"] = {k: v for k, v in plain["learning"].items() if k != "sample_rows"}
    return plain


def check_one_config(runs: Sequence[RunData | RunHead], out: Path) -> None:
    """ValueError when the runs differ in anything but task, method and seed, or when two
    runs share task, method and seed (e.g. folders left by older code)."""
    shared = [_shared_part(r.config) for r in runs]
    if any(s != shared[0] for s in shared):
        differ = sorted({f"{section}.{key}" for s in shared for section, table in s.items()
                         for key, value in table.items() if shared[0][section][key] != value})
        n = len({json.dumps(s, sort_keys=True) for s in shared})
        raise ValueError(f"{out} holds runs of {n} different configs (they differ in "
                         f"{', '.join(differ)}); give each config its own output folder")
    seen: dict[tuple[Task, MethodSpec, SampleRows | None, int], str] = {}
    for r in runs:
        twin = seen.setdefault((r.task, *arm(r.config), r.seed), r.name)
        if twin != r.name:
            raise ValueError(f"{out} holds two runs of task {r.task}, {r.method}, seed "
                             f"{r.seed}: {twin} and {r.name} (from different code "
                             "versions?); give each its own output folder")


def _check_others(out: Path, planned: Sequence[RunHead]) -> None:
    """ValueError when ``out`` holds run folders that are not planned and could not share
    one report with the planned ones."""
    names = {head.name for head in planned}
    others = []
    for folder in run_folders(out):
        if folder.name in names:
            continue
        problem = run_problem(folder)
        if problem is not None:
            raise ValueError(f"{out} holds {folder.name}, which is not a complete run folder "
                             f"({problem}); remove it or give another output folder")
        others.append(load_head(folder))
    check_one_config([*planned, *others], out)


def _check_only_planned(out: Path, planned: Sequence[RunHead]) -> None:
    """ValueError naming the first run folder in ``out`` that is not planned (another
    study's, other code's)."""
    names = {head.name for head in planned}
    others = [folder.name for folder in run_folders(out) if folder.name not in names]
    if others:
        raise ValueError(f"{out} holds {len(others)} run folders this command does not make "
                         f"(e.g. {others[0]}: another study's, or other code's); give "
                         "another output folder")


def prepare_out(out: Path, jobs: Sequence[Job], *, one_config: bool = False,
                only_planned: bool = False) -> list[str]:
    """Before ``jobs`` run into ``out`` (held by this command): with ``one_config``, refuse
    a folder that holds runs of another config or code; with ``only_planned``, one that
    holds any run folder the jobs do not make; report on stderr, and remove, every planned
    run folder that is there but incomplete or altered. Returns the removed names."""
    planned = planned_runs(jobs)
    if one_config:
        _check_others(out, planned)
    if only_planned:
        _check_only_planned(out, planned)
    removed = []
    for head in planned:
        folder = out / head.name
        if not folder.exists():
            continue
        problem = run_problem(folder)
        if problem is not None:
            print(f"pursuit-bn: run folder {folder} is incomplete or altered ({problem}); "
                  "running it again", file=sys.stderr)
            remove_folder(folder)
            removed.append(head.name)
    return removed
