"""The report's videos: the first and the last successful trial of each task x method (its
lowest seed), recorded from the run folders (``record RUN_DIR``: one replay per run, on the
executor) into ``videos/`` beside the report, and the report's section that shows them."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from concurrent.futures import Executor
from pathlib import Path

from experiments.commands.record import record_folder, video_name
from experiments.executors import run_jobs
from experiments.recording import SELECTORS
from experiments.rundir import RunData

__all__ = ["REPORT_TRIALS", "VIDEOS", "record_report_videos", "video_runs", "video_section"]

VIDEOS = "videos"
#: The trials each task x method shows.
REPORT_TRIALS = ("first-success", "last-success")


def video_runs(runs: Sequence[RunData]) -> list[RunData]:
    """The run of the lowest seed of each task x method, when it has a successful trial."""
    chosen: dict[tuple[object, object], RunData] = {}
    for run in sorted(runs, key=lambda r: (r.task, r.method, r.seed)):
        if any(r.success for r in run.records):
            chosen.setdefault((run.task, run.method), run)
    return list(chosen.values())


def record_report_videos(executor: Executor, out: Path, runs: Sequence[RunData], *,
                         quiet: bool = False) -> list[Path]:
    """Record the report's videos of ``runs`` (folders in ``out``) into ``out/videos``; each
    task x method without a successful trial is named on stderr (it has no video)."""
    chosen = video_runs(runs)
    for task, method in sorted({(r.task, r.method) for r in runs} - {(r.task, r.method)
                                                                     for r in chosen}):
        print(f"no video of task {task}, {method}: none of its runs has a successful trial",
              file=sys.stderr)
    jobs = [(out / run.name, ",".join(REPORT_TRIALS), out / VIDEOS) for run in chosen]
    done = run_jobs(executor, record_folder, jobs, desc="videos", quiet=quiet, unit="run",
                    writes_to=[out / VIDEOS])
    return [path for paths in done for path in paths]


def _caption(run: RunData, trial: int) -> str:
    names = [name.replace("-", " ") for name in REPORT_TRIALS
             if SELECTORS[name].pick(run.records) == trial]
    steps = run.records[trial - 1].steps
    return (f"{run.method}, seed {run.seed}, trial {trial} "
            f"({' and '.join(names) or 'chosen'}, {steps} steps)")


def video_section(runs: Sequence[RunData], out: Path) -> list[str]:
    """Markdown lines: per task, a line with a link for each video of its runs found in
    ``out/videos`` (none when there are no videos)."""
    files = {p.name for p in (out / VIDEOS).glob("*.mp4")} if (out / VIDEOS).is_dir() else set()
    lines: list[str] = []
    for task in sorted({r.task for r in runs}):
        found = []
        for run in sorted((r for r in runs if r.task == task), key=lambda r: (r.method, r.seed)):
            for trial in range(1, len(run.records) + 1):
                name = video_name(run.name, trial, ".mp4")
                if name in files:
                    found.append(f"{_caption(run, trial)}: [{name}]({VIDEOS}/{name})")
        if found:
            lines += ["", f"### Task ({task}): {task.escape} EA", "", *found]
    if not lines:
        return []
    return ["", "## Videos", "",
            "The first and the last successful trial of each method (its lowest seed), "
            f"replayed from the run folders; the files are in {VIDEOS}/.", *lines]
