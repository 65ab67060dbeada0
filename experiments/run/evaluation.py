"""A learned policy evaluated without learning: the run's learner with its final value table
loaded and learning off, acting greedily (the best pair of the current inputs) or by its own
stochastic selection as in training,
over fresh episodes of the run's world and task; the success rate with its Wilson interval
and the steps with t-intervals over episodes."""

from __future__ import annotations

import random
from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from experiments.config import Config
from experiments.run.runner import TrialRecord
from experiments.run.trial_log import TrialLog
from experiments.stats.intervals import Estimate, mean_ci, proportion_ci
from experiments.util.errors import ArgumentError
from learning import Learner, Mode, make_learner
from sim import Trajectory, make_escape_strategy, run_trial
from sim.starts import trial_starts

__all__ = ["EVAL_DOMAIN", "Evaluation", "PolicyMode", "check_counts", "evaluate",
           "evaluation_streams", "frozen_learner"]

#: Mixed into the evaluation's seed, so its streams never coincide with a run's.
EVAL_DOMAIN = 0x6576616C  # "eval"


class PolicyMode(StrEnum):
    """How a frozen policy selects: the best pair of the inputs, or the learner's own
    stochastic selection as in training (roulette for profit sharing, softmax for Q-learning
    and SARSA)."""

    GREEDY = "greedy"
    ROULETTE = "roulette"


def frozen_learner(config: Config, table: Sequence[Sequence[float]], mode: PolicyMode | str,
                   rng: random.Random) -> Learner:
    """The run's learner with its value table loaded and learning off (``learning.Mode``
    greedy or sample): sim's ``Policy`` protocol, nothing learned."""
    spec = config.experiment.method.learner
    learner = make_learner(spec, config.learning, rng)
    load = getattr(learner, "set_values", None)
    if not callable(load):
        raise ValueError(f"learner {spec!r} has no set_values(table): its learned policy "
                         "cannot be loaded for evaluation (docs/learners.md)")
    load(table)
    learner.set_mode(Mode.GREEDY if PolicyMode(mode) is PolicyMode.GREEDY else Mode.SAMPLE)
    return learner


def evaluation_streams(run_seed: int, seed: int) -> tuple[random.Random, random.Random]:
    """The policy's and the EA's streams of an evaluation, from the run's seed and the
    evaluation's own ``seed`` (apart from every run's streams)."""
    policy, ea = np.random.SeedSequence([EVAL_DOMAIN, run_seed, seed]).spawn(2)
    return (random.Random(int(policy.generate_state(2, np.uint64).view(np.uint64)[0])),
            random.Random(int(ea.generate_state(2, np.uint64).view(np.uint64)[0])))


@dataclass(frozen=True)
class Evaluation:
    """The episodes of an evaluation (as trial records, numbered from 1, streamed to
    ``log``: memory does not grow with the episodes), the recorded trajectories, and the
    estimates over episodes (from the steps alone, kept as 4-byte integers)."""

    mode: PolicyMode
    seed: int
    log: TrialLog
    trajectories: dict[int, Trajectory]
    steps: array[int] = field(default_factory=lambda: array("i"))
    steps_of_successes: array[int] = field(default_factory=lambda: array("i"))
    #: Each distinct episode's record (success, steps, energy left, wall touches, reward
    #: counts): a deterministic world, EA and policy replay one trajectory every episode.
    outcomes: set[tuple[Any, ...]] = field(default_factory=set)

    @property
    def n_distinct(self) -> int:
        """Distinct episodes played, told apart by their records (two episodes with equal
        records are counted as one trajectory played twice)."""
        return len(self.outcomes)

    @property
    def one_trajectory(self) -> bool:
        """Every episode played the same trajectory (more than one episode, one record):
        the episodes are not independent, and the success is that of one trajectory."""
        return self.n_episodes > 1 and self.n_distinct == 1

    @property
    def n_episodes(self) -> int:
        """Episodes played."""
        return len(self.log)

    @property
    def episodes(self) -> list[TrialRecord]:
        """Every episode's record, read back from the log."""
        return self.log.records()

    @property
    def success(self) -> Estimate:
        """Success rate with its Wilson 95% interval over what is independent: the
        episodes, or, when every one replayed the same trajectory (``one_trajectory``),
        that one trajectory (n = 1)."""
        if self.one_trajectory:
            return proportion_ci(1 if self.steps_of_successes else 0, 1)
        return proportion_ci(len(self.steps_of_successes), len(self.steps))

    @property
    def steps_success(self) -> Estimate:
        """Mean steps of the successful episodes with a 95% t-interval."""
        return mean_ci(self.steps_of_successes.tolist())

    @property
    def steps_all(self) -> Estimate:
        """Mean steps of all episodes with a 95% t-interval."""
        return mean_ci(self.steps.tolist())


def check_counts(episodes: int, record: int) -> None:
    """``ArgumentError`` (a ValueError) naming the argument when ``episodes`` is not >= 1 or
    ``record`` not in 0..episodes."""
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ArgumentError("episodes", episodes, "must be an integer >= 1")
    if isinstance(record, bool) or not isinstance(record, int) or not 0 <= record <= episodes:
        raise ArgumentError("record", record, f"must be in 0..episodes = {episodes}")


def evaluate(config: Config, run_seed: int, strengths: Sequence[Sequence[float]],
             episodes: int, *, mode: PolicyMode | str = PolicyMode.GREEDY, seed: int = 0,
             record: int = 0, progress: Callable[[int], None] | None = None) -> Evaluation:
    """``episodes`` fresh episodes of the world and task of ``config`` with the frozen
    ``strengths``; the first ``record`` episodes keep their trajectories."""
    check_counts(episodes, record)
    policy_rng, ea_rng = evaluation_streams(run_seed, seed)
    policy = frozen_learner(config, strengths, mode, policy_rng)
    escape = make_escape_strategy(config.experiment.escape, config.sim)
    random_starts = config.sim.starts == "random"
    ev = Evaluation(PolicyMode(mode), seed, TrialLog(starts=random_starts), {})
    for episode in range(1, episodes + 1):
        # Random starts: episode e's from the evaluation's own stream for them (sim.starts).
        starts = (trial_starts(config.sim, (EVAL_DOMAIN, run_seed, seed), episode)
                  if random_starts else None)
        result = run_trial(config.sim, policy, escape, ea_rng, record=episode <= record,
                           starts=starts)
        record_ = TrialRecord(episode, result.success, result.steps, result.energy_left,
                              result.wall_touches, result.positive_rewards,
                              result.negative_rewards, starts)
        ev.log.append(record_)
        ev.outcomes.add((record_.success, record_.steps, record_.energy_left,
                         record_.wall_touches, record_.positive_rewards,
                         record_.negative_rewards))
        ev.steps.append(result.steps)
        if result.success:
            ev.steps_of_successes.append(result.steps)
        if result.trajectory is not None:
            ev.trajectories[episode] = result.trajectory
        if progress is not None:
            progress(1)
    return ev
