"""A run: reproducible bytes, learning on task (a), ps and ps+bn paired, the improvement."""

from __future__ import annotations

from pathlib import Path

import pytest

from bayes import DiscreteData, best_values, learn_structure
from experiments.config import load_config
from experiments.run import Runner, run, set_summary
from experiments.store import write_run
from learning import NONE
from sim import ACTION_NAMES, STATE_NAMES


def _config(*overrides: str):  # type: ignore[no-untyped-def]
    return load_config(overrides=list(overrides))


def test_same_config_and_seed_give_the_same_bytes(tmp_path: Path) -> None:
    config = _config('experiment.task="c"', 'experiment.method="ps+bn"', "experiment.trials=60")
    first = write_run(run(config, 5), tmp_path / "one")
    second = write_run(run(config, 5), tmp_path / "two")
    assert first.name == second.name
    names = sorted(p.name for p in first.iterdir())
    assert names == sorted(p.name for p in second.iterdir())
    assert {"trials.csv", "run.json", "strengths.csv", "timing.json", "samples.csv",
            "strengths_before.csv", "strengths_after.csv"} <= set(names)
    for name in names:
        if name != "timing.json":
            assert (first / name).read_bytes() == (second / name).read_bytes(), name
    other = run(config, 6)
    assert [r.steps for r in other.records] != [r.steps for r in run(config, 5).records]


def test_ps_and_ps_bn_are_identical_up_to_improve_at() -> None:
    ps = run(_config('experiment.task="b"', "experiment.trials=40"), 2)
    bn = run(_config('experiment.task="b"', 'experiment.method="ps+bn"',
                     "experiment.trials=40"), 2)
    assert ps.records[:20] == bn.records[:20]
    assert bn.improvement is not None
    assert ps.improvement is None


def test_fork_continues_exactly_like_a_fresh_run() -> None:
    config = _config('experiment.task="c"', 'experiment.method="ps+bn"', "experiment.trials=30")
    runner = Runner(_config('experiment.task="c"', "experiment.trials=30"), 1)
    runner.run_trials(15)
    twin = runner.fork(config)
    twin.improve()
    twin.run_trials(30)
    fresh = run(config, 1)
    assert twin.records == fresh.records
    assert (twin.learner.strength_array() == fresh.strengths).all()


def test_the_improvement_boosts_exactly_the_argmax_pairs() -> None:
    config = _config('experiment.method="ps+bn"', "experiment.trials=120")
    runner = Runner(config, 3)
    runner.run_trials(60)
    memory = runner.learner.memory
    data = DiscreteData.from_columns(memory.columns(), states=memory.states())
    dag = learn_structure(data, tabu_length=config.bayes.tabu_length, seed=runner.search_seed)
    expected = best_values(dag, data, "R", "positive", exclude=(NONE,))
    improvement = runner.improve()
    boosted = {(STATE_NAMES.index(b.node), ACTION_NAMES.index(b.value)) for b in expected}
    delta = improvement.strengths_after - improvement.strengths_before
    changed = {(int(s), int(a)) for s, a in zip(*delta.nonzero(), strict=True)}
    assert changed == boosted
    for s, a in boosted:
        after = improvement.strengths_after[s, a]
        assert after == min(config.learning.s_max,
                            improvement.strengths_before[s, a] + config.learning.r_im)
    assert improvement.edges_at_r == len([e for e in improvement.edges if "R" in e])
    assert improvement.n_samples == len(memory)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_the_calibrated_defaults_still_learn_task_a(seed: int) -> None:
    """At the calibrated defaults every one of 10 seeds reached >= 0.56 in set 6 of task (a)
    (docs/reconstruction.md); a change that breaks learning fails here."""
    sets = set_summary(run(_config("experiment.trials=600"), seed).records)
    rates = [s["success_rate"] for s in sets]
    assert rates[-1] >= 0.45, rates
    assert rates[-1] > rates[0] + 0.3, rates


def test_set_summary_leaves_sets_without_success_empty() -> None:
    config = _config("experiment.trials=3", "sim.e_ca0=5", "sim.e_run=1")  # 5 steps, no win
    sets = set_summary(run(config, 0).records)
    assert sets == [{"set": 1, "trials": 3, "success_rate": 0.0, "mean_steps_success": None,
                     "mean_steps_all": 5.0}]


def test_a_negative_seed_is_refused() -> None:
    with pytest.raises(ValueError, match="seed"):
        Runner(_config(), -1)
