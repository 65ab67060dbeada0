"""The Bayesian network's data (docs/design.md §4): the learner's sample memory coded straight
into a ``bayes.DiscreteData`` (one small integer per cell: no column of strings is ever built,
so the table of a long run stays small), written back as ``samples.csv`` row by row; and the learned
network as ``network.bif`` and ``network.json``."""

from __future__ import annotations

import csv
from pathlib import Path

import networkx as nx
import numpy as np

from bayes import DiscreteData
from experiments.run.records import Improvement
from experiments.util.text_tables import cell
from learning import NEGATIVE, NONE, POSITIVE, REWARD_NODE, SampleMemory, SampleRows
from sim import ACTION_NAMES, N_STATES

__all__ = ["NETWORK_FILES", "network_files", "sample_data", "write_samples_csv"]

#: The learned network of a ps+bn run, as its run folder holds it.
NETWORK_FILES = ("network.bif", "network.json")


def sample_data(memory: SampleMemory, definition: SampleRows | None = None) -> DiscreteData:
    """The rows of ``memory`` under ``definition`` (its own by default) as coded data: the
    25 state nodes (named by the memory's sensor layout; an action or ``none``) and R, with
    every node's declared values.

    >>> memory = SampleMemory(SampleRows.TRIAL)
    >>> memory.add_trial([2] + [-1] * 24, success=True)
    >>> data = sample_data(memory)
    >>> data.n_rows, data.states[0][data.codes[0, 0]], data.states[1][data.codes[0, 1]]
    (1, 'walk_NE', 'none')
    >>> data.states[-1][data.codes[0, -1]]
    'positive'
    """
    declared = SampleMemory.states(memory.state_names)
    names = (*memory.state_names, REWARD_NODE)
    states = tuple(tuple(declared[name]) for name in names)
    shifted, outcomes = _shifted_rows(memory, definition)
    codes = np.empty((len(outcomes), len(names)), dtype=np.int8)
    if len(outcomes):
        for j in range(N_STATES):
            lookup = np.array([states[j].index(NONE),
                               *(states[j].index(a) for a in ACTION_NAMES)], dtype=np.int8)
            codes[:, j] = lookup[shifted[:, j]]
        del shifted
        reward = states[-1]
        codes[:, -1] = np.where(outcomes, reward.index(POSITIVE), reward.index(NEGATIVE))
    codes.setflags(write=False)
    return DiscreteData(names=names, states=states, codes=codes)


def _shifted_rows(memory: SampleMemory, definition: SampleRows | None,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Each row's action index + 1 per state (0 = none) and each row's R (True = positive).
    Trial rows come straight from the memory's stored bytes (its own layout: one byte of
    action + 1 per state and trial), so no row of Python objects is ever built."""
    chosen = memory.definition if definition is None else SampleRows(definition)
    if chosen is SampleRows.TRIAL:
        state = memory.to_state()
        if len(state["trials"]) == len(state["successes"]) * N_STATES:
            return (np.frombuffer(state["trials"], dtype=np.uint8).reshape(-1, N_STATES),
                    np.frombuffer(state["successes"], dtype=np.uint8).astype(bool))
    rows = memory.rows(chosen)
    shifted = (np.array(rows, dtype=np.int16).reshape(len(rows), N_STATES) + 1)
    return shifted, np.array(memory.outcomes(chosen), dtype=bool)


def write_samples_csv(data: DiscreteData, path: Path) -> None:
    """``samples.csv``: a header of the node names, then one row of value names per sample."""
    with open(path, "w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(data.names)
        states = data.states
        for row in data.codes:
            writer.writerow([cell(states[j][code]) for j, code in enumerate(row.tolist())])


def network_files(improvement: Improvement) -> dict[str, str]:
    """The learned network with its maximum-likelihood CPTs (those ``bayes.query`` uses) as
    ``network.bif`` (pgmpy, pyAgrum, GeNIe, Netica read it) and ``network.json``."""
    from bayes import to_bif, to_json

    data = improvement.samples
    dag = nx.DiGraph()
    dag.add_nodes_from(data.names)
    dag.add_edges_from(improvement.edges)
    return {NETWORK_FILES[0]: to_bif(dag, data), NETWORK_FILES[1]: to_json(dag, data)}
