"""Shared-prefix jobs on a local executor: every job's stage 1, and each prefix's continuations
as soon as it is done (docs/design.md §5), with a bound on the jobs in flight (on a Dask
cluster: ``experiments.execute.dask_jobs``; ``experiments.execute.backends`` picks one)."""

from __future__ import annotations

import dataclasses
from collections import deque
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait

from experiments.config import Config
from experiments.execute.executors import stop_and_clean
from experiments.execute.jobs import Job, JobOutcome, continue_job, pair_job
from experiments.run.runner import Runner
from experiments.util.progress import progress_bar

__all__ = ["run_pairs"]


def run_pairs(executor: Executor, jobs: Sequence[Job], *, desc: str, slots: int,
              quiet: bool = False) -> list[JobOutcome]:
    """Run ``pair_job(job)`` for every job, and each prefix's continuations as soon as it is
    done; returns one merged outcome per job, in job order, with a progress bar over runs.

    At most ``slots`` jobs (the workers) are in flight, and continuations go first: runs are
    finished, and so written to disk, as early as they can be (an interrupted command loses
    at most the jobs in flight), and no prefixes pile up in memory. When it fails or is
    interrupted, local workers are stopped at once and the temporaries of those stopped while
    writing a run folder removed (the output folders are still the command's then)."""
    if slots < 1:
        raise ValueError(f"slots = {slots!r}: must be >= 1")
    bar = progress_bar(sum(job.n_runs for job in jobs), desc, "run", show=not quiet)
    merged: list[JobOutcome | None] = [None] * len(jobs)
    waiting = deque(range(len(jobs)))  # stage-1 jobs not yet submitted
    ready: deque[tuple[int, Runner, Config]] = deque()  # continuations not yet submitted
    pending: dict[Future[JobOutcome], int] = {}
    try:
        while waiting or ready or pending:
            while len(pending) < slots and (ready or waiting):
                if ready:
                    index, prefix, config = ready.popleft()
                    job = jobs[index]
                    future = executor.submit(continue_job, prefix, config, job.out,
                                             job.show_trials)
                else:
                    index = waiting.popleft()
                    future = executor.submit(pair_job, jobs[index])
                pending[future] = index
            finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for future in finished:
                index = pending.pop(future)
                outcome = future.result()  # re-raise a failed job at once
                total = merged[index]
                if total is None:  # stage 1: all but its continuations are done
                    merged[index] = dataclasses.replace(outcome, prefix=None, later=(),
                                                        continuations=())
                    bar.update(len(outcome.folders) - len(outcome.continuations))
                else:
                    total.add(outcome)
                    bar.update(1)
                if outcome.prefix is not None:
                    ready.extend((index, outcome.prefix_for(m), m)
                                 for m in outcome.continuations)
        return [m for m in merged if m is not None]
    except BaseException:
        stop_and_clean(executor, (job.out for job in jobs))
        raise
    finally:
        bar.close()
