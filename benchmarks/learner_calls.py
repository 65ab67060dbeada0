"""What each learner's own calls cost per time step, beside the whole
trial loop's. The calls of real trials (select, reward, begin/end) are captured, then
replayed to fresh twins of the learner (same seed, so the same choices) and to the random
policy, interleaved, median of the rounds, in CPU time of this thread (so other users' load
on the machine hardly counts). With OLDTREE, profit sharing of that tree too (its
``learning`` imported under another name; both use this tree's ``sim``).

    python benchmarks/learner_calls.py . [OLDTREE] [--trials 100] [--rounds 9]
"""

from __future__ import annotations

import argparse
import copy
import importlib
import random
import statistics
import sys
import time
from types import ModuleType
from typing import Any

clock = time.thread_time


class Taped:
    """The loop's policy: passes the calls on to ``learner`` and keeps them."""

    def __init__(self, learner: Any) -> None:
        self.learner = learner
        self.ops: list[tuple[int, Any]] = []

    def select(self, inputs: tuple[int, ...]) -> int:
        self.ops.append((1, inputs))
        return int(self.learner.select(inputs))

    def reward(self, events: tuple[Any, ...]) -> None:
        self.ops.append((2, events))
        self.learner.reward(events)


def replay(driver: Any, ops: list[tuple[int, Any]]) -> float:
    """CPU seconds ``driver`` takes for the captured calls."""
    select, reward = driver.select, driver.reward
    begin, end = driver.begin_trial, driver.end_trial
    start = clock()
    for op, arg in ops:
        if op == 1:
            select(arg)
        elif op == 2:
            reward(arg)
        elif op == 0:
            begin()
        else:
            end(arg)
    return clock() - start


def measure(task: str, drivers: dict[str, Any], reference: Any, trials: int,
            rounds: int) -> None:
    """Capture ``trials`` trials of ``reference``; replay them to each of ``drivers`` (each
    makes the reference's choices) and to the random policy; print us per step."""
    from sim import RandomPolicy, WorldParams, make_escape_strategy, run_trial

    class Random(RandomPolicy):
        def begin_trial(self) -> None:
            pass

        def end_trial(self, success: bool) -> None:
            pass

    world = WorldParams()
    taped, escape, ea = Taped(reference), make_escape_strategy(task, world), random.Random(8)
    steps, loop = 0, 0.0
    for _ in range(trials):
        taped.ops.append((0, None))
        start = clock()
        reference.begin_trial()
        result = run_trial(world, taped, escape, ea)
        reference.end_trial(result.success)
        loop += clock() - start
        taped.ops.append((3, result.success))
        steps += result.steps
    everyone = {**drivers, "random policy": Random(random.Random(1))}
    times: dict[str, list[float]] = {name: [] for name in everyone}
    for _ in range(rounds):
        for name in random.sample(list(everyone), len(everyone)):
            times[name].append(replay(copy.deepcopy(everyone[name]), taped.ops))
    us = {name: statistics.median(t) / steps * 1e6 for name, t in times.items()}
    loop_us = loop / steps * 1e6  # the reference's loop, taped calls included
    random_loop = loop_us - us[next(iter(drivers))] + us["random policy"]
    selects = sum(1 for op, _ in taped.ops if op == 1)
    print(f"  {task}: {steps} steps, a selection every {steps / selects:.1f} steps; "
          f"the random policy's loop {random_loop:.2f} us/step")
    for name, value in us.items():
        print(f"    {name:24s} calls {value:.3f} us/step = {value / random_loop:6.2%} of it")


def load_old(old_tree: str) -> ModuleType:
    """``learning`` of ``old_tree``, then forgotten, so the current tree's can be imported."""
    sys.path.insert(0, old_tree)
    old = importlib.import_module("learning")
    for name in [m for m in sys.modules if m == "learning" or m.startswith("learning.")]:
        sys.modules["old_" + name] = sys.modules.pop(name)
    sys.path.pop(0)
    return old


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tree", help="the tree to measure (e.g. .)")
    parser.add_argument("old_tree", nargs="?", help="a tree to compare profit sharing with")
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=9)
    args = parser.parse_args()
    old = load_old(args.old_tree) if args.old_tree else None
    sys.path.insert(0, args.tree)
    learning = importlib.import_module("learning")
    params = learning.LearningParams()
    for spec in ("ps", "q", "sarsa"):
        print(spec)
        for task in ("static", "flee", "random"):
            def make(spec: str = spec) -> Any:
                return learning.make_learner(spec, params, random.Random(7))

            drivers = {spec: make()}
            if spec == "ps":
                drivers = {"ps": make(),
                           "ps + SampleRecorder": learning.SampleRecorder(make(), params)}
                if old is not None:
                    drivers["old tree's ps"] = old.ProfitSharing(old.LearningParams(),
                                                                 random.Random(7))
            measure(task, drivers, make(), args.trials, args.rounds)


if __name__ == "__main__":
    main()
