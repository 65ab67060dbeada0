"""A run: reproducible bytes, learning on task (a), ps and ps+bn paired, the improvement."""

from __future__ import annotations

from pathlib import Path

import pytest
from experiments_helpers import planted_memory

from experiments.config import load_config
from experiments.run.metrics import SetSummary, set_summary
from experiments.run.runner import Runner, run
from experiments.store.rundir import write_run
from experiments.store.strengths import load_strengths
from learning import SampleMemory, SampleRows
from sim import ACTION_NAMES, N_STATES, STATE_NAMES, state_names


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
    assert bn.improvement is not None and bn.improvement.applied
    assert ps.improvement is not None and not ps.improvement.applied  # the shadow network


def test_fork_continues_exactly_like_a_fresh_run() -> None:
    config = _config('experiment.task="c"', 'experiment.method="ps+bn"', "experiment.trials=30")
    runner = Runner(_config('experiment.task="c"', "experiment.trials=30"), 1)
    runner.run_trials(15)
    twin = runner.fork(config)
    twin.improve()
    twin.run_trials(30)
    fresh = run(config, 1)
    assert twin.records == fresh.records
    assert (twin.learner.value_table() == fresh.strengths).all()


@pytest.mark.parametrize("layout", ["walls8", "other_split_walls8"])
def test_the_configured_layout_names_the_run_files(tmp_path: Path, layout: str) -> None:
    config = _config(f'sim.sensor_layout="{layout}"', 'experiment.task="b"',
                     'experiment.method="ps+bn"', "experiment.trials=30", "sim.e_ca0=300")
    names = state_names(config.sim)
    assert names != STATE_NAMES
    folder = write_run(run(config, 1), tmp_path)
    for table in ("strengths.csv", "strengths_before.csv", "strengths_after.csv"):
        assert len(load_strengths(folder / table, names)) == N_STATES
        with pytest.raises(ValueError, match="not a strength table"):
            load_strengths(folder / table, STATE_NAMES)
    header = (folder / "samples.csv").read_text().splitlines()[0]
    assert header.split(",") == [*names, "R"]
    # The boost finds a node by the layout's name.
    runner = Runner(config, 3)
    runner.recorder.memory = planted_memory(names=names)
    (boosted,) = runner.improve().boosted
    assert (boosted.state, boosted.action) == (names[3], ACTION_NAMES[5])


def test_the_improvement_boosts_the_planted_pair_by_r_im() -> None:
    config = _config('experiment.method="ps+bn"', "experiment.trials=4",
                     'sim.sensor_layout="split"')  # planted_memory's names
    runner = Runner(config, 3)
    runner.recorder.memory = planted_memory()
    improvement = runner.improve()
    assert improvement.n_samples == 200
    assert improvement.edges_at_r == 1 and len(improvement.edges) == 1
    assert [(b.state, b.action, b.probability) for b in improvement.boosted] == [
        (STATE_NAMES[3], ACTION_NAMES[5], 1.0)]
    delta = improvement.strengths_after - improvement.strengths_before
    assert delta[3, 5] == config.learning.r_im == 100.0
    delta[3, 5] = 0.0
    assert not delta.any()


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_the_calibrated_defaults_still_learn_task_a(seed: int) -> None:
    """At the calibrated defaults every one of 10 seeds reached >= 0.56 in set 6 of task (a)
    (docs/reconstruction.md); a change that breaks learning fails here."""
    sets = set_summary(run(_config("experiment.trials=600"), seed).records)
    rates = [s.success_rate for s in sets]
    assert rates[-1] >= 0.45, rates
    assert rates[-1] > rates[0] + 0.3, rates


def test_set_summary_leaves_sets_without_success_empty() -> None:
    config = _config("experiment.trials=3", "sim.e_ca0=5", "sim.e_run=1")  # 5 steps, no win
    sets = set_summary(run(config, 0).records)
    assert sets == [SetSummary(set=1, trials=3, success_rate=0.0, mean_steps_success=None,
                               mean_steps_all=5.0)]


def test_a_negative_seed_is_refused() -> None:
    with pytest.raises(ValueError, match="seed"):
        Runner(_config(), -1)


def test_a_node_whose_best_p_is_zero_is_boosted_only_when_asked() -> None:
    """State 3 decides the outcome only by being selected at all: never selected (none)
    wins, actions 2 and 5 always lose. R depends on it (an edge), yet no action of it raises
    p(R = positive): eq. 4's argmax is 0 for both, so by default nothing is boosted; with
    learning.boost_p0 the literal argmax (the first of the tie, action 2) is, as in round 1."""
    memory = SampleMemory(SampleRows.TRIAL)
    for i in range(300):
        row = [-1] * N_STATES
        row[3] = (-1, 5, 2)[i % 3]
        memory.add_trial(row, success=row[3] == -1)
    for boost_p0, expected in ((False, []), (True, [(STATE_NAMES[3], ACTION_NAMES[2], 0.0)])):
        config = _config('experiment.method="ps+bn"', "experiment.trials=4",
                         f"learning.boost_p0={str(boost_p0).lower()}",
                         'sim.sensor_layout="split"')  # STATE_NAMES' layout
        runner = Runner(config, 0)
        runner.recorder.memory = memory
        improvement = runner.improve()
        assert improvement.edges_at_r == 1
        assert [(b.state, b.action, b.probability) for b in improvement.boosted] == expected
