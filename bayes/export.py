"""The network out: a learned DAG with its maximum-likelihood CPTs as BIF text, as JSON, or as a
fitted pgmpy model (pgmpy is imported only by :func:`to_pgmpy`).

The CPTs are those :func:`bayes.query` uses (relative frequencies; a parent configuration
never seen in the data gets the uniform distribution), so another tool that reads the file
gives the same probabilities. Every column of the data is a node, parentless when it is not in
the DAG; parents are listed in column order.
"""

from __future__ import annotations

import itertools
import json
import math
import re
import warnings
from collections.abc import Hashable, Iterator, Sequence
from typing import Any

import networkx as nx
import numpy as np

from bayes.data import DiscreteData
from bayes.inference import CptCache
from bayes.score import check_dag

__all__ = ["bif_names", "to_bif", "to_json", "to_pgmpy"]

#: The version of the JSON layout written by :func:`to_json`.
JSON_VERSION = 1

_NOT_BIF = re.compile(r"[^A-Za-z0-9_-]")
# Words of the BIF grammar; a name equal to one (in any case) gets a trailing "_".
_RESERVED = frozenset(
    {"network", "variable", "probability", "property", "type", "discrete", "table", "default"}
)
# The network's own name: pgmpy's reader finds blocks by the words "variable" and
# "probability" anywhere outside a block, so they must not occur in it.
_NETWORK_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _bif_word(value: Hashable) -> str:
    word = _NOT_BIF.sub("_", str(value))
    if word == "" or word[0] == "-":
        word = "_" + word
    if word.lower() in _RESERVED:
        word += "_"
    return word


def bif_names(values: Sequence[Hashable]) -> list[str]:
    """The BIF spelling of node names or of one node's states, in order.

    Every character outside ``A-Z a-z 0-9 _ -`` becomes ``_`` (``str`` of the value first),
    a leading ``-`` or an empty name gets a leading ``_``, and a BIF keyword (``table``,
    ``variable``, ...) a trailing ``_``. Names that then coincide, ignoring case (some readers,
    pgmpy's among them, match node names without case), get ``_2``, ``_3``, ... in order. So
    every name is a plain BIF word, never quoted (pgmpy's reader drops quotes and cuts names
    at ``,`` ``)`` ``}`` and ``//``); a name may start with a digit, as in pgmpy's own BIF
    files. :func:`to_json` keeps the original names in the same order, so the i-th BIF state
    of a node is its i-th original state.

    Examples
    --------
    >>> bif_names(["walk_N", "ps+bn", "a b", "A_B", "table", -1, None])
    ['walk_N', 'ps_bn', 'a_b', 'A_B_2', 'table_', '_-1', 'None']
    """
    result: list[str] = []
    used: set[str] = set()
    for value in values:
        base = _bif_word(value)
        word, k = base, 2
        while word.lower() in used:
            word, k = f"{base}_{k}", k + 1
        used.add(word.lower())
        result.append(word)
    return result


def _cpts(dag: nx.DiGraph, data: DiscreteData) -> Iterator[tuple[int, list[int], np.ndarray]]:
    """Per column in order: its index, its parents' indices (column order) and its CPT with
    axes (parents..., node)."""
    check_dag(data, dag)
    if data.n_rows == 0:
        raise ValueError("data has no rows; the CPTs cannot be fitted")
    cache = CptCache(dag, data)
    for node in range(len(data.names)):
        variables, table = cache.cpt(node)
        yield node, list(variables[:-1]), table


def _configurations(table: np.ndarray) -> Iterator[tuple[tuple[int, ...], np.ndarray]]:
    """(parent codes, distribution) for every parent configuration, the first parent slowest."""
    for config in itertools.product(*(range(n) for n in table.shape[:-1])):
        yield config, table[config]


def _numbers(values: np.ndarray) -> str:
    # repr of a float round-trips exactly, so a reader gets the very probabilities of query.
    return ", ".join(repr(float(p)) for p in values)


