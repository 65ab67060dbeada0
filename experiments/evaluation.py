"""A learned policy evaluated without learning: the run's final strength table frozen,
acting greedily (the strongest pair of the current inputs) or by roulette as in training,
over fresh episodes of the run's world and task; the success rate with its Wilson interval
and the steps with t-intervals over episodes."""

from __future__ import annotations

import bisect
import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from itertools import accumulate

import numpy as np

from experiments.config import Config
from experiments.runner import TrialRecord
from experiments.stats import Estimate, mean_ci, proportion_ci
from sim import N_ACTIONS, Event, Trajectory, make_escape_strategy, run_trial

__all__ = ["EVAL_DOMAIN", "Evaluation", "FrozenPolicy", "PolicyMode", "evaluate",
           "evaluation_streams"]

#: Mixed into the evaluation's seed, so its streams never coincide with a run's.
EVAL_DOMAIN = 0x6576616C  # "eval"


class PolicyMode(StrEnum):
    """How a frozen policy selects: the strongest pair, or roulette as in training."""

    GREEDY = "greedy"
    ROULETTE = "roulette"


class FrozenPolicy:
    """A strength table (25 states x 17 actions) that acts and never learns: sim's
    ``Policy`` protocol. Greedy ties go to the first pair in input order, then action order.

    >>> table = [[1.0] * N_ACTIONS for _ in range(25)]
    >>> table[24][11] = 50.0
    >>> FrozenPolicy(table, "greedy").select((24,))
    11
    """

    def __init__(self, strengths: Sequence[Sequence[float]], mode: PolicyMode | str,
                 rng: random.Random | None = None) -> None:
        self.mode = PolicyMode(mode)
        if self.mode is PolicyMode.ROULETTE and rng is None:
            raise ValueError("rng: a roulette policy needs a random stream")
        self.strengths = [list(map(float, row)) for row in strengths]
        self.rng = rng

    def select(self, inputs: tuple[int, ...]) -> int:
        """An action for the current inputs (sorted state indices)."""
        weights = [w for state in inputs for w in self.strengths[state]]
        if self.mode is PolicyMode.GREEDY:
            return weights.index(max(weights)) % N_ACTIONS
        assert self.rng is not None
        cumulative = list(accumulate(weights))
        index = bisect.bisect_right(cumulative, self.rng.random() * cumulative[-1])
        return min(index, len(cumulative) - 1) % N_ACTIONS

    def reward(self, events: tuple[Event, ...]) -> None:
        """Nothing is learned."""


def evaluation_streams(run_seed: int, seed: int) -> tuple[random.Random, random.Random]:
    """The policy's and the EA's streams of an evaluation, from the run's seed and the
    evaluation's own ``seed`` (apart from every run's streams)."""
    policy, ea = np.random.SeedSequence([EVAL_DOMAIN, run_seed, seed]).spawn(2)
    return (random.Random(int(policy.generate_state(2, np.uint64).view(np.uint64)[0])),
            random.Random(int(ea.generate_state(2, np.uint64).view(np.uint64)[0])))


@dataclass(frozen=True)
class Evaluation:
    """The episodes of an evaluation (as trial records, numbered from 1), the recorded
    trajectories, and the estimates over episodes."""

    mode: PolicyMode
    seed: int
    episodes: list[TrialRecord]
    trajectories: dict[int, Trajectory]

    @property
    def success(self) -> Estimate:
        """Success rate with its Wilson 95% interval."""
        return proportion_ci(sum(e.success for e in self.episodes), len(self.episodes))

    @property
    def steps_success(self) -> Estimate:
        """Mean steps of the successful episodes with a 95% t-interval."""
        return mean_ci([e.steps for e in self.episodes if e.success])

    @property
    def steps_all(self) -> Estimate:
        """Mean steps of all episodes with a 95% t-interval."""
        return mean_ci([e.steps for e in self.episodes])


def evaluate(config: Config, run_seed: int, strengths: Sequence[Sequence[float]],
             episodes: int, *, mode: PolicyMode | str = PolicyMode.GREEDY, seed: int = 0,
             record: int = 0, progress: Callable[[int], None] | None = None) -> Evaluation:
    """``episodes`` fresh episodes of the world and task of ``config`` with the frozen
    ``strengths``; the first ``record`` episodes keep their trajectories."""
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"--episodes {episodes!r}: must be an integer >= 1")
    if not 0 <= record <= episodes:
        raise ValueError(f"--record {record!r}: must be in 0..episodes = {episodes}")
    policy_rng, ea_rng = evaluation_streams(run_seed, seed)
    policy = FrozenPolicy(strengths, mode, policy_rng)
    escape = make_escape_strategy(config.experiment.escape, config.sim)
    records, trajectories = [], {}
    for episode in range(1, episodes + 1):
        result = run_trial(config.sim, policy, escape, ea_rng, record=episode <= record)
        records.append(TrialRecord(episode, result.success, result.steps, result.energy_left,
                                   result.wall_touches, result.positive_rewards,
                                   result.negative_rewards))
        if result.trajectory is not None:
            trajectories[episode] = result.trajectory
        if progress is not None:
            progress(1)
    return Evaluation(policy.mode, seed, records, trajectories)
