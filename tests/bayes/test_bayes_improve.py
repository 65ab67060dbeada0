"""Tests of bayes.improve: the best value per neighbour of the reward node (paper eqs. 4-5)."""

import dataclasses

import networkx as nx
import numpy as np
import pytest

from bayes import BestValue, DiscreteData, best_values, learn_structure, query

ACTIONS = ["a0", "a1", "a2", "a3", "none"]


def rows(*groups: tuple[str, str, int]) -> tuple[list[str], list[str]]:
    """Expand (x, r, count) groups into two columns."""
    xs: list[str] = []
    rs: list[str] = []
    for x, r, count in groups:
        xs += [x] * count
        rs += [r] * count
    return xs, rs


def test_argmax_value_is_chosen_and_none_is_excluded() -> None:
    # p(pos | a0) = 1/2, p(pos | a1) = 3/4, p(pos | a2) = 1/4, p(pos | none) = 1 (excluded);
    # a3 is declared but never observed (its uniform CPT row would give 1/2).
    x, r = rows(
        ("a0", "pos", 2),
        ("a0", "neg", 2),
        ("a1", "pos", 3),
        ("a1", "neg", 1),
        ("a2", "pos", 1),
        ("a2", "neg", 3),
        ("none", "pos", 5),
    )
    data = DiscreteData.from_columns({"X": x, "R": r}, states={"X": ACTIONS})
    dag = nx.DiGraph([("X", "R")])
    got = best_values(dag, data, "R", "pos", exclude=("none",))
    assert got == [BestValue(node="X", value="a1", probability=pytest.approx(0.75), n_samples=4)]
    # Without the exclusion "none" wins.
    assert best_values(dag, data, "R", "pos")[0].value == "none"
    # The lowest p(neg | x) is also a1's complement: a1 maximises p(pos), a2 p(neg).
    assert best_values(dag, data, "R", "neg", exclude=("none",))[0].value == "a2"


def test_children_of_the_target_count_and_use_bayes_rule() -> None:
    # R -> Y: p(pos | Y = y) needs Bayes' rule through the network.
    y, r = rows(("a0", "pos", 6), ("a1", "pos", 2), ("a0", "neg", 1), ("a1", "neg", 7))
    data = DiscreteData.from_columns({"R": r, "Y": y})
    dag = nx.DiGraph([("R", "Y")])
    [best] = best_values(dag, data, "R", "pos")
    assert best.node == "Y" and best.value == "a0" and best.n_samples == 7
    assert best.probability == pytest.approx(6 / 7, abs=1e-12)


def test_ties_go_to_the_earliest_declared_state() -> None:
    x, r = rows(("a0", "pos", 1), ("a0", "neg", 1), ("a1", "pos", 2), ("a1", "neg", 2))
    for order, expected in ((["a0", "a1"], "a0"), (["a1", "a0"], "a1")):
        data = DiscreteData.from_columns({"X": x, "R": r}, states={"X": order})
        [best] = best_values(nx.DiGraph([("X", "R")]), data, "R", "pos")
        assert best.value == expected
        assert best.n_samples == (2 if expected == "a0" else 4)
        assert best.probability == pytest.approx(0.5)


def test_neighbours_in_column_order_and_nodes_without_candidates_skipped() -> None:
    n = 8
    data = DiscreteData.from_columns(
        {
            "C": ["a0", "a1"] * (n // 2),
            "R": ["pos", "neg"] * (n // 2),
            "A": ["none"] * n,  # only "none" observed: no pair to boost
            "B": ["a2", "a2", "a3", "a3"] * (n // 4),
            "D": ["a0"] * n,  # not adjacent to R
        },
        states={k: ACTIONS for k in "ABCD"},
    )
    dag = nx.DiGraph([("R", "C"), ("A", "R"), ("R", "B"), ("B", "D")])
    got = best_values(dag, data, "R", "pos", exclude=("none",))
    assert [b.node for b in got] == ["C", "B"]
    assert got[0].value == "a0" and got[0].probability == pytest.approx(1.0)


def test_matches_the_argmax_of_single_queries_on_learned_networks() -> None:
    rng = np.random.default_rng(4)
    n = 400
    reward = rng.random(n) < 0.4
    columns: dict[str, list[str]] = {"R": ["pos" if p else "neg" for p in reward]}
    for i in range(4):
        acts = rng.integers(0, 4, size=n)
        if i < 2:
            acts = np.where(reward & (rng.random(n) < 0.7), i, acts)
        vals = np.array(ACTIONS, dtype=object)[acts]
        vals[rng.random(n) < 0.3] = "none"
        columns[f"X{i}"] = vals.tolist()
    data = DiscreteData.from_columns(columns, states={k: ACTIONS for k in columns if k != "R"})
    dag = learn_structure(data)
    got = best_values(dag, data, "R", "pos", exclude=("none",))
    neighbours = set(dag.predecessors("R")) | set(dag.successors("R"))
    assert {b.node for b in got} == neighbours and neighbours >= {"X0", "X1"}
    for b in got:
        observed = [v for v in ACTIONS if v != "none" and v in columns[b.node]]
        probs = {v: query(dag, data, "R", {b.node: v})["pos"] for v in observed}
        best = max(probs.values())
        assert b.probability == pytest.approx(best, abs=1e-12)
        assert b.value == next(v for v in observed if probs[v] >= best - 1e-12)
        assert b.n_samples == columns[b.node].count(b.value)


def test_result_is_frozen_and_errors_are_clear() -> None:
    data = DiscreteData.from_columns({"X": ["a0", "a1"], "R": ["pos", "neg"]})
    dag = nx.DiGraph([("X", "R")])
    [best] = best_values(dag, data, "R", "pos")
    with pytest.raises(dataclasses.FrozenInstanceError):
        best.value = "a1"  # type: ignore[misc]
    with pytest.raises(ValueError, match="unknown target node 'Q'"):
        best_values(dag, data, "Q", "pos")
    with pytest.raises(ValueError, match="value 'maybe' is not a state of node 'R'"):
        best_values(dag, data, "R", "maybe")
    assert best_values(nx.DiGraph(), data, "R", "pos") == []