def to_bif(dag: nx.DiGraph, data: DiscreteData, *, name: str = "pursuit_bn") -> str:
    """Return the network ``dag`` with its CPTs fitted on ``data`` as BIF text.

    Standard BIF: a ``network`` block, one ``variable`` block per column (``type discrete``
    with its states) and one ``probability`` block per column, a ``table`` for a parentless
    node and one ``(parent values) p1, ..., pr;`` line per parent configuration otherwise.
    Node and state names are spelled by :func:`bif_names`.

    Parameters
    ----------
    dag : networkx.DiGraph
        An acyclic graph over column names (e.g. from :func:`bayes.learn_structure`).
    data : DiscreteData
        The table the maximum-likelihood CPTs are fitted on; at least one row.
    name : str, optional
        The network's name: a letter or ``_``, then letters, digits and ``_``, and not
        containing ``variable`` or ``probability``.

    Returns
    -------
    str
        The BIF document, ``\\n`` line ends, ending in a newline.

    Raises
    ------
    ValueError
        A cyclic graph or one over unknown columns, data without rows, or a bad ``name``.

    Examples
    --------
    >>> import networkx as nx
    >>> d = DiscreteData.from_columns({"A": ["x", "x", "y", "y"], "R": ["no", "yes", "yes", "yes"]})
    >>> print(to_bif(nx.DiGraph([("A", "R")]), d), end="")
    network pursuit_bn {
    }
    variable A {
      type discrete [ 2 ] { x, y };
    }
    variable R {
      type discrete [ 2 ] { no, yes };
    }
    probability ( A ) {
      table 0.5, 0.5;
    }
    probability ( R | A ) {
      (x) 0.5, 0.5;
      (y) 0.0, 1.0;
    }
    """
    lowered = name.lower() if isinstance(name, str) else ""
    if (
        not isinstance(name, str)
        or _NETWORK_NAME.fullmatch(name) is None
        or "variable" in lowered
        or "probability" in lowered
    ):
        raise ValueError(
            f"name = {name!r}: must be a letter or _, then letters, digits or _, without the "
            "words 'variable' and 'probability'"
        )
    cpts = list(_cpts(dag, data))
    nodes = bif_names(data.names)
    states = [bif_names(s) for s in data.states]
    lines = [f"network {name} {{", "}"]
    for word, node_states in zip(nodes, states, strict=True):
        lines += [
            f"variable {word} {{",
            f"  type discrete [ {len(node_states)} ] {{ {', '.join(node_states)} }};",
            "}",
        ]
    for node, parents, table in cpts:
        if not parents:
            lines += [f"probability ( {nodes[node]} ) {{", f"  table {_numbers(table)};", "}"]
            continue
        given = ", ".join(nodes[p] for p in parents)
        lines.append(f"probability ( {nodes[node]} | {given} ) {{")
        for config, distribution in _configurations(table):
            values = ", ".join(states[p][k] for p, k in zip(parents, config, strict=True))
            lines.append(f"  ({values}) {_numbers(distribution)};")
        lines.append("}")
    return "\n".join(lines) + "\n"


def _json_value(value: Hashable) -> Any:
    """A state as a JSON scalar: str, int, bool, None and finite floats as they are (numpy
    scalars as their Python value), anything else as its ``str``."""
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, str | bool | int):
        return value
    if isinstance(value, float) and math.isfinite(value):
        return value
    return str(value)


