"""The Bayesian network's sample table (DESIGN §4): the learner's sample memory coded straight
into a ``bayes.DiscreteData`` (one small integer per cell: no column of strings is ever built,
so the table of a long run stays small), and written back as ``samples.csv``, one column per
node, row by row."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from bayes import DiscreteData
from experiments.tables import cell
from learning import NEGATIVE, NONE, POSITIVE, REWARD_NODE, SampleMemory, SampleRows
from sim import ACTION_NAMES, STATE_NAMES

__all__ = ["sample_data", "write_samples_csv"]


def sample_data(memory: SampleMemory, definition: SampleRows | None = None) -> DiscreteData:
    """The rows of ``memory`` under ``definition`` (its own by default) as coded data: the
    25 state nodes (an action or ``none``) and R, with every node's declared values.

    >>> memory = SampleMemory(SampleRows.TRIAL)
    >>> memory.add_trial([2] + [-1] * 24, success=True)
    >>> data = sample_data(memory)
    >>> data.n_rows, data.states[0][data.codes[0, 0]], data.states[1][data.codes[0, 1]]
    (1, 'walk_NE', 'none')
    >>> data.states[-1][data.codes[0, -1]]
    'positive'
    """
    declared = SampleMemory.states()
    names = (*STATE_NAMES, REWARD_NODE)
    states = tuple(tuple(declared[name]) for name in names)
    rows = memory.rows(definition)
    outcomes = memory.outcomes(definition)
    codes = np.empty((len(rows), len(names)), dtype=np.int8)
    if rows:
        shifted = np.array(rows, dtype=np.int16) + 1  # action index + 1; 0 = none
        for j in range(len(STATE_NAMES)):
            lookup = np.array([states[j].index(NONE),
                               *(states[j].index(a) for a in ACTION_NAMES)], dtype=np.int8)
            codes[:, j] = lookup[shifted[:, j]]
        del shifted
        reward = states[-1]
        codes[:, -1] = np.where(np.array(outcomes, dtype=bool), reward.index(POSITIVE),
                                reward.index(NEGATIVE))
    codes.setflags(write=False)
    return DiscreteData(names=names, states=states, codes=codes)


def write_samples_csv(data: DiscreteData, path: Path) -> None:
    """``samples.csv``: a header of the node names, then one row of value names per sample."""
    with open(path, "w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(data.names)
        states = data.states
        for row in data.codes:
            writer.writerow([cell(states[j][code]) for j, code in enumerate(row.tolist())])
