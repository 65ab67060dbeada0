"""Microseconds per time step of a whole trial (both agents sensing and acting, a random CA
policy) against a bare pymunk loop over the same two bodies, measured in one run; and what the
profit-sharing learner adds on top of the random policy.

    python benchmarks/step_speed.py [--steps N] [--repeats R]
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from learning import LearningParams, ProfitSharing
from sim import Policy, RandomPolicy, WorldParams, make_escape_strategy, run_trial
from sim.world import World


def trial_us_per_step(
    params: WorldParams, task: str, min_steps: int, seed: int, learner: bool = False
) -> float:
    """Per-step time of whole trials with a random CA policy, or with the profit-sharing
    learner (kept across trials, as in a run)."""
    steps = 0
    elapsed = 0.0
    trial = 0
    escape = make_escape_strategy(task, params)
    ea_rng = random.Random(seed + 1)
    ps = ProfitSharing(LearningParams(), random.Random(seed))
    while steps < min_steps:
        policy: Policy = ps if learner else RandomPolicy(random.Random(seed * 1000 + trial))
        start = time.perf_counter()
        ps.begin_trial()
        result = run_trial(params, policy, escape, ea_rng)
        ps.end_trial(result.success)
        elapsed += time.perf_counter() - start
        steps += result.steps
        trial += 1
    return elapsed / steps * 1e6


def bare_us_per_step(params: WorldParams, steps: int) -> float:
    """Set both velocities and step, nothing else (the floor any trial loop pays)."""
    world = World(params)
    ca, ea, space = world.ca, world.ea, world.space
    start = time.perf_counter()
    for i in range(steps):
        v = 0.5 if i % 400 < 200 else -0.5
        ca.velocity = (v, 0.0)
        ea.velocity = (0.0, v)
        space.step(1.0)
    return (time.perf_counter() - start) / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="steps per measurement")
    parser.add_argument("--repeats", type=int, default=5, help="repeats; the median is shown")
    args = parser.parse_args()
    params = WorldParams()
    bare = statistics.median(bare_us_per_step(params, args.steps) for _ in range(args.repeats))
    print(f"bare pymunk loop (2 velocity writes + space.step): {bare:6.2f} us/step")
    for task in ("static", "flee", "random"):
        full = statistics.median(
            trial_us_per_step(params, task, args.steps, seed) for seed in range(args.repeats)
        )
        learned = statistics.median(
            trial_us_per_step(params, task, args.steps, seed, learner=True)
            for seed in range(args.repeats)
        )
        print(f"trial loop, EA {task:<6}, random CA policy:      {full:6.2f} us/step"
              f"   ratio to bare {full / bare:4.2f}")
        print(f"trial loop, EA {task:<6}, profit-sharing CA:     {learned:6.2f} us/step"
              f"   learner adds {learned / full - 1:+6.1%}")


if __name__ == "__main__":
    main()
