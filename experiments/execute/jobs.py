"""Jobs for the executors: one seed of one config, run for one or more methods (and, with the
improvement, one or more sample-row definitions). When several runs of one learner are to
run, their shared prefix (trials 1..improve_at) runs once (stage 1) and each run continues
from it in a job of its own (stage 2, in parallel), which gives the same files as separate
runs (docs/design.md §5). Jobs skip runs already complete on disk (resume)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from experiments.config import Config, with_improve_at, with_method, with_sample_rows
from experiments.config.methods import PAPER_METHODS, MethodSpec
from experiments.run.runner import Runner, run
from experiments.store.rundir import is_complete, run_dir_name, write_run
from experiments.util.progress import trial_bar
from learning import SampleRows

__all__ = ["Job", "JobOutcome", "continue_job", "pair_job"]


@dataclass(frozen=True)
class Job:
    """Run ``config`` with ``seed`` for each of ``methods`` into ``out``; a method with the
    improvement once per definition of ``sample_rows`` (none given: the config's) and per
    value of ``improve_at`` (none given: the config's; the runs without the improvement
    keep the config's own). The runs share the prefix up to the earliest improve_at."""

    config: Config
    seed: int
    out: Path
    methods: tuple[MethodSpec, ...] = PAPER_METHODS
    show_trials: bool = False  # a progress bar over trials (serial runs only)
    sample_rows: tuple[SampleRows, ...] = ()
    improve_at: tuple[int, ...] = ()

    def configs(self) -> list[Config]:
        """The config of every run of the job, in method (then definition) order."""
        found = []
        for method in self.methods:
            config = with_method(self.config, method)
            if not method.bn:
                found.append(config)
                continue
            rows = [with_sample_rows(config, r) for r in self.sample_rows] or [config]
            found += [with_improve_at(c, at) for c in rows for at in self.improve_at] or rows
        return found

    @property
    def n_runs(self) -> int:
        return len(self.configs())


@dataclass
class JobOutcome:
    """What a job did: the run folder names (in method order), the names it actually ran,
    its wall time and its trial-loop seconds (a shared prefix counted once). ``prefix`` is
    stage 1's Runner when continuations are still to run (and ``later`` its copies at
    later improve_at values: ``prefix_for``)."""

    folders: list[str]
    ran: list[str] = field(default_factory=list)
    job_seconds: float = 0.0
    trial_loop_seconds: float = 0.0
    prefix: Runner | None = None
    continuations: tuple[Config, ...] = ()
    #: With runs of several improve_at: the prefix at each later one (``prefix`` is at the
    #: earliest), so the trials up to each improve_at run once.
    later: tuple[Runner, ...] = ()

    def prefix_for(self, config: Config) -> Runner:
        """The prefix ``config`` continues from: the latest not past its improve_at."""
        assert self.prefix is not None
        found = self.prefix
        for runner in self.later:
            if runner.done <= config.experiment.split:
                found = runner
        return found

    def add(self, part: JobOutcome) -> None:
        """Add a continuation's outcome (the job's folder names come from stage 1)."""
        self.ran += part.ran
        self.job_seconds += part.job_seconds
        self.trial_loop_seconds += part.trial_loop_seconds


def _sharing(todo: Sequence[Config]) -> list[Config]:
    """The runs of ``todo`` that share a prefix: the first learner with more than one run to
    do (its plain run, with or without the improvement, under any row definition)."""
    for config in todo:
        learner = config.experiment.method.learner
        same = [c for c in todo if c.experiment.method.learner == learner]
        if len(same) > 1:
            return same
    return []


def pair_job(job: Job) -> JobOutcome:
    """Stage 1 of a job: run into ``job.out`` whatever of its runs is not complete there.
    Runs of one learner share their prefix: it runs here, and the outcome carries the Runner:
    stage 2 (``continue_job``, one job per run, in parallel) finishes them. When they differ
    in improve_at, the prefix runs on to the last of them and a copy is kept at each (a run
    continues from the one at its own improve_at), so no trial runs twice. A top-level
    function, so a process pool or a Dask worker can take it."""
    start = time.perf_counter()
    configs = job.configs()
    names = [run_dir_name(c, job.seed) for c in configs]
    todo = [c for c, n in zip(configs, names, strict=True) if not is_complete(job.out / n)]
    outcome = JobOutcome(folders=names)
    task = job.config.experiment.task
    shared = _sharing(todo)
    if shared:
        # Each run forks at its own improve_at, before its improvement or shadow network
        # (the paper's runs share one). The prefix records samples up to the last of them.
        splits = sorted({c.experiment.split for c in shared})
        plain = with_improve_at(with_method(shared[0], shared[0].experiment.method
                                            .with_bn(False)), splits[-1])
        update, close = trial_bar(splits[-1], f"{task} {plain.experiment.method}… "
                                              f"s{job.seed} prefix", job.show_trials)
        try:
            runner = Runner(plain, job.seed)
            prefixes = []
            for split in splits:
                runner.run_trials(split, progress=update)
                prefixes.append(runner if split == splits[-1] else runner.fork(plain))
        finally:
            close()
        outcome.prefix, outcome.later = prefixes[0], tuple(prefixes[1:])
        outcome.continuations = tuple(shared)
        outcome.trial_loop_seconds = runner.trial_seconds
    for config in (c for c in todo if c not in shared):
        update, close = trial_bar(config.experiment.trials,
                                  f"{task} {config.experiment.method} s{job.seed}",
                                  job.show_trials)
        try:
            result = run(config, job.seed, progress=update)
        finally:
            close()
        outcome.ran.append(write_run(result, job.out).name)
        outcome.trial_loop_seconds += result.timing["trial_loop_seconds"]
    outcome.job_seconds = time.perf_counter() - start
    return outcome


def continue_job(prefix: Runner, config: Config, out: Path,
                 show_trials: bool = False) -> JobOutcome:
    """Stage 2: finish one run from a shared prefix (with the BN, the improvement first;
    without it, the shadow network) and write it; the same files as a separate run of
    ``config``."""
    start = time.perf_counter()
    done = prefix.trial_seconds
    runner = prefix.fork(config)  # never the prefix itself: a serial executor shares it
    exp = config.experiment
    update, close = trial_bar(exp.trials - runner.done,
                              f"{exp.task} {exp.method} s{runner.seed}", show_trials)
    try:
        runner.advance(exp.trials, progress=update)  # the improvement (or shadow) first
    finally:
        close()
    result = runner.result()
    # Its trial loop includes the prefix it inherited; say so, so that sums of
    # trial_loop_seconds can count it once.
    result.timing["shared_prefix_seconds"] = done
    folder = write_run(result, out)
    return JobOutcome(folders=[folder.name], ran=[folder.name],
                      job_seconds=time.perf_counter() - start,
                      trial_loop_seconds=runner.trial_seconds - done)
