"""A user's own learner for pursuit-bn (docs/learners.md): an epsilon-greedy average-reward
learner. Any class with these members is a ``learning.Learner``; no base class is needed.

    PYTHONPATH=tests/learning pursuit-bn run --method my_learner:AverageReward+bn ...
"""

from __future__ import annotations

import random
from collections.abc import Iterable
from typing import Any

import numpy as np

from learning import LearningParams, Mode, Pair, check_mode, check_pairs
from sim import N_ACTIONS, N_STATES, Event


class AverageReward:
    """Each pair's value is the mean reward that followed its selection (until the next
    selection); epsilon-greedy over the pairs of all current inputs."""

    value_name = "mean reward"
    epsilon = 0.1

    def __init__(self, params: LearningParams, rng: random.Random) -> None:
        self.params = params
        self.rng = rng
        self.total = np.zeros((N_STATES, N_ACTIONS))
        self.count = np.zeros((N_STATES, N_ACTIONS))
        self.bonus = np.zeros((N_STATES, N_ACTIONS))  # from the BN boost
        self.last_pair: Pair = (-1, -1)
        self.mode = Mode.LEARN

    def _values(self) -> np.ndarray:
        return self.total / np.maximum(self.count, 1.0) + self.bonus

    def select(self, inputs: tuple[int, ...]) -> int:
        values = self._values()[list(inputs)]  # one row per input
        if self.mode is not Mode.GREEDY and self.rng.random() < self.epsilon:
            index = self.rng.randrange(values.size)
        else:
            index = int(values.argmax())
        self.last_pair = (inputs[index // N_ACTIONS], index % N_ACTIONS)
        if self.mode is Mode.LEARN:
            self.count[self.last_pair] += 1
        return self.last_pair[1]

    def reward(self, events: tuple[Event, ...]) -> None:
        if self.mode is Mode.LEARN and self.last_pair[0] >= 0:
            self.total[self.last_pair] += self.params.summed_reward(events)

    def begin_trial(self) -> None:
        self.last_pair = (-1, -1)

    def end_trial(self, success: bool) -> None:
        pass

    def boost(self, pairs: Iterable[Pair]) -> None:
        for pair in check_pairs(pairs):
            self.bonus[pair] += 1.0

    def value_table(self) -> np.ndarray:
        return self._values()

    def set_mode(self, mode: Mode | str) -> None:
        self.mode = check_mode(mode)

    def to_state(self) -> dict[str, Any]:
        return {"total": self.total.copy(), "count": self.count.copy(),
                "bonus": self.bonus.copy(), "last_pair": self.last_pair,
                "mode": self.mode.value, "rng": self.rng.getstate()}

    def from_state(self, state: dict[str, Any]) -> None:
        self.total, self.count = state["total"].copy(), state["count"].copy()
        self.bonus = state["bonus"].copy()
        self.last_pair, self.mode = tuple(state["last_pair"]), Mode(state["mode"])
        self.rng.setstate(state["rng"])
