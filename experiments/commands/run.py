"""``pursuit-bn run``: one task, method and seed, written as a run folder, with the per-set
summary and the network's size on the terminal. A run already complete in ``--out`` is not
run again (the message says so); one there but incomplete or altered is reported and redone."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from experiments.config import Config
from experiments.run.metrics import SetSummary, set_summary
from experiments.run.recording import parse_trials, record_run
from experiments.run.runner import RunResult, run
from experiments.store.rundata import load_run
from experiments.store.rundir import run_dir_name, run_problem, write_run
from experiments.store.workspace import output_folder
from experiments.util.atomic import remove_folder
from experiments.util.progress import trial_bar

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


def _complete(folder: Path) -> bool:
    """Whether ``folder`` is a complete run folder; a broken one is reported and removed."""
    if not folder.exists():
        return False
    problem = run_problem(folder)
    if problem is None:
        return True
    print(f"pursuit-bn run: run folder {folder} is incomplete or altered ({problem}); "
          "running it again", file=sys.stderr)
    remove_folder(folder)
    return False


def run_command(config: Config, seed: int, out: Path, *, quiet: bool = False,
                record: str | None = None, video_suffix: str = ".mp4") -> Path:
    """Run ``config`` with ``seed``, write its folder into ``out``, print a summary; returns
    the folder. ``out`` is checked and held before anything runs; a complete run is not run
    again, unless ``record`` (trials as in ``record --trials``) asks for the videos of the
    chosen trials, which go to ``out/videos`` from the same pass."""
    exp = config.experiment
    items = None if record is None else parse_trials(record, exp.trials, "record")
    with output_folder(out, subfolders=["videos"]):
        folder = out / run_dir_name(config, seed)
        if _complete(folder) and items is None:
            done = load_run(folder)
            print(format_sets(set_summary(done.records)))
            bn = done.bn or done.shadow_bn
            if bn is not None:
                print(_bn_line(exp.split, bn.n_samples, len(bn.edges), bn.edges_at_r,
                               len(bn.boosted), applied=done.bn is not None))
            print(f"already complete: {folder} (not run again)")
            return folder
        update, close = trial_bar(exp.trials, f"{exp.task} {exp.method} s{seed}", not quiet)
        try:
            recorded = None if items is None else record_run(config, seed, items,
                                                             progress=update)
            result = run(config, seed, progress=update) if recorded is None else recorded.result
        finally:
            close()
        folder = write_run(result, out)
        _summary(result, exp.split, folder)
        if recorded is not None:
            from experiments.report.videos import write_videos

            for path in write_videos(recorded.trajectories, config, seed, folder.name,
                                     out / "videos", suffix=video_suffix):
                print(f"wrote {path}")
            for selector in recorded.unmatched:
                print(f"no video for {selector}: no trial of this run matches it")
    return folder


def _summary(result: RunResult, split: int, folder: Path) -> None:
    print(format_sets(result.sets))
    if result.improvement is not None:
        imp = result.improvement
        print(_bn_line(split, imp.n_samples, len(imp.edges), imp.edges_at_r, len(imp.boosted),
                       applied=imp.applied))
    print(f"wrote {folder}")


def _bn_line(split: int, samples: int, edges: int, at_r: int, boosted: int, *,
             applied: bool) -> str:
    did = "boosted" if applied else "it would boost (shadow network, not applied)"
    return (f"BN after trial {split}: {samples} samples, {edges} edges, {at_r} at R, "
            f"{boosted} pairs {did}")
