"""The Bayesian network's vocabulary as the learners and the sample memory write it: the
reward node's name and values, and the value of a state node no pair fills (docs/design.md §4).
Every package that reads sample columns should use these names, not string literals."""

from __future__ import annotations

__all__ = ["NEGATIVE", "NONE", "POSITIVE", "REWARD_NODE", "REWARD_VALUES"]

#: The reward node's column name in the sample data (the network's 26th node).
REWARD_NODE = "R"
#: R's value for a positive reward (or a successful trial, under ``trial`` rows).
POSITIVE = "positive"
#: R's value for a negative reward (or a failed trial).
NEGATIVE = "negative"
#: R's declared values, in the order the sample memory declares them.
REWARD_VALUES: tuple[str, str] = (NEGATIVE, POSITIVE)
#: The value of a state node that no pair of the row has (stored as -1).
NONE = "none"
