"""The paper's strategy improvement (eqs. 4-5) on the network side: the best value per neighbour.

For each node X adjacent to the target (the reward node), the value x' that maximises
p(target = target_value | X = x) over the values of X observed in the data. The caller then
adds r_im to the strength of the pair (X, x').
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from dataclasses import dataclass

import networkx as nx
import numpy as np

from bayes.data import DiscreteData
from bayes.inference import CptCache, check_node, joint_marginal
from bayes.score import check_dag

__all__ = ["BestValue", "best_values"]

# Probabilities this close (relative) count as a tie, so float rounding in the elimination
# cannot decide between values that are equally good in exact arithmetic.
_TIE_RTOL = 1e-12


@dataclass(frozen=True)
class BestValue:
    """The value of a neighbour node that most raises p(target = target_value).

    Attributes
    ----------
    node : str
        The neighbour X of the target.
    value : hashable
        The maximising value x' (an original value of the column).
    probability : float
        p(target = target_value | X = x') under the fitted network.
    n_samples : int
        The number of rows with X == x', the samples behind that probability.
    """

    node: str
    value: Hashable
    probability: float
    n_samples: int


def best_values(
    dag: nx.DiGraph,
    data: DiscreteData,
    target: str,
    target_value: Hashable,
    exclude: Iterable[Hashable] = (),
) -> list[BestValue]:
    """Return, per neighbour of ``target``, the observed value maximising p(target_value | X=x).

    The neighbours M are the parents and children of ``target`` in ``dag``, in column order.
    For each X in M the candidates are the values of X that occur in ``data`` and are not in
    ``exclude``; ties (equal within a relative 1e-12) go to the earliest value in X's declared
    state order. Nodes without a candidate are skipped. Each p(target | X) comes from one exact
    variable elimination giving P(target, X) for all values of X at once; the fitted CPTs are
    shared between the neighbours.

    Parameters
    ----------
    dag : networkx.DiGraph
        An acyclic graph over column names (e.g. from :func:`bayes.learn_structure`).
    data : DiscreteData
        The table the maximum-likelihood CPTs are fitted on.
    target : str
        The reward node.
    target_value : hashable
        The target's value to raise (e.g. ``"positive"``).
    exclude : iterable of hashable, optional
        Values never chosen (e.g. ``("none",)``); values that are not states of a node are
        ignored for that node.

    Returns
    -------
    list of BestValue

    Raises
    ------
    ValueError
        Unknown target or target value, a cyclic graph, or data without rows.

    Examples
    --------
    >>> import networkx as nx
    >>> d = DiscreteData.from_columns({
    ...     "X": ["a0", "a0", "a1", "a1", "none"],
    ...     "R": ["neg", "pos", "pos", "pos", "pos"],
    ... })
    >>> best_values(nx.DiGraph([("X", "R")]), d, "R", "pos", exclude=("none",))
    [BestValue(node='X', value='a1', probability=1.0, n_samples=2)]
    """
    check_dag(data, dag)
    if data.n_rows == 0:
        raise ValueError("data has no rows; the CPTs cannot be fitted")
    target_idx = check_node(data, target, "target")
    target_code = data.code(target, target_value)
    excluded = set(exclude) if not isinstance(exclude, str) else {exclude}
    if target not in dag:
        return []
    neighbours = sorted(
        data.index(n) for n in set(dag.predecessors(target)) | set(dag.successors(target))
    )
    cpts = CptCache(dag, data)
    result: list[BestValue] = []
    for node in neighbours:
        states = data.states[node]
        counts = np.bincount(data.codes[:, node], minlength=len(states))
        allowed = [k for k in range(len(states)) if counts[k] > 0 and states[k] not in excluded]
        if not allowed:
            continue
        joint = joint_marginal(cpts, [target_idx, node])
        # Every observed value has P(X = x) > 0: its rows have positive probability under MLE.
        probabilities = joint[target_code, allowed] / joint[:, allowed].sum(axis=0)
        top = float(probabilities.max())
        first = next(
            i for i, p in enumerate(probabilities.tolist()) if p >= top - _TIE_RTOL * abs(top)
        )
        k = allowed[first]
        result.append(
            BestValue(
                node=data.names[node],
                value=states[k],
                probability=float(probabilities[first]),
                n_samples=int(counts[k]),
            )
        )
    return result
