"""`pursuit-bn bn FILE.csv`: the network of a planted CSV, eq. 4's best values, one line for a
bad CSV; and every ps+bn run folder keeps its network as BIF and JSON that pgmpy reads."""

from __future__ import annotations

import csv
import json
import random
from pathlib import Path

import pytest

from experiments.cli.parser import main


def _planted(path: Path, rows: int = 400) -> Path:
    """smoker -> cancer -> cough, and tired independent of all."""
    rng = random.Random(3)
    lines = ["smoker,cough,tired,cancer"]
    for _ in range(rows):
        smoker = rng.random() < 0.4
        cancer = rng.random() < (0.5 if smoker else 0.05)
        cough = rng.random() < (0.8 if cancer else 0.2)
        tired = rng.random() < 0.5
        lines.append(",".join("yes" if v else "no" for v in (smoker, cough, tired, cancer)))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_bn_learns_a_planted_csv_and_the_best_values(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    from pgmpy.readwrite import BIFReader

    from bayes import DiscreteData, mdl_score
    from bayes.search import nx

    source = _planted(tmp_path / "health.csv")
    out = tmp_path / "out"
    assert main(["bn", str(source), "--target", "cancer", "--positive", "yes", "--out",
                 str(out)]) == 0
    assert "MDL" in capsys.readouterr().out
    summary = json.loads((out / "health.summary.json").read_text())
    assert {frozenset(e) for e in summary["edges"]} == {frozenset(("smoker", "cancer")),
                                                        frozenset(("cough", "cancer"))}
    data = DiscreteData.from_csv(source)
    assert summary["mdl"] < mdl_score(data, nx.DiGraph()) - 50  # far better than no edges
    best = {b["node"]: (b["value"], b["probability"]) for b in summary["best_values"]}
    with open(source, newline="") as handle:
        rows = list(csv.DictReader(handle))
    smokers = [r for r in rows if r["smoker"] == "yes"]
    assert best["smoker"] == ("yes", pytest.approx(
        sum(r["cancer"] == "yes" for r in smokers) / len(smokers)))
    assert set(best) == {"smoker", "cough"}
    model = BIFReader(path=str(out / "health.bif")).get_model()
    assert {frozenset(e) for e in model.edges()} == {frozenset(e) for e in summary["edges"]}
    tired = model.get_cpds("tired").values
    assert tired[1] == pytest.approx(sum(r["tired"] == "yes" for r in rows) / len(rows))
    network = json.loads((out / "health.json").read_text())
    assert [n["name"] for n in network["nodes"]] == ["smoker", "cough", "tired", "cancer"]
    assert (out / "health.png").stat().st_size > 0


@pytest.mark.parametrize(("text", "extra", "message"), [
    ("a,b\n1,2\n3\n", [], "line 3 has 1 fields, the header has 2"),
    ("a\n1\n2\n", [], "single column"),
    ("x,y\n" + "".join(f"{i * 0.001},{i % 2}\n" for i in range(3000)), [],
     "has 3000 distinct values"),
    ("a,b\n1,\n2,3\n", [], "missing value"),
    ("a,b\n1,2\n2,3\n", ["--target", "c", "--positive", "1"], "no such column"),
    ("a,b\n1,2\n2,3\n", ["--target", "b", "--positive", "9"], "takes 2, 3"),
    ("a,b\n1,2\n2,3\n", ["--target", "b"], "go together"),
])
def test_a_bad_csv_gets_one_clear_line(tmp_path: Path, text: str, extra: list[str],
                                       message: str, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    source = tmp_path / "t.csv"
    source.write_text(text)
    assert main(["bn", str(source), "--out", str(tmp_path / "out"), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_a_missing_cell_can_be_dropped_or_kept(tmp_path: Path) -> None:
    source = tmp_path / "t.csv"
    source.write_text("a,b\n" + "x,1\ny,2\n" * 20 + "x,\n")
    assert main(["bn", str(source), "--missing", "drop", "--out", str(tmp_path / "d")]) == 0
    assert json.loads((tmp_path / "d" / "t.summary.json").read_text())["rows"] == 40
    assert main(["bn", str(source), "--missing", "state", "--out", str(tmp_path / "s")]) == 0
    assert json.loads((tmp_path / "s" / "t.summary.json").read_text())["rows"] == 41


def test_a_ps_bn_run_folder_keeps_its_network_as_bif_and_json(tmp_path: Path) -> None:
    from pgmpy.inference import VariableElimination
    from pgmpy.readwrite import BIFReader

    assert main(["run", "--task", "c", "--method", "ps+bn", "--trials", "40", "--set",
                 "sim.e_ca0=150", "--set", "sim.ca_start=[300,250]", "--out", str(tmp_path),
                 "--quiet"]) == 0
    (folder,) = tmp_path.iterdir()
    info = json.loads((folder / "run.json").read_text())
    model = BIFReader(path=str(folder / "network.bif")).get_model()
    assert sorted(model.edges()) == sorted(tuple(e) for e in info["bn"]["edges"])
    assert len(model.nodes()) == 26
    with open(folder / "samples.csv", newline="") as handle:
        rewards = [row["R"] for row in csv.DictReader(handle)]
    marginal = VariableElimination(model).query(["R"], show_progress=False)
    positive = marginal.state_names["R"].index("positive")
    assert marginal.values[positive] == pytest.approx(rewards.count("positive") / len(rewards),
                                                      abs=1e-9)
    network = json.loads((folder / "network.json").read_text())
    assert network["n_rows"] == info["bn"]["n_samples"]
    assert sorted(map(tuple, network["edges"])) == sorted(map(tuple, info["bn"]["edges"]))
    assert main(["run", "--task", "c", "--method", "ps", "--trials", "4", "--out",
                 str(tmp_path / "ps"), "--quiet"]) == 0
    assert not list((tmp_path / "ps").glob("*/network.*"))


def test_bn_writes_all_four_files_or_none(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    """A failure at the last file (the PNG) used to leave the BIF and both JSON files."""
    import errno

    import experiments.report.figures

    table = _planted(tmp_path / "t.csv", rows=60)

    def full(*args: object, **kwargs: object) -> Path:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(experiments.report.figures, "draw_network", full)
    out = tmp_path / "bn"
    assert main(["bn", str(table), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert "No space left on device" in err and str(out / "t") in err, err
    assert [p.name for p in out.iterdir()] == []


def test_bn_from_run_gives_the_runs_own_network(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """The run declares all 18 states of every input and seeds its search from its
    SeedSequence; `bn --from-run` reads both (with the bayes.* settings) from run.json, so it
    writes the run's network.bif byte for byte. The plain CSV's states are only those
    present, and the CLI names them."""
    from bayes import DiscreteData, mdl_score
    from experiments.commands.bn import run_samples

    assert main(["run", "--task", "b", "--method", "ps+bn", "--trials", "60", "--seed", "3",
                 "--set", "sim.e_ca0=300", "--set", "bayes.tabu_length=3", "--out",
                 str(tmp_path / "runs"), "--quiet"]) == 0
    (folder,) = (tmp_path / "runs").iterdir()
    info = json.loads((folder / "run.json").read_text())
    capsys.readouterr()
    assert main(["bn", "--from-run", str(folder), "--out", str(tmp_path / "again")]) == 0
    printed = capsys.readouterr().out
    assert "no declared states" not in printed
    again = tmp_path / "again" / "samples"
    assert again.with_suffix(".bif").read_text() == (folder / "network.bif").read_text()
    summary = json.loads(again.with_suffix(".summary.json").read_text())
    assert summary["edges"] == info["bn"]["edges"]
    run = run_samples(folder)
    data = DiscreteData.from_csv(run.csv, run.states)
    import networkx as nx

    dag = nx.DiGraph(info["bn"]["edges"])
    dag.add_nodes_from(data.names)
    assert summary["mdl"] == mdl_score(data, dag)
    assert run.search.tabu_length == 3
    # The plain CSV: the states present only, named column by column.
    assert main(["bn", str(folder / "samples.csv"), "--out", str(tmp_path / "plain")]) == 0
    printed = capsys.readouterr().out
    assert "no declared states for 26 column(s)" in printed
    plain = DiscreteData.from_csv(folder / "samples.csv")
    sizes = [len(s) for s in plain.states]
    assert min(sizes[:-1]) < 18  # some input lacks some action in the rows
    name = plain.names[sizes.index(min(sizes))]
    assert f"  {name}: {min(sizes)} states (" in printed
    assert (tmp_path / "plain" / "samples.bif").read_text() != (folder / "network.bif").read_text()
    assert main(["bn", "--out", str(tmp_path / "x")]) == 2
    assert main(["bn", str(folder / "samples.csv"), "--from-run", str(folder)]) == 2
    assert main(["bn", "--from-run", str(folder), "--set", "bayes.tabu_length=4"]) == 2
    assert main(["bn", "--from-run", str(tmp_path)]) == 2
