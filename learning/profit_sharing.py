"""Profit sharing (paper §2, eqs. 1-2; Miyazaki et al. 1994): a strength per state-action pair,
roulette selection among the pairs of the current inputs, an episode of the last C selected
pairs, and credit ``S_i += r * gamma**(i-1)`` shared back along it at every reward."""

from __future__ import annotations

import bisect
import random
from collections import deque
from collections.abc import Iterable, Sequence
from itertools import accumulate

import numpy as np

from learning.memory import SampleMemory
from learning.params import LearningParams
from sim import N_ACTIONS, N_STATES, Event

__all__ = ["Pair", "ProfitSharing", "credit"]

#: A state-action pair: (state index 0..24, action index 0..16).
Pair = tuple[int, int]


def credit(
    strengths: list[list[float]],
    episode: Sequence[Pair],
    r: float,
    gamma: float,
    s_min: float,
    s_max: float,
) -> None:
    """Share the reward ``r`` along ``episode`` (oldest first) in place: the i-th last pair
    (i = 1 the newest) gets ``S <- clip(S + r * gamma**(i-1), s_min, s_max)``.

    >>> s = [[10.0, 10.0]]
    >>> credit(s, [(0, 0), (0, 1)], 4.0, 0.5, 1.0, 13.0)
    >>> s
    [[12.0, 13.0]]
    """
    weight = r
    for state, action in reversed(episode):
        value = strengths[state][action] + weight
        strengths[state][action] = s_min if value < s_min else s_max if value > s_max else value
        weight *= gamma


class ProfitSharing:
    """The learning CA: plugs into ``sim.run_trial`` as its policy.

    The run loop calls ``begin_trial()`` before and ``end_trial(success)`` after each trial;
    the reward scale is ``reward_decay ** k`` with k the consecutive successes so far.
    """

    def __init__(self, params: LearningParams, rng: random.Random) -> None:
        self.params = params
        self.rng = rng
        self.strengths: list[list[float]] = [[params.s0] * N_ACTIONS for _ in range(N_STATES)]
        self.episode: deque[Pair] = deque(maxlen=params.c)
        self.memory = SampleMemory(params.sample_rows)
        self.consecutive_successes = 0
        self.scale = 1.0
        self.trial_actions = [-1] * N_STATES  # last action selected per state this trial

    # -- the sim.Policy protocol -------------------------------------------------------------
    def select(self, inputs: tuple[int, ...]) -> int:
        """Roulette over all pairs whose state is one of ``inputs``, proportional to strength;
        the chosen pair joins the episode."""
        strengths = self.strengths
        if len(inputs) == 1:
            weights: list[float] = strengths[inputs[0]]
        else:
            weights = [w for state in inputs for w in strengths[state]]
        cumulative = list(accumulate(weights))
        index = bisect.bisect_right(cumulative, self.rng.random() * cumulative[-1])
        index = min(index, len(cumulative) - 1)  # guards a draw equal to the total
        state, action = inputs[index // N_ACTIONS], index % N_ACTIONS
        self.episode.append((state, action))
        self.trial_actions[state] = action
        return action

    def reward(self, events: tuple[Event, ...]) -> None:
        """One step's reward events, summed into one r (DESIGN §2 step 6)."""
        p = self.params
        r = sum(p.positive_reward if e.positive else p.negative_reward for e in events)
        r *= self.scale
        if r != 0 and self.episode:
            credit(self.strengths, self.episode, r, p.gamma, p.s_min, p.s_max)
            self.memory.add(self.episode, positive=r > 0)
        self.episode.clear()

    # -- the run loop's hooks ----------------------------------------------------------------
    def begin_trial(self) -> None:
        """Start a trial: pairs of an earlier trial's world never share this trial's rewards."""
        self.episode.clear()
        self.scale = self.params.reward_decay**self.consecutive_successes
        self.trial_actions = [-1] * N_STATES

    def end_trial(self, success: bool) -> None:
        """Count consecutive successes for the reward scale (reset by a failure); keep the
        trial's sample row."""
        self.consecutive_successes = self.consecutive_successes + 1 if success else 0
        self.memory.add_trial(self.trial_actions, success=success)

    # -- the Bayesian-network improvement (paper eq. 5) --------------------------------------
    def boost(self, pairs: Iterable[Pair]) -> None:
        """``S(X_i, x_i') <- clip(S + r_im)`` for each given pair."""
        p = self.params
        for state, action in pairs:
            self.strengths[state][action] = min(p.s_max, max(p.s_min,
                                                             self.strengths[state][action]
                                                             + p.r_im))

    def strength_array(self) -> np.ndarray:
        """The strength table as a (25, 17) array (a copy)."""
        return np.array(self.strengths, dtype=float)
