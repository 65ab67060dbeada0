"""Discrete Bayesian networks for pursuit-bn: MDL score, structure search, inference, improvement.

Works on any discrete table and imports none of the project's other packages.
"""

from bayes.data import DiscreteData
from bayes.score import local_score, mdl_score
from bayes.search import learn_structure

__all__ = ["DiscreteData", "learn_structure", "local_score", "mdl_score"]
