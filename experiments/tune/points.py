"""Points of ``pursuit-bn tune`` and their runs: a point is the config the space's values
give (one per task), evaluated on every task x seed as ordinary run folders in
``points/<id>/``, ``<id>`` a short hash of its resolved config (task aside) and the code
version, so a point proposed again finds its runs complete and none is computed twice.

A run advances as a job on the executor (``advance_job``): to its end in one job, or, when
the point may be pruned, one set of 100 trials per job, its ``Runner`` travelling to the
worker and back. The runs of a point go in lockstep (every run of the point has its set j
before any starts set j + 1); other points in flight keep the workers busy meanwhile."""

from __future__ import annotations

import gc
import hashlib
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.config import Config, to_record
from experiments.config.methods import Task
from experiments.run.metrics import SET_SIZE
from experiments.run.runner import Runner
from experiments.store.provenance import result_version
from experiments.store.rundata import RunData, load_run
from experiments.store.rundir import is_complete, run_dir_name, write_run

__all__ = ["POINTS", "Plan", "Point", "RunSlot", "StepResult", "advance_job", "point_id"]

POINTS = "points"


def point_id(config: Config) -> str:
    """A short hash of a point's resolved config without its task, and of the code version
    (so a point's folder never mixes runs of two versions)."""
    plain = to_record(config)  # issue 26's keys at their defaults left out, as in run.json
    del plain["experiment"]["task"]
    blob = json.dumps({"config": plain, "version": result_version()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:10]


@dataclass(frozen=True)
class Point:
    """One point: its space values, its config for each task, its folder."""

    id: str
    values: dict[str, Any]
    configs: tuple[Config, ...]
    folder: Path


@dataclass(frozen=True)
class Plan:
    """What every point runs: ``build(values, task)`` gives a point's validated config
    (ValueError when the config refuses the values), for each task and seed."""

    tasks: tuple[Task, ...]
    seeds: tuple[int, ...]
    build: Callable[[Mapping[str, Any], Task], Config]
    out: Path

    def point(self, values: Mapping[str, Any], tasks: Sequence[Task] | None = None) -> Point:
        configs = tuple(self.build(values, t) for t in (tasks or self.tasks))
        pid = point_id(configs[0])
        return Point(pid, dict(values), configs, self.out / POINTS / pid)

    @property
    def n_sets(self) -> int:
        trials = self.build({}, self.tasks[0]).experiment.trials
        return -(-trials // SET_SIZE)


@dataclass(eq=False)  # a slot is itself: compared by identity
class RunSlot:
    """One run of a point: complete (read back from its folder) or in progress."""

    config: Config
    seed: int
    data: RunData | None = None
    runner: Runner | None = None
    seconds: float = 0.0  # trial-loop seconds computed by this tune
    computed: bool = False

    @property
    def done(self) -> int:
        """Trials run so far."""
        if self.data is not None:
            return len(self.data.records)
        return 0 if self.runner is None else self.runner.done

    def partial(self) -> RunData:
        """The run so far, as RunData (only complete runs have their network)."""
        if self.data is not None:
            return self.data
        assert self.runner is not None
        return RunData("", self.config, self.seed, list(self.runner.records), None)


def slots_of(point: Point, seeds: Sequence[int]) -> list[RunSlot]:
    """The point's runs, those complete in its folder already read back."""
    slots = []
    for config in point.configs:
        for seed in seeds:
            slot = RunSlot(config, seed)
            folder = point.folder / run_dir_name(config, seed)
            if is_complete(folder):
                slot.data = load_run(folder)
            slots.append(slot)
    return slots


@dataclass
class StepResult:
    """What ``advance_job`` sends back: the runner (unfinished) or the run folder's name."""

    runner: Runner | None
    folder: str | None
    trial_seconds: float
    ran: int = 0  # trials this job ran


_FROZEN: list[bool] = []


def _collect_finished() -> None:
    """Free the finished runs' garbage before a new run. Their worlds' pymunk bodies and
    shapes are reference cycles holding native memory the collector cannot weigh, so over a
    study of hundreds of points they waited for rare full collections (RSS +42 MB from 10 to
    240 points; benchmarks/memory.py --command tune). The first time, what survives (the
    modules, the study) is frozen, so that each later collection looks at new objects only
    and costs little."""
    gc.collect()
    if not _FROZEN:
        gc.freeze()
        _FROZEN.append(True)


def advance_job(config: Config, seed: int, runner: Runner | None, upto: int,
                out: Path) -> StepResult:
    """Bring a run to trial ``upto`` (a fresh one when ``runner`` is None); at its last
    trial write its run folder into ``out``. A top-level function, so a process pool or a
    Dask worker can take it."""
    if runner is None:
        _collect_finished()
        runner = Runner(config, seed)
    ran = upto - runner.done
    runner.advance(upto)
    if upto < config.experiment.trials:
        return StepResult(runner, None, runner.trial_seconds, ran)
    folder = write_run(runner.result(), out)
    return StepResult(None, folder.name, runner.trial_seconds, ran)
