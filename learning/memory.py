"""The sample memory (DESIGN §4): at every reward event, one row of 25 state nodes (an action
or none) and the reward node R, from which the Bayesian network is learned."""

from __future__ import annotations

from collections.abc import Sequence

from learning.params import SampleRows
from sim import ACTION_NAMES, N_STATES, STATE_NAMES

__all__ = ["NONE", "SampleMemory"]

#: The value of a state node that no pair of the episode has (stored as -1).
NONE = "none"


class SampleMemory:
    """Rows of action indices (-1 = none) per state node, and R as a bool (True = positive)."""

    def __init__(self, rows: SampleRows = SampleRows.EPISODE_NEWEST) -> None:
        self.definition = SampleRows(rows)
        self.actions: list[tuple[int, ...]] = []
        self.positive: list[bool] = []

    def __len__(self) -> int:
        return len(self.actions)

    def add(self, episode: Sequence[tuple[int, int]], *, positive: bool) -> None:
        """Add the row of one reward event from the episode as it stands (oldest pair first)."""
        row = [-1] * N_STATES
        if self.definition is SampleRows.EPISODE_NEWEST:
            for state, action in episode:  # later (newer) pairs overwrite older ones
                row[state] = action
        elif self.definition is SampleRows.EPISODE_OLDEST:
            for state, action in reversed(episode):
                row[state] = action
        else:  # LAST_PAIR
            state, action = episode[-1]
            row[state] = action
        self.actions.append(tuple(row))
        self.positive.append(positive)

    def columns(self) -> dict[str, list[str]]:
        """The rows as named columns of strings: each state node's action name or ``none``,
        and ``R`` = positive / negative."""
        names = [NONE, *ACTION_NAMES]  # index -1 -> none
        cols: dict[str, list[str]] = {
            state: [names[row[i] + 1] for row in self.actions]
            for i, state in enumerate(STATE_NAMES)
        }
        cols["R"] = ["positive" if p else "negative" for p in self.positive]
        return cols

    @staticmethod
    def states() -> dict[str, list[str]]:
        """Each column's declared values: 17 actions + none for a state node, two for R."""
        declared: dict[str, list[str]] = {s: [*ACTION_NAMES, NONE] for s in STATE_NAMES}
        declared["R"] = ["negative", "positive"]
        return declared
