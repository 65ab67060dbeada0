"""``run_pairs`` on a Dask cluster: at most as many jobs in flight as the cluster has worker
threads, and each paired continuation submitted with its prefix's future as argument
(``client.submit(continue, prefix_future, ...)``), so Dask runs it where the prefix is and
the forked state never travels through the client; the client only ever receives the small
outcomes. The same files as on any executor (docs/design.md §5)."""

from __future__ import annotations

import dataclasses
import sys
from collections import deque
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments.config import Config
from experiments.execute.jobs import Job, JobOutcome, continue_job, pair_job

__all__ = ["continue_from", "run_pairs_on_dask", "summary_of"]


def summary_of(outcome: JobOutcome) -> JobOutcome:
    """A stage-1 outcome without its prefix (what the client needs to know)."""
    return dataclasses.replace(outcome, prefix=None, later=())


def continue_from(outcome: JobOutcome, config: Config, out: Path,
                  show_trials: bool = False) -> JobOutcome:
    """``continue_job`` from the prefix a stage-1 outcome carries (run on a worker)."""
    assert outcome.prefix is not None
    return continue_job(outcome.prefix_for(config), config, out, show_trials)


def run_pairs_on_dask(client: Any, jobs: Sequence[Job], *, desc: str,
                      quiet: bool = False) -> list[JobOutcome]:
    """As ``experiments.execute.pairs.run_pairs``, on the cluster of ``client``: the jobs in
    flight are bounded by the cluster's worker threads (read again as it scales), and each
    prefix stays on the cluster, its continuations submitted with its future."""
    from distributed import wait

    from experiments.util.progress import tqdm_class

    tqdm = tqdm_class()

    bar = tqdm(total=sum(job.n_runs for job in jobs), desc=desc, unit="run",
               file=sys.stderr, disable=quiet, dynamic_ncols=True)
    merged: list[JobOutcome | None] = [None] * len(jobs)
    waiting = deque(range(len(jobs)))
    ready: deque[tuple[int, Config]] = deque()
    stage1: dict[int, Any] = {}  # prefixes kept on the cluster while continuations need them
    left: dict[int, int] = {}  # continuations of a prefix not yet finished
    pending: dict[Any, int] = {}
    try:
        while waiting or ready or pending:
            slots = max(1, sum(client.nthreads().values()))  # the cluster may scale
            while len(pending) < slots and (ready or waiting):
                if ready:
                    index, config = ready.popleft()
                    job = jobs[index]
                    future = client.submit(continue_from, stage1[index], config, job.out,
                                           job.show_trials, pure=False)
                else:
                    index = waiting.popleft()
                    stage1[index] = client.submit(pair_job, jobs[index], pure=False)
                    future = client.submit(summary_of, stage1[index], pure=False)
                pending[future] = index
            done = wait(list(pending), return_when="FIRST_COMPLETED").done
            for future in done:
                index = pending.pop(future)
                outcome = future.result()  # small; re-raises a failed job at once
                total = merged[index]
                if total is None:
                    merged[index] = dataclasses.replace(outcome, continuations=())
                    bar.update(len(outcome.folders) - len(outcome.continuations))
                    ready.extend((index, m) for m in outcome.continuations)
                    left[index] = len(outcome.continuations)
                else:
                    total.add(outcome)
                    bar.update(1)
                    left[index] -= 1
                if left[index] == 0:
                    stage1.pop(index, None)  # releases the prefix on the cluster
        return [m for m in merged if m is not None]
    finally:
        bar.close()
