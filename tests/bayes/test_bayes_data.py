"""Tests of bayes.data: coding columns into DiscreteData and its validation."""

import numpy as np
import pytest

from bayes import DiscreteData


def test_inferred_states_are_sorted_and_codes_index_them() -> None:
    d = DiscreteData.from_columns({"A": ["b", "a", "c", "a"], "B": [3, 1, 2, 1]})
    assert d.names == ("A", "B")
    assert d.states == (("a", "b", "c"), (1, 2, 3))
    assert d.cardinalities == (3, 3)
    assert d.n_rows == 4
    assert d.codes.tolist() == [[1, 2], [0, 0], [2, 1], [0, 0]]


def test_mixed_types_sort_by_str_deterministically() -> None:
    d1 = DiscreteData.from_columns({"A": [None, "x", 1]}, missing="state")
    d2 = DiscreteData.from_columns({"A": [1, "x", None]}, missing="state")
    assert d1.states == d2.states == ((1, None, "x"),)


def test_declared_states_keep_unseen_values_and_order() -> None:
    states = [f"a{k}" for k in range(17)] + ["none"]
    d = DiscreteData.from_columns({"X": ["none", "a3"]}, states={"X": states})
    assert d.cardinalities == (18,)
    assert d.codes[:, 0].tolist() == [17, 3]
    assert d.states[0] == tuple(states)


def test_codes_are_small_and_read_only() -> None:
    d = DiscreteData.from_columns({"A": [0, 1]})
    assert d.codes.dtype == np.int8
    with pytest.raises(ValueError):
        d.codes[0, 0] = 1
    big = DiscreteData.from_columns({"A": list(range(300))})
    assert big.codes.dtype == np.int16
    assert big.column("A").tolist() == list(range(300))


def test_value_outside_declared_states_names_column_and_value() -> None:
    with pytest.raises(ValueError, match=r"'X'.*'a9'"):
        DiscreteData.from_columns({"X": ["a0", "a9"]}, states={"X": ["a0", "a1"]})


