"""Profit sharing (paper §2, eqs. 1-2; Miyazaki et al. 1994): a strength per state-action pair,
roulette selection among the pairs of the current inputs, an episode of the last C selected
pairs, and credit ``S_i += r * gamma**(i-1)`` shared back along it at every reward."""

from __future__ import annotations

import copy
import math
import random
from bisect import bisect_right
from collections import deque
from collections.abc import Iterable, Sequence
from itertools import accumulate, chain
from typing import Any

import numpy as np

from learning.params import LearningParams
from learning.protocol import Mode, Pair, check_mode, check_pairs
from sim import N_ACTIONS, N_STATES, Event

__all__ = ["Pair", "ProfitSharing", "credit"]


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
    >>> credit(s, [(0, 0)], float("nan"), 0.5, 1.0, 13.0)
    Traceback (most recent call last):
    ...
    ValueError: r = nan: must be a finite number (the summed reward of a step)
    """
    if not -math.inf < r < math.inf:  # NaN fails both comparisons: never stored
        raise ValueError(f"r = {r!r}: must be a finite number (the summed reward of a step)")
    weight = r
    for state, action in reversed(episode):
        value = strengths[state][action] + weight
        strengths[state][action] = s_min if value < s_min else s_max if value > s_max else value
        weight *= gamma


class ProfitSharing:
    """The paper's learning CA, a ``learning.Learner``.

    The run loop calls ``begin_trial()`` before and ``end_trial(success)`` after each trial;
    the reward scale is ``reward_decay ** k`` with k the consecutive successes so far.

    Its sample rows for the network are kept by ``learning.SampleRecorder`` from what the
    trial loop sees, as for any learner.

    >>> ps = ProfitSharing(LearningParams(), random.Random(0))
    >>> ps.begin_trial(); ps.select((24,)), ps.last_pair
    (14, (24, 14))
    >>> ps.reward((Event.CAPTURE,)); ps.value_table()[24, 14]
    np.float64(205.0)
    """

    value_name = "strength"

    def __init__(self, params: LearningParams, rng: random.Random) -> None:
        self.params = params
        self.rng = rng
        self.strengths: list[list[float]] = [[params.s0] * N_ACTIONS for _ in range(N_STATES)]
        self.episode: deque[Pair] = deque(maxlen=params.c)
        self.consecutive_successes = 0
        self.scale = 1.0
        self.last_pair: Pair = (-1, -1)  # none selected yet
        self._mode = Mode.LEARN
        self._frozen = False  # not learning: the hot paths test one bool

    # -- the sim.Policy protocol -------------------------------------------------------------
    def select(self, inputs: tuple[int, ...]) -> int:
        """Roulette over all pairs whose state is one of ``inputs``, proportional to strength;
        the chosen pair joins the episode."""
        if self._frozen:
            return self._select_frozen(inputs)
        strengths = self.strengths
        # The strengths of every pair of the inputs, in order, summed as they come (the same
        # floats as summing a list of them; chain and map: no list built first).
        if len(inputs) == 1:
            cumulative = list(accumulate(strengths[inputs[0]]))
        else:
            cumulative = list(accumulate(chain.from_iterable(map(strengths.__getitem__, inputs))))
        last = len(cumulative) - 1
        # hi = last: a draw rounded up to the total still picks the last pair.
        row, action = divmod(bisect_right(cumulative, self.rng.random() * cumulative[last],
                                          0, last), N_ACTIONS)
        pair = self.last_pair = (inputs[row], action)
        self.episode.append(pair)
        return action

    def _select_frozen(self, inputs: tuple[int, ...]) -> int:
        weights = [w for state in inputs for w in self.strengths[state]]
        if self._mode is Mode.GREEDY:
            index = max(range(len(weights)), key=weights.__getitem__)  # the first best
        else:
            cumulative = list(accumulate(weights))
            index = bisect_right(cumulative, self.rng.random() * cumulative[-1])
            index = min(index, len(cumulative) - 1)
        self.last_pair = (inputs[index // N_ACTIONS], index % N_ACTIONS)
        return self.last_pair[1]

    def reward(self, events: tuple[Event, ...]) -> None:
        """One step's reward events, summed into one r (docs/design.md §2 step 6)."""
        if self._frozen:
            return
        p = self.params
        r = p.summed_reward(events) * self.scale
        if r != 0 and self.episode:
            credit(self.strengths, self.episode, r, p.gamma, p.s_min, p.s_max)
        self.episode.clear()

    # -- the run loop's hooks ----------------------------------------------------------------
    def begin_trial(self) -> None:
        """Start a trial: pairs of an earlier trial's world never share this trial's rewards."""
        if self._frozen:
            return
        self.episode.clear()
        self.scale = self.params.reward_decay**self.consecutive_successes

    def end_trial(self, success: bool) -> None:
        """Count consecutive successes for the reward scale (reset by a failure)."""
        if self._frozen:
            return
        self.consecutive_successes = self.consecutive_successes + 1 if success else 0

    # -- the Bayesian-network improvement (paper eq. 5) --------------------------------------
    def boost(self, pairs: Iterable[Pair]) -> None:
        """``S(X_i, x_i') <- clip(S + r_im)`` for each given pair (a ValueError naming
        ``pairs`` for a pair out of range, before any strength changes)."""
        p = self.params
        for state, action in check_pairs(pairs):
            self.strengths[state][action] = min(p.s_max, max(p.s_min,
                                                             self.strengths[state][action]
                                                             + p.r_im))

    # -- outputs, forks and evaluation -------------------------------------------------------
    def value_table(self) -> np.ndarray:
        """The strength table as a (25, 17) array (a copy)."""
        return np.array(self.strengths, dtype=float)

    def set_values(self, table: Any) -> None:
        """Replace the strengths by ``table`` (25 x 17 numbers in s_min..s_max), e.g. a run's
        final strengths.csv to evaluate in ``greedy`` or ``sample`` mode."""
        values = np.asarray(table, dtype=float)
        p = self.params
        if values.shape != (N_STATES, N_ACTIONS):
            raise ValueError(f"table: must be {N_STATES} x {N_ACTIONS} strengths in "
                             f"{p.s_min:g}..{p.s_max:g}, got shape {values.shape}")
        outside = ~((values >= p.s_min) & (values <= p.s_max))
        if outside.any():
            state, action = (int(i) for i in np.argwhere(outside)[0])
            raise ValueError(f"table: strengths must be in {p.s_min:g}..{p.s_max:g} "
                             f"(learning.s_min..s_max); {int(outside.sum())} are not, the first "
                             f"at state {state}, action {action}: {float(values[state, action])!r}")
        self.strengths = values.tolist()

    @property
    def mode(self) -> Mode:
        """The current ``learning.Mode`` (change it with ``set_mode``)."""
        return self._mode

    def set_mode(self, mode: Mode | str) -> None:
        """``learn`` (roulette and credit), ``greedy`` (the strongest pair of the inputs) or
        ``sample`` (roulette, no credit); see ``learning.Mode``."""
        self._mode = check_mode(mode)
        self._frozen = self._mode is not Mode.LEARN

    def to_state(self) -> dict[str, Any]:
        """Strengths, episode, reward scale and its counter and the random stream, as plain
        data."""
        return {
            "strengths": [row[:] for row in self.strengths],
            "episode": list(self.episode),
            "consecutive_successes": self.consecutive_successes,
            "scale": self.scale,
            "last_pair": self.last_pair,
            "mode": self._mode.value,
            "rng": self.rng.getstate(),
        }

    def from_state(self, state: dict[str, Any]) -> None:
        """Restore ``to_state``'s data (the parameters are the learner's own)."""
        self.strengths = [list(row) for row in state["strengths"]]
        self.episode = deque(state["episode"], maxlen=self.params.c)
        self.consecutive_successes = state["consecutive_successes"]
        self.scale = state["scale"]
        self.last_pair = tuple(state["last_pair"])
        self._mode = Mode(state["mode"])
        self._frozen = self._mode is not Mode.LEARN
        self.rng.setstate(copy.deepcopy(state["rng"]))
