"""``pursuit-bn run``: one task, method and seed, written as a run folder, with the per-set
summary and the network's size on the terminal."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from experiments.config import Config
from experiments.metrics import SetSummary, set_summary
from experiments.progress import trial_bar
from experiments.recording import parse_trials, record_run
from experiments.rundir import write_run
from experiments.runner import run

__all__ = ["format_sets", "run_command"]


def format_sets(sets: Sequence[SetSummary]) -> str:
    """The per-set summary as an aligned text table (an empty cell where no trial of a set
    succeeded)."""
    lines = [f"{'set':>4} {'trials':>6} {'success':>8} {'steps(success)':>15} {'steps(all)':>11}"]
    for s in sets:
        shown = "" if s.mean_steps_success is None else f"{s.mean_steps_success:.1f}"
        lines.append(f"{s.set:>4} {s.trials:>6} {s.success_rate:>8.2f} {shown:>15} "
                     f"{s.mean_steps_all:>11.1f}")
    return "\n".join(lines)


def run_command(config: Config, seed: int, out: Path, *, quiet: bool = False,
                record: str | None = None, video_suffix: str = ".mp4") -> Path:
    """Run ``config`` with ``seed``, write its folder into ``out``, print a summary; returns
    the folder. With ``record`` (trials as in ``record --trials``) the videos of the chosen
    trials go to ``out/videos`` from the same pass."""
    exp = config.experiment
    items = None if record is None else parse_trials(record, exp.trials)
    update, close = trial_bar(exp.trials, f"{exp.task} {exp.method} s{seed}", not quiet)
    try:
        recorded = None if items is None else record_run(config, seed, items, progress=update)
        result = run(config, seed, progress=update) if recorded is None else recorded.result
    finally:
        close()
    folder = write_run(result, out)
    print(format_sets(set_summary(result.records)))
    if result.improvement is not None:
        imp = result.improvement
        did = "boosted" if imp.applied else "it would boost (shadow network, not applied)"
        print(f"BN after trial {exp.split}: {imp.n_samples} samples, {len(imp.edges)} edges, "
              f"{imp.edges_at_r} at R, {len(imp.boosted)} pairs {did}")
    print(f"wrote {folder}")
    if recorded is not None:
        from experiments.commands.record import write_videos

        for path in write_videos(recorded.trajectories, config, seed, folder.name,
                                 out / "videos", suffix=video_suffix):
            print(f"wrote {path}")
        for selector in recorded.unmatched:
            print(f"no video for {selector}: no trial of this run matches it")
    return folder
