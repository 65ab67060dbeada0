"""A run: one task, one method, one seed, ``trials`` trials with the learner kept across them
and a fresh world each trial (docs/design.md §5). With the BN improvement it is applied once after
trial ``improve_at``. Everything random comes from the seed."""

from __future__ import annotations

import copy
import random
import time
from array import array
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np

from bayes import BestValue, DiscreteData, SearchParams, best_values, learn_structure
from experiments.config import Config
from experiments.run.records import BoostedPair, Improvement, SetSummary, TrialRecord
from experiments.run.samples import sample_data
from experiments.run.trial_log import TrialLog
from experiments.util import interrupts
from learning import NONE, POSITIVE, REWARD_NODE, SampleRecorder, make_learner
from sim import ACTION_NAMES, Trajectory, make_escape_strategy, run_trial, state_names
from sim.starts import trial_starts
from sim.validation import check_int

__all__ = [
    "BoostedPair",
    "Improvement",
    "RunResult",
    "Runner",
    "TrialRecord",
    "learn_network",
    "run",
    "seed_streams",
]


@dataclass
class RunResult:
    """Everything a run produced; ``experiments.store.rundir`` writes it to disk. The trials are in
    ``log`` (on disk, not in memory: ``records`` reads them back)."""

    config: Config
    seed: int
    log: TrialLog
    strengths: np.ndarray
    improvement: Improvement | None
    timing: dict[str, float]
    trajectories: dict[int, Trajectory] = field(default_factory=dict)
    #: Per trial in order, the step the CA first had the EA within Vr (-1: never): the
    #: phase breakdown (``experiments.store.rundir.PHASES_FILE``).
    first_seen: list[int] = field(default_factory=list)

    @property
    def records(self) -> list[TrialRecord]:
        """Every trial's row, read back from the log."""
        return self.log.records()

    @property
    def sets(self) -> list[SetSummary]:
        """The per-set summary (from the log's sums; no rows are read)."""
        return self.log.summaries()


def seed_streams(seed: int) -> tuple[random.Random, random.Random, int]:
    """Independent streams for the CA, the EA and the structure search, from the seed alone
    (not the method: ps and ps+bn with one seed share their streams, so they are paired)."""
    ca, ea, search = np.random.SeedSequence(seed).spawn(3)
    return (
        random.Random(int(ca.generate_state(2, np.uint64).view(np.uint64)[0])),
        random.Random(int(ea.generate_state(2, np.uint64).view(np.uint64)[0])),
        int(search.generate_state(1)[0]),
    )


def learn_network(
    data: DiscreteData, search: SearchParams, seed: int, *, boost_p0: bool = False,
) -> tuple[nx.DiGraph, list[BestValue]]:
    """The network MDL learns from the sample rows, and eq. 4's best action of every node
    adjacent to R (without the nodes whose best p is 0, unless ``boost_p0``). No rows (e.g.
    no reward event before ``improve_at`` under an episode row definition) give a network
    without edges, and nothing to boost."""
    if data.n_rows == 0:
        empty = nx.DiGraph()
        empty.add_nodes_from(data.names)
        return empty, []
    dag = learn_structure(
        data,
        max_parents=search.max_parents,
        tabu_length=search.tabu_length,
        max_iter=search.max_iter,
        seed=seed,
    )
    best = best_values(dag, data, REWARD_NODE, POSITIVE, exclude=(NONE,))
    return dag, [b for b in best if boost_p0 or b.probability > 0.0]


