"""`pursuit-bn structure`: every row definition learned from one ps prefix."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.commands.structure import structure_study
from experiments.config import load_config
from experiments.run.runner import run
from learning import SampleRows


def test_structure_study_matches_the_ps_bn_improvement_under_each_definition() -> None:
    overrides = ['experiment.task="c"', "experiment.trials=40"]
    rows = structure_study(load_config(overrides=overrides), 4)
    assert [r.sample_rows for r in rows] == [d.value for d in SampleRows]
    for row in rows:
        bn = run(load_config(overrides=[*overrides, 'experiment.method="ps+bn"',
                                        f'learning.sample_rows="{row.sample_rows}"']), 4)
        assert bn.improvement is not None
        assert row.edges_at_r == bn.improvement.edges_at_r
        assert row.n_samples == bn.improvement.n_samples
        assert row.boosted == len(bn.improvement.boosted)
    trial_rows = next(r for r in rows if r.sample_rows == "trial")
    assert trial_rows.n_samples == 20  # one row per trial before improve_at


def test_every_definition_finds_the_planted_relation() -> None:
    """The planted memory (experiments_helpers.py) gives the same rows under every
    definition: 200 samples, one edge at R, state 3's winning action boosted with p = 1."""
    from experiments_helpers import planted_memory

    from experiments.commands.structure import memory_study

    rows = memory_study(planted_memory(), load_config(), 0, search_seed=1)
    assert [(r.sample_rows, r.n_samples, r.edges, r.edges_at_r, r.boosted,
             r.boosted_on_le2_samples, r.boosted_p1) for r in rows] == [
        (d.value, 200, 1, 1, 1, 0, 1) for d in SampleRows]


def test_structure_command_writes_csv_and_table(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["structure", "--task", "a", "--seeds", "2", "--trials", "30", "--workers", "1",
                 "--out", str(tmp_path), "--quiet"])
    assert code == 0
    with open(tmp_path / "structure.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2 * len(SampleRows)
    assert "edges at R (a; paper 8)" in (tmp_path / "structure.md").read_text()
    assert "episode_newest" in capsys.readouterr().out


def test_structure_of_a_value_learner_uses_its_own_trials(tmp_path: Path) -> None:
    """--method q: the samples are Q-learning's trials up to improve_at, those of its q+bn
    twin (the same prefix), and the CSV says whose they are."""
    rows = structure_study(load_config(overrides=['experiment.task="a"', "experiment.trials=40",
                                                  'experiment.method="q"']), 2)
    bn = run(load_config(overrides=['experiment.task="a"', "experiment.trials=40",
                                    'experiment.method="q+bn"', 'learning.sample_rows="trial"']),
             2)
    trial_rows = next(r for r in rows if r.sample_rows == "trial")
    assert bn.improvement is not None and trial_rows.learner == "q"
    assert (trial_rows.n_samples, trial_rows.edges_at_r) == (bn.improvement.n_samples,
                                                             bn.improvement.edges_at_r)
    assert main(["structure", "--task", "a", "--method", "q", "--seeds", "1", "--trials", "30",
                 "--workers", "1", "--out", str(tmp_path), "--quiet"]) == 0
    with open(tmp_path / "structure.csv", newline="") as handle:
        assert {r["learner"] for r in csv.DictReader(handle)} == {"q"}
    assert "sample rows (q)" in (tmp_path / "structure.md").read_text()
