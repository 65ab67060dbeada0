"""The executors runs execute on (docs/design.md §5): this process (``SerialExecutor``,
debuggable) or local worker processes (``process_pool``; a Dask cluster's is Dask's own), how
to stop them, and ``run_jobs``, one function over many jobs. ``experiments.execute.backends``
chooses one for a command. All take the same top-level, picklable job functions, so results
never depend on the executor."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from experiments.execute.lifeline import WorkerContext, worker_init

__all__ = [
    "CLUSTER_HINT",
    "SerialExecutor",
    "default_workers",
    "max_workers",
    "process_pool",
    "run_jobs",
    "stop_and_clean",
    "stop_workers",
]

T = TypeVar("T")

CLUSTER_HINT = "pip install 'pursuit-bn[cluster]'"


def default_workers() -> int:
    """All cores of this machine."""
    return os.cpu_count() or 1


def max_workers() -> int:
    """The most local workers a command takes: 4 per core."""
    return 4 * default_workers()


class SerialExecutor(Executor):
    """Runs each job at ``submit``, in this process (breakpoints and tracebacks just work)."""

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> Future[T]:
        future: Future[T] = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            if isinstance(exc, KeyboardInterrupt | SystemExit):
                raise
            future.set_exception(exc)
        return future


@contextmanager
def process_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """``workers`` spawned worker processes, stopped at once when the block fails."""
    # "spawn": workers start clean (no forked locks or half-initialised state) and the
    # pool is built here, never at import time. Workers die with this process
    # (experiments.execute.lifeline); the pool spawns them from the thread that submits, so
    # the kernel's parent-death signal is safe when that is the main thread.
    main = threading.current_thread() is threading.main_thread()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=WorkerContext(),
                               initializer=worker_init, initargs=(os.getpid(), main))
    try:
        yield pool
    except BaseException:
        stop_workers(pool)
        raise
    else:
        pool.shutdown(wait=True)


def stop_workers(pool: ProcessPoolExecutor, timeout: float = 5.0) -> None:
    """End a pool now: queued jobs cancelled, running ones killed (their temporaries are
    never trusted), and wait until the workers are gone, so nothing more is written."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        process.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + timeout
    for process in processes:
        process.join(max(0.0, deadline - time.monotonic()))
        if process.is_alive():
            process.kill()


def stop_and_clean(executor: Executor, folders: Iterable[Path]) -> None:
    """After a failure or an interrupt, while the command still holds its output folders:
    stop a process pool's workers now (a stopped worker dies with no clean-up, and
    the backend would stop them only after the folders are let go), then remove the
    temporaries they left in ``folders``."""
    if isinstance(executor, ProcessPoolExecutor):
        from experiments.store.workspace import clean_stray_temp

        stop_workers(executor)
        for folder in dict.fromkeys(folders):
            clean_stray_temp(folder)


def run_jobs(
    executor: Executor,
    fn: Callable[..., T],
    jobs: Iterable[tuple[Any, ...]],
    *,
    desc: str = "runs",
    quiet: bool = False,
    unit: str = "job",
    writes_to: Iterable[Path] = (),
) -> list[T]:
    """Submit ``fn(*job)`` for every job and return the results in job order, with a
    progress bar over finished jobs on stderr. When one fails or the command is
    interrupted, the workers are stopped and their temporaries in ``writes_to`` (the folders
    the jobs write into) removed (``stop_and_clean``)."""
    from experiments.util.progress import progress_bar

    job_list = list(jobs)
    bar = progress_bar(len(job_list), desc, unit, show=not quiet)
    try:
        if isinstance(executor, SerialExecutor):
            # One job at a time, so the bar moves while the rest wait.
            results = []
            for job in job_list:
                results.append(fn(*job))
                bar.update(1)
            return results
        futures = [executor.submit(fn, *job) for job in job_list]
        for future in as_completed(futures):
            future.result()  # re-raise a failed job at once
            bar.update(1)
        return [f.result() for f in futures]
    except BaseException:
        stop_and_clean(executor, writes_to)
        raise
    finally:
        bar.close()
