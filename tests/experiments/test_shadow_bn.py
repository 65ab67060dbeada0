"""The shadow network: a run without the BN learns the network at improve_at and keeps it
(run.json's ``shadow_bn`` block, samples.csv) without applying it, and the tables never count
it as the improvement's."""

from __future__ import annotations

import json
from pathlib import Path

from experiments.config import load_config
from experiments.report.build import render_report
from experiments.run.runner import run
from experiments.store.rundata import load_run, load_runs
from experiments.store.rundir import write_run

BASE = ['experiment.task="b"', "experiment.trials=40", "sim.e_ca0=400"]


def test_the_shadow_changes_no_trial_and_is_the_network_ps_bn_applies(tmp_path: Path) -> None:
    shadow = run(load_config(overrides=BASE), 3)
    plain = run(load_config(overrides=[*BASE, "experiment.shadow_bn=false"]), 3)
    applied = run(load_config(overrides=[*BASE, 'experiment.method="ps+bn"']), 3)
    assert shadow.records == plain.records
    assert (shadow.strengths == plain.strengths).all()
    assert plain.improvement is None
    assert shadow.improvement is not None and applied.improvement is not None
    assert not shadow.improvement.applied and applied.improvement.applied
    assert shadow.improvement.edges == applied.improvement.edges
    assert shadow.improvement.boosted == applied.improvement.boosted

    folder = write_run(shadow, tmp_path)
    info = json.loads((folder / "run.json").read_text())
    assert "bn" not in info
    assert info["shadow_bn"]["edges"] == [list(e) for e in applied.improvement.edges]
    files = {p.name for p in folder.iterdir()}
    assert "samples.csv" in files
    assert not files & {"strengths_before.csv", "strengths_after.csv"}
    back = load_run(folder)
    assert back.bn is None and back.edges_at_r is None
    assert back.shadow_bn is not None
    assert back.shadow_bn.edges == applied.improvement.edges


def test_table_4_counts_only_the_runs_that_applied_the_network(tmp_path: Path) -> None:
    for seed in (0, 1):
        for method in ("ps", "ps+bn"):
            config = load_config(overrides=[*BASE, f'experiment.method="{method}"'])
            write_run(run(config, seed), tmp_path)
    runs = load_runs(tmp_path)
    assert sum(r.shadow_bn is not None for r in runs) == 2
    report = render_report(runs)
    row = next(line for line in report.splitlines() if line.startswith("| edges at R, ours"))
    assert "(n=2)" in row  # the two ps+bn seeds, not the ps runs' shadows too
