"""Videos of a run's trials: chosen trials of a run folder replayed once and rendered
headless (``record RUN_DIR``); and the report's videos, the first and the last successful
trial of each task x method (its lowest seed), recorded from the run folders (one replay per
run, on the executor) into ``videos/`` beside the report, and the report's section that shows
them."""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from pathlib import Path

from experiments.config import Config
from experiments.execute.executors import run_jobs
from experiments.run.recording import SELECTORS, parse_trials, resolve_trials, verify_replay
from experiments.run.runner import run as run_config
from experiments.store.rundata import RunData, check_same_code, read_folder
from experiments.util.progress import trial_bar
from renderers import VideoLabel, VideoOptions, render_trial
from sim import Trajectory

__all__ = ["REPORT_TRIALS", "VIDEOS", "record_folder", "record_report_videos", "replay_folder",
           "video_name", "video_runs", "video_section", "write_videos"]

VIDEOS = "videos"
#: The trials each task x method shows.
REPORT_TRIALS = ("first-success", "last-success")


def video_name(run_name: str, trial: int, suffix: str) -> str:
    """``<run folder name>-t<trial>.<suffix>``: the run folder's name carries task, method,
    seed and the config hash, so videos of different runs never overwrite each other.

    >>> video_name("b-ps_bn-s0-0123456789", 7, ".mp4")
    'b-ps_bn-s0-0123456789-t0007.mp4'
    """
    return f"{run_name}-t{trial:04d}{suffix}"


def write_videos(trajectories: Mapping[int, Trajectory], config: Config, seed: int,
                 run_name: str, out: Path, *, suffix: str = ".mp4",
                 options: VideoOptions | None = None) -> list[Path]:
    """One video per trajectory (by trial number) into ``out``; returns the paths."""
    exp = config.experiment
    written = []
    for trial in sorted(trajectories):
        label = VideoLabel(task=str(exp.task), method=str(exp.method), seed=seed, trial=trial)
        written.append(render_trial(trajectories[trial], config.sim,
                                    out / video_name(run_name, trial, suffix), label,
                                    options or VideoOptions()))
    return written


def replay_folder(data: RunData, folder: Path, items: Sequence[int | str], *,
                  progress: Callable[[int], None] | None = None) -> dict[int, Trajectory]:
    """The trajectories of the chosen trials of a run folder (selectors resolved from its
    trials.csv), replayed once up to the last of them and checked against trials.csv."""
    check_same_code(data, folder)
    chosen = resolve_trials(items, data.records)
    result = run_config(data.config, data.seed, record=set(chosen).__contains__, upto=max(chosen),
                 progress=progress)
    verify_replay(result.records, data.records, str(folder))
    return {t: result.trajectories[t] for t in chosen}


def record_folder(folder: Path, trials: str, out: Path, *, suffix: str = ".mp4",
                  options: VideoOptions | None = None, quiet: bool = True) -> list[Path]:
    """Videos of the chosen trials of the run in ``folder`` (``trials`` as in
    ``parse_trials``), written into ``out``. A top-level function, so an executor can take
    it."""
    data = read_folder(folder)
    items = parse_trials(trials, data.trials)
    update, close = trial_bar(data.trials, folder.name, not quiet)
    try:
        trajectories = replay_folder(data, folder, items, progress=update)
    finally:
        close()
    return write_videos(trajectories, data.config, data.seed, folder.name, out,
                        suffix=suffix, options=options)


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
