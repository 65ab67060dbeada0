"""The tune objectives on hand-made runs: the last-half success rate, the steps (a task with
no success is worst), and paper-pm's terms worked out by hand."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from experiments.config import load_config
from experiments.run.runner import TrialRecord
from experiments.store.rundata import BnSummary, RunData
from experiments.tune.objectives import (
    WORST_STEPS,
    last_half_success,
    make_objective,
    mean_steps,
    paper_pm_terms,
    per_seed,
    truncated,
)


def _run(task: str, seed: int, outcome: Callable[[int], int | None], edges_at_r: int = 0,
         trials: int = 2000) -> RunData:
    """A run whose trial t succeeds with ``outcome(t)`` steps, or fails (None) after 9."""
    records = []
    for t in range(1, trials + 1):
        steps = outcome(t)
        records.append(TrialRecord(t, steps is not None, steps or 9, 0.0, 0, 0, 0))
    config = load_config(overrides=[f'experiment.task="{task}"', f"experiment.trials={trials}"])
    shadow = BnSummary(100, [("R", f"s{i}") for i in range(edges_at_r)], [])
    return RunData(f"{task}-s{seed}", config, seed, records, None, shadow_bn=shadow)


def test_success_is_the_last_half_and_its_intermediate_the_first_sets() -> None:
    run = _run("a", 0, lambda t: 10 if t > 100 else None, trials=200)
    assert last_half_success([run]) == 1.0
    assert last_half_success(truncated([run], 100)) == 0.0  # trials 51-100 all fail
    other = _run("a", 1, lambda t: 10 if t % 4 == 0 else None, trials=200)
    assert last_half_success([run, other]) == pytest.approx(0.625)
    assert per_seed(make_objective("success"), [run, other]) == {0: 1.0, 1: 0.25}


def test_steps_is_worst_when_a_task_never_succeeds() -> None:
    a0 = _run("a", 0, lambda t: 100 if t % 2 else None, trials=100)
    a1 = _run("a", 1, lambda t: 300 if t % 2 else None, trials=100)
    never = _run("b", 0, lambda t: None, trials=100)
    assert mean_steps([a0, a1]) == 200.0
    assert mean_steps([a0, never]) == WORST_STEPS
    assert make_objective("steps").direction == "minimize"


def test_paper_pm_terms_by_hand() -> None:
    # Task (a): successes on even trials, 400 steps in the first half and 500 in the second;
    # set 10 has a success rate of 0.5; its shadow network has 4 edges at R.
    a = _run("a", 0, lambda t: (400 if t <= 1000 else 500) if t % 2 == 0 else None, 4)
    # Task (b): never a success, 1 edge at R; (c) not run: e_c = 3 from the fixed config.
    b = _run("b", 0, lambda t: None, 1)
    weights = {"w_s": 1.0, "w_a": 2.0, "w_t": 1.0, "w_b": 0.5}
    terms = paper_pm_terms([a, b], weights, edges_c=3.0)
    steps = abs(400 - 492.93) / 492.93 + abs(500 - 475.95) / 475.95 + 1.0 + 1.0
    assert terms == pytest.approx({
        "steps": steps,
        "set 10": 2.0 * (0.7 - 0.5) / 0.7,
        "table 4": abs(4 - 8) / 8,
        "(b) represented": 0.5 * max(0.0, 2 - 1, 3.0 - 1),
    })
    objective = make_objective("paper-pm", {"w_a": 2.0, "w_b": 0.5}, edges_c=3.0)
    assert objective.value([a, b]) == pytest.approx(sum(terms.values()))
    assert not objective.partial and objective.direction == "minimize"


def test_paper_pm_uses_the_runs_own_task_c() -> None:
    c = _run("c", 0, lambda t: None, 2)
    b = _run("b", 0, lambda t: None, 1)
    terms = paper_pm_terms([b, c], {"w_s": 0.0, "w_a": 1.0, "w_t": 1.0, "w_b": 1.0},
                           edges_c=9.0)
    assert terms["table 4"] == 1.0  # |2 - 1|
    assert terms["(b) represented"] == 1.0  # max(0, 2 - 1, 2 - 1): ē_c is (c)'s own 2
    assert "set 10" not in terms
