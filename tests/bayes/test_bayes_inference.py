"""Tests of bayes.inference: variable elimination against brute-force enumeration of the joint."""

import math
from collections import Counter
from itertools import product

import networkx as nx
import numpy as np
import pytest

from bayes import DiscreteData, query


def brute_force_posterior(
    dag: nx.DiGraph, data: DiscreteData, target: str, evidence: dict[str, object]
) -> dict[object, float]:
    """Sum the full joint (product of loop-counted MLE CPTs) over every state combination."""
    names = data.names
    rows = [tuple(data.states[j][c] for j, c in enumerate(r)) for r in data.codes.tolist()]

    def parents(node: str) -> list[str]:
        return sorted(dag.predecessors(node)) if node in dag else []

    family: dict[str, Counter] = {}
    config: dict[str, Counter] = {}
    for node in names:
        j = names.index(node)
        idx = [names.index(p) for p in parents(node)]
        family[node] = Counter((tuple(r[i] for i in idx), r[j]) for r in rows)
        config[node] = Counter(tuple(r[i] for i in idx) for r in rows)

    def cpt(node: str, value: object, assignment: dict[str, object]) -> float:
        pa = tuple(assignment[p] for p in parents(node))
        if config[node][pa] == 0:
            return 1.0 / len(data.states[names.index(node)])
        return family[node][(pa, value)] / config[node][pa]

    posterior = dict.fromkeys(data.states[names.index(target)], 0.0)
    for values in product(*data.states):
        assignment = dict(zip(names, values, strict=True))
        if any(assignment[k] != v for k, v in evidence.items()):
            continue
        posterior[assignment[target]] += math.prod(cpt(n, assignment[n], assignment) for n in names)
    total = sum(posterior.values())
    return {k: v / total for k, v in posterior.items()}


def random_case(seed: int) -> tuple[nx.DiGraph, DiscreteData]:
    rng = np.random.default_rng(seed)
    names = ["A", "B", "C", "D", "E"][: int(rng.integers(3, 6))]
    # Declared states beyond the observed ones give unseen parent configurations.
    cards = {n: int(rng.integers(2, 4)) for n in names}
    observed = {n: max(1, cards[n] - int(rng.integers(0, 2))) for n in names}
    n_rows = int(rng.integers(8, 40))
    columns = {n: rng.integers(0, observed[n], size=n_rows).tolist() for n in names}
    dag = nx.DiGraph()
    dag.add_nodes_from(names)
    for i, j in product(range(len(names)), repeat=2):
        if i < j and rng.random() < 0.5:
            dag.add_edge(names[i], names[j])
    states = {n: list(range(cards[n])) for n in names}
    return dag, DiscreteData.from_columns(columns, states=states)


@pytest.mark.parametrize("seed", range(30))
def test_query_equals_brute_force(seed: int) -> None:
    dag, data = random_case(seed)
    rng = np.random.default_rng(1000 + seed)
    names = list(data.names)
    for _ in range(4):
        target = names[int(rng.integers(len(names)))]
        others = [n for n in names if n != target]
        chosen = [n for n in others if rng.random() < 0.4]
        # Evidence values taken from a data row, so the evidence has positive probability.
        row = data.codes[int(rng.integers(data.n_rows))]
        evidence = {n: data.states[data.index(n)][row[data.index(n)]] for n in chosen}
        got = query(dag, data, target, evidence)
        expected = brute_force_posterior(dag, data, target, evidence)
        assert list(got) == list(expected)
        for k in expected:
            assert got[k] == pytest.approx(expected[k], abs=1e-12)


def test_unseen_parent_configuration_is_uniform() -> None:
    # A and B are parentless and each value is seen, but the configuration (A=0, B=1) never is:
    # it has probability 1/4 under the network and C's CPT there is uniform over 3 states.
    data = DiscreteData.from_columns(
        {"A": [0, 0, 1, 1], "B": [0, 0, 1, 1], "C": ["x", "x", "y", "x"]},
        states={"C": ["x", "y", "z"]},
    )
    dag = nx.DiGraph([("A", "C"), ("B", "C")])
    third = 1 / 3
    assert query(dag, data, "C", {"A": 0, "B": 1}) == pytest.approx(
        {"x": third, "y": third, "z": third}, abs=1e-15
    )
    assert query(dag, data, "C", {"A": 1, "B": 1}) == {"x": 0.5, "y": 0.5, "z": 0.0}
    # Marginal: 1/4 each configuration; (0,0) -> x, (1,1) -> x|y, (0,1), (1,0) -> uniform.
    expected = {"x": (1 + 0.5 + 2 * third) / 4, "y": (0.5 + 2 * third) / 4, "z": 2 * third / 4}
    assert query(dag, data, "C") == pytest.approx(expected, abs=1e-12)
    assert query(dag, data, "C") == pytest.approx(brute_force_posterior(dag, data, "C", {}))
    # A declared but never seen value has probability zero, so it cannot be evidence.
    declared = DiscreteData.from_columns({"A": [0, 1], "B": [0, 1]}, states={"A": [0, 1, 2]})
    with pytest.raises(ValueError, match="probability zero"):
        query(nx.DiGraph([("A", "B")]), declared, "B", {"A": 2})


def test_evidence_on_a_descendant() -> None:
    # A -> B -> C; evidence on C informs A through B.
    data = DiscreteData.from_columns(
        {"A": [0, 0, 0, 1, 1, 1], "B": [0, 0, 1, 1, 1, 0], "C": [0, 1, 1, 1, 1, 0]}
    )
    dag = nx.DiGraph([("A", "B"), ("B", "C")])
    got = query(dag, data, "A", {"C": 1})
    expected = brute_force_posterior(dag, data, "A", {"C": 1})
    assert got == pytest.approx(expected, abs=1e-12)
    assert got[1] > 0.5


def test_nodes_outside_the_graph_are_independent() -> None:
    data = DiscreteData.from_columns({"A": [0, 0, 1, 1], "B": [0, 1, 1, 1]})
    assert query(nx.DiGraph(), data, "B", {"A": 0}) == {0: 0.25, 1: 0.75}


def test_invalid_queries_raise() -> None:
    data = DiscreteData.from_columns({"A": [0, 0, 1], "B": [0, 1, 1]})
    dag = nx.DiGraph([("A", "B")])
    with pytest.raises(ValueError, match="unknown target node 'Z'"):
        query(dag, data, "Z", {})
    with pytest.raises(ValueError, match="unknown evidence node 'Z'"):
        query(dag, data, "A", {"Z": 0})
    with pytest.raises(ValueError, match="value 7 is not a state of node 'B'"):
        query(dag, data, "A", {"B": 7})
    with pytest.raises(ValueError, match="cannot also be evidence"):
        query(dag, data, "A", {"A": 0})
    with pytest.raises(ValueError, match="acyclic"):
        query(nx.DiGraph([("A", "B"), ("B", "A")]), data, "A", {})
    with pytest.raises(ValueError, match="mapping"):
        query(dag, data, "A", [("B", 0)])  # type: ignore[arg-type]
    zero = DiscreteData.from_columns({"A": [0, 1], "B": [0, 1], "C": [0, 0]})
    with pytest.raises(ValueError, match="probability zero"):
        query(dag, zero, "C", {"A": 0, "B": 1})
