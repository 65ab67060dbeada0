"""`pursuit-bn run` and `pursuit-bn config` from the command line."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from experiments.cli import main


def test_run_writes_its_files_and_prints_the_sets(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "--task", "a", "--method", "ps", "--seed", "1", "--trials", "30",
                 "--out", str(tmp_path), "--quiet", "--set", "sim.vr=120"])
    assert code == 0
    (folder,) = [p for p in tmp_path.iterdir() if not p.name.startswith(".")]  # not the lock
    assert folder.name.startswith("a-ps-s1-")
    data = json.loads((folder / "run.json").read_text())
    assert data["config"]["sim"]["vr"] == 120.0
    assert data["seed"] == 1 and len(data["sets"]) == 1
    assert len((folder / "trials.csv").read_text().splitlines()) == 31
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["--set", "sim.vr=-1"],
        ["--set", "sim.bogus=1"],
        ["--trials", "0"],
        ["--seed", "-2"],
        ["--set", "experiment.improve_at=50", "--method", "ps+bn"],
        ["--config", "does-not-exist.toml"],
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path: Path, argv: list[str],
                                                            capsys: pytest.CaptureFixture[str]
                                                            ) -> None:
    out = tmp_path / "out"
    code = main(["run", "--trials", "20", "--out", str(out), "--quiet", *argv])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err and "Traceback" not in err
    assert not out.exists()


def test_config_lists_keys_and_writes_a_loadable_toml(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    assert main(["config"]) == 0
    listing = capsys.readouterr().out
    assert "sim.vr" in listing and "learning.gamma" in listing
    path = tmp_path / "defaults.toml"
    assert main(["config", "--toml", str(path)]) == 0
    assert tomllib.loads(path.read_text())["sim"]["vr"] == 140.0
    assert path.stat().st_mode & 0o777 == 0o644  # not left private like its temporary file


def test_console_script_help() -> None:
    done = subprocess.run([sys.executable, "-m", "experiments.cli", "run", "--help"],
                          capture_output=True, text=True, check=True)
    assert "--task" in done.stdout and "--set" in done.stdout
