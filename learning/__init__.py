"""The chasing agent's learners and the sample memory for the Bayesian network: the
``Learner`` protocol; profit sharing (paper §2, Table 1), Q-learning and SARSA implementing
it; a user's learner by ``package.module:Class``; the sample recorder that keeps the network's
rows from what the trial loop sees (docs/design.md §3-4, §7; docs/learners.md). Imports sim only for
the shared vocabulary and its validation helpers."""

from learning.memory import SampleMemory, sample_row
from learning.nodes import NEGATIVE, NONE, POSITIVE, REWARD_NODE, REWARD_VALUES
from learning.params import LearningParams, SampleRows
from learning.profit_sharing import ProfitSharing, credit
from learning.protocol import LEARNER_METHODS, Learner, Mode, Pair, check_mode, check_pairs
from learning.recorder import SampleRecorder
from learning.registry import BUILTIN_LEARNERS, learner_class, make_learner
from learning.td import QLearning, Sarsa, TabularTD, boost_value
from learning.user_code import TRACEBACK_ENV, CheckedLearner, UserCodeError, call_user

__all__ = [
    "BUILTIN_LEARNERS",
    "LEARNER_METHODS",
    "NEGATIVE",
    "NONE",
    "POSITIVE",
    "REWARD_NODE",
    "REWARD_VALUES",
    "TRACEBACK_ENV",
    "CheckedLearner",
    "Learner",
    "LearningParams",
    "Mode",
    "Pair",
    "ProfitSharing",
    "QLearning",
    "SampleMemory",
    "SampleRecorder",
    "SampleRows",
    "Sarsa",
    "TabularTD",
    "UserCodeError",
    "boost_value",
    "call_user",
    "check_mode",
    "check_pairs",
    "credit",
    "learner_class",
    "make_learner",
    "sample_row",
]
