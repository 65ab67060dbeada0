"""Exact inference by variable elimination over the maximum-likelihood CPTs of a network.

The CPTs are fitted on the data as pgmpy's maximum-likelihood estimator does (relative
frequencies; a parent configuration never seen gets the uniform distribution over the child's
declared states). Nodes that are neither ancestors of the target nor of the evidence are pruned
first: they sum out to one.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import Any

import networkx as nx
import numpy as np

from bayes.data import DiscreteData
from bayes.score import check_dag

__all__ = ["query"]

# A dense CPT beyond this many cells would not fit in memory comfortably (8 bytes a cell).
_MAX_CPT_CELLS = 1 << 26

Factor = tuple[tuple[int, ...], np.ndarray]


class CptCache:
    """MLE CPTs of the nodes of one network on one table, built on first use."""

    def __init__(self, dag: nx.DiGraph, data: DiscreteData) -> None:
        self.dag = dag
        self.data = data
        self.cards = data.cardinalities
        self._cpts: dict[int, Factor] = {}

    def parents(self, node: int) -> list[int]:
        """Parent indices of ``node`` in column order."""
        name = self.data.names[node]
        if name not in self.dag:
            return []
        return sorted(self.data.index(p) for p in self.dag.predecessors(name))

    def cpt(self, node: int) -> Factor:
        """The factor P(node | parents), axes (parents in column order..., node)."""
        cached = self._cpts.get(node)
        if cached is not None:
            return cached
        parents = self.parents(node)
        variables = (*parents, node)
        shape = tuple(self.cards[v] for v in variables)
        cells = int(np.prod(shape, dtype=object))
        if cells > _MAX_CPT_CELLS:
            raise ValueError(
                f"the CPT of node {self.data.names[node]!r} would have {cells} cells "
                f"(more than {_MAX_CPT_CELLS}); too many parents for exact inference"
            )
        code = np.zeros(self.data.n_rows, dtype=np.int64)
        for v in variables:
            code = code * self.cards[v] + self.data.codes[:, v]
        counts = np.bincount(code, minlength=cells).astype(np.float64).reshape(shape)
        totals = counts.sum(axis=-1, keepdims=True)
        r = self.cards[node]
        with np.errstate(divide="ignore", invalid="ignore"):
            table = np.where(totals > 0, counts / totals, 1.0 / r)
        factor: Factor = (variables, table)
        self._cpts[node] = factor
        return factor

    def relevant(self, nodes: Iterable[int]) -> list[int]:
        """The given nodes and all their ancestors in the network, in column order."""
        names = self.data.names
        keep: set[int] = set()
        for node in nodes:
            keep.add(node)
            if names[node] in self.dag:
                keep.update(self.data.index(a) for a in nx.ancestors(self.dag, names[node]))
        return sorted(keep)


def _contract(factors: Sequence[Factor], output: Sequence[int]) -> np.ndarray:
    """Multiply the factors and sum out every variable not in ``output`` (one einsum)."""
    labels: dict[int, int] = {}
    for variables, _ in factors:
        for v in variables:
            labels.setdefault(v, len(labels))
    if len(labels) > 52:
        raise ValueError(f"an elimination step involves {len(labels)} variables (at most 52)")
    operands: list[Any] = []
    for variables, table in factors:
        operands.extend([table, [labels[v] for v in variables]])
    operands.append([labels[v] for v in output])
    # Pairwise contraction order for many factors; a single loop is cheapest for one or two.
    optimize: Any = "greedy" if len(factors) > 2 else False
    return np.asarray(np.einsum(*operands, optimize=optimize))


def joint_marginal(
    cpts: CptCache, keep: Sequence[int], evidence: Mapping[int, int] | None = None
) -> np.ndarray:
    """Unnormalised P(keep, evidence) as an array with one axis per ``keep`` variable."""
    evidence = {} if evidence is None else dict(evidence)
    factors: list[Factor] = []
    for node in cpts.relevant([*keep, *evidence]):
        variables, table = cpts.cpt(node)
        for v, code in evidence.items():
            if v in variables:
                axis = variables.index(v)
                table = np.take(table, code, axis=axis)
                variables = variables[:axis] + variables[axis + 1 :]
        factors.append((variables, table))

    cards = cpts.cards
    remaining = {v for variables, _ in factors for v in variables} - set(keep)
    while remaining:
        # Greedy min-size order: eliminate the variable whose new factor is smallest.
        best: tuple[int, int] | None = None
        for v in sorted(remaining):
            union = {u for variables, _ in factors if v in variables for u in variables}
            size = int(np.prod([cards[u] for u in union if u != v], dtype=object))
            if best is None or size < best[0]:
                best = (size, v)
        assert best is not None
        v = best[1]
        involved = [f for f in factors if v in f[0]]
        others = [f for f in factors if v not in f[0]]
        union_vars = sorted({u for variables, _ in involved for u in variables} - {v})
        factors = [*others, (tuple(union_vars), _contract(involved, union_vars))]
        remaining.discard(v)
    return _contract(factors, keep)


def check_node(data: DiscreteData, name: Hashable, role: str) -> int:
    """Index of ``name`` as a column, or ValueError naming the role (target, evidence...)."""
    if not isinstance(name, str) or name not in data.names:
        raise ValueError(f"unknown {role} node {name!r}; the columns are {list(data.names)!r}")
    return data.index(name)


def query(
    dag: nx.DiGraph,
    data: DiscreteData,
    target: str,
    evidence: Mapping[str, Hashable] | None = None,
) -> dict[Hashable, float]:
    """Return the posterior P(target | evidence) of the network ``dag`` fitted on ``data``.

    Parameters
    ----------
    dag : networkx.DiGraph
        An acyclic graph over column names; columns missing from it are parentless.
    data : DiscreteData
        The table the maximum-likelihood CPTs are fitted on.
    target : str
        The queried node.
    evidence : mapping of str to hashable, optional
        Observed node -> its value (an original value, not a code).

    Returns
    -------
    dict
        The target's declared values (in order) -> their posterior probabilities.

    Raises
    ------
    ValueError
        Unknown node or value, the target among the evidence, a cyclic graph, data without
        rows, or evidence of probability zero under the fitted network.

    Examples
    --------
    >>> import networkx as nx
    >>> d = DiscreteData.from_columns({"A": [0, 0, 1, 1], "R": ["n", "p", "p", "p"]})
    >>> query(nx.DiGraph([("A", "R")]), d, "R", {"A": 0})
    {'n': 0.5, 'p': 0.5}
    >>> query(nx.DiGraph([("A", "R")]), d, "A", {"R": "p"})
    {0: 0.3333333333333333, 1: 0.6666666666666666}
    """
    check_dag(data, dag)
    if data.n_rows == 0:
        raise ValueError("data has no rows; the CPTs cannot be fitted")
    target_idx = check_node(data, target, "target")
    evidence = {} if evidence is None else evidence
    if not isinstance(evidence, Mapping):
        raise ValueError(f"evidence must be a mapping node -> value, got {type(evidence)!r}")
    coded: dict[int, int] = {}
    for name, value in evidence.items():
        index = check_node(data, name, "evidence")
        if index == target_idx:
            raise ValueError(f"the target {target!r} cannot also be evidence")
        coded[index] = data.code(name, value)
    joint = joint_marginal(CptCache(dag, data), [target_idx], coded)
    total = float(joint.sum())
    if not total > 0.0:
        raise ValueError(
            f"the evidence {dict(evidence)!r} has probability zero under the fitted network"
        )
    return {
        value: float(p) for value, p in zip(data.states[target_idx], joint / total, strict=True)
    }
