"""Discrete Bayesian networks for pursuit-bn: MDL score, structure search, inference, improvement,
tables in (columns, pandas, CSV) and networks out (BIF, JSON, pgmpy).

Works on any discrete table and imports none of the project's other packages; pandas and pgmpy
(the optional extra ``pursuit-bn[bn]``) are imported only by the functions that need them.

Examples
--------
>>> from bayes import DiscreteData, best_values, learn_structure
>>> d = DiscreteData.from_columns({"X": ["a0", "a1"] * 30, "R": ["neg", "pos"] * 30})
>>> dag = learn_structure(d)
>>> [(b.node, b.value) for b in best_values(dag, d, "R", "pos")]
[('X', 'a1')]
>>> print(to_bif(dag, d).splitlines()[-4])
probability ( R | X ) {
"""

from bayes.coding import MISSING_POLICIES, Missing
from bayes.data import DiscreteData
from bayes.export import bif_names, to_bif, to_json, to_pgmpy
from bayes.improve import BestValue, best_values
from bayes.inference import query
from bayes.params import SearchParams
from bayes.score import local_score, mdl_score
from bayes.search import learn_structure
from bayes.tables import NA_VALUES

__all__ = [
    "MISSING_POLICIES",
    "NA_VALUES",
    "BestValue",
    "DiscreteData",
    "Missing",
    "SearchParams",
    "best_values",
    "bif_names",
    "learn_structure",
    "local_score",
    "mdl_score",
    "query",
    "to_bif",
    "to_json",
    "to_pgmpy",
]
