"""Tests of bayes.score: the MDL score against hand computation and an independent -BIC."""

import math
from collections import Counter
from itertools import product

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bayes import DiscreteData, local_score, mdl_score
from bayes.score import LocalScorer


def test_hand_computed_three_node_example() -> None:
    # A -> B, C alone; N = 4 rows. A, B binary; C declared with 3 states.
    d = DiscreteData.from_columns({"A": [0, 0, 1, 1], "B": [0, 0, 0, 1], "C": [0, 1, 2, 2]})
    # -log-likelihood: A: 4 * ln 2; B | A=0: 0 (both 0); B | A=1: 2 * ln 2;
    # C: -(ln 1/4 + ln 1/4 + 2 ln 1/2) = 4 ln 2 + 2 ln 2.
    neg_log_lik = 4 * math.log(2) + 2 * math.log(2) + (2 * math.log(4) + 2 * math.log(2))
    # d = (2-1)*1 + (2-1)*2 + (3-1)*1 = 5 free parameters.
    expected = neg_log_lik + 5 / 2 * math.log(4)
    assert mdl_score(d, nx.DiGraph([("A", "B")])) == pytest.approx(expected, abs=1e-12)
    # The empty graph: B has 1 one and 3 zeros.
    neg_b = -(3 * math.log(3 / 4) + math.log(1 / 4))
    empty = 4 * math.log(2) + neg_b + 6 * math.log(2) + 4 / 2 * math.log(4)
    assert mdl_score(d, nx.DiGraph()) == pytest.approx(empty, abs=1e-12)
    assert local_score(d, "B", ["A"]) == pytest.approx(2 * math.log(2) + math.log(4), abs=1e-12)


def _bic_by_loops(columns: dict[str, list[int]], cards: dict[str, int], dag: nx.DiGraph) -> float:
    """BIC as pgmpy defines it, written with plain loops and dicts."""
    n = len(next(iter(columns.values())))
    total = 0.0
    for node in columns:
        parents = sorted(dag.predecessors(node)) if node in dag else []
        family = Counter()
        config = Counter()
        for row in range(n):
            pa = tuple(columns[p][row] for p in parents)
            family[(pa, columns[node][row])] += 1
            config[pa] += 1
        log_lik = sum(c * math.log(c / config[pa]) for (pa, _), c in family.items())
        q = math.prod(cards[p] for p in parents)
        total += log_lik - 0.5 * math.log(n) * (cards[node] - 1) * q
    return total


@pytest.mark.parametrize("seed", range(8))
def test_equals_minus_bic_on_random_data(seed: int) -> None:
    rng = np.random.default_rng(seed)
    names = ["A", "B", "C", "D", "E"]
    cards = {name: int(rng.integers(2, 5)) for name in names}
    n = int(rng.integers(20, 300))
    columns = {name: rng.integers(0, cards[name], size=n).tolist() for name in names}
    # Make some columns depend on others so the likelihood terms are not trivial.
    columns["C"] = [
        (a + b) % cards["C"] if rng.random() < 0.7 else c
        for a, b, c in zip(columns["A"], columns["B"], columns["C"], strict=True)
    ]
    d = DiscreteData.from_columns(columns, states={k: range(c) for k, c in cards.items()})
    dag = nx.gnp_random_graph(5, 0.5, seed=seed, directed=True)
    dag = nx.DiGraph((names[u], names[v]) for u, v in dag.edges if u < v)
    assert mdl_score(d, dag) == pytest.approx(-_bic_by_loops(columns, cards, dag), rel=1e-12)


def test_unseen_declared_states_change_only_the_parameter_term() -> None:
    rng = np.random.default_rng(1)
    a = rng.choice(["a0", "a1", "none"], size=200).tolist()
    b = [x if rng.random() < 0.8 else "none" for x in a]
    declared = [f"a{k}" for k in range(17)] + ["none"]
    plain = DiscreteData.from_columns({"A": a, "B": b})
    full = DiscreteData.from_columns({"A": a, "B": b}, states={"A": declared, "B": declared})
    half_log_n = 0.5 * math.log(200)
    # Child B: (18 - 1) * 1 vs (3 - 1) * 1 parameters, same likelihood.
    diff = local_score(full, "B") - local_score(plain, "B")
    assert diff == pytest.approx(half_log_n * (17 - 2), abs=1e-9)
    # B given A: (18 - 1) * 18 vs (3 - 1) * 3.
    diff = local_score(full, "B", ["A"]) - local_score(plain, "B", ["A"])
    assert diff == pytest.approx(half_log_n * (17 * 18 - 2 * 3), abs=1e-9)
    g = nx.DiGraph([("A", "B")])
    diff = mdl_score(full, g) - mdl_score(plain, g)
    assert diff == pytest.approx(half_log_n * (17 * 18 - 2 * 3 + 17 - 2), abs=1e-9)


