"""Profit sharing for the chasing agent (paper §2, Table 1) and its sample memory for the
Bayesian network (DESIGN §3-4). Imports sim only for the shared vocabulary."""

from learning.memory import SampleMemory, sample_row
from learning.nodes import NEGATIVE, NONE, POSITIVE, REWARD_NODE, REWARD_VALUES
from learning.params import LearningParams, SampleRows
from learning.profit_sharing import ProfitSharing, credit
from learning.protocol import LEARNER_METHODS, Learner, Mode, Pair, check_mode, check_pairs
from learning.recorder import SampleRecorder

__all__ = [
    "LEARNER_METHODS",
    "NEGATIVE",
    "NONE",
    "POSITIVE",
    "REWARD_NODE",
    "REWARD_VALUES",
    "Learner",
    "LearningParams",
    "Mode",
    "Pair",
    "ProfitSharing",
    "SampleMemory",
    "SampleRecorder",
    "SampleRows",
    "check_mode",
    "check_pairs",
    "credit",
    "sample_row",
]
