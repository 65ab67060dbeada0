"""Tests of bayes.search: hill climbing against exhaustive DAG enumeration, planted edges."""

from functools import cache
from itertools import combinations, product

import networkx as nx
import numpy as np
import pytest

from bayes import DiscreteData, SearchParams, learn_structure, local_score, mdl_score


@cache
def all_dags(n: int) -> np.ndarray:
    """Every DAG on n nodes as an array (n_dags, n) of parent-set bitmasks.

    Each unordered pair is absent, forward or backward (no 2-cycles); keep the acyclic ones.
    """
    pairs = list(combinations(range(n), 2))
    dags = []
    for choice in product((0, 1, 2), repeat=len(pairs)):
        parents = [0] * n
        for (a, b), c in zip(pairs, choice, strict=True):
            if c == 1:
                parents[b] |= 1 << a
            elif c == 2:
                parents[a] |= 1 << b
        # Acyclic iff nodes can be removed one by one, each with no remaining parent.
        left = (1 << n) - 1
        while left:
            free = [v for v in range(n) if left >> v & 1 and not parents[v] & left]
            if not free:
                break
            for v in free:
                left &= ~(1 << v)
        if not left:
            dags.append(parents)
    return np.array(dags, dtype=np.int64)


def test_enumerator_counts_match_the_known_dag_numbers() -> None:
    # OEIS A003024: 1, 3, 25, 543, 29281 labelled DAGs.
    assert [len(all_dags(n)) for n in range(1, 6)] == [1, 3, 25, 543, 29281]


def exhaustive_optimum(data: DiscreteData) -> float:
    n = len(data.names)
    table = np.empty((n, 1 << n))
    for v in range(n):
        for mask in range(1 << n):
            if mask >> v & 1:
                table[v, mask] = np.inf
                continue
            parents = [data.names[u] for u in range(n) if mask >> u & 1]
            table[v, mask] = local_score(data, data.names[v], parents)
    dags = all_dags(n)
    return float(table[np.arange(n), dags].sum(axis=1).min())


def random_network_data(seed: int, n_nodes: int) -> DiscreteData:
    """Samples of a random DAG with random CPTs; small cardinalities, a few hundred rows."""
    rng = np.random.default_rng(seed)
    cards = rng.integers(2, 4, size=n_nodes)
    n_rows = int(rng.integers(150, 400))
    order = rng.permutation(n_nodes)
    columns: dict[str, np.ndarray] = {}
    for pos, v in enumerate(order):
        earlier = [int(u) for u in order[:pos]]
        parents = [u for u in earlier if rng.random() < 0.4][:2]
        config = np.zeros(n_rows, dtype=np.int64)
        for u in parents:
            config = config * cards[u] + columns[f"V{u}"]
        q = int(np.prod([cards[u] for u in parents])) if parents else 1
        cpt = rng.dirichlet(np.full(cards[v], 0.5), size=q)
        cumulative = cpt.cumsum(axis=1)[config]
        columns[f"V{v}"] = (rng.random(n_rows)[:, None] > cumulative).sum(axis=1)
    names = [f"V{v}" for v in range(n_nodes)]
    return DiscreteData.from_columns(
        {k: columns[k].tolist() for k in names},
        states={k: range(int(cards[int(k[1:])])) for k in names},
    )


@pytest.mark.parametrize("n_nodes", [3, 4, 5])
def test_never_beats_and_mostly_finds_the_exhaustive_optimum(n_nodes: int) -> None:
    hits = 0
    seeds = range(10)
    for seed in seeds:
        data = random_network_data(100 * n_nodes + seed, n_nodes)
        optimum = exhaustive_optimum(data)
        found = mdl_score(data, learn_structure(data, seed=seed))
        assert found >= optimum - 1e-9
        hits += found <= optimum + 1e-9
    assert hits >= 7, f"hill climbing found the optimum on {hits} of {len(seeds)} data sets"


def test_planted_chain_skeleton_is_recovered() -> None:
    rng = np.random.default_rng(7)
    n = 1000
    a = rng.integers(0, 3, size=n)
    b = np.where(rng.random(n) < 0.85, a, rng.integers(0, 3, size=n))
    c = np.where(rng.random(n) < 0.85, (b + 1) % 3, rng.integers(0, 3, size=n))
    d = rng.integers(0, 3, size=n)
    data = DiscreteData.from_columns(
        {"A": a.tolist(), "B": b.tolist(), "C": c.tolist(), "D": d.tolist()}
    )
    dag = learn_structure(data)
    skeleton = {frozenset(e) for e in dag.edges}
    assert skeleton == {frozenset("AB"), frozenset("BC")}


