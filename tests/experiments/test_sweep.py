"""`pursuit-bn sweep`: the grid, its validation, and a small sweep's CSV and plots."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.commands.sweep import expand_grid, parse_sweeps, sweep_points


def test_expand_grid_is_the_product_first_key_slowest() -> None:
    grid = expand_grid({"sim.vr": [60, 100, 140], "sim.e_run": [2, 3]})
    assert grid == [{"sim.vr": v, "sim.e_run": e} for v in (60, 100, 140) for e in (2, 3)]
    assert expand_grid({}) == [{}]
    assert expand_grid({"sim.vr": []}) == []
    assert expand_grid({"sim.ca_start": [[100, 250], [150, 250]]}) == [
        {"sim.ca_start": [100, 250]}, {"sim.ca_start": [150, 250]}]


def test_parse_sweeps_reads_toml_arrays() -> None:
    assert parse_sweeps(["sim.vr=[60, 100.5]", "sim.reward_detect=[true,false]"]) == {
        "sim.vr": [60, 100.5], "sim.reward_detect": [True, False]}


@pytest.mark.parametrize(("texts", "fixed", "match"), [
    (["sim.bogus=[1,2]"], [], "unknown key"),
    (["sim.vr=100"], [], "non-empty TOML array"),
    (["sim.vr=[]"], [], "non-empty TOML array"),
    (["sim.vr=[1,"], [], "not a TOML value"),
    (["sim.vr=[1,1]"], [], "repeat"),
    (["sim.vr=[1,2]", "sim.vr=[3]"], [], "twice"),
    (["experiment.task=[\"a\"]"], [], "several tasks"),
    (["sim.vr=[1,2]"], ["sim.vr=3"], "both fixed"),
])
def test_parse_sweeps_rejects_bad_input(texts: list[str], fixed: list[str], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        parse_sweeps(texts, fixed)


def test_sweep_points_validate_every_value() -> None:
    with pytest.raises(ValueError, match=r"sweep point sim.vr=-5.*sim.vr"):
        sweep_points({"sim.vr": [100, -5]}, ["a"])
    points = sweep_points({"sim.vr": [100, 120]}, ["a", "b"], overrides=["sim.e_run=2"])
    assert [(p.params["sim.vr"], p.config.experiment.task) for p in points] == [
        (100, "a"), (100, "b"), (120, "a"), (120, "b")]
    assert all(p.config.sim.e_run == 2.0 for p in points)


@pytest.mark.parametrize("argv", [
    ["--sweep", "sim.vr=[60,-1]"],
    ["--sweep", "sim.nope=[1]"],
    ["--sweep", "sim.vr=60"],
    [],
    ["--sweep", "sim.vr=[60]", "--task", "d"],
    ["--sweep", "sim.vr=[60]", "--method", "ps,pm"],
    ["--sweep", "sim.vr=[60]", "--seeds", "0"],
    ["--sweep", "sim.vr=[60]", "--set", "sim.e_run=-1"],
])
def test_bad_sweeps_exit_2_with_one_line_and_write_nothing(
        tmp_path: Path, argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code = main(["sweep", "--trials", "20", "--out", str(out), "--workers", "1", "--quiet",
                 *argv])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err
    assert not out.exists()


def test_a_small_sweep_writes_a_flat_csv_and_plots(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    argv = ["sweep", "--task", "a", "--sweep", "sim.vr=[100,140]", "--sweep",
            "sim.e_run=[2,3]", "--seeds", "1", "--trials", "20", "--set", "sim.e_ca0=300",
            "--workers", "1", "--quiet", "--out", str(out)]
    assert main(argv) == 0
    with open(out / "sweep.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4 * 2  # 4 points x 2 methods x 1 seed x 1 set
    assert list(rows[0])[:6] == ["run", "task", "method", "seed", "sim.vr", "sim.e_run"]
    assert {(r["sim.vr"], r["sim.e_run"], r["method"]) for r in rows} == {
        (v, e, m) for v in ("100", "140") for e in ("2", "3") for m in ("ps", "ps+bn")}
    assert all(r["edges_at_r"] == "" for r in rows if r["method"] == "ps")
    for name in ("sweep_sim.vr.png", "sweep_sim.e_run.png", "sweep_heatmap.png"):
        assert (out / "figures" / name).stat().st_size > 0
    runs = sorted(p.name for p in out.iterdir() if p.name[0] in "abc")
    assert len(runs) == 8
    # A rerun finds every run complete and rewrites the same CSV.
    before = (out / "sweep.csv").read_bytes()
    assert main(argv) == 0
    assert (out / "sweep.csv").read_bytes() == before


def test_sweep_table_averages_sets_over_seeds_and_leaves_no_success_empty() -> None:
    from experiments.report.sweep_tables import sweep_table

    def row(seed: int, value: int, set_: int, rate: float, steps: float | None) -> dict:
        return {"task": "a", "method": "ps", "seed": seed, "sim.vr": value, "set": set_,
                "trials": 10, "success_rate": rate, "mean_steps_success": steps}

    rows = [row(0, 60, 1, 0.0, None), row(0, 60, 2, 0.5, 300.0),
            row(1, 60, 1, 0.2, 100.0), row(1, 60, 2, 0.3, 200.0),
            row(0, 140, 1, 0.0, None), row(0, 140, 2, 0.0, None)]
    table = sweep_table(rows, ["sim.vr"])
    lines = table.splitlines()
    assert lines[0] == "**task a**"
    # Pooled per seed: seed 0 has 5 wins of 300 steps; seed 1 has 2 of 100 and 3 of 200, so
    # 800 / 5 = 160 (not the mean of its sets' means, 150); the mean over seeds is 230.
    assert "| ps | 60 | 0.10 | 0.40 | 230 ± 889 (n=2) | 2 |" in table
    assert "| ps | 140 | 0.00 | 0.00 |  | 1 |" in table


def test_a_sweep_into_another_sweep_s_folder_is_refused_and_changes_nothing(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    common = ["sweep", "--task", "a", "--method", "ps", "--seeds", "1", "--trials", "10",
              "--workers", "1", "--quiet", "--out", str(out)]
    assert main([*common, "--sweep", "sim.vr=[100,140]"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    capsys.readouterr()
    for other, said in ((["--sweep", "sim.e_run=[2,3]"], "holds another sweep, over sim.vr"),
                        (["--sweep", "sim.vr=[100,140]", "--set", "sim.e_ca0=300"],
                         "another fixed config")):
        assert main([*common, *other]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and said in err, err
        assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    # The same keys over more values extend the sweep: its runs are reused, the table grows.
    assert main([*common, "--sweep", "sim.vr=[100,140,180]"]) == 0
    with open(out / "sweep.csv", newline="") as handle:
        assert {r["sim.vr"] for r in csv.DictReader(handle)} == {"100", "140", "180"}


def test_an_extension_with_fewer_tasks_methods_or_values_keeps_the_earlier_rows(
        tmp_path: Path) -> None:
    """sweep.csv used to be rewritten with the last grid alone."""
    out = tmp_path / "sweep"
    common = ["sweep", "--seeds", "1", "--trials", "10", "--workers", "1", "--quiet", "--out",
              str(out), "--sweep"]
    assert main([*common, "sim.vr=[100,140]", "--task", "a,b", "--method", "ps,ps+bn"]) == 0
    first = (out / "sweep.csv").read_bytes()
    assert main([*common, "sim.vr=[100]", "--task", "a", "--method", "ps"]) == 0
    assert (out / "sweep.csv").read_bytes() == first  # every run was there: the same table
    with open(out / "sweep.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert {(r["task"], r["method"], r["sim.vr"]) for r in rows} == {
        (t, m, v) for t in "ab" for m in ("ps", "ps+bn") for v in ("100", "140")}


@pytest.mark.parametrize("held", ["[]", "{}", '{"keys": 3}', "{\n"])
def test_a_sweep_json_that_is_no_definition_is_named(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], held: str) -> None:
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.json").write_text(held)
    assert main(["sweep", "--task", "a", "--method", "ps", "--seeds", "1", "--trials", "10",
                 "--workers", "1", "--quiet", "--out", str(out), "--sweep",
                 "sim.vr=[100]"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{out / 'sweep.json'} is not" in err, err
    assert "remove it" in err
