"""``pursuit-bn paper``: the paper's experiment as one command (docs/design.md §5): tasks a, b, c x
methods ps, ps+bn x N seeds, per (task, seed) the shared prefix once and then ps and ps+bn
as two jobs, then the report. Complete runs on disk are skipped, so a rerun resumes an
interrupted command."""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.config import Config, with_method, with_task
from experiments.config.methods import PAPER_METHODS, MethodSpec, Task
from experiments.execute.backends import open_backend
from experiments.execute.jobs import Job, JobOutcome
from experiments.execute.resume import prepare_out
from experiments.report.build import HTML_FILE, REPORT_FILE, build_report
from experiments.report.figures import FIGURES
from experiments.report.videos import VIDEOS, record_report_videos
from experiments.store.rundata import load_runs
from experiments.store.workspace import output_folder
from experiments.util.atomic import write_atomic
from experiments.util.errors import ArgumentError
from experiments.util.preload import REPORT_LIBRARIES
from learning import SampleRows

__all__ = ["TIMING_FILE", "PaperOutcome", "paper_command", "paper_jobs", "run_paper",
           "timing_summary"]

TIMING_FILE = "paper_timing.json"
#: Longest jobs first, so the last job to start is a short one (moving EAs take longer).
TASK_ORDER = (Task.C, Task.B, Task.A)


@dataclass(frozen=True)
class PaperOutcome:
    """What ``run_paper`` did: the run folder names, those it ran, its timings."""

    folders: list[str]
    ran: list[str]
    reports: list[Path]
    timing: dict[str, Any]


def learner_methods(learners: Sequence[str]) -> tuple[MethodSpec, ...]:
    """Each learner without and with the improvement (``ps`` gives the paper's PM, PM1).

    >>> [str(m) for m in learner_methods(["ps", "q"])]
    ['ps', 'ps+bn', 'q', 'q+bn']
    """
    return tuple(MethodSpec(name, bn) for name in learners for bn in (False, True))


def paper_jobs(base: Config, seeds: int, out: Path, *, show_trials: bool = False,
               seed_start: int = 0, methods: Sequence[MethodSpec] = PAPER_METHODS,
               sample_rows: Sequence[SampleRows] = ()) -> list[Job]:
    """One job per (task, seed), seeds ``seed_start .. seed_start + seeds - 1``; with
    ``sample_rows``, the runs with the improvement once per definition."""
    return [Job(with_task(base, task), seed, out, tuple(methods), show_trials,
                tuple(sample_rows))
            for seed in range(seed_start, seed_start + seeds) for task in TASK_ORDER]


def timing_summary(outcomes: Sequence[JobOutcome], wall: float,
                   workers: int) -> dict[str, Any]:
    """Wall time against the ideal: the trial loops of the runs done (a shared prefix
    counted once) divided by the workers."""
    loops = sum(o.trial_loop_seconds for o in outcomes)
    jobs = [o.job_seconds for o in outcomes if o.ran]
    ideal = loops / workers
    return {
        "wall_seconds": wall,
        "workers": workers,
        "jobs_run": len(jobs),
        "trial_loop_seconds": loops,
        "ideal_seconds": ideal,
        "longest_job_seconds": max(jobs, default=0.0),
        "overhead": wall / ideal - 1.0 if ideal > 0 else None,
    }


def run_paper(base: Config, seeds: int, out: Path, *, workers: int,
              scheduler: str | None = None, quiet: bool = False,
              videos: bool = False, seed_start: int = 0,
              methods: Sequence[MethodSpec] = PAPER_METHODS,
              sample_rows: Sequence[SampleRows] = ()) -> PaperOutcome:
    """Run (or resume) the paper's experiment into ``out`` and write its report (every
    method of ``methods``: the paper's ps and ps+bn, or more learners); with
    ``videos``, the first and last successful trial of each task x method (its lowest seed)
    are replayed into ``out/videos`` and shown in report.html."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ArgumentError("seeds", seeds, "must be an integer >= 1")
    for task in TASK_ORDER:  # every run's config is valid before anything is written
        for method in methods:
            with_method(with_task(base, task), method)
    out = out.resolve()  # workers (Dask) may run in another folder
    start = time.perf_counter()
    with (open_backend(workers, scheduler) as backend,
          output_folder(out, subfolders=[FIGURES, VIDEOS])):
        # The backend is open (workers and scheduler are valid) before anything is
        # written; then the folder is ours until the report is written.
        jobs = paper_jobs(base, seeds, out, show_trials=backend.serial and not quiet,
                          seed_start=seed_start, methods=methods, sample_rows=sample_rows)
        prepare_out(out, jobs, one_config=True)
        outcomes = backend.run_pairs(jobs, desc="paper runs", quiet=quiet,
                                       preload=REPORT_LIBRARIES)
        wall_runs = time.perf_counter() - start
        parallel = backend.slots  # a cluster's worker threads
        folders = [name for o in outcomes for name in o.folders]
        if videos:
            record_report_videos(backend.executor, out, load_runs(out, folders), quiet=quiet)
        wall_videos = time.perf_counter() - start - wall_runs
        reports = build_report(out, folders)
        timing = timing_summary(outcomes, wall_runs, parallel)
        timing["videos_seconds"] = wall_videos
        timing["report_seconds"] = time.perf_counter() - start - wall_runs - wall_videos
        write_atomic(out / TIMING_FILE, json.dumps(timing, indent=2) + "\n")
    return PaperOutcome(folders, [n for o in outcomes for n in o.ran], reports, timing)


def paper_command(base: Config, seeds: int, out: Path, *, workers: int,
                  scheduler: str | None = None, quiet: bool = False,
                  videos: bool = False, seed_start: int = 0,
                  methods: Sequence[MethodSpec] = PAPER_METHODS,
                  sample_rows: Sequence[SampleRows] = ()) -> PaperOutcome:
    """``run_paper`` and a summary on the terminal."""
    outcome = run_paper(base, seeds, out, workers=workers, scheduler=scheduler, quiet=quiet,
                        videos=videos, seed_start=seed_start, methods=methods,
                        sample_rows=sample_rows)
    t = outcome.timing
    skipped = len(outcome.folders) - len(outcome.ran)
    print(f"{len(outcome.ran)} runs done, {skipped} already complete; wall "
          f"{t['wall_seconds']:.1f} s for the runs (trial loops {t['trial_loop_seconds']:.1f} s"
          f" over {t['workers']} workers), "
          + (f"videos {t['videos_seconds']:.1f} s, " if videos else "")
          + f"report {t['report_seconds']:.1f} s")
    idle = [r.name for r in load_runs(out, outcome.folders)
            if r.bn is not None and not r.bn.boosted]
    if idle:
        print(f"{len(idle)} runs with the improvement boosted nothing (after improve_at "
              f"they are their runs without it): {', '.join(idle)}")
    print(f"wrote {out / REPORT_FILE} and {out / HTML_FILE}")
    return outcome
