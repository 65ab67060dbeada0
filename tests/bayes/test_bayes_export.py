"""Tests of the network out: BIF (read back by pgmpy's reader), JSON and to_pgmpy, all agreeing
with bayes.query."""

import json
import warnings
from collections.abc import Hashable

import networkx as nx
import numpy as np
import pytest

from bayes import DiscreteData, bif_names, query, to_bif, to_json, to_pgmpy

with warnings.catch_warnings():
    warnings.simplefilter("ignore", FutureWarning)
    from pgmpy.inference import VariableElimination
    from pgmpy.readwrite import BIFReader

# Names that BIF cannot spell as they are: signs, spaces, a keyword, a number, a case clash.
STATES = {
    "A+": ["up+", "down-", "a 0"],
    "B": ["yes", "no", "never"],  # "never" is never observed: unseen parent configurations
    "c": ["table", "1", "-1"],
    "C": ["lo", "hi"],
}
DAG = nx.DiGraph([("A+", "B"), ("A+", "c"), ("B", "c"), ("c", "C")])


def sample_data(n: int = 400) -> DiscreteData:
    rng = np.random.default_rng(3)
    a = rng.integers(0, 3, n)
    b = (a + rng.integers(0, 2, n)) % 2
    c = (a + b + (rng.random(n) < 0.2)) % 3
    big = (c == 2) ^ (rng.random(n) < 0.1)
    codes = np.column_stack([a, b, c, big.astype(int)])
    return DiscreteData(
        names=tuple(STATES), states=tuple(tuple(s) for s in STATES.values()), codes=codes
    )


def pgmpy_posterior(
    model: object, target: str, evidence: dict[str, str], states: list[Hashable]
) -> list[float]:
    factor = VariableElimination(model).query([target], evidence=evidence, show_progress=False)
    return [float(factor.get_value(**{target: s})) for s in states]


def test_bif_read_by_pgmpy_agrees_with_query() -> None:
    data = sample_data()
    model = BIFReader(string=to_bif(DAG, data)).get_model()
    bif = {name: bif_names(data.states[data.index(name)]) for name in data.names}
    node = dict(zip(data.names, bif_names(data.names), strict=True))
    assert sorted(model.nodes()) == sorted(node.values())
    assert sorted(model.edges()) == sorted((node[u], node[v]) for u, v in DAG.edges)
    for name in data.names:
        expected = list(query(DAG, data, name).values())
        got = pgmpy_posterior(model, node[name], {}, bif[name])
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
    evidence = {"C": "hi", "B": "no"}
    expected = list(query(DAG, data, "A+", evidence).values())
    bif_evidence = {node[k]: bif[k][STATES[k].index(v)] for k, v in evidence.items()}
    got = pgmpy_posterior(model, node["A+"], bif_evidence, bif["A+"])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_to_pgmpy_agrees_with_query_in_original_names() -> None:
    data = sample_data()
    model = to_pgmpy(DAG, data)
    assert sorted(model.nodes()) == sorted(data.names)
    for name in data.names:
        expected = list(query(DAG, data, name).values())
        np.testing.assert_allclose(
            pgmpy_posterior(model, name, {}, STATES[name]), expected, rtol=0, atol=1e-9
        )
    expected = list(query(DAG, data, "B", {"C": "lo"}).values())
    got = pgmpy_posterior(model, "B", {"C": "lo"}, STATES["B"])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_bif_spells_names_as_strict_words() -> None:
    text = to_bif(DAG, sample_data())
    assert "variable A_ {" in text and "variable c {" in text and "variable C_2 {" in text
    assert "{ up_, down-, a_0 };" in text
    assert "{ table_, 1, _-1 };" in text
    assert "probability ( c | A_, B ) {" in text
    assert text.endswith("}\n") and "\r" not in text
    assert bif_names(["x", "X", "x_2"]) == ["x", "X_2", "x_2_2"]


def test_cpts_by_hand_including_an_unseen_parent_configuration() -> None:
    # B's state "b2" never occurs: P(C | B=b2) is uniform, as pgmpy's estimator gives.
    data = DiscreteData.from_columns(
        {"B": ["b0", "b0", "b0", "b1"], "C": ["x", "y", "y", "x"]},
        states={"B": ["b0", "b1", "b2"], "C": ["x", "y"]},
    )
    dag = nx.DiGraph([("B", "C")])
    doc = json.loads(to_json(dag, data))
    assert doc["format"] == "pursuit-bn network" and doc["version"] == 1
    assert doc["n_rows"] == 4 and doc["edges"] == [["B", "C"]]
    b, c = doc["nodes"]
    assert b == {"name": "B", "states": ["b0", "b1", "b2"], "parents": [],
                 "cpt": [{"given": [], "p": [0.75, 0.25, 0.0]}]}
    assert c["parents"] == ["B"]
    assert c["cpt"] == [
        {"given": ["b0"], "p": [1 / 3, 2 / 3]},
        {"given": ["b1"], "p": [1.0, 0.0]},
        {"given": ["b2"], "p": [0.5, 0.5]},
    ]
    assert "  (b2) 0.5, 0.5;" in to_bif(dag, data)
    assert to_json(dag, data) == to_json(dag, data)  # same bytes every time


def test_columns_outside_the_dag_are_parentless_nodes() -> None:
    data = DiscreteData.from_columns({"A": [0, 1, 1, 1], "B": [True, False, True, True]})
    doc = json.loads(to_json(nx.DiGraph(), data))
    assert [n["states"] for n in doc["nodes"]] == [[0, 1], [False, True]]
    assert doc["nodes"][1]["cpt"] == [{"given": [], "p": [0.25, 0.75]}]
    assert "probability ( B ) {\n  table 0.25, 0.75;\n}" in to_bif(nx.DiGraph(), data)


@pytest.mark.parametrize("name", ["my_variable", "1net", "a-b", "", "Probability_x"])
def test_bad_network_name(name: str) -> None:
    data = DiscreteData.from_columns({"A": [0, 1]})
    with pytest.raises(ValueError, match=r"^name = "):
        to_bif(nx.DiGraph(), data, name=name)


def test_bad_dag_or_data() -> None:
    data = DiscreteData.from_columns({"A": [0, 1], "B": [0, 1]})
    for write in (to_bif, to_json, to_pgmpy):
        with pytest.raises(ValueError, match="acyclic"):
            write(nx.DiGraph([("A", "B"), ("B", "A")]), data)
        with pytest.raises(ValueError, match="not columns"):
            write(nx.DiGraph([("A", "Z")]), data)
        with pytest.raises(ValueError, match="no rows"):
            write(nx.DiGraph(), DiscreteData.from_columns({"A": []}, states={"A": [0]}))
