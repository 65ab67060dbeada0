"""Issue 26 item 5, the phase breakdown: every run folder has phases.csv (the step at which
the CA first had the EA within Vr, per trial), listed in its manifest, read back with the
run; the report's "Phases" table splits the successful trials' steps at it. trials.csv keeps
its bytes (the golden digests)."""

from __future__ import annotations

import json
from pathlib import Path

from experiments.config import load_config
from experiments.report.tables import phase_means, phases_table
from experiments.run.runner import Runner, run
from experiments.store.rundata import load_run
from experiments.store.rundir import PHASES_FILE, write_run


def test_phases_csv_is_written_listed_and_read_back(tmp_path: Path) -> None:
    config = load_config(overrides=['experiment.task="b"', "experiment.trials=40"])
    result = run(config, 0)  # one capture, trial 30
    assert len(result.first_seen) == 40
    for record, seen in zip(result.records, result.first_seen, strict=True):
        assert -1 <= seen <= record.steps
        if record.success:  # a capture is within Vr
            assert 0 < seen < record.steps
    folder = write_run(result, tmp_path)
    assert PHASES_FILE in json.loads((folder / "manifest.json").read_text())["files"]
    assert (folder / PHASES_FILE).read_text().splitlines()[:2] == [
        "trial,first_seen", f"1,{result.first_seen[0]}"]
    data = load_run(folder)
    assert data.first_seen == result.first_seen
    assert phase_means(data, 0) is None  # no success up to improve_at (20)
    means = phase_means(data, 1)
    assert means is not None
    wins = [(t, r.steps) for r, t in zip(data.records, data.first_seen, strict=True)
            if r.success and r.trial > data.split]
    assert means == (sum(t for t, _ in wins) / len(wins),
                     sum(s - t for t, s in wins) / len(wins))
    table = "\n".join(phases_table([data], [data.task]))
    # the paper's (b) PM, sets 11-20, beside ours
    assert "before the first detection" in table and "315.07" in table


def test_a_fork_carries_the_phases() -> None:
    config = load_config(overrides=['experiment.task="c"', "experiment.trials=30"])
    runner = Runner(config, 1)
    runner.run_trials(15)
    twin = runner.fork(config)
    twin.run_trials(30)
    assert twin.result().first_seen == run(config, 1).first_seen


def test_an_older_folder_without_phases_still_loads(tmp_path: Path) -> None:
    config = load_config(overrides=['experiment.task="a"', "experiment.trials=20"])
    folder = write_run(run(config, 0), tmp_path)
    (folder / PHASES_FILE).unlink()
    manifest = json.loads((folder / "manifest.json").read_text())
    del manifest["files"][PHASES_FILE]
    (folder / "manifest.json").write_text(json.dumps(manifest))
    data = load_run(folder)
    assert data.first_seen is None and phase_means(data, 0) is None
    assert phases_table([data], [data.task]) == [
        "No run folder has phases.csv (written by older code)."]
