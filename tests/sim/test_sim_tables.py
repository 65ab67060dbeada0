"""The trial loop's tables (velocities, costs, events) are built once per parameter set and
strategy, not once per trial (issue 10)."""

from __future__ import annotations

import random

from sim import RandomPolicy, WorldParams, run_trial
from sim.escape import RandomMoves
from sim.kernel import trial_rules


class CountingEA(RandomMoves):
    """A random EA that counts how often its velocity table is built."""

    built = 0

    def velocities(self) -> tuple[tuple[float, float], ...]:
        CountingEA.built += 1
        return super().velocities()


def test_tables_are_built_once_for_many_trials() -> None:
    params = WorldParams(e_ca0=50.0, vr=123.0)  # a parameter set no other test uses
    escape = CountingEA(params)
    CountingEA.built = 0
    before = trial_rules.cache_info()
    for seed in range(5):
        run_trial(params, RandomPolicy(random.Random(seed)), escape, random.Random(seed))
    after = trial_rules.cache_info()
    assert after.misses - before.misses == 1
    assert after.hits - before.hits == 4
    assert CountingEA.built == 1


def test_equal_parameters_share_their_tables() -> None:
    assert trial_rules(WorldParams(vr=77.0)) is trial_rules(WorldParams(vr=77.0))
    assert trial_rules(WorldParams(vr=77.0)) is not trial_rules(WorldParams(vr=78.0))
