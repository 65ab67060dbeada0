"""LearningParams bounds what a run can hold (issue 25, item 9) and set_values names what is
out of range (item 12)."""

from __future__ import annotations

import pytest

from learning import LearningParams


def test_strengths_are_bounded_so_a_roulette_sum_stays_finite() -> None:
    """s0 = 1e308 with s_max = 1.7e308 was accepted: the roulette sum overflowed to inf and
    every trial was the same."""
    with pytest.raises(ValueError, match=r"learning.s_max = 1.7e\+308: must be .*<= 1e300"):
        LearningParams(s0=1e308, s_max=1.7e308)
    assert LearningParams(s0=1e300, s_max=1e300).s_max * 425 < float("inf")


def test_set_values_names_the_first_strength_out_of_range() -> None:
    import random

    import numpy as np

    from learning import ProfitSharing

    table = np.full((25, 17), 200.0)
    table[3, 5] = 1e9
    with pytest.raises(ValueError,
                       match=r"1 are not, the first at state 3, action 5: 1000000000.0"):
        ProfitSharing(LearningParams(), random.Random(0)).set_values(table)


@pytest.mark.parametrize("field", ["positive_reward", "negative_reward", "r_im", "q0"])
def test_rewards_boosts_and_initial_values_are_bounded_too(field: str) -> None:
    value = -1e308 if field == "negative_reward" else 1e308
    with pytest.raises(ValueError, match=f"learning.{field} = "):
        LearningParams(**{field: value})
