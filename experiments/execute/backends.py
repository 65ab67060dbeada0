"""Where a command's jobs run, as one object (docs/design.md §5): this process
(``workers == 1``: breakpoints and tracebacks just work), local worker processes, or an
existing Dask cluster. A ``Backend`` owns submitting, how many jobs to keep in flight
(``slots``) and the paired runs (``run_pairs``); its errors name its arguments, and the command
line spells them as its options."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Executor, Future
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from experiments.execute.dask_jobs import run_pairs_on_dask
from experiments.execute.executors import CLUSTER_HINT, SerialExecutor, process_pool, run_jobs
from experiments.execute.jobs import Job, JobOutcome
from experiments.execute.pairs import run_pairs
from experiments.util.errors import ArgumentError
from experiments.util.preload import preloaded

__all__ = ["Backend", "open_backend"]

T = TypeVar("T")


class Backend:
    """An executor with what a command asks of it. ``client`` is the Dask client of a cluster
    (None for this process and local workers)."""

    def __init__(self, executor: Executor, workers: int, client: Any | None = None) -> None:
        self.executor, self.workers, self.client = executor, workers, client

    @property
    def serial(self) -> bool:
        """True when every job runs in this process, one at a time."""
        return isinstance(self.executor, SerialExecutor)

    @property
    def slots(self) -> int:
        """How many jobs run at once: a cluster's worker threads now (it may scale), else
        the local workers."""
        if self.client is None:
            return self.workers
        return max(1, sum(self.client.nthreads().values()))

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> Future[T]:
        """``fn(*args, **kwargs)`` as a job."""
        return self.executor.submit(fn, *args, **kwargs)

    def run_jobs(self, fn: Callable[..., T], jobs: Iterable[tuple[Any, ...]], *,
                 desc: str = "runs", quiet: bool = False, unit: str = "job",
                 writes_to: Iterable[Path] = ()) -> list[T]:
        """``fn(*job)`` for every job, in job order (``executors.run_jobs``)."""
        return run_jobs(self.executor, fn, jobs, desc=desc, quiet=quiet, unit=unit,
                        writes_to=writes_to)

    def run_pairs(self, jobs: Sequence[Job], *, desc: str, quiet: bool = False,
                  preload: Sequence[str] = ()) -> list[JobOutcome]:
        """Every job's prefix, then its continuations: on a cluster with the prefixes kept
        there (``dask_jobs``), else with at most ``slots`` jobs in flight (``pairs``). While
        they run in other processes, this one imports ``preload`` (what it needs next:
        ``experiments.util.preload``)."""
        with preloaded(() if self.serial else preload):
            if self.client is not None:
                return run_pairs_on_dask(self.client, jobs, desc=desc, quiet=quiet)
            return run_pairs(self.executor, jobs, desc=desc, slots=self.workers, quiet=quiet)


@contextmanager
def open_backend(workers: int, scheduler: str | None = None) -> Iterator[Backend]:
    """The Dask cluster at ``scheduler`` when given, else this process when
    ``workers == 1``, else ``workers`` spawned processes; closed when the block ends.

    Raises ``ArgumentError`` (a ValueError) for ``workers < 1``, when ``distributed`` is
    missing and when the scheduler cannot be reached."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ArgumentError("workers", workers, "must be an integer >= 1")
    if scheduler is None:
        if workers == 1:
            yield Backend(SerialExecutor(), 1)
        else:
            with process_pool(workers) as pool:
                yield Backend(pool, workers)
        return
    try:
        from distributed import Client
    except ImportError:
        raise ArgumentError("scheduler", scheduler, "needs the Dask 'distributed' package: "
                            f"{CLUSTER_HINT}", show_value=False) from None
    try:
        client = Client(scheduler, timeout="10s")
    except OSError as exc:
        raise ArgumentError("scheduler", scheduler, f"cannot connect ({exc})") from None
    try:
        yield Backend(client.get_executor(pure=False), workers, client)
    finally:
        client.close()
