"""Jobs for the executors: one seed of one config, run for one or both methods. With both,
the shared prefix (trials 1..improve_at) is run once and forked, which gives the same files
as two separate runs (DESIGN §5). Jobs skip runs already complete on disk (resume)."""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from experiments.config import METHODS, Config, build_config
from experiments.run import Runner, run
from experiments.store import is_complete, run_dir_name, write_run

__all__ = ["JobOutcome", "clean_stray_temp", "pair_job", "with_method"]

#: What a job returns: the run folder names (in method order), the names it actually ran,
#: the job's wall time and its trial-loop seconds counting the shared prefix once.
JobOutcome = dict[str, Any]


def with_method(config: Config, method: str) -> Config:
    """``config`` with ``experiment.method`` set (validated)."""
    exp = config.experiment
    return dataclasses.replace(config, experiment=dataclasses.replace(exp, method=method))


def _as_config(config: Config | Mapping[str, Mapping[str, Any]]) -> Config:
    return config if isinstance(config, Config) else build_config(config)


def _trial_bar(total: int, desc: str, show: bool) -> tuple[Callable[[int], None] | None,
                                                            Callable[[], None]]:
    if not show:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="trial", file=sys.stderr, leave=False,
               dynamic_ncols=True)
    return bar.update, bar.close


def pair_job(
    config: Config | Mapping[str, Mapping[str, Any]],
    seed: int,
    out: str | Path,
    methods: Sequence[str] = METHODS,
    show_trials: bool = False,
) -> JobOutcome:
    """Run ``config`` with ``seed`` for each of ``methods`` into ``out`` and return a
    JobOutcome. Runs whose folder is complete are skipped. A top-level function, so a
    process pool or a Dask worker can take it."""
    start = time.perf_counter()
    base = _as_config(config)
    out = Path(out)
    configs = {m: with_method(base, m) for m in methods}
    names = {m: run_dir_name(c, seed) for m, c in configs.items()}
    todo = [m for m in methods if not is_complete(out / names[m])]
    loop_seconds = 0.0
    exp = base.experiment
    if set(todo) == {"ps", "ps+bn"}:
        split = configs["ps+bn"].experiment.split
        update, close = _trial_bar(split + 2 * (exp.trials - split),
                                   f"{exp.task} ps|ps+bn s{seed}", show_trials)
        try:
            runner = Runner(configs["ps"], seed)
            runner.run_trials(split, progress=update)
            prefix = runner.trial_seconds
            twin = runner.fork(configs["ps+bn"])
            twin.improve()
            runner.run_trials(exp.trials, progress=update)
            twin.run_trials(exp.trials, progress=update)
        finally:
            close()
        twin_result = twin.result()
        # The twin's trial loop includes the prefix it inherited; say so, so that sums of
        # trial_loop_seconds can count it once.
        twin_result.timing["shared_prefix_seconds"] = prefix
        write_run(runner.result(), out)
        write_run(twin_result, out)
        loop_seconds = runner.trial_seconds + twin.trial_seconds - prefix
    else:
        for method in todo:
            update, close = _trial_bar(exp.trials, f"{exp.task} {method} s{seed}", show_trials)
            try:
                result = run(configs[method], seed, progress=update)
            finally:
                close()
            write_run(result, out)
            loop_seconds += result.timing["trial_loop_seconds"]
    return {
        "folders": [names[m] for m in methods],
        "ran": [names[m] for m in todo],
        "job_seconds": time.perf_counter() - start,
        "trial_loop_seconds": loop_seconds,
    }


def clean_stray_temp(out: Path) -> list[Path]:
    """Remove the ``.*.tmp`` folders/files an interrupted command left in ``out`` (never
    trusted: a run folder or report exists only after its rename). Call it only when no
    other command writes into ``out``."""
    import shutil

    removed = []
    if out.is_dir():
        for path in sorted(out.glob(".*.tmp")):
            if path.is_dir():
                shutil.rmtree(path, ignore_errors=True)
            else:
                path.unlink(missing_ok=True)
            removed.append(path)
    return removed
