"""The sample memory (docs/design.md §4): at every reward event, the episode as it stood and
the sign of the reward; per trial, the last action selected in each state and the outcome. From
it come the rows of 25 state nodes (an action or none) and the reward node R from which the Bayesian
network is learned. Keeping the episodes lets one run give the rows of every row definition
(the definition does not change how the agent acts).

Stored compactly (issue 11, item 13): a pair is one 16-bit code ``state * 17 + action``, the
episodes are one flat array with their end offsets, a trial row is 25 bytes, an outcome one
byte: about 15 bytes per reward event and 26 per trial, whatever the learner."""

from __future__ import annotations

from array import array
from collections.abc import Sequence
from typing import Any

from learning.nodes import NEGATIVE, NONE, POSITIVE, REWARD_NODE, REWARD_VALUES
from learning.params import SampleRows
from sim import ACTION_NAMES, N_ACTIONS, N_STATES, STATE_NAMES

__all__ = ["NEGATIVE", "NONE", "POSITIVE", "REWARD_NODE", "SampleMemory", "sample_row"]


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
    per trial, the last action selected in each state and whether the trial succeeded.

    >>> memory = SampleMemory(SampleRows.EPISODE_NEWEST)
    >>> memory.add([(0, 1), (7, 9), (0, 3)], positive=True)
    >>> memory.add_trial([-1] * 24 + [16], success=False)
    >>> memory.episodes, memory.positive, memory.trials[0][24], len(memory)
    ([((0, 1), (7, 9), (0, 3))], [True], 16, 1)
    >>> memory.columns(SampleRows.TRIAL)["R"]
    ['negative']
    """

    def __init__(self, rows: SampleRows = SampleRows.TRIAL,
                 state_names: Sequence[str] = STATE_NAMES) -> None:
        self.definition = SampleRows(rows)
        if len(state_names) != N_STATES:
            raise ValueError(f"state_names has {len(state_names)} names: must have one per "
                             f"state ({N_STATES})")
        #: The state nodes' names: the run's sensor layout's (``sim.state_names(params)``).
        self.state_names = tuple(state_names)
        self._codes = array("H")  # every episode's pairs, one after the other
        self._ends = array("L")  # where each episode ends in _codes
        self._positive = bytearray()
        self._trials = bytearray()  # N_STATES bytes per trial: action + 1, 0 = none
        self._successes = bytearray()

    def __len__(self) -> int:
        """The number of rows under the memory's own definition."""
        return self.n_trials if self.definition is SampleRows.TRIAL else self.n_events

    @property
    def n_events(self) -> int:
        """Reward events kept (rows of the episode definitions)."""
        return len(self._ends)

    @property
    def n_trials(self) -> int:
        """Trials kept (rows of the ``trial`` definition)."""
        return len(self._successes)

    @property
    def nbytes(self) -> int:
        """The bytes the stored samples take (the containers' own overhead aside)."""
        return (self._codes.itemsize * len(self._codes) + self._ends.itemsize * len(self._ends)
                + len(self._positive) + len(self._trials) + len(self._successes))

    def to_state(self) -> dict[str, Any]:
        """The stored samples as plain bytes (for a fork of a run)."""
        return {"definition": self.definition.value, "codes": self._codes.tobytes(),
                "ends": self._ends.tobytes(), "positive": bytes(self._positive),
                "trials": bytes(self._trials), "successes": bytes(self._successes)}

    def from_state(self, state: dict[str, Any]) -> None:
        """Replace the samples by those of ``to_state``."""
        self.definition = SampleRows(state["definition"])
        self._codes = array("H", state["codes"])
        self._ends = array("L", state["ends"])
        self._positive = bytearray(state["positive"])
        self._trials = bytearray(state["trials"])
        self._successes = bytearray(state["successes"])

    def add_trial(self, last_actions: Sequence[int], *, success: bool) -> None:
        """Keep one trial's last action per state (-1 = never selected) and its outcome."""
        if len(last_actions) != N_STATES:
            raise ValueError(f"last_actions has {len(last_actions)} entries: must have one "
                             f"per state ({N_STATES})")
        for action in last_actions:
            if isinstance(action, bool) or not isinstance(action, int) \
                    or not -1 <= action < N_ACTIONS:
                raise ValueError(f"last_actions holds {action!r}: each entry must be an "
                                 f"action index 0..{N_ACTIONS - 1} or -1 (none)")
        self._trials.extend(a + 1 for a in last_actions)
        self._successes.append(bool(success))

    def add(self, episode: Sequence[tuple[int, int]], *, positive: bool) -> None:
        """Keep one reward event's episode as it stands (never empty: no row from nothing)."""
        if not episode:
            raise ValueError("episode is empty: a sample needs at least one pair")
        for state, action in episode:
            if not (0 <= state < N_STATES and 0 <= action < N_ACTIONS):
                raise ValueError(f"episode holds the pair {(state, action)!r}: states are "
                                 f"0..{N_STATES - 1}, actions 0..{N_ACTIONS - 1}")
        self._codes.extend(state * N_ACTIONS + action for state, action in episode)
        self._ends.append(len(self._codes))
        self._positive.append(bool(positive))

    @property
    def episodes(self) -> list[tuple[tuple[int, int], ...]]:
        """Each reward event's episode as (state, action) pairs, oldest first."""
        codes, out, start = self._codes, [], 0
        for end in self._ends:
            out.append(tuple(divmod(code, N_ACTIONS) for code in codes[start:end]))
            start = end
        return out

    @property
    def positive(self) -> list[bool]:
        """R of each reward event (True = positive)."""
        return [bool(p) for p in self._positive]

    @property
    def trials(self) -> list[tuple[int, ...]]:
        """Each trial's last action per state (-1 = none)."""
        data, n = self._trials, N_STATES
        return [tuple(b - 1 for b in data[i:i + n]) for i in range(0, len(data), n)]

    @property
    def successes(self) -> list[bool]:
        """Each trial's outcome (True = the CA captured the EA)."""
        return [bool(s) for s in self._successes]

    def rows(self, definition: SampleRows | None = None) -> list[tuple[int, ...]]:
        """Action indices (-1 = none) per state node, one row per reward event (or per
        trial under ``trial``)."""
        chosen = self.definition if definition is None else SampleRows(definition)
        if chosen is SampleRows.TRIAL:
            return self.trials
        return [sample_row(e, chosen) for e in self.episodes]

    def outcomes(self, definition: SampleRows | None = None) -> list[bool]:
        """R of each row (True = positive) under ``definition``."""
        chosen = self.definition if definition is None else SampleRows(definition)
        return self.successes if chosen is SampleRows.TRIAL else self.positive

    def columns(self, definition: SampleRows | None = None) -> dict[str, list[str]]:
        """The rows as named columns of strings: each state node's action name or ``none``,
        and ``R`` = positive / negative."""
        names = [*ACTION_NAMES, NONE]  # index -1 -> none
        rows = self.rows(definition)
        cols: dict[str, list[str]] = {
            state: [names[row[i]] for row in rows] for i, state in enumerate(self.state_names)
        }
        cols[REWARD_NODE] = [POSITIVE if p else NEGATIVE for p in self.outcomes(definition)]
        return cols

    @staticmethod
    def states(state_names: Sequence[str] = STATE_NAMES) -> dict[str, list[str]]:
        """Each column's declared values: 17 actions + none for each of the state nodes
        ``state_names``, two for R."""
        declared: dict[str, list[str]] = {s: [*ACTION_NAMES, NONE] for s in state_names}
        declared[REWARD_NODE] = list(REWARD_VALUES)
        return declared
