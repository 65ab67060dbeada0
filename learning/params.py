"""The learners' parameters: profit sharing's (paper Table 1; docs/design.md §3 and §4), named after
the paper's symbols, the sample memory's, and the value learners' (Q-learning, SARSA;
docs/learners.md): one frozen, validated dataclass, the config's ``learning`` section."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from enum import StrEnum

from sim import Event
from sim.params import param
from sim.validation import Choice, Flag, Interval, check_declared

#: The highest s_max (and the largest reward, boost and q0): a roulette over the pairs of every
#: input (25 x 17 of them) sums at most 425 strengths, and a value learner's update adds a
#: reward to a value, both far from the float range (1.8e308) at this bound.
MAX_STRENGTH = 1e300
#: The strength S_ref at which a value learner's boost matches profit sharing's +r_im in
#: selection odds (docs/learners.md, "The boost's equivalence": the median strength, before
#: the boost, of the pairs the improvement boosts at improve_at in ps runs).
BOOST_REFERENCE = 275.0
#: The constraints several fields share.
UNIT_OPEN_LOW = Interval(0.0, 1.0, low_open=True)
POSITIVE = Interval(0.0, low_open=True)
#: ``Event.positive`` by event value: a tuple index instead of a property call per event
#: (``summed_reward`` runs at every step with reward events, twice while samples are kept).
_POSITIVE: tuple[bool, ...] = tuple(Event(i).positive for i in range(len(Event)))

__all__ = ["LearningParams", "SampleRows"]


class SampleRows(StrEnum):
    """How a reward event becomes a sample row for the Bayesian network (docs/design.md §4,
    reconstruction of "the contents of the episode and inputs are stored").

    For each of the 25 state nodes the row holds one action or ``none``:

    - ``episode_newest``: the action of the newest episode pair with that state (default);
    - ``episode_oldest``: the action of the oldest episode pair with that state;
    - ``last_pair``: only the newest pair of the episode (the one that earned the reward);
    - ``trial``: one row per trial instead of per reward event: the last action the CA
      selected in each state during the trial, and R = positive when the trial succeeded.
    """

    EPISODE_NEWEST = "episode_newest"
    EPISODE_OLDEST = "episode_oldest"
    LAST_PAIR = "last_pair"
    TRIAL = "trial"


@dataclass(frozen=True)
class LearningParams:
    """Profit sharing, the sample memory, and the value learners (``q``, ``sarsa``).

    Profit sharing uses ``s_min`` .. ``r_im``; every learner gets the same reward events,
    ``positive_reward``, ``negative_reward`` and ``reward_decay``; the sample memory uses
    ``c`` and ``sample_rows`` whatever the learner; ``alpha`` .. ``boost_reference`` are the
    value learners' own, their defaults from a calibration sweep on the learners alone (no
    BN; docs/learners.md).
    """

    s_min: float = param(1.0, "lowest strength S_min (paper)", POSITIVE, "<= s0")
    s_max: float = param(20000.0, "highest strength S_max (paper)",
                         Interval(0.0, MAX_STRENGTH, low_open=True),
                         ">= s0 (the bound 1e300 keeps a roulette sum over every pair finite)")
    s0: float = param(200.0, "initial strength S_0 of every pair (paper)", POSITIVE,
                      "s_min..s_max")
    gamma: float = param(0.9, "credit decay gamma along the episode (paper)", UNIT_OPEN_LOW)
    c: int = param(5, "episode capacity C, selected pairs (paper)", Interval(1, integer=True))
    positive_reward: float = param(5.0, "reward for detect and capture (paper)",
                                   Interval(0.0, MAX_STRENGTH, low_open=True))
    negative_reward: float = param(-5.0, "reward for wall touch and lose sight (paper)",
                                   Interval(-MAX_STRENGTH, 0.0, high_open=True))
    r_im: float = param(100.0, "strength added to each boosted pair r_im (paper)",
                         Interval(0.0, MAX_STRENGTH))
    boost_p0: bool = param(
        False,
        "boost a node even when its best p(R = positive | X = x) is 0 (reconstruction: round 1 "
        "boosted eq. 4's literal argmax, true; no action of such a node raises the chance of "
        "a positive reward, so by default it is not boosted)",
        Flag(),
    )
    reward_decay: float = param(
        0.9,
        "rewards scaled by reward_decay ** (consecutive successes); 1 = off (reconstruction)",
        UNIT_OPEN_LOW,
    )
    sample_rows: SampleRows = param(
        SampleRows.TRIAL,
        "what becomes a BN sample row (reconstruction, calibrated on Table 4: "
        "docs/reconstruction.md; DESIGN's default is episode_newest): "
        + ", ".join(r.value for r in SampleRows),
        Choice(tuple(r.value for r in SampleRows)),
    )
    alpha: float = param(0.05, "q, sarsa: step size alpha of the TD update (calibrated: "
                         "docs/learners.md)", UNIT_OPEN_LOW)
    discount: float = param(
        0.8, "q, sarsa: discount of the TD target per decision, i.e. per selection "
        "(calibrated; not profit sharing's credit decay gamma)", Interval(0.0, 1.0),
    )
    q0: float = param(0.0, "q, sarsa: initial value of every pair (not searched)",
                      Interval(-MAX_STRENGTH, MAX_STRENGTH))
    temperature: float = param(
        0.03, "q, sarsa: softmax temperature tau of the first trial (calibrated)", POSITIVE
    )
    temperature_decay: float = param(
        0.999, "q, sarsa: tau is multiplied by this after every trial; 1 = constant "
        "(calibrated)", UNIT_OPEN_LOW,
    )
    temperature_min: float = param(
        0.01, "q, sarsa: tau never falls below this (not searched)", POSITIVE,
        "<= temperature"
    )
    boost_reference: float = param(
        BOOST_REFERENCE,
        "q, sarsa: the BN boost adds tau * ln(1 + r_im / boost_reference) to Q, multiplying "
        "the pair's selection odds as +r_im does at strength boost_reference (default: "
        "from ps data, docs/learners.md)",
        POSITIVE,
    )

    def summed_reward(self, events: Iterable[Event]) -> float:
        """One step's reward before any scaling (docs/design.md §2 step 6): ``positive_reward`` per
        positive event (capture, detect), ``negative_reward`` per other one, summed."""
        positive, negative = self.positive_reward, self.negative_reward
        return sum(positive if _POSITIVE[e] else negative for e in events)

    def __post_init__(self) -> None:
        check_declared(self, "learning")  # every field declared with a constraint
        # Cross-field: the strengths' order, S_min <= S_0 <= S_max.
        if not self.s_min <= self.s0 <= self.s_max:
            raise ValueError(f"learning.s0 = {self.s0:g}: must be >= s_min = {self.s_min:g} "
                             f"and <= s_max = {self.s_max:g}")
        # Cross-field: tau's floor below its start.
        if not self.temperature_min <= self.temperature:
            raise ValueError(f"learning.temperature_min = {self.temperature_min:g}: must be "
                             f"<= temperature = {self.temperature:g}")
        # The declared choice passed: store the enum.
        object.__setattr__(self, "sample_rows", SampleRows(self.sample_rows))
