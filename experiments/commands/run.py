"""``pursuit-bn run``: one task, method and seed, written as a run folder, with the per-set
summary and the network's size on the terminal. A run already complete in ``--out`` is not
run again (the message says so); one there but incomplete or altered is reported and redone."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from experiments.atomic import remove_folder
from experiments.config import Config
from experiments.metrics import SetSummary
from experiments.progress import trial_bar
from experiments.rundir import load_run, run_dir_name, run_problem, write_run
from experiments.runner import run
from experiments.workspace import output_folder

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


def _done_before(folder: Path) -> bool:
    """Whether ``folder`` is complete (then its summary is printed); a broken one is
    reported and removed."""
    if not folder.exists():
        return False
    problem = run_problem(folder)
    if problem is None:
        from experiments.metrics import set_summary

        print(format_sets(set_summary(load_run(folder).records)))
        print(f"already complete: {folder} (not run again)")
        return True
    print(f"pursuit-bn run: run folder {folder} is incomplete or altered ({problem}); "
          "running it again", file=sys.stderr)
    remove_folder(folder)
    return False


def run_command(config: Config, seed: int, out: Path, *, quiet: bool = False) -> Path:
    """Run ``config`` with ``seed``, write its folder into ``out``, print a summary; returns
    the folder. ``out`` is checked and held before anything runs."""
    exp = config.experiment
    with output_folder(out):
        folder = out / run_dir_name(config, seed)
        if _done_before(folder):
            return folder
        update, close = trial_bar(exp.trials, f"{exp.task} {exp.method} s{seed}", not quiet)
        try:
            result = run(config, seed, progress=update)
        finally:
            close()
        folder = write_run(result, out)
    print(format_sets(result.sets))
    if result.improvement is not None:
        imp = result.improvement
        print(f"BN after trial {exp.split}: {imp.n_samples} samples, {len(imp.edges)} edges, "
              f"{imp.edges_at_r} at R, {len(imp.boosted)} pairs boosted")
    print(f"wrote {folder}")
    return folder
