"""The sample memory (DESIGN §4): at every reward event, the episode as it stood and the sign
of the reward; from it, rows of 25 state nodes (an action or none) and the reward node R, from
which the Bayesian network is learned. Keeping the episodes lets one run give the rows of
every row definition (the definition does not change how the agent acts)."""

from __future__ import annotations

from collections.abc import Sequence

from learning.nodes import NEGATIVE, NONE, POSITIVE, REWARD_NODE, REWARD_VALUES
from learning.params import SampleRows
from sim import ACTION_NAMES, N_STATES, STATE_NAMES

__all__ = ["NONE", "SampleMemory", "sample_row"]


def sample_row(episode: Sequence[tuple[int, int]], definition: SampleRows) -> tuple[int, ...]:
    """The action index (-1 = none) of each of the 25 state nodes for one reward event.

    >>> row = sample_row([(3, 1), (7, 2), (3, 5)], SampleRows.EPISODE_NEWEST)
    >>> row[3], row[7], row[0]
    (5, 2, -1)
    """
    row = [-1] * N_STATES
    if definition is SampleRows.EPISODE_NEWEST:
        for state, action in episode:  # later (newer) pairs overwrite older ones
            row[state] = action
    elif definition is SampleRows.EPISODE_OLDEST:
        for state, action in reversed(episode):
            row[state] = action
    elif definition is SampleRows.LAST_PAIR:
        state, action = episode[-1]
        row[state] = action
    else:
        raise ValueError(f"{definition.value!r} rows come from trials, not from an episode")
    return tuple(row)


class SampleMemory:
    """The episodes (oldest pair first) at each reward event and R (True = positive); and
    per trial, the last action selected in each state and whether the trial succeeded."""

    def __init__(self, rows: SampleRows = SampleRows.TRIAL) -> None:
        self.definition = SampleRows(rows)
        self.episodes: list[tuple[tuple[int, int], ...]] = []
        self.positive: list[bool] = []
        self.trials: list[tuple[int, ...]] = []
        self.successes: list[bool] = []

    def __len__(self) -> int:
        """The number of rows under the memory's own definition."""
        return len(self.trials if self.definition is SampleRows.TRIAL else self.episodes)

    def add_trial(self, last_actions: Sequence[int], *, success: bool) -> None:
        """Keep one trial's last action per state (-1 = never selected) and its outcome."""
        self.trials.append(tuple(last_actions))
        self.successes.append(success)

    def add(self, episode: Sequence[tuple[int, int]], *, positive: bool) -> None:
        """Keep one reward event's episode as it stands (never empty: no row from nothing)."""
        if not episode:
            raise ValueError("a sample needs a non-empty episode")
        self.episodes.append(tuple(episode))
        self.positive.append(positive)

    def rows(self, definition: SampleRows | None = None) -> list[tuple[int, ...]]:
        """Action indices (-1 = none) per state node, one row per reward event."""
        chosen = self.definition if definition is None else SampleRows(definition)
        if chosen is SampleRows.TRIAL:
            return list(self.trials)
        return [sample_row(e, chosen) for e in self.episodes]

    def outcomes(self, definition: SampleRows | None = None) -> list[bool]:
        """R of each row (True = positive) under ``definition``."""
        chosen = self.definition if definition is None else SampleRows(definition)
        return list(self.successes if chosen is SampleRows.TRIAL else self.positive)

    def columns(self, definition: SampleRows | None = None) -> dict[str, list[str]]:
        """The rows as named columns of strings: each state node's action name or ``none``,
        and ``R`` = positive / negative."""
        names = [*ACTION_NAMES, NONE]  # index -1 -> none
        rows = self.rows(definition)
        cols: dict[str, list[str]] = {
            state: [names[row[i]] for row in rows] for i, state in enumerate(STATE_NAMES)
        }
        cols[REWARD_NODE] = [POSITIVE if p else NEGATIVE for p in self.outcomes(definition)]
        return cols

    @staticmethod
    def states() -> dict[str, list[str]]:
        """Each column's declared values: 17 actions + none for a state node, two for R."""
        declared: dict[str, list[str]] = {s: [*ACTION_NAMES, NONE] for s in STATE_NAMES}
        declared[REWARD_NODE] = list(REWARD_VALUES)
        return declared
