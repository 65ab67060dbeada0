"""Tests of reading foreign tables: DiscreteData.from_csv and DiscreteData.from_pandas."""

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from bayes import DiscreteData


def write(tmp_path: Path, text: str, name: str = "t.csv") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode())
    return path


def test_csv_values_are_stripped_strings(tmp_path: Path) -> None:
    path = write(tmp_path, "\ufeffA , B\n x,1\n\ny ,2\r\nx,\"1\"\n\n")
    d = DiscreteData.from_csv(path)
    assert d.names == ("A", "B")
    assert d.states == (("x", "y"), ("1", "2"))
    assert d.codes.tolist() == [[0, 0], [1, 1], [0, 0]]


def test_csv_missing_policy_names_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, "A,B\nx,1\n\ny,NA\nx,\n")
    expected = rf"^{re.escape(str(path))}: column 'B' has a missing value \(None\) at line 4;"
    with pytest.raises(ValueError, match=expected):
        DiscreteData.from_csv(path)
    assert DiscreteData.from_csv(path, missing="drop").n_rows == 1
    kept = DiscreteData.from_csv(path, missing="state")
    assert kept.states[1] == ("1", None)
    as_text = DiscreteData.from_csv(path, missing="drop", na_values=("",))
    assert as_text.states[1] == ("1", "NA")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("A,B\nx,1\ny,2,3\n", r"line 3 has 3 fields, the header has 2"),
        ("A,B\nx,1\ny\n", r"line 3 has 1 fields, the header has 2"),
        ("A;B\nx;1\n", r"the header has a single column 'A;B'.*delimiter ','"),
        ("", r"is empty; expected a header line"),
        ("\n\n", r"is empty; expected a header line"),
        ("A,B\n", r"has a header but no data lines"),
        ("A,,C\nx,1,2\n", r"column 2 of the header has no name"),
        ("A,B,A\nx,1,2\n", r"the header repeats the column names \['A'\]"),
        ('A,B\n"x,1\n', r"not a valid CSV file"),
    ],
)
def test_bad_csv_gets_one_clear_error(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ValueError, match=message) as info:
        DiscreteData.from_csv(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_continuous_column_is_refused(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    rows = [f"{rng.normal():.6f},{i % 2}" for i in range(3000)]
    path = write(tmp_path, "x,y\n" + "\n".join(rows) + "\n")
    with pytest.raises(ValueError, match=r"column 'x' has 3000 distinct values, more than "
                       r"max_states = 100: it looks continuous"):
        DiscreteData.from_csv(path)
    assert DiscreteData.from_csv(path, max_states=None).cardinalities == (3000, 2)
    declared = sorted({row.split(",")[0] for row in rows})
    assert DiscreteData.from_csv(path, states={"x": declared}).cardinalities == (3000, 2)


def test_csv_file_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"^cannot read .*absent.csv: No such file"):
        DiscreteData.from_csv(tmp_path / "absent.csv")
    latin = tmp_path / "latin.csv"
    latin.write_bytes("A,B\ncaf\xe9,1\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin.csv is not UTF-8 text"):
        DiscreteData.from_csv(latin)
    with pytest.raises(ValueError, match=r"^delimiter = ';;': must be one character"):
        DiscreteData.from_csv(latin, delimiter=";;")
    semi = write(tmp_path, "A;B\nx;1\n", "semi.csv")
    assert DiscreteData.from_csv(semi, delimiter=";").names == ("A", "B")


def test_from_pandas_python_values_categories_and_missing() -> None:
    df = pd.DataFrame(
        {
            "i": np.array([3, 1, 3, 2], dtype=np.int64),
            "c": pd.Categorical(["lo", "hi", None, "lo"], categories=["lo", "mid", "hi"]),
            "n": pd.array([1, None, 1, 2], dtype="Int64"),
        },
        index=["a", "b", "c", "d"],
    )
    with pytest.raises(ValueError, match=r"^column 'c' has a missing value \(nan\) at row 2 "
                       r"\(index 'c'\)"):
        DiscreteData.from_pandas(df)
    dropped = DiscreteData.from_pandas(df, missing="drop")
    assert dropped.states == ((2, 3), ("lo", "mid", "hi"), (1, 2))
    assert all(type(s) is int for s in dropped.states[0])  # Python ints, not numpy's
    assert dropped.codes.tolist() == [[1, 0, 0], [0, 0, 1]]
    kept = DiscreteData.from_pandas(df, missing="state")
    assert kept.states[1] == ("lo", "mid", "hi", None)
    assert kept.states[2] == (1, 2, None)
    assert kept.codes[:, 1].tolist() == [0, 2, 3, 0]


def test_from_pandas_refuses_what_is_not_a_table() -> None:
    with pytest.raises(ValueError, match="df must be a pandas.DataFrame"):
        DiscreteData.from_pandas({"A": [1]})
    with pytest.raises(ValueError, match="column labels must be non-empty strings, got 0"):
        DiscreteData.from_pandas(pd.DataFrame([[1, 2]]))
    with pytest.raises(ValueError, match=r"repeats the column labels \['A'\]"):
        DiscreteData.from_pandas(pd.DataFrame([[1, 2]], columns=["A", "A"]))
    many = pd.DataFrame({"x": np.arange(500) / 7, "y": [0, 1] * 250})
    with pytest.raises(ValueError, match="column 'x' has 500 distinct values"):
        DiscreteData.from_pandas(many)


def test_from_pandas_matches_from_columns() -> None:
    columns = {"A": ["p", "q", "p"], "R": ["neg", "pos", "pos"]}
    a = DiscreteData.from_pandas(pd.DataFrame(columns))
    b = DiscreteData.from_columns(columns)
    assert (a.names, a.states, a.codes.tolist()) == (b.names, b.states, b.codes.tolist())
