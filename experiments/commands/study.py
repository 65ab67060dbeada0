"""``pursuit-bn study STUDY.toml --out DIR``: one registered family as one command
(docs/study-command.md). Per rung × learner × seed the learner alone and, per improve_at, the
same with the improvement there: one job whose prefix runs once, up to the last improve_at,
and whose runs continue from it at their own improve_at (``experiments.execute.jobs``), so
each run with the improvement is its baseline's trials up to its improve_at. Complete run
folders are skipped, so a rerun resumes; then the report. ``--table`` recomputes the family
table from a differences CSV and the study file alone."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.commands.paper import timing_summary
from experiments.config.study_file import read_study
from experiments.config.study_spec import StudySpec
from experiments.execute.backends import open_backend
from experiments.execute.jobs import Job
from experiments.execute.resume import prepare_out
from experiments.report.figures import FIGURES
from experiments.report.study_family import RunKey, table_from_csv
from experiments.report.study_report import HTML_FILE, REPORT_FILE, write_study_report
from experiments.store.rundata import load_runs
from experiments.store.rundir import run_dir_name
from experiments.store.workspace import output_folder
from experiments.util.atomic import write_atomic
from experiments.util.preload import REPORT_LIBRARIES

__all__ = ["TIMING_FILE", "StudyOutcome", "run_study", "study_command", "study_jobs",
           "table_command"]

TIMING_FILE = "study_timing.json"


@dataclass(frozen=True)
class StudyOutcome:
    """What ``run_study`` did: every run folder by its key, those it ran, its timings."""

    folders: dict[RunKey, str]
    ran: list[str]
    report: Path
    timing: dict[str, Any]


def study_jobs(spec: StudySpec, out: Path, *,
               show_trials: bool = False) -> tuple[list[Job], dict[RunKey, str]]:
    """One job per seed × rung × learner (its baseline, then one run per improve_at), and
    the run folder of every run by its key."""
    jobs, folders = [], {}
    for seed in spec.seed_range:
        for i in range(len(spec.rungs)):
            for learner in spec.learners:
                method = learner.method
                base = spec.baselines[(i, method.name)]
                job = Job(base, seed, out, (method, method.with_bn(True)), show_trials,
                          improve_at=spec.improve_at)
                configs = job.configs()
                assert configs == spec.run_configs(i, method)  # one definition of the runs
                for at, config in zip((None, *spec.improve_at), configs, strict=True):
                    folders[(i, method.name, at, seed)] = run_dir_name(config, seed)
                jobs.append(job)
    return jobs, folders


def run_study(spec: StudySpec, out: Path, *, workers: int, scheduler: str | None = None,
              quiet: bool = False) -> StudyOutcome:
    """Run (or resume) the study into ``out`` and write its report. ``out`` may hold only
    this study's run folders (of this code)."""
    out = out.resolve()  # workers (Dask) may run in another folder
    start = time.perf_counter()
    with (open_backend(workers, scheduler) as backend,
          output_folder(out, subfolders=[FIGURES])):
        jobs, folders = study_jobs(spec, out, show_trials=backend.serial and not quiet)
        prepare_out(out, jobs, only_planned=True)
        outcomes = backend.run_pairs(jobs, desc="study runs", quiet=quiet,
                                       preload=REPORT_LIBRARIES)
        wall_runs = time.perf_counter() - start
        # Every folder checked against its manifest before the report reads it.
        loaded = {r.name: r for r in load_runs(out, folders.values())}
        runs = {key: loaded[name] for key, name in folders.items()}
        command = f"pursuit-bn study {spec.path.name} --out {out.name}"
        report = write_study_report(spec, runs, out, command)
        timing = timing_summary(outcomes, wall_runs, backend.slots)
        timing["report_seconds"] = time.perf_counter() - start - wall_runs
        write_atomic(out / TIMING_FILE, json.dumps(timing, indent=2) + "\n")
    return StudyOutcome(folders, [n for o in outcomes for n in o.ran], report, timing)


def study_command(path: Path, out: Path, *, workers: int, scheduler: str | None = None,
                  quiet: bool = False) -> StudyOutcome:
    """Read the study file, ``run_study`` and a summary on the terminal (no results)."""
    spec = read_study(path)
    outcome = run_study(spec, out, workers=workers, scheduler=scheduler, quiet=quiet)
    t = outcome.timing
    skipped = len(outcome.folders) - len(outcome.ran)
    print(f"{len(outcome.ran)} runs done, {skipped} already complete; wall "
          f"{t['wall_seconds']:.1f} s for the runs (trial loops {t['trial_loop_seconds']:.1f} s"
          f" over {t['workers']} workers), report {t['report_seconds']:.1f} s")
    print(f"wrote {out / REPORT_FILE} and {out / HTML_FILE}")
    return outcome


def table_command(csv_path: Path, path: Path) -> list[str]:
    """Print the family table recomputed from ``csv_path`` and the study file at ``path``."""
    lines = table_from_csv(csv_path, read_study(path))
    print("\n".join(lines))
    return lines