@pytest.mark.parametrize(
    ("columns", "states", "message"),
    [
        ({}, None, "at least one column"),
        ({"": [1]}, None, "non-empty strings"),
        ({1: [1]}, None, "non-empty strings"),
        ({"A": [1, 2], "B": [1]}, None, "same length"),
        ({"A": [1]}, {"B": [1]}, "unknown columns"),
        ({"A": [1]}, {"A": [1, 1]}, "distinct"),
        ({"A": [1]}, {"A": []}, "must not be empty"),
        ({"A": []}, None, "no rows and no declared states"),
        ({"A": [[1]]}, None, "unhashable"),
        ([1, 2], None, "mapping"),
    ],
)
def test_invalid_columns_raise(columns: object, states: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        DiscreteData.from_columns(columns, states)  # type: ignore[arg-type]


def test_code_and_index_lookups() -> None:
    d = DiscreteData.from_columns({"A": ["p", "q"], "B": [0, 1]})
    assert d.index("B") == 1
    assert d.code("A", "q") == 1
    with pytest.raises(ValueError, match="unknown node 'C'"):
        d.index("C")
    with pytest.raises(ValueError, match="value 'r' is not a state of node 'A'"):
        d.code("A", "r")


def test_empty_table_with_declared_states() -> None:
    d = DiscreteData.from_columns({"A": []}, states={"A": [0, 1]})
    assert d.n_rows == 0
    assert d.codes.shape == (0, 1)


# -- built directly: every argument is checked -------------------------------------------------


def test_direct_construction_checks_codes() -> None:
    states = (("x", "y"), (0, 1, 2))
    d = DiscreteData(names=("A", "B"), states=states, codes=np.array([[1, 2], [0, 0]]))
    assert d.codes.tolist() == [[1, 2], [0, 0]]
    with pytest.raises(ValueError, match=r"^codes\[:, 1\] \(column 'B'\) holds 3, outside 0..2"):
        DiscreteData(names=("A", "B"), states=states, codes=np.array([[1, 3]]))
    with pytest.raises(ValueError, match=r"^codes\[:, 0\] \(column 'A'\) holds -1, outside 0..1"):
        DiscreteData(names=("A", "B"), states=states, codes=np.array([[-1, 0]]))
    with pytest.raises(ValueError, match="^codes must hold integers, got an array of dtype float"):
        DiscreteData(names=("A", "B"), states=states, codes=np.array([[0.0, 1.0]]))
    with pytest.raises(ValueError, match="^codes must hold integers"):
        DiscreteData(names=("A", "B"), states=states, codes=np.array([[True, False]]))
    with pytest.raises(ValueError, match=r"^codes must have shape \(n_rows, 2\)"):
        DiscreteData(names=("A", "B"), states=states, codes=np.array([0, 1]))


def test_direct_construction_keeps_a_read_only_copy() -> None:
    codes = np.array([[0], [1]])
    d = DiscreteData(names=("A",), states=((0, 1),), codes=codes)
    codes[0, 0] = 7  # the caller's array is not the table's
    assert d.codes.tolist() == [[0], [1]]
    assert not d.codes.flags.writeable


@pytest.mark.parametrize(
    ("names", "states", "message"),
    [
        (("A", "A"), ((0,), (0,)), "must be distinct"),
        (("",), ((0,),), "non-empty strings"),
        ("A", ((0,),), "sequence of column names"),
        (("A",), ((0,), (1,)), "one sequence of values per column"),
        (("A",), ((),), "must not be empty"),
        (("A",), ((0, 0),), "must be distinct"),
        (("A",), ("xy",), "must be a sequence"),
    ],
)
def test_direct_construction_checks_names_and_states(
    names: object, states: object, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        DiscreteData(names=names, states=states, codes=np.zeros((1, 1), dtype=int))  # type: ignore[arg-type]


# -- missing cells: refused by default, or dropped, or one explicit state --------------------------


def test_missing_cells_are_refused_naming_column_and_row() -> None:
    columns = {"A": ["x", "y", "x"], "B": [1.0, float("nan"), 2.0]}
    with pytest.raises(ValueError, match=r"^column 'B' has a missing value \(nan\) at row 1; "):
        DiscreteData.from_columns(columns)
    with pytest.raises(ValueError, match=r"^missing = 'skip': must be one of 'error', 'drop'"):
        DiscreteData.from_columns(columns, missing="skip")  # type: ignore[arg-type]


def test_missing_drop_drops_the_rows_of_any_column() -> None:
    columns = {"A": ["x", None, "y", "x"], "B": [1.0, 2.0, float("nan"), 2.0]}
    d = DiscreteData.from_columns(columns, missing="drop")
    assert d.n_rows == 2
    assert d.states == (("x",), (1.0, 2.0))
    assert d.codes.tolist() == [[0, 0], [0, 1]]


def test_missing_state_is_one_state_for_every_marker() -> None:
    # Two distinct NaN objects and None: before, each NaN became a state of its own.
    columns = {"A": [float("nan"), "x", float("nan"), None, np.float64("nan")]}
    d = DiscreteData.from_columns(columns, missing="state")
    assert d.states == ((None, "x"),)
    assert d.codes[:, 0].tolist() == [0, 1, 0, 0, 0]
    declared = DiscreteData.from_columns({"A": ["x", None]}, {"A": ["x", None]}, missing="state")
    assert declared.codes[:, 0].tolist() == [0, 1]
    with pytest.raises(ValueError, match="holds value None, which is not among its declared"):
        DiscreteData.from_columns({"A": ["x", None]}, {"A": ["x"]}, missing="state")


def test_a_string_where_a_sequence_is_meant_is_refused() -> None:
    """from_columns({"X": "abc"}) and local_score(parents="XY") iterated the characters."""
    from bayes import DiscreteData, local_score

    with pytest.raises(ValueError, match="column 'X' = 'abc': must be a sequence of values"):
        DiscreteData.from_columns({"X": "abc"})
    with pytest.raises(ValueError, match="states of 'X' = 'ab': must be a sequence"):
        DiscreteData.from_columns({"X": ["a"]}, states={"X": "ab"})
    data = DiscreteData.from_columns({"X": [0, 1], "Y": [1, 0], "Z": [0, 0]})
    with pytest.raises(ValueError, match=r"parents = 'XY': must be a sequence of column names"):
        local_score(data, "Z", parents="XY")
