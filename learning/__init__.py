"""Profit sharing for the chasing agent (paper §2, Table 1) and its sample memory for the
Bayesian network (DESIGN §3-4). Imports sim only for the shared vocabulary."""

from learning.memory import SampleMemory, sample_row
from learning.nodes import NEGATIVE, NONE, POSITIVE, REWARD_NODE, REWARD_VALUES
from learning.params import LearningParams, SampleRows
from learning.profit_sharing import Pair, ProfitSharing, credit

__all__ = [
    "NEGATIVE",
    "NONE",
    "POSITIVE",
    "REWARD_NODE",
    "REWARD_VALUES",
    "LearningParams",
    "Pair",
    "ProfitSharing",
    "SampleMemory",
    "SampleRows",
    "credit",
    "sample_row",
]
