"""A run's trial loop for the learning tests: the loop of ``experiments/run.py``'s
``Runner.run_trials``, over ``sim.run_trial`` directly."""

from __future__ import annotations

import random
from typing import Any

from sim import TrialResult, WorldParams, make_escape_strategy, run_trial

#: Short trials (little energy), so a test can afford dozens of them.
SHORT = WorldParams(e_ca0=300.0)


def run_trials(driver: Any, n: int, task: str = "flee", seed: int = 0,
               world: WorldParams = SHORT, ea_rng: random.Random | None = None,
               ) -> list[TrialResult]:
    """``n`` trials of ``driver`` (a learner or a SampleRecorder): begin, run, end."""
    escape = make_escape_strategy(task, world)
    rng = random.Random(seed + 1) if ea_rng is None else ea_rng
    results = []
    for _ in range(n):
        driver.begin_trial()
        policy = getattr(driver, "policy", driver)
        result = run_trial(world, policy, escape, rng)
        driver.end_trial(result.success)
        results.append(result)
    return results
