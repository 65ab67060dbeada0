"""Profit sharing for the chasing agent (paper §2, Table 1) and its sample memory for the
Bayesian network (DESIGN §3-4). Imports sim only for the shared vocabulary."""

from learning.memory import NEGATIVE, NONE, POSITIVE, REWARD_NODE, SampleMemory, sample_row
from learning.params import LearningParams, SampleRows
from learning.profit_sharing import Pair, ProfitSharing, credit

__all__ = [
    "NEGATIVE",
    "NONE",
    "POSITIVE",
    "REWARD_NODE",
    "LearningParams",
    "Pair",
    "ProfitSharing",
    "SampleMemory",
    "SampleRows",
    "credit",
    "sample_row",
]
