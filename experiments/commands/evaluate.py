"""``pursuit-bn evaluate``: the learned policy of a run folder (its final strengths.csv),
frozen, over fresh episodes of the run's world and task; the success rate and steps with
their intervals over episodes on the terminal and in OUT, and videos of the first episodes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from experiments.run.evaluation import Evaluation, PolicyMode, check_counts, evaluate
from experiments.stats.intervals import Estimate
from experiments.store.provenance import versions
from experiments.store.rundata import RunData, read_folder
from experiments.store.strengths import load_strengths
from experiments.store.workspace import output_folder
from experiments.util.atomic import atomic_path, write_atomic
from experiments.util.progress import trial_bar
from renderers import VideoLabel, VideoOptions, render_trial
from sim import state_names

__all__ = ["evaluate_command", "evaluation_json", "format_evaluation"]


def _estimate(e: Estimate) -> dict[str, Any]:
    return {"mean": e.mean, "low": e.low, "high": e.high, "n": e.n}


def evaluation_json(ev: Evaluation, run_name: str, made_by: str) -> dict[str, Any]:
    """The summary file: what was evaluated, how, and the estimates over episodes."""
    return {
        "run": run_name,
        "run_code": made_by,
        "policy": ev.mode.value,
        "seed": ev.seed,
        "episodes": ev.n_episodes,
        "distinct_episodes": ev.n_distinct,
        "success_rate": {**_estimate(ev.success), "interval": "Wilson 95%",
                         "over": "one trajectory" if ev.one_trajectory else "episodes"},
        "mean_steps_success": {**_estimate(ev.steps_success), "interval": "t 95%"},
        "mean_steps_all": {**_estimate(ev.steps_all), "interval": "t 95%"},
        "versions": versions(),
    }


def _interval(e: Estimate, digits: int) -> str:
    if e.mean is None:
        return "none"
    if e.low is None or e.high is None:
        return f"{e.mean:.{digits}f} (n={e.n})"
    return f"{e.mean:.{digits}f} [{e.low:.{digits}f}, {e.high:.{digits}f}] (n={e.n})"


def format_evaluation(ev: Evaluation, run_name: str) -> str:
    """Three lines for the terminal, and a fourth when every episode replayed one
    trajectory."""
    text = (f"{ev.mode.value} policy of {run_name}, {ev.n_episodes} episodes, "
            f"{ev.n_distinct} distinct (seed {ev.seed}):\n"
            f"  success rate {_interval(ev.success, 3)} (Wilson 95%)\n"
            f"  steps of successes {_interval(ev.steps_success, 1)}, of all episodes "
            f"{_interval(ev.steps_all, 1)} (t 95%)")
    if ev.one_trajectory:
        text += ("\n  every episode played the same trajectory (a deterministic world, EA "
                 "and policy): the success is that of one trajectory, its interval over "
                 "n=1; for a rate, --policy roulette draws the actions")
    return text


def evaluate_command(folder: Path, episodes: int, out: Path, *,
                     mode: PolicyMode | str = PolicyMode.GREEDY, seed: int = 0,
                     record: int = 0, quiet: bool = False) -> list[Path]:
    """Evaluate the run in ``folder``; write ``<run>-<mode>-e<seed>-n<episodes>.csv`` (one
    row per episode) and ``.json`` (the estimates) and the videos into ``out``."""
    check_counts(episodes, record)
    data = read_folder(folder)
    strengths = load_strengths(folder / "strengths.csv", state_names(data.config.sim))
    mode = PolicyMode(mode)
    with output_folder(out):  # checked and held before the episodes, not after them
        written = _evaluate(data, strengths, folder, episodes, out, mode, seed, record, quiet)
    for path in written:
        print(f"wrote {path}")
    return written


def _evaluate(data: RunData, strengths: Any, folder: Path, episodes: int, out: Path,
              mode: PolicyMode, seed: int, record: int, quiet: bool) -> list[Path]:
    update, close = trial_bar(episodes, f"{folder.name} {mode.value}", not quiet)
    try:
        ev = evaluate(data.config, data.seed, strengths, episodes, mode=mode, seed=seed,
                      record=record, progress=update)
    finally:
        close()
    stem = f"{folder.name}-{mode.value}-e{seed}-n{episodes}"
    written = [out / f"{stem}.csv", out / f"{stem}.json"]
    with atomic_path(written[0]) as tmp:  # streamed from the log, never held in memory
        ev.log.copy_to(tmp, first_column="episode")
    summary = evaluation_json(ev, folder.name, data.versions.get("code", "unknown"))
    write_atomic(written[1], json.dumps(summary, indent=2) + "\n")
    exp = data.config.experiment
    for episode, trajectory in sorted(ev.trajectories.items()):
        label = VideoLabel(task=str(exp.task), method=f"{exp.method} {mode.value}",
                           seed=data.seed, trial=episode)
        written.append(render_trial(trajectory, data.config.sim,
                                    out / f"{stem}-ep{episode:04d}.mp4", label, VideoOptions()))
    print(format_evaluation(ev, folder.name))
    return written

