"""Resuming into an output folder. Of the run folders a command is about to make, those
already complete are skipped (by the jobs); those present but incomplete or altered (their
manifest disagrees) are reported by name, removed and made again; and a command whose report
covers one config refuses, before anything runs, a folder that holds runs of another config or
of other code (its report would mix them)."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from experiments.atomic import remove_folder
from experiments.config import with_method
from experiments.jobs import Job
from experiments.rundir import (
    RunHead,
    check_one_config,
    load_head,
    run_dir_name,
    run_folders,
    run_problem,
)

__all__ = ["planned_runs", "prepare_out"]


def planned_runs(jobs: Sequence[Job]) -> list[RunHead]:
    """The run folders ``jobs`` make (names as this process computes them)."""
    heads = []
    for job in jobs:
        for method in job.methods:
            config = with_method(job.config, method)
            heads.append(RunHead(run_dir_name(config, job.seed), config, job.seed))
    return heads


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
                             f"({problem}); remove it or give another --out")
        others.append(load_head(folder))
    check_one_config([*planned, *others], out)


def prepare_out(out: Path, jobs: Sequence[Job], *, one_config: bool = False) -> list[str]:
    """Before ``jobs`` run into ``out`` (held by this command): with ``one_config``, refuse
    a folder that holds runs of another config or code; report on stderr, and remove, every
    planned run folder that is there but incomplete or altered. Returns the removed names."""
    planned = planned_runs(jobs)
    if one_config:
        _check_others(out, planned)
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