def to_json(dag: nx.DiGraph, data: DiscreteData) -> str:
    """Return the network ``dag`` with its CPTs fitted on ``data`` as a JSON document.

    The document is an object: ``format`` (``"pursuit-bn network"``), ``version`` (1),
    ``n_rows`` (the rows the CPTs were fitted on), ``nodes`` and ``edges``. Each node, in
    column order, has its ``name``, its ``states`` (original values, as JSON scalars; any
    other value as its ``str``), its ``parents`` (column order) and its ``cpt``: one entry
    ``{"given": [a value per parent], "p": [a probability per state]}`` per parent
    configuration, the first parent varying slowest (one entry with ``given = []`` for a
    parentless node). ``edges`` lists ``[parent, child]`` pairs in column order.

    Parameters
    ----------
    dag : networkx.DiGraph
        An acyclic graph over column names.
    data : DiscreteData
        The table the maximum-likelihood CPTs are fitted on; at least one row.

    Returns
    -------
    str
        JSON with one line per node and per CPT row, ending in a newline; the same bytes for
        the same network and data.

    Raises
    ------
    ValueError
        A cyclic graph or one over unknown columns, or data without rows.

    Examples
    --------
    >>> import json, networkx as nx
    >>> d = DiscreteData.from_columns({"A": [0, 0, 1, 1], "R": ["n", "p", "p", "p"]})
    >>> doc = json.loads(to_json(nx.DiGraph([("A", "R")]), d))
    >>> doc["edges"], doc["nodes"][1]["parents"], doc["nodes"][1]["cpt"]
    ([['A', 'R']], ['A'], [{'given': [0], 'p': [0.5, 0.5]}, {'given': [1], 'p': [0.0, 1.0]}])
    """
    def dumps(value: Any) -> str:
        return json.dumps(value, ensure_ascii=False, allow_nan=False)

    # Laid out by hand: one line per node's header and per CPT row, so a person can read it
    # (json.dumps' indent puts every number on a line of its own).
    blocks = []
    for node, parents, table in _cpts(dag, data):
        header = {
            "name": data.names[node],
            "states": [_json_value(s) for s in data.states[node]],
            "parents": [data.names[p] for p in parents],
        }
        rows = [
            dumps(
                {
                    "given": [
                        _json_value(data.states[p][k])
                        for p, k in zip(parents, config, strict=True)
                    ],
                    "p": [float(p) for p in distribution],
                }
            )
            for config, distribution in _configurations(table)
        ]
        cpt = ",\n".join(f"    {row}" for row in rows)
        blocks.append(f'  {dumps(header)[:-1]}, "cpt": [\n{cpt}\n  ]}}')
    edges = sorted((data.index(u), data.index(v)) for u, v in dag.edges)
    lines = [
        "{",
        f' "format": "pursuit-bn network", "version": {JSON_VERSION}, "n_rows": {data.n_rows},',
        ' "nodes": [',
        ",\n".join(blocks),
        " ],",
        f' "edges": {dumps([[data.names[u], data.names[v]] for u, v in edges])}',
        "}",
    ]
    return "\n".join(lines) + "\n"


def to_pgmpy(dag: nx.DiGraph, data: DiscreteData) -> Any:
    """Return the network as a fitted ``pgmpy.models.DiscreteBayesianNetwork``.

    pgmpy (an optional extra: ``pip install "pursuit-bn[bn]"``) is imported here only. The
    model has every column as a node and one ``TabularCPD`` per node holding the CPT of
    :func:`bayes.query`, with the original values as state names; pgmpy's inference on it
    gives :func:`bayes.query`'s probabilities.

    Parameters
    ----------
    dag : networkx.DiGraph
        An acyclic graph over column names.
    data : DiscreteData
        The table the maximum-likelihood CPTs are fitted on; at least one row.

    Returns
    -------
    pgmpy.models.DiscreteBayesianNetwork

    Raises
    ------
    ImportError
        pgmpy is not installed.
    ValueError
        A cyclic graph or one over unknown columns, or data without rows.

    Examples
    --------
    >>> import networkx as nx
    >>> d = DiscreteData.from_columns({"A": [0, 0, 1, 1], "R": ["n", "p", "p", "p"]})
    >>> model = to_pgmpy(nx.DiGraph([("A", "R")]), d)
    >>> sorted(model.edges()), model.get_cpds("R").get_values().tolist()
    ([('A', 'R')], [[0.5, 0.0], [0.5, 1.0]])
    """
    cpts = list(_cpts(dag, data))
    try:
        with warnings.catch_warnings():
            # pgmpy's own deprecations at import time are not the caller's business.
            warnings.simplefilter("ignore", FutureWarning)
            from pgmpy.factors.discrete import TabularCPD
            from pgmpy.models import DiscreteBayesianNetwork
    except ImportError as error:
        raise ImportError(
            f"to_pgmpy needs pgmpy: pip install 'pursuit-bn[bn]' ({error})"
        ) from error
    names = data.names
    model = DiscreteBayesianNetwork()
    model.add_nodes_from(names)
    model.add_edges_from(
        (names[p], names[node]) for node, parents, _ in cpts for p in parents
    )
    for node, parents, table in cpts:
        r = data.cardinalities[node]
        model.add_cpds(
            TabularCPD(
                variable=names[node],
                variable_card=r,
                values=table.reshape(-1, r).T,
                evidence=[names[p] for p in parents] or None,
                evidence_card=[data.cardinalities[p] for p in parents] or None,
                state_names={names[v]: list(data.states[v]) for v in [*parents, node]},
            )
        )
    model.check_model()
    return model
