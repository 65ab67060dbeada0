"""The MDL score of a network structure on discrete data (paper eq. 3), and its local terms.

MDL(G) = -ln P(D | MLE CPTs) + (d / 2) ln N, with d = sum_i (r_i - 1) q_i over the declared
cardinalities; this is exactly minus the BIC score of pgmpy and bnlearn. It decomposes into one
local score per node, which the structure search caches.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import networkx as nx
import numpy as np

from bayes.data import DiscreteData

__all__ = ["local_score", "mdl_score"]

# Above this many cells a combined parent code is renumbered to its observed configurations,
# which keeps bincount small and int64 codes from overflowing however many parents there are.
_MAX_DENSE_CELLS = 1 << 20
#: The most family codes stacked at once in a batch (int64: 2 MB an array).
_MAX_STACKED_CODES = 1 << 18


def combined_code(
    columns: Sequence[np.ndarray], cardinalities: Sequence[int]
) -> tuple[np.ndarray, int]:
    """Return one int64 code per row for the joint value of ``columns``, and its radix.

    Codes are dense mixed-radix codes (first column most significant) while the product of the
    cardinalities stays small; otherwise they are renumbered to the observed configurations,
    so the radix can be smaller than the product.
    """
    n_rows = columns[0].shape[0] if columns else 0
    code = np.zeros(n_rows, dtype=np.int64)
    radix = 1
    for column, card in zip(columns, cardinalities, strict=True):
        if radix * card > _MAX_DENSE_CELLS:
            _, code = np.unique(code, return_inverse=True)
            code = code.astype(np.int64, copy=False).ravel()
            radix = int(code.max()) + 1 if n_rows else 1
        code = code * card + column
        radix *= card
    return code, radix


class LocalScorer:
    """Local MDL scores of one table, cached by (node index, parent set).

    Internal helper shared by :func:`mdl_score` and the structure search; it works on column
    indices and does not validate its arguments.
    """

    def __init__(self, data: DiscreteData) -> None:
        if data.n_rows == 0:
            raise ValueError("data has no rows; the MDL score needs at least one sample")
        self.n_rows = data.n_rows
        self.cards = data.cardinalities
        # One contiguous int32 row per column (codes are small; every product is int64):
        # candidate parents are stacked by fancy indexing.
        self.matrix = np.ascontiguousarray(data.codes.T, dtype=np.int32)
        self.columns = list(self.matrix)
        counts = np.arange(self.n_rows + 1, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            # n ln n with 0 ln 0 = 0: a lookup table replaces a log per cell.
            self.xlogx = np.where(counts > 0, counts * np.log(counts), 0.0)
        self.half_log_n = 0.5 * float(np.log(self.n_rows))
        self.cache: dict[tuple[int, frozenset[int]], float] = {}

    def score(self, node: int, parents: Iterable[int]) -> float:
        """Local score of ``node`` given the parent indices (order does not matter)."""
        parent_set = frozenset(parents)
        key = (node, parent_set)
        cached = self.cache.get(key)
        if cached is not None:
            return cached
        value = self._compute(node, sorted(parent_set))
        self.cache[key] = value
        return value

    def add_scores(self, node: int, parents: frozenset[int], candidates: list[int]) -> list[float]:
        """Local scores of ``node`` with ``parents | {u}`` for each ``u`` in ``candidates``.

        The misses of the cache are counted together: one bincount over the stacked family
        codes of all candidates (segment per candidate), which is what makes the first
        iterations of the search (every node x every possible parent) cheap.
        """
        misses = [u for u in candidates if (node, parents | {u}) not in self.cache]
        # In chunks, so the stacked codes stay a few MB however many rows there are (each
        # candidate's segment is counted alone: the same floats as one batch).
        chunk = max(1, _MAX_STACKED_CODES // self.n_rows)
        for start in range(0, len(misses), chunk):
            self._batch(node, parents, misses[start:start + chunk])
        return [self.cache[(node, parents | {u})] for u in candidates]

    def _batch(self, node: int, parents: frozenset[int], misses: list[int]) -> None:
        r = self.cards[node]
        ordered = sorted(parents)
        if ordered:
            config, radix = combined_code(
                [self.columns[p] for p in ordered], [self.cards[p] for p in ordered]
            )
        else:
            config, radix = np.zeros(self.n_rows, dtype=np.int64), 1
        cards = np.array([self.cards[u] for u in misses], dtype=np.int64)
        sizes = radix * cards * r
        if int(sizes.sum()) > _MAX_DENSE_CELLS:
            for u in misses:
                self.score(node, parents | {u})
            return
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        stacked = self.matrix[misses]
        family = (config[None, :] * cards[:, None] + stacked) * r + self.columns[node][None, :]
        family += starts[:, None]
        counts = np.bincount(family.ravel(), minlength=int(sizes.sum()))
        # Segments start at multiples of r, so family // r indexes the parent configurations.
        config_counts = counts.reshape(-1, r).sum(axis=1)
        fam_term = np.add.reduceat(self.xlogx[counts], starts)
        cfg_term = np.add.reduceat(self.xlogx[config_counts], starts // r)
        q = 1
        for p in ordered:
            q *= self.cards[p]
        for i, u in enumerate(misses):
            log_lik = float(fam_term[i] - cfg_term[i])
            penalty = self.half_log_n * float((r - 1) * q * self.cards[u])
            self.cache[(node, parents | {u})] = -log_lik + penalty

    def _compute(self, node: int, parents: list[int]) -> float:
        r = self.cards[node]
        child = self.columns[node]
        q = 1
        for p in parents:
            q *= self.cards[p]
        if parents:
            config, radix = combined_code(
                [self.columns[p] for p in parents], [self.cards[p] for p in parents]
            )
            if radix * r > _MAX_DENSE_CELLS:
                _, config = np.unique(config, return_inverse=True)
                config = config.ravel()
                radix = int(config.max()) + 1
            counts = np.bincount(config * r + child, minlength=radix * r).reshape(radix, r)
            log_lik = float(self.xlogx[counts].sum() - self.xlogx[counts.sum(axis=1)].sum())
        else:
            counts1 = np.bincount(child, minlength=r)
            log_lik = float(self.xlogx[counts1].sum()) - float(self.xlogx[self.n_rows])
        # Python ints keep q exact however many parents; the penalty uses declared cardinalities.
        return -log_lik + self.half_log_n * float((r - 1) * q)


def _check_parents(data: DiscreteData, node: str, parents: Iterable[str]) -> list[int]:
    index = data.index(node)
    if isinstance(parents, str | bytes):  # "XY" would be the parents "X" and "Y"
        raise ValueError(f"parents = {parents!r}: must be a sequence of column names, e.g. "
                         f"[{parents!r}], not a string")
    parent_list = list(parents)
    parent_idx = [data.index(p) for p in parent_list]
    if index in parent_idx:
        raise ValueError(f"node {node!r} cannot be its own parent; parents {parent_list!r}")
    if len(set(parent_idx)) != len(parent_idx):
        raise ValueError(f"parents of {node!r} must be distinct, got {parent_list!r}")
    return parent_idx


def local_score(data: DiscreteData, node: str, parents: Iterable[str] = ()) -> float:
    """Return the local MDL score of ``node`` with the given parents.

    ``-sum_jk N_ijk ln(N_ijk / N_ij) + ((r_i - 1) q_i / 2) ln N``, with ``r_i`` the declared
    cardinality of the node and ``q_i`` the product of its parents' declared cardinalities.

    Parameters
    ----------
    data : DiscreteData
        The table; must have at least one row.
    node : str
        The child column.
    parents : iterable of str, optional
        Its parent columns.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Unknown columns, the node among its parents, duplicate parents, or no rows.

    Examples
    --------
    >>> import math
    >>> d = DiscreteData.from_columns({"A": [0, 0, 1, 1]})
    >>> math.isclose(local_score(d, "A"), -4 * math.log(0.5) + 0.5 * math.log(4))
    True
    """
    parent_idx = _check_parents(data, node, parents)
    return LocalScorer(data).score(data.index(node), parent_idx)


def check_dag(data: DiscreteData, dag: nx.DiGraph) -> None:
    """Raise ValueError unless ``dag`` is a DiGraph, acyclic, over columns of ``data``."""
    if not isinstance(dag, nx.DiGraph):
        raise ValueError(f"dag must be a networkx.DiGraph, got {type(dag)!r}")
    unknown = [n for n in dag.nodes if n not in data.names]
    if unknown:
        raise ValueError(
            f"dag has nodes {unknown!r} that are not columns; the columns are {list(data.names)!r}"
        )
    if not nx.is_directed_acyclic_graph(dag):
        raise ValueError(f"dag must be acyclic; it has the cycle {nx.find_cycle(dag)!r}")


def mdl_score(data: DiscreteData, dag: nx.DiGraph) -> float:
    """Return the MDL score (paper eq. 3, natural logs) of ``dag`` on ``data``; lower is better.

    Parameters
    ----------
    data : DiscreteData
        The table; must have at least one row.
    dag : networkx.DiGraph
        An acyclic graph whose nodes are column names; columns missing from it are parentless.

    Returns
    -------
    float
        ``-ln P(D | MLE CPTs) + (d / 2) ln N``, equal to minus the BIC score.

    Raises
    ------
    ValueError
        If ``dag`` is not an acyclic DiGraph over the columns, or ``data`` has no rows.

    Examples
    --------
    >>> import networkx as nx
    >>> d = DiscreteData.from_columns({"A": [0, 0, 1, 1], "B": [0, 0, 1, 1]})
    >>> empty, linked = nx.DiGraph(), nx.DiGraph([("A", "B")])
    >>> mdl_score(d, linked) < mdl_score(d, empty)
    True
    """
    check_dag(data, dag)
    scorer = LocalScorer(data)
    total = 0.0
    for j, name in enumerate(data.names):
        parents = [data.index(p) for p in dag.predecessors(name)] if name in dag else []
        total += scorer.score(j, parents)
    return total
