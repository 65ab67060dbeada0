"""``pursuit-bn record``: replay a run's schedule headless and write videos of chosen trials.
Only the chosen trials record a trajectory; the rest run at full speed."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from experiments.config import Config, config_hash
from experiments.progress import trial_bar
from experiments.provenance import result_version
from experiments.runner import TrialRecord, run
from experiments.workspace import check_writable
from renderers import VideoLabel, VideoOptions, render_trial

__all__ = ["SELECTORS", "parse_trials", "record_command", "record_trials", "resolve_trials",
           "video_name"]


def _fastest_success(records: Sequence[TrialRecord]) -> int | None:
    wins = [r for r in records if r.success]
    return min(wins, key=lambda r: (r.steps, r.trial)).trial if wins else None


#: Trials chosen by outcome, resolved after a first pass over the whole run.
SELECTORS: dict[str, Callable[[Sequence[TrialRecord]], int | None]] = {
    "first-success": lambda rs: next((r.trial for r in rs if r.success), None),
    "last-success": lambda rs: next((r.trial for r in reversed(rs) if r.success), None),
    "first-failure": lambda rs: next((r.trial for r in rs if not r.success), None),
    "last-failure": lambda rs: next((r.trial for r in reversed(rs) if not r.success), None),
    "fastest-success": _fastest_success,
}


def parse_trials(text: str, trials: int) -> list[int | str]:
    """Parse ``1,1000,2000`` or selectors such as ``last-success`` (mixed freely).

    >>> parse_trials("1, 20,last-success", 100)
    [1, 20, 'last-success']
    """
    items: list[int | str] = []
    for part in (p.strip() for p in text.split(",")):
        if part in SELECTORS:
            items.append(part)
            continue
        try:
            number = int(part)
        except ValueError:
            raise ValueError(
                f"--trials {text!r}: {part!r} is neither a trial number nor one of "
                f"{', '.join(SELECTORS)}"
            ) from None
        if not 1 <= number <= trials:
            raise ValueError(f"--trials {text!r}: trial {number} is outside 1..{trials}")
        items.append(number)
    if not items:
        raise ValueError("--trials: name at least one trial")
    return items


def resolve_trials(items: Sequence[int | str], records: Sequence[TrialRecord]) -> list[int]:
    """Trial numbers for ``items``; ValueError when a selector matches no trial."""
    found: list[int] = []
    for item in items:
        trial = item if isinstance(item, int) else SELECTORS[item](records)
        if trial is None:
            raise ValueError(f"--trials: no trial is a {str(item).split('-')[1]} in this run")
        if trial not in found:
            found.append(trial)
    return sorted(found)


def video_name(config: Config, seed: int, trial: int, suffix: str) -> str:
    """``<task>-<method>-s<seed>-<config hash>-t<trial>.<suffix>`` (the hash as in run
    folders, so videos of different configs never overwrite each other)."""
    exp = config.experiment
    digest = config_hash(config, result_version())
    return f"{exp.task}-{exp.method.folder_name}-s{seed}-{digest}-t{trial:04d}{suffix}"


def record_trials(
    config: Config,
    seed: int,
    items: Sequence[int | str],
    out: Path,
    *,
    suffix: str = ".mp4",
    options: VideoOptions | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[Path]:
    """Run the schedule up to the last chosen trial and write one video per chosen trial."""
    if any(isinstance(item, str) for item in items):
        chosen = resolve_trials(items, run(config, seed, progress=progress).records)
    else:
        chosen = resolve_trials(items, [])
    wanted = set(chosen)
    result = run(config, seed, record=wanted.__contains__, upto=max(chosen), progress=progress)
    video_options = options if options is not None else VideoOptions()
    exp = config.experiment
    written = []
    for trial in chosen:
        label = VideoLabel(task=str(exp.task), method=str(exp.method), seed=seed, trial=trial)
        path = out / video_name(config, seed, trial, suffix)
        written.append(render_trial(result.trajectories[trial], config.sim, path, label,
                                    video_options))
    return written


def record_command(config: Config, seed: int, trials: str, out: Path, *, suffix: str,
                   options: VideoOptions, quiet: bool = False) -> list[Path]:
    """Parse the trial list, record the videos into ``out`` and print their paths."""
    items = parse_trials(trials, config.experiment.trials)
    check_writable(out)  # before the replay, not after it
    exp = config.experiment
    passes = 2 if any(isinstance(i, str) for i in items) else 1
    update, close = trial_bar(passes * exp.trials, f"{exp.task} {exp.method} s{seed}",
                              not quiet)
    try:
        paths = record_trials(config, seed, items, out, suffix=suffix, options=options,
                              progress=update)
    finally:
        close()
    for path in paths:
        print(f"wrote {path}")
    return paths
