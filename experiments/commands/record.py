"""``pursuit-bn record``: videos of chosen trials of a run, rendered headless. From a run
folder (``record RUN_DIR``) the config and seed come from its run.json and the selectors from
its trials.csv, and the run is replayed once up to the last chosen trial; from options
(``record --task ...``) the run is made in one pass (``experiments.run.recording``)."""

from __future__ import annotations

from pathlib import Path

from experiments.config import Config
from experiments.report.videos import record_folder, write_videos
from experiments.run.recording import parse_trials, record_run
from experiments.store.rundata import check_same_code, read_folder
from experiments.store.rundir import run_dir_name
from experiments.store.workspace import check_writable, output_folder
from experiments.util.progress import trial_bar
from renderers import VideoOptions

__all__ = ["record_command"]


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