class Runner:
    """Runs a schedule's trials in order and applies the improvement; can be copied at any
    point (``fork``) so ps and ps+bn share the trials before ``improve_at``."""

    def __init__(self, config: Config, seed: int) -> None:
        check_int("seed", seed, low=0)
        self.config = config
        self.seed = seed
        ca_rng, self.ea_rng, self.search_seed = seed_streams(seed)
        self.learner = make_learner(config.experiment.method.learner, config.learning, ca_rng)
        # The network's rows, from what the trial loop sees, up to improve_at only.
        self.recorder = SampleRecorder(self.learner, config.learning,
                                       until=config.experiment.split,
                                       state_names=state_names(config.sim))
        self.escape = make_escape_strategy(config.experiment.escape, config.sim)
        self.log = TrialLog(starts=config.sim.starts == "random")
        self.trajectories: dict[int, Trajectory] = {}
        # Per trial: the phase breakdown's detection (4 bytes a trial: test_memory's bound).
        self.first_seen = array("i")
        self.improvement: Improvement | None = None
        self.trial_seconds = 0.0

    @property
    def done(self) -> int:
        """Trials run so far."""
        return len(self.log)

    @property
    def records(self) -> list[TrialRecord]:
        """The rows of the trials run so far, read back from the log."""
        return self.log.records()

    @property
    def last_record(self) -> TrialRecord | None:
        """The row of the newest trial (None before the first), without reading the log."""
        return self.log.last

    def to_state(self) -> dict[str, Any]:
        """Everything that decides this runner's future and what it has recorded, as data
        that shares nothing with it: the recorder's and the learner's ``to_state`` (the
        learners' one snapshot mechanism), the EA's stream, the trials so far."""
        return {
            "recorder": self.recorder.to_state(),
            "ea_rng": self.ea_rng.getstate(),
            "log": copy.deepcopy(self.log),  # its rows, compressed (TrialLog.__getstate__)
            "trajectories": dict(self.trajectories),  # recorded once, never changed
            "first_seen": array("i", self.first_seen),
            "improvement": self.improvement,
            "trial_seconds": self.trial_seconds,
        }

    def from_state(self, state: dict[str, Any]) -> None:
        """Restore a ``to_state`` of a runner of the same seed and learner."""
        self.recorder.from_state(state["recorder"])
        self.ea_rng.setstate(state["ea_rng"])
        self.log = copy.deepcopy(state["log"])
        self.trajectories = dict(state["trajectories"])
        self.first_seen = array("i", state.get("first_seen", ()))
        self.improvement = state["improvement"]
        self.trial_seconds = state["trial_seconds"]

    def fork(self, config: Config) -> Runner:
        """A runner of ``config`` (same seed) that continues from this one's state."""
        twin = Runner(config, self.seed)
        twin.from_state(self.to_state())
        return twin

    def run_trials(
        self,
        upto: int,
        *,
        record: Callable[[int], bool] | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> None:
        """Run trials ``done + 1 .. upto``; ``record(trial)`` says which keep a trajectory."""
        check_int("upto", upto, low=self.done, high=self.config.experiment.trials)
        params, recorder, escape, ea_rng = (self.config.sim, self.recorder, self.escape,
                                            self.ea_rng)
        random_starts = params.starts == "random"
        start = time.perf_counter()
        for trial in range(self.done + 1, upto + 1):
            # A signal a pymunk callback swallowed ends the run here, not at its rename.
            interrupts.check()
            keep = record is not None and record(trial)
            recorder.begin_trial()
            # Random starts: trial t's from the seed's own stream for them (sim.starts).
            starts = trial_starts(params, self.seed, trial) if random_starts else None
            result = run_trial(params, recorder.policy, escape, ea_rng, record=keep,
                               starts=starts)
            recorder.end_trial(result.success)
            self.log.append(TrialRecord(
                trial=trial,
                success=result.success,
                steps=result.steps,
                energy_left=result.energy_left,
                wall_touches=result.wall_touches,
                positive_rewards=result.positive_rewards,
                negative_rewards=result.negative_rewards,
                starts=starts,
            ))
            self.first_seen.append(result.first_seen)
            if result.trajectory is not None:
                self.trajectories[trial] = result.trajectory
            if progress is not None:
                progress(1)
        self.trial_seconds += time.perf_counter() - start

    def improve(self, *, apply: bool = True) -> Improvement:
        """Learn the network from the sample memory and boost the best action of every node
        adjacent to R (paper eqs. 4-5); with ``apply=False`` only learn it (a shadow
        network: the strengths and every later trial stay as without it)."""
        start = time.perf_counter()
        learner = self.learner
        before = learner.value_table()
        # The config's row definition (a fork may continue under another than its prefix's).
        data = sample_data(self.recorder.memory, self.config.learning.sample_rows)
        dag, best = learn_network(data, self.config.bayes, self.search_seed,
                                  boost_p0=self.config.learning.boost_p0)
        order = {name: i for i, name in enumerate(data.names)}
        edges = sorted(dag.edges(), key=lambda e: (order[e[0]], order[e[1]]))
        if apply:
            names = state_names(self.config.sim)
            learner.boost([(names.index(b.node), ACTION_NAMES.index(b.value)) for b in best])
        self.improvement = Improvement(
            n_samples=data.n_rows,
            edges=[(str(u), str(v)) for u, v in edges],
            boosted=[BoostedPair(str(b.node), str(b.value), float(b.probability),
                                 int(b.n_samples)) for b in best],
            strengths_before=before,
            strengths_after=learner.value_table(),
            samples=data,
            search_seconds=time.perf_counter() - start,
            applied=apply,
        )
        return self.improvement

    def advance(
        self,
        upto: int,
        *,
        record: Callable[[int], bool] | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> None:
        """Run trials ``done + 1 .. upto`` as the schedule says: after trial ``improve_at``
        the improvement (with the BN), or the shadow network (without it, when
        ``experiment.shadow_bn``), before going on. Any split of a run into ``advance`` calls
        gives the same run."""
        exp = self.config.experiment
        if self.learns_network and self.improvement is None and self.done <= exp.split < upto:
            self.run_trials(exp.split, record=record, progress=progress)
            self.improve(apply=exp.method.bn)
        self.run_trials(upto, record=record, progress=progress)

    @property
    def learns_network(self) -> bool:
        """Whether the schedule learns the network after trial ``improve_at``: to apply it
        (with the BN) or as a shadow (without it, when ``experiment.shadow_bn``)."""
        exp = self.config.experiment
        return (exp.method.bn or exp.shadow_bn) and exp.split > 0

    def result(self) -> RunResult:
        """What the run produced so far (its log is this runner's, not a copy)."""
        return RunResult(
            config=self.config,
            seed=self.seed,
            log=self.log,
            strengths=self.learner.value_table(),
            improvement=self.improvement,
            timing={
                "trial_loop_seconds": self.trial_seconds,
                "search_seconds": self.improvement.search_seconds if self.improvement else 0.0,
            },
            trajectories=dict(self.trajectories),
            first_seen=list(self.first_seen),
        )


def run(
    config: Config,
    seed: int,
    *,
    record: Callable[[int], bool] | None = None,
    progress: Callable[[int], None] | None = None,
    upto: int | None = None,
) -> RunResult:
    """Run the schedule of ``config`` with ``seed``: all its trials, or the first ``upto``
    (the improvement, or the shadow network, included when the run gets past
    ``improve_at``)."""
    exp = config.experiment
    last = exp.trials if upto is None else check_int("upto", upto, low=1, high=exp.trials)
    runner = Runner(config, seed)
    runner.advance(last, record=record, progress=progress)
    return runner.result()
