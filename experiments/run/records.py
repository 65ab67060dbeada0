"""The records a run's modules share, in one leaf module so that none of them imports
another for a type: a trial's row (``TrialRecord``), a set's summary (``SetSummary``), and
what the BN improvement learned and did (``Improvement``, ``BoostedPair``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bayes import DiscreteData
from learning import REWARD_NODE

__all__ = ["SET_SIZE", "BoostedPair", "Improvement", "SetSummary", "TrialRecord"]

SET_SIZE = 100  # trials per set (the paper's unit of its curves)


@dataclass(frozen=True)
class SetSummary:
    """One set of trials: its number (from 1), how many trials, the success rate, the mean
    steps of the successful trials (None when there is none: an empty cell, never 0) and the
    mean steps of all trials."""

    set: int
    trials: int
    success_rate: float
    mean_steps_success: float | None
    mean_steps_all: float


@dataclass(frozen=True)
class TrialRecord:
    """One row of ``trials.csv``."""

    trial: int
    success: bool
    steps: int
    energy_left: float
    wall_touches: int
    positive_rewards: int
    negative_rewards: int
    #: The trial's start centres (CA, EA) when they are random (``sim.starts``), else None.
    starts: tuple[tuple[float, float], tuple[float, float]] | None = None


@dataclass(frozen=True)
class BoostedPair:
    """One pair the improvement boosted: eq. 4's best action of a node adjacent to R, with
    p(R = positive | node = action) and the number of samples it rests on."""

    state: str
    action: str
    probability: float
    n_samples: int


@dataclass
class Improvement:
    """What the BN improvement learned and did (paper eqs. 4-5). ``applied`` is False for a
    shadow network: learned by a run without the BN, never boosted (its strengths after are
    its strengths before)."""

    n_samples: int
    edges: list[tuple[str, str]]
    boosted: list[BoostedPair]
    strengths_before: np.ndarray
    strengths_after: np.ndarray
    samples: DiscreteData
    search_seconds: float
    applied: bool = True

    @property
    def edges_at_r(self) -> int:
        """Edges with R at either end: the paper's "number of stochastic relations"."""
        return sum(1 for u, v in self.edges if REWARD_NODE in (u, v))