def test_many_parents_do_not_overflow() -> None:
    # 12 parents of 18 states: q = 18**12 overflows nothing, counts use observed configs.
    rng = np.random.default_rng(0)
    names = [f"X{i}" for i in range(13)]
    columns = {n: rng.integers(0, 18, size=50).tolist() for n in names}
    d = DiscreteData.from_columns(columns, states={n: range(18) for n in names})
    score = local_score(d, "X0", names[1:])
    # Every row has its own parent configuration: the likelihood is 1.
    assert score == pytest.approx(0.5 * math.log(50) * 17 * 18**12, rel=1e-12)


def test_parentless_columns_missing_from_graph() -> None:
    d = DiscreteData.from_columns({"A": [0, 1, 1], "B": [1, 1, 0]})
    assert mdl_score(d, nx.DiGraph()) == pytest.approx(local_score(d, "A") + local_score(d, "B"))


@pytest.mark.parametrize(
    ("dag", "message"),
    [
        (nx.DiGraph([("A", "Z")]), "not columns"),
        (nx.DiGraph([("A", "B"), ("B", "A")]), "acyclic"),
        (nx.Graph([("A", "B")]), "DiGraph"),
    ],
)
def test_invalid_graphs_raise(dag: nx.DiGraph, message: str) -> None:
    d = DiscreteData.from_columns({"A": [0, 1], "B": [0, 1]})
    with pytest.raises(ValueError, match=message):
        mdl_score(d, dag)


def test_invalid_local_score_arguments_raise() -> None:
    d = DiscreteData.from_columns({"A": [0, 1], "B": [0, 1]})
    with pytest.raises(ValueError, match="unknown node 'C'"):
        local_score(d, "A", ["C"])
    with pytest.raises(ValueError, match="own parent"):
        local_score(d, "A", ["A"])
    with pytest.raises(ValueError, match="distinct"):
        local_score(d, "A", ["B", "B"])
    empty = DiscreteData.from_columns({"A": []}, states={"A": [0, 1]})
    with pytest.raises(ValueError, match="no rows"):
        local_score(empty, "A")


def test_score_is_the_same_for_any_parent_order() -> None:
    rng = np.random.default_rng(3)
    cols = {k: rng.integers(0, 3, size=100).tolist() for k in "ABC"}
    d = DiscreteData.from_columns(cols)
    scores = {local_score(d, "A", list(p)) for p in product("BC", repeat=2) if p[0] != p[1]}
    assert max(scores) - min(scores) < 1e-9


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_rows=st.integers(1, 60),
    n_parents=st.integers(0, 3),
)
def test_batched_add_scores_equal_single_local_scores(
    seed: int, n_rows: int, n_parents: int
) -> None:
    # The search scores all candidate parents of a node in one bincount; it must agree with
    # the plain one-family computation.
    rng = np.random.default_rng(seed)
    names = [f"V{i}" for i in range(6)]
    cards = {n: int(rng.integers(1, 5)) for n in names}
    columns = {n: rng.integers(0, cards[n], size=n_rows).tolist() for n in names}
    data = DiscreteData.from_columns(columns, states={n: range(c) for n, c in cards.items()})
    scorer = LocalScorer(data)
    parents = frozenset(range(1, 1 + n_parents))
    candidates = [u for u in range(1, 6) if u not in parents]
    batched = scorer.add_scores(0, parents, candidates)
    for u, value in zip(candidates, batched, strict=True):
        single = local_score(data, "V0", [names[p] for p in sorted(parents | {u})])
        assert value == pytest.approx(single, rel=1e-12, abs=1e-9)
