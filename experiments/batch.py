"""Jobs for the executors: one seed of one config, run for one or both methods. With both,
the shared prefix (trials 1..improve_at) is run once (stage 1) and each method continues
from it in a job of its own (stage 2, in parallel), which gives the same files as two
separate runs (DESIGN §5). Jobs skip runs already complete on disk (resume)."""

from __future__ import annotations

import dataclasses
import sys
import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from pathlib import Path
from typing import Any

from experiments.config import METHODS, Config, build_config
from experiments.run import Runner, run
from experiments.store import is_complete, run_dir_name, write_run

__all__ = [
    "JobOutcome",
    "clean_stray_temp",
    "continue_job",
    "pair_job",
    "run_pairs",
    "slots_for",
    "with_method",
]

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
    """Stage 1 of a (config, seed) pair: run into ``out`` whatever of ``methods`` is not
    complete there. When both ps and ps+bn are to run, only their shared prefix (trials
    1..improve_at) runs here and the outcome carries the Runner under ``"prefix"``: stage 2
    (``continue_job``, one job per method, in parallel) finishes them. A top-level function
    of plain arguments, so a process pool or a Dask worker can take it."""
    start = time.perf_counter()
    base = _as_config(config)
    out = Path(out)
    configs = {m: with_method(base, m) for m in methods}
    names = {m: run_dir_name(c, seed) for m, c in configs.items()}
    todo = [m for m in methods if not is_complete(out / names[m])]
    outcome: JobOutcome = {"folders": [names[m] for m in methods], "ran": [],
                           "job_seconds": 0.0, "trial_loop_seconds": 0.0, "prefix": None}
    exp = base.experiment
    if set(todo) == {"ps", "ps+bn"}:
        split = configs["ps+bn"].experiment.split
        update, close = _trial_bar(split, f"{exp.task} ps|ps+bn s{seed} prefix", show_trials)
        try:
            runner = Runner(configs["ps"], seed)
            runner.run_trials(split, progress=update)
        finally:
            close()
        outcome["prefix"] = runner
        outcome["trial_loop_seconds"] = runner.trial_seconds
    else:
        for method in todo:
            update, close = _trial_bar(exp.trials, f"{exp.task} {method} s{seed}", show_trials)
            try:
                result = run(configs[method], seed, progress=update)
            finally:
                close()
            write_run(result, out)
            outcome["ran"].append(names[method])
            outcome["trial_loop_seconds"] += result.timing["trial_loop_seconds"]
    outcome["job_seconds"] = time.perf_counter() - start
    return outcome


def continue_job(prefix: Runner, method: str, out: str | Path,
                 show_trials: bool = False) -> JobOutcome:
    """Stage 2: finish one method from a shared prefix (ps+bn applies the improvement
    first) and write its run; the same files as a separate run of that method."""
    start = time.perf_counter()
    done = prefix.trial_seconds
    config = with_method(prefix.config, method)
    runner = prefix.fork(config)  # never the prefix itself: a serial executor shares it
    if method == "ps+bn":
        runner.improve()
    exp = config.experiment
    update, close = _trial_bar(exp.trials - runner.done, f"{exp.task} {method} s{runner.seed}",
                               show_trials)
    try:
        runner.run_trials(exp.trials, progress=update)
    finally:
        close()
    result = runner.result()
    # Its trial loop includes the prefix it inherited; say so, so that sums of
    # trial_loop_seconds can count it once.
    result.timing["shared_prefix_seconds"] = done
    folder = write_run(result, Path(out))
    return {"folders": [folder.name], "ran": [folder.name],
            "job_seconds": time.perf_counter() - start,
            "trial_loop_seconds": runner.trial_seconds - done, "prefix": None}


def slots_for(workers: int, scheduler: str | None) -> int:
    """Jobs to keep in flight: the local workers; on a Dask cluster (whose size the scheduler
    knows, not us) no limit."""
    return workers if scheduler is None else 1 << 30


def run_pairs(executor: Executor, jobs: Sequence[tuple[Any, ...]], *, desc: str,
              slots: int, quiet: bool = False) -> list[JobOutcome]:
    """Run ``pair_job(*job)`` for every job, and each prefix's two continuations as soon as it
    is done; returns one merged outcome per job, in job order, with a progress bar over runs.

    At most ``slots`` jobs (the workers) are in flight, and continuations go first: runs are
    finished, and so written to disk, as early as they can be (an interrupted command loses
    at most the jobs in flight), and no prefixes pile up in memory."""
    from tqdm import tqdm

    if slots < 1:
        raise ValueError(f"slots = {slots!r}: must be >= 1")
    total = sum(len(job[3]) if len(job) > 3 else len(METHODS) for job in jobs)
    bar = tqdm(total=total, desc=desc, unit="run", file=sys.stderr, disable=quiet,
               dynamic_ncols=True)
    merged: list[JobOutcome] = [{} for _ in jobs]
    waiting = deque(range(len(jobs)))  # stage-1 jobs not yet submitted
    ready: deque[tuple[int, Runner, str]] = deque()  # continuations not yet submitted
    pending: dict[Future[JobOutcome], int] = {}
    try:
        while waiting or ready or pending:
            while len(pending) < slots and (ready or waiting):
                if ready:
                    index, prefix, method = ready.popleft()
                    show = len(jobs[index]) > 4 and bool(jobs[index][4])
                    future = executor.submit(continue_job, prefix, method, jobs[index][2], show)
                else:
                    index = waiting.popleft()
                    future = executor.submit(pair_job, *jobs[index])
                pending[future] = index
            finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for future in finished:
                index = pending.pop(future)
                outcome = future.result()  # re-raise a failed job at once
                prefix = outcome.pop("prefix")
                first_stage = not merged[index]
                merged[index] = _merge(merged[index], outcome)
                if prefix is None:  # all of this job's runs, or one continuation, are done
                    bar.update(len(outcome["folders"]) if first_stage else 1)
                else:
                    ready.extend((index, prefix, method) for method in ("ps", "ps+bn"))
        return merged
    finally:
        bar.close()


def _merge(total: JobOutcome, part: JobOutcome) -> JobOutcome:
    """Add a stage's outcome to its job's: the job's folder names come from stage 1."""
    if not total:
        return {**part, "ran": list(part["ran"])}
    total["ran"] = total["ran"] + part["ran"]
    total["job_seconds"] += part["job_seconds"]
    total["trial_loop_seconds"] += part["trial_loop_seconds"]
    return total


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