def test_result_has_every_column_with_states_and_is_acyclic() -> None:
    data = random_network_data(3, 5)
    dag = learn_structure(data)
    assert list(dag.nodes) == list(data.names)
    assert [dag.nodes[n]["states"] for n in dag.nodes] == list(data.states)
    assert nx.is_directed_acyclic_graph(dag)
    assert mdl_score(data, dag) <= mdl_score(data, nx.DiGraph()) + 1e-9


def test_same_data_and_seed_give_the_same_edges() -> None:
    for seed in range(5):
        data = random_network_data(seed, 5)
        first = learn_structure(data, seed=seed)
        again = learn_structure(data, seed=seed)
        assert list(first.edges) == list(again.edges)


def test_seed_only_breaks_ties() -> None:
    # A and B are copies: A -> B and B -> A score the same; either is a correct answer.
    data = DiscreteData.from_columns({"A": [0, 1] * 50, "B": [0, 1] * 50})
    found = {tuple(learn_structure(data, seed=s).edges) for s in range(20)}
    assert found <= {(("A", "B"),), (("B", "A"),)}
    assert len(found) == 2


def test_max_parents_is_respected() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.integers(0, 2, size=(2, 500))
    c = a + b  # explained best by both parents; each alone already helps
    data = DiscreteData.from_columns({"A": a.tolist(), "B": b.tolist(), "C": c.tolist()})
    unlimited = learn_structure(data)
    assert max(d for _, d in unlimited.in_degree) == 2
    limited = learn_structure(data, max_parents=1)
    assert max(d for _, d in limited.in_degree) <= 1
    assert learn_structure(data, max_parents=0).number_of_edges() == 0


def test_max_iter_and_tabu_length() -> None:
    data = random_network_data(5, 5)
    assert learn_structure(data, max_iter=0).number_of_edges() == 0
    assert learn_structure(data, max_iter=1).number_of_edges() == 1
    assert nx.is_directed_acyclic_graph(learn_structure(data, tabu_length=0))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"max_parents": -1}, "max_parents"),
        ({"max_parents": 1.5}, "max_parents"),
        ({"tabu_length": -2}, "tabu_length"),
        ({"tabu_length": True}, "tabu_length"),
        ({"max_iter": "10"}, "max_iter"),
        ({"seed": -1}, "seed"),
        ({"seed": None}, "seed"),
    ],
)
def test_invalid_arguments_raise(kwargs: dict[str, object], name: str) -> None:
    data = DiscreteData.from_columns({"A": [0, 1]})
    with pytest.raises(ValueError, match=name):
        learn_structure(data, **kwargs)  # type: ignore[arg-type]


def test_invalid_data_raises() -> None:
    with pytest.raises(ValueError, match="DiscreteData"):
        learn_structure({"A": [0, 1]})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="no rows"):
        learn_structure(DiscreteData.from_columns({"A": []}, states={"A": [0]}))


def test_single_column_and_search_params() -> None:
    data = DiscreteData.from_columns({"A": [0, 1, 1]})
    assert list(learn_structure(data).nodes) == ["A"]
    params = SearchParams(max_parents=1, tabu_length=0, max_iter=5)
    assert learn_structure(data, max_parents=params.max_parents).number_of_edges() == 0
    with pytest.raises(ValueError, match="bayes.max_parents"):
        SearchParams(max_parents=-3)
    with pytest.raises(ValueError, match="^max_parents = -3: must be None or an integer >= 0$"):
        learn_structure(data, max_parents=-3)


def test_search_params_no_limit_is_none_and_old_zero_still_means_it() -> None:
    assert SearchParams().max_parents is None
    assert SearchParams(max_parents=0).max_parents is None  # older config files' "no limit"
    assert SearchParams(max_parents=np.int64(2)).max_parents == 2
    rng = np.random.default_rng(0)
    a, b = rng.integers(0, 2, size=(2, 500))
    data = DiscreteData.from_columns({"A": a.tolist(), "B": b.tolist(), "C": (a + b).tolist()})
    from_config = learn_structure(data, max_parents=SearchParams(max_parents=0).max_parents)
    assert max(d for _, d in from_config.in_degree) == 2


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"max_parents": -1}, "bayes.max_parents = -1: must be None or an integer >= 0"),
        ({"max_parents": True}, "bayes.max_parents = True: must be None or an integer >= 0"),
        ({"tabu_length": 1.0}, "bayes.tabu_length = 1.0: must be an integer (>= 0)"),
        ({"max_iter": -1}, "bayes.max_iter = -1: must be an integer >= 0"),
    ],
)
def test_search_params_messages(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError) as info:
        SearchParams(**kwargs)  # type: ignore[arg-type]
    assert str(info.value) == message
