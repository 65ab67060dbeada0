"""`pursuit-bn run` and `pursuit-bn config` from the command line."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from experiments.cli.parser import main


def test_run_writes_its_files_and_prints_the_sets(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "--task", "a", "--method", "ps", "--seed", "1", "--trials", "30",
                 "--out", str(tmp_path), "--quiet", "--set", "sim.vr=120"])
    assert code == 0
    (folder,) = tmp_path.iterdir()
    assert folder.name.startswith("a-ps-s1-")
    data = json.loads((folder / "run.json").read_text())
    assert data["config"]["sim"]["vr"] == 120.0
    assert data["seed"] == 1 and len(data["sets"]) == 1
    assert len((folder / "trials.csv").read_text().splitlines()) == 31
    assert "wrote" in capsys.readouterr().out
    from importlib import metadata

    # Every library that computes a number in a report, at the version installed.
    for name in ("pymunk", "numpy", "networkx", "scipy", "optuna", "pandas"):
        assert data["versions"][name] == metadata.version(name), name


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


def test_the_batch_commands_start_without_the_report_libraries() -> None:
    # scipy and matplotlib (~1.2 s) are imported by the report, or while the runs play
    # (experiments.util.preload), never before the runs start.
    code = ("import sys, experiments.cli.parser, experiments.commands.paper, "
            "experiments.commands.sweep, experiments.commands.study; "
            "print(sorted(m for m in ('scipy.stats', 'matplotlib') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "[]"


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    from experiments.store.provenance import code_fingerprint, package_version

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == (f"pursuit-bn {package_version()} (code "
                                               f"{code_fingerprint()})")


def test_config_set_prints_the_resolved_config(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "--set", "sim.vr=100", "--set", "experiment.trials=300"]) == 0
    text = capsys.readouterr().out
    resolved = tomllib.loads(text)
    assert resolved["sim"]["vr"] == 100.0 and resolved["sim"]["e_run"] == 3.0
    # Derived (trials // 2): shown, never written as a setting (issue 25, item 13).
    assert "improve_at" not in resolved["experiment"]
    assert "\n# improve_at = 150  (unset: trials // 2)\n" in text
    path = tmp_path / "mine.toml"
    assert main(["config", "--set", "learning.gamma=0.8", "--toml", str(path)]) == 0
    assert tomllib.loads(path.read_text())["learning"]["gamma"] == 0.8
    capsys.readouterr()
    assert main(["config", "--config", str(path), "--set", "sim.vr=90"]) == 0
    resolved = tomllib.loads(capsys.readouterr().out)
    assert (resolved["learning"]["gamma"], resolved["sim"]["vr"]) == (0.8, 90.0)


@pytest.mark.parametrize(("argv", "hint"), [
    (["config", "--set", "vr=100"], "did you mean sim.vr?"),
    (["config", "--set", "sim.vrr=100"], "did you mean sim.vr?"),
    (["config", "--set", "learning.gama=0.5"], "did you mean learning.gamma?"),
    (["config", "--set", "hold_limt=5"], "did you mean sim.hold_limit?"),
    (["sweep", "--sweep", "sim.e_rn=[1,2]", "--out", "x"], "did you mean sim.e_run?"),
    (["config", "--set", "zzz=1"], "`pursuit-bn config` lists every key"),
])
def test_a_near_miss_key_gets_a_suggestion(argv: list[str], hint: str,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.endswith(hint)


def test_a_near_miss_key_in_a_config_file_gets_a_suggestion(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "c.toml"
    path.write_text("[sim]\ne_ca=100\n")
    assert main(["config", "--config", str(path)]) == 2
    assert capsys.readouterr().err.strip().endswith(f"{path}: unknown key 'sim.e_ca'; did "
                                                    "you mean sim.e_ca0?")
