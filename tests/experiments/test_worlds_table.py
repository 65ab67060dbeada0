"""docs/worlds_table.py: the ladder's tables come from complete run folders only, halves split
at improve_at, and a run with the network is refused (issue 27: baselines only)."""

from __future__ import annotations

import json
from pathlib import Path
from types import ModuleType

import pytest
from experiments_helpers import load_script as load_docs_script


def load_script() -> ModuleType:
    return load_docs_script("docs/worlds_table.py")


def fake_run(ladder: Path, scenario: str, method: str, seed: int, rates: list[float],
             complete: bool = True) -> None:
    folder = ladder / scenario / f"b-{method}-s{seed}-0123456789"
    folder.mkdir(parents=True)
    sets = [{"set": k + 1, "trials": 100, "success_rate": r,
             "mean_steps_success": 100.0 * (k + 1) if r else None, "mean_steps_all": 900.0}
            for k, r in enumerate(rates)]
    info = {"config": {"experiment": {"task": "b", "method": method}}, "seed": seed,
            "improve_at": 100 * len(rates) // 2, "sets": sets,
            "shadow_bn": {"edges_at_r": seed + 2}}
    (folder / "run.json").write_text(json.dumps(info))
    if complete:
        (folder / "manifest.json").write_text("{}")


def test_the_ladder_row_averages_complete_runs_split_at_improve_at(tmp_path: Path) -> None:
    script = load_script()
    fake_run(tmp_path, "rooms", "ps", 0, [0.0, 0.2, 0.4, 0.6])
    fake_run(tmp_path, "rooms", "ps", 1, [0.0, 0.0, 0.2, 0.0])
    fake_run(tmp_path, "rooms", "q", 0, [1.0, 1.0, 1.0, 1.0], complete=False)  # skipped
    runs = script.read_runs(tmp_path)
    assert set(runs) == {("rooms", "b", "ps")}
    row = script.summary_table(runs).splitlines()[2].split(" | ")
    # 1st half: (0.1 + 0.0) / 2; 2nd: (0.5 + 0.1) / 2; steps 2nd: seed 0 (40*300 + 60*400) /
    # 100 = 360, seed 1 300: 330.
    assert row[:6] == ["| rooms", "b", "2/0/0", "0.05", "0.30", "330"]
    assert row[-1] == "2 3 |"
    sets = script.sets_table(runs, "success_rate", 2).splitlines()[2]
    assert sets == "| rooms | b | ps | 0.00 | 0.10 | 0.30 | 0.30 |"


def test_a_run_with_the_network_is_refused(tmp_path: Path) -> None:
    script = load_script()
    fake_run(tmp_path, "rooms", "ps+bn", 0, [0.5, 0.5])
    with pytest.raises(SystemExit, match="baselines only"):
        script.read_runs(tmp_path)


def test_several_folders_give_their_rows_together_each_row_from_one(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    script = load_script()
    fake_run(tmp_path / "one", "rooms", "ps", 0, [0.0, 0.2])
    fake_run(tmp_path / "two", "paper", "ps", 0, [0.5, 0.7])
    assert script.main([str(tmp_path / "one"), str(tmp_path / "two"), "--print"]) == 0
    rows = [line.split(" | ")[0] for line in capsys.readouterr().out.splitlines()
            if line.startswith("| ") and " | b | 1/0/0 |" in line]
    assert rows == ["| paper", "| rooms"]  # the ladder's order, whichever folder
    fake_run(tmp_path / "three", "rooms", "ps", 1, [0.0, 0.2])
    with pytest.raises(SystemExit, match="rooms b ps is in an earlier folder"):
        script.main([str(tmp_path / "one"), str(tmp_path / "three"), "--print"])
