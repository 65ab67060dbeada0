"""``pursuit-bn record``: videos of chosen trials of a run, rendered headless. From a run
folder (``record RUN_DIR``) the config and seed come from its run.json and the selectors from
its trials.csv, and the run is replayed once up to the last chosen trial; from options
(``record --task ...``) the run is made in one pass (``experiments.recording``)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from experiments.config import Config
from experiments.progress import trial_bar
from experiments.provenance import code_fingerprint
from experiments.recording import parse_trials, record_run, resolve_trials, verify_replay
from experiments.rundir import RUN_FILE, RunData, load_run, run_dir_name, run_problem
from experiments.runner import run
from experiments.workspace import check_writable, output_folder
from renderers import VideoLabel, VideoOptions, render_trial
from sim import Trajectory

__all__ = ["check_same_code", "read_folder", "record_command", "record_folder",
           "replay_folder", "video_name", "write_videos"]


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


def check_same_code(run: RunData, folder: Path) -> None:
    """ValueError, naming both fingerprints, when ``folder`` was made by other code than
    this (its trials would not replay the same)."""
    made_by = run.versions.get("code", "unknown")
    if made_by != code_fingerprint():
        raise ValueError(f"{folder} was made by code {made_by}, this is code "
                         f"{code_fingerprint()}: its trials cannot be replayed; run it again "
                         "with this code, or check out the code that made it")


def read_folder(folder: Path) -> RunData:
    """A run folder read back, checked as ``report`` checks it (its manifest, its name
    against its run.json); ValueError when it is none or not as written."""
    if not (folder / RUN_FILE).is_file():
        raise ValueError(f"{folder} is not a run folder (no {RUN_FILE})")
    problem = run_problem(folder)
    if problem is not None:
        raise ValueError(f"{folder} is not a complete, unaltered run folder ({problem}); "
                         "rerun the command that wrote it (it redoes it)")
    return load_run(folder)


def replay_folder(data: RunData, folder: Path, items: Sequence[int | str], *,
                  progress: Callable[[int], None] | None = None) -> dict[int, Trajectory]:
    """The trajectories of the chosen trials of a run folder (selectors resolved from its
    trials.csv), replayed once up to the last of them and checked against trials.csv."""
    check_same_code(data, folder)
    chosen = resolve_trials(items, data.records)
    result = run(data.config, data.seed, record=set(chosen).__contains__, upto=max(chosen),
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


def record_command(source: Path | tuple[Config, int], trials: str, out: Path, *,
                   suffix: str, options: VideoOptions, quiet: bool = False) -> list[Path]:
    """Record from a run folder or from (config, seed), and print the videos' paths. ``out``
    is checked and held (``output_folder``) before the replay, not after it."""
    check_writable(out, create=False)
    if isinstance(source, Path):  # the folder and the trials checked before taking ``out``
        data = read_folder(source)
        check_same_code(data, source)
        parse_trials(trials, data.trials)
    else:
        parse_trials(trials, source[0].experiment.trials)
    with output_folder(out):
        paths = _record(source, trials, out, suffix=suffix, options=options, quiet=quiet)
    for path in paths:
        print(f"wrote {path}")
    return paths


def _record(source: Path | tuple[Config, int], trials: str, out: Path, *,
            suffix: str, options: VideoOptions, quiet: bool) -> list[Path]:
    if isinstance(source, Path):
        paths = record_folder(source, trials, out, suffix=suffix, options=options,
                              quiet=quiet)
    else:
        config, seed = source
        exp = config.experiment
        items = parse_trials(trials, exp.trials)
        update, close = trial_bar(exp.trials, f"{exp.task} {exp.method} s{seed}", not quiet)
        try:
            recorded = record_run(config, seed, items, progress=update)
        finally:
            close()
        recorded.check()
        paths = write_videos(recorded.trajectories, config, seed, run_dir_name(config, seed), out,
                             suffix=suffix, options=options)
    return paths
