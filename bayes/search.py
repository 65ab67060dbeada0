"""Greedy hill-climbing structure search minimising the MDL score, with a tabu list.

The search starts from the empty graph and applies, at each step, the best single-edge move
(add, delete, reverse) that keeps the graph acyclic and is not tabu, until no move improves the
score. Local scores are cached and a table of score deltas is kept, so a move recomputes only
the columns of the nodes whose parent set changed.
"""

from __future__ import annotations

from collections import deque

import networkx as nx
import numpy as np

from bayes._checks import check_int, check_search_settings
from bayes.data import DiscreteData
from bayes.score import LocalScorer

__all__ = ["learn_structure"]

# A move must lower the score by more than this to be applied: it ignores float noise between
# score-equivalent structures, so the search cannot wander between them.
_EPSILON = 1e-9

_ADD, _DELETE, _REVERSE = 0, 1, 2


class _Search:
    """State of one hill climb: parent sets, local scores and the delta table."""

    def __init__(self, data: DiscreteData, max_parents: int | None) -> None:
        self.scorer = LocalScorer(data)
        n = len(data.names)
        self.n = n
        self.max_parents = n if max_parents is None else max_parents
        self.parents: list[set[int]] = [set() for _ in range(n)]
        self.local = np.array([self.scorer.score(v, ()) for v in range(n)])
        # delta[u, v]: change of the total score when u is toggled in the parent set of v.
        self.delta = np.full((n, n), np.inf)
        self.adj = np.zeros((n, n), dtype=bool)
        self.graph = nx.DiGraph()
        self.graph.add_nodes_from(range(n))
        for v in range(n):
            self._refresh(v)

    def _refresh(self, v: int) -> None:
        """Recompute the local score of ``v`` and every delta of toggling a parent of ``v``."""
        parents = frozenset(self.parents[v])
        score = self.scorer.score
        current = score(v, parents)
        self.local[v] = current
        column = self.delta[:, v]
        others = [u for u in range(self.n) if u != v and u not in parents]
        for u in parents:
            column[u] = score(v, parents - {u}) - current
        if len(parents) < self.max_parents:
            column[others] = np.array(self.scorer.add_scores(v, parents, others)) - current
        else:
            column[others] = np.inf

    def candidates(self) -> np.ndarray:
        """Score deltas of all moves, flattened as (kind, u, v); inf where not allowed."""
        adj, delta = self.adj, self.delta
        linked = adj | adj.T
        add = np.where(linked, np.inf, delta)  # delta is inf on the diagonal and when full
        delete = np.where(adj, delta, np.inf)
        # Reversing u -> v deletes u from pa(v) and adds v to pa(u): delta[u, v] + delta[v, u].
        reverse = np.where(adj, delta + delta.T, np.inf)
        return np.concatenate([add.ravel(), delete.ravel(), reverse.ravel()])

    def acyclic_after(self, kind: int, u: int, v: int) -> bool:
        graph = self.graph
        if kind == _ADD:
            return not nx.has_path(graph, v, u)
        if kind == _REVERSE:
            graph.remove_edge(u, v)
            try:
                return not nx.has_path(graph, u, v)
            finally:
                graph.add_edge(u, v)
        return True

    def apply(self, kind: int, u: int, v: int) -> None:
        if kind == _ADD:
            self.parents[v].add(u)
            self.adj[u, v] = True
            self.graph.add_edge(u, v)
            self._refresh(v)
        elif kind == _DELETE:
            self.parents[v].discard(u)
            self.adj[u, v] = False
            self.graph.remove_edge(u, v)
            self._refresh(v)
        else:
            self.parents[v].discard(u)
            self.parents[u].add(v)
            self.adj[u, v] = False
            self.adj[v, u] = True
            self.graph.remove_edge(u, v)
            self.graph.add_edge(v, u)
            self._refresh(v)
            self._refresh(u)


def learn_structure(
    data: DiscreteData,
    *,
    max_parents: int | None = None,
    tabu_length: int = 100,
    max_iter: int = 1_000_000,
    seed: int = 0,
) -> nx.DiGraph:
    """Learn a DAG over the columns of ``data`` by tabu hill climbing on the MDL score.

    From the empty graph, repeatedly apply the single-edge move (add, delete or reverse) that
    lowers :func:`bayes.mdl_score` the most, among the moves that keep the graph acyclic, keep
    at most ``max_parents`` parents per node and are not in the tabu list. Applying a move puts
    its inverse in the tabu list (the last ``tabu_length`` ones stay there), as pgmpy's
    ``HillClimbSearch`` does. Stop when no allowed move lowers the score by more than 1e-9, or
    after ``max_iter`` moves.

    Parameters
    ----------
    data : DiscreteData
        The table; must have at least one row.
    max_parents : int or None, optional
        Maximum number of parents of a node; None (the default) for no limit. 0 allows no
        parents at all (only ``SearchParams`` reads 0 as "no limit", for older config files).
    tabu_length : int, optional
        How many recent inverse moves are forbidden; 0 for no tabu list.
    max_iter : int, optional
        Maximum number of moves applied.
    seed : int, optional
        Seed of the numpy Generator that breaks exact ties between moves.

    Returns
    -------
    networkx.DiGraph
        Every column is a node (in column order) with attribute ``states``, its declared values.

    Raises
    ------
    ValueError
        If an argument is out of range or ``data`` has no rows.

    Examples
    --------
    >>> d = DiscreteData.from_columns({"A": [0, 1] * 20, "B": [0, 1] * 20, "C": [0, 0, 1, 1] * 10})
    >>> g = learn_structure(d)
    >>> sorted(map(sorted, g.to_undirected().edges))
    [['A', 'B']]
    >>> g.nodes["C"]["states"]
    (0, 1)
    """
    if not isinstance(data, DiscreteData):
        raise ValueError(f"data must be a DiscreteData, got {type(data)!r}")
    max_parents, tabu_length, max_iter = check_search_settings(max_parents, tabu_length, max_iter)
    seed = check_int("seed", seed, low=0)
    if data.n_rows == 0:
        raise ValueError("data has no rows; the structure search needs at least one sample")

    search = _Search(data, max_parents)
    n = search.n
    rng = np.random.default_rng(seed)
    # One random rank per move: among moves with exactly equal deltas the lower rank wins.
    tie_rank = rng.permutation(3 * n * n)
    # maxlen=0 keeps nothing, so tabu_length=0 turns the tabu list off.
    tabu: deque[tuple[int, int, int]] = deque(maxlen=tabu_length)

    for _ in range(max_iter):
        deltas = search.candidates()
        improving = np.flatnonzero(deltas < -_EPSILON)
        if improving.size == 0:
            break
        order = improving[np.lexsort((tie_rank[improving], deltas[improving]))]
        chosen: tuple[int, int, int] | None = None
        for flat in order.tolist():
            kind, rest = divmod(flat, n * n)
            u, v = divmod(rest, n)
            if (kind, u, v) in tabu or not search.acyclic_after(kind, u, v):
                continue
            chosen = (kind, u, v)
            break
        if chosen is None:
            break
        kind, u, v = chosen
        search.apply(kind, u, v)
        inverse = {_ADD: (_DELETE, u, v), _DELETE: (_ADD, u, v), _REVERSE: (_REVERSE, v, u)}
        tabu.append(inverse[kind])

    result = nx.DiGraph()
    for name, states in zip(data.names, data.states, strict=True):
        result.add_node(name, states=states)
    edges = sorted((u, v) for v in range(n) for u in search.parents[v])
    result.add_edges_from((data.names[u], data.names[v]) for u, v in edges)
    return result
