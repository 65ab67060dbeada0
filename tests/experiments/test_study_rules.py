"""docs/study/rungs.py applies docs/preregistration-study.md's stage-2 rules as written: the
band, the ranking, one rung per scenario, the variants, the widened band; and reads baselines
only."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from experiments_helpers import load_script

rules = load_script("docs/study/rungs.py")


def fake_run(ladder: Path, scenario: str, task: str, method: str, seed: int,
             rate_500: float, rate_1000: float) -> None:
    """A complete run folder whose set 5 and set 10 succeed at the given rates (the other
    trials fail)."""
    folder = ladder / scenario / f"{task}-{method}-s{seed}-0000000000"
    folder.mkdir(parents=True)
    wins = [0] * 2000
    for first, rate in ((401, rate_500), (901, rate_1000)):
        for k in range(round(rate * 100)):
            wins[first - 1 + k] = 1
    (folder / "trials.csv").write_text(
        "trial,success\n" + "".join(f"{i},{w}\n" for i, w in enumerate(wins, start=1)))
    (folder / "run.json").write_text(json.dumps(
        {"seed": seed, "config": {"experiment": {"method": method, "task": task},
                                  "sim": {"e_ca0": 1000.0}}}))
    (folder / "timing.json").write_text(json.dumps({"trial_loop_seconds": 10.0}))
    (folder / "manifest.json").write_text("{}")


def fill(ladder: Path, scenario: str, task: str, rates: dict[str, tuple[float, float]]) -> None:
    for method, (r5, r10) in rates.items():
        for seed in (910, 911):
            fake_run(ladder, scenario, task, method, seed, r5, r10)


MID = {"ps": (0.4, 0.5), "q": (0.5, 0.6), "sarsa": (0.5, 0.5)}


def test_the_band_the_ranking_and_one_rung_per_scenario(tmp_path: Path) -> None:
    fill(tmp_path, "corridor", "a", MID)
    fill(tmp_path, "corridor", "b", dict.fromkeys(MID, (0.5, 0.5)))  # at 0.5: ranked first
    fill(tmp_path, "cluttered", "c", {**MID, "q": (0.75, 0.8)})
    fill(tmp_path, "short-sight", "c", {**MID, "ps": (0.15, 0.5)})  # widened band only
    fill(tmp_path, "low-energy", "a", {**MID, "q": (0.95, 0.95)})  # too easy for q
    table = rules.qualification(rules.read_ladder(tmp_path))
    tiers = {row: tier for row, _, _, tier in table}
    assert tiers == {("corridor", "a"): 0, ("corridor", "b"): 0, ("cluttered", "c"): 0,
                     ("short-sight", "c"): 1, ("low-energy", "a"): 2}
    # Two scenarios qualify in the band: corridor's second row fills the third place.
    assert rules.choose_rungs(table, widen=False) == [
        ("corridor", "b"), ("cluttered", "c"), ("corridor", "a")]
    # Widened, short-sight's row joins after the band's rows and takes a scenario's place.
    assert rules.choose_rungs(table, widen=True) == [
        ("corridor", "b"), ("cluttered", "c"), ("short-sight", "c")]
    assert rules.variants_asked(table) == [
        "short-sight (c): easier, sim.e_ca0 doubled", "low-energy (a): harder, sim.e_ca0 halved"]


def test_a_variant_ladder_joins_as_rows_of_its_scenario(tmp_path: Path) -> None:
    fill(tmp_path / "main", "low-energy", "a", {**MID, "q": (0.95, 0.95)})
    fill(tmp_path / "half-energy", "low-energy", "a", MID)
    data = rules.read_ladder(tmp_path / "main")
    data.update(rules.read_ladder(tmp_path / "half-energy", "half-energy"))
    table = rules.qualification(data)
    assert rules.choose_rungs(table, widen=False) == [("low-energy+half-energy", "a")]
    assert rules.variants_asked(table) == ["low-energy (a): harder, sim.e_ca0 halved"]


def test_a_run_with_the_network_is_refused(tmp_path: Path) -> None:
    fake_run(tmp_path, "corridor", "a", "ps+bn", 910, 0.5, 0.5)
    with pytest.raises(SystemExit, match="baselines only"):
        rules.read_ladder(tmp_path)


def test_stage_1s_point_is_the_rules_on_the_committed_studies(
        capsys: pytest.CaptureFixture[str]) -> None:
    """docs/study/learners.toml holds the point docs/calibration/learners_rule.py picks from
    stage 1's two points.csv files (committed beside it)."""
    import tomllib

    from experiments_helpers import ROOT

    rule = load_script("docs/calibration/learners_rule.py")
    study = ROOT / "docs" / "study"
    rule.main(study / "hyperparameters-q.csv", study / "hyperparameters-sarsa.csv")
    chosen = next(line for line in capsys.readouterr().out.splitlines() if "**default**" in line)
    values = [float(cell) for cell in chosen.strip("|").split("|")[:4]]
    table = tomllib.loads((study / "learners.toml").read_text())["learning"]
    assert values == [table[key.removeprefix("learning.")] for key in rule.KEYS]


