"""A run's memory does not grow with its trials (issue 11, item 13): trial rows go to a file
as they are made, and a trial's world is freed when the trial ends (the learner's sample
memory is the learning package's, and left out here). ``benchmarks/memory.py`` measures the
peak RSS of whole runs."""

from __future__ import annotations

import gc
import pickle
import tracemalloc

import pymunk

from experiments.config import load_config
from experiments.run.runner import Runner
from experiments.run.trial_log import TrialLog, TrialRecord

SHORT = ["experiment.trials=2000", "sim.e_ca0=20"]


def test_trial_rows_do_not_stay_in_memory() -> None:
    runner = Runner(load_config(overrides=SHORT), 0)
    runner.run_trials(300)
    tracemalloc.start(1)  # the allocating line: the learner's memory allocates in learning/
    try:
        before = tracemalloc.take_snapshot()
        runner.run_trials(1300)
        gc.collect()
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    grown = sum(stat.size_diff for stat in after.compare_to(before, "traceback")
                if not any("learning" in frame.filename for frame in stat.traceback))
    assert grown < 48 * 1024, f"{grown} bytes more after 1000 trials"
    assert len(runner.records) == 1300 and runner.records[-1].trial == 1300


def _spaces() -> int:
    return sum(1 for o in gc.get_objects() if isinstance(o, pymunk.Space))


def test_dead_worlds_do_not_pile_up() -> None:
    gc.collect()
    before = _spaces()  # live ones (e.g. worlds the sim keeps for reuse)
    runner = Runner(load_config(overrides=SHORT), 1)
    runner.run_trials(2000)
    grown = _spaces() - before  # garbage is counted too: no collection in between
    assert grown <= 2, f"{grown} more pymunk spaces after 2000 trials"


def test_a_log_travels_with_its_rows_and_goes_on_where_it_was() -> None:
    log = TrialLog()
    for t in range(1, 251):
        log.append(TrialRecord(t, t % 3 == 0, t, 0.5, 0, 1, 0))
    twin = pickle.loads(pickle.dumps(log))
    twin.append(TrialRecord(251, True, 7, 1.0, 0, 1, 0))
    assert twin.records()[:250] == log.records() and len(twin) == 251 and len(log) == 250
    assert twin.summaries()[:2] == log.summaries()[:2]
    assert [s.trials for s in twin.summaries()] == [100, 100, 51]
    assert len(pickle.dumps(log)) < 4000  # compressed, not 250 objects