def test_the_written_study_file_is_one_the_study_command_reads(tmp_path: Path) -> None:
    """rungs.py --write gives a study file `pursuit-bn study` accepts, with the registered
    design and each rung's b as the baselines' mean success in the set before improve_at."""
    import shutil

    from experiments_helpers import ROOT

    from experiments.config.study_file import read_study

    fill(tmp_path / "ladder", "corridor", "b", MID)
    fill(tmp_path / "half", "low-energy", "a", MID)
    data = rules.read_ladder(tmp_path / "ladder")
    data.update(rules.read_ladder(tmp_path / "half", "half"))
    path = tmp_path / "study.toml"
    path.write_text(rules.study_file(data, [("corridor", "b"), ("low-energy+half", "a")],
                                     seeds=12))
    shutil.copy(ROOT / "docs" / "study" / "learners.toml", tmp_path / "learners.toml")
    spec = read_study(path)
    assert (spec.seed_range, spec.improve_at) == (range(1000, 1012), (500, 1000))
    assert [learner.method.name for learner in spec.learners] == ["ps", "q", "sarsa"]
    assert "q = [0.500, 0.600]" in path.read_text()
    assert [r.label for r in spec.rungs] == ["corridor (b)", "low-energy [sim.e_ca0=1000.0] (a)"]


def test_the_summary_finds_every_members_planning_sd_in_the_registration(
        tmp_path: Path) -> None:
    # docs/study/summary.py puts each member's planning SD (stage 3's table) beside the SD
    # observed; here on made-up differences (0.01 · seed parity: SD about 0.005).
    summary = load_script("docs/study/summary.py")
    spec = summary.read_study(summary.ROOT / "docs" / "study" / "study.toml")
    csv = tmp_path / "differences.csv"
    csv.write_text("member,seed,difference\n" + "".join(
        f"{m.name},{s},{0.01 * (s % 2)!r}\n" for m in spec.members() for s in spec.seed_range))
    lines = summary.summary(spec, csv, summary.REGISTRATION.read_text())
    assert len(lines) == 2 + 36
    assert lines[2].split(" | ")[6:] == ["0.0050", "0.0909", "1.00 / 1.00 |"]
    assert lines[6].split(" | ")[6:] == ["0.0050", "0.2469", "0.26 / 0.00 |"]  # q @500 W1
    with pytest.raises(ValueError, match="no planning SD"):
        summary.summary(spec, csv, "")


def test_docs_study_md_holds_the_family_table_of_the_committed_differences() -> None:
    # docs/study.md's family table is `pursuit-bn study --table docs/study/differences.csv
    # docs/study/study.toml`, row for row.
    from experiments.config.study_file import read_study
    from experiments.report.study_family import table_from_csv

    root = Path(__file__).resolve().parents[2]
    spec = read_study(root / "docs" / "study" / "study.toml")
    rows = [line for line in table_from_csv(root / "docs" / "study" / "differences.csv", spec)
            if line.startswith("| ")]
    assert len(rows) == 1 + 36  # the header and the members
    doc = (root / "docs" / "study.md").read_text().splitlines()
    for row in rows:
        assert row in doc, row
