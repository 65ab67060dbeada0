"""A user's learner named ``module:Class`` runs through the CLI in this process, on worker
processes and on a Dask cluster, with and without the improvement, and a bad name is one
line before anything runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from experiments.cli.parser import main

ROOT = Path(__file__).resolve().parents[2]
LEARNER = "my_learner:AverageReward"  # tests/learning/my_learner.py, docs/learners.md
TINY = ["--trials", "20", "--set", "sim.e_ca0=150", "--quiet"]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "tests" / "learning"),
                                                         str(ROOT)])}


def _folders(out: Path) -> list[str]:
    return sorted(p.name.rsplit("-", 1)[0] for p in out.iterdir() if p.name[0] in "abc")


def test_a_users_learner_runs_on_worker_processes(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "experiments.cli", "paper", "--learners",
                           LEARNER, "--seeds", "1", "--workers", "2", *TINY, "--out",
                           str(tmp_path)], cwd=ROOT, env=_env(), capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    assert _folders(tmp_path) == sorted(f"{t}-my_learner_AverageReward{bn}-s0"
                                        for t in "abc" for bn in ("", "+bn"))
    assert "| (a) | 1 |" in (tmp_path / "report.md").read_text()  # paired, seed 0


@pytest.mark.slow
def test_a_users_learner_runs_on_a_dask_cluster(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    distributed = pytest.importorskip("distributed")
    monkeypatch.setenv("PYTHONPATH", _env()["PYTHONPATH"])  # the workers import it too
    monkeypatch.syspath_prepend(str(ROOT / "tests" / "learning"))
    with distributed.LocalCluster(n_workers=1, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        code = main(["paper", "--learners", LEARNER, "--seeds", "1", *TINY, "--scheduler",
                     cluster.scheduler_address, "--out", str(tmp_path)])
    assert code == 0
    assert len(_folders(tmp_path)) == 6


def test_a_bad_learner_is_one_line_before_anything_runs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for method in ("nomodule:X", "os:path", "learning.td:TabularTDX"):
        assert main(["run", "--method", method, *TINY, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and method in err
    assert not (tmp_path / "o").exists()


BROKEN = '''
from my_learner import AverageReward

class Ninety(AverageReward):
    def select(self, inputs):
        super().select(inputs)
        return 99

class Float(AverageReward):
    def select(self, inputs):
        return float(super().select(inputs))

class Raises(AverageReward):
    def end_trial(self, success):
        raise KeyError("success")
'''


@pytest.mark.parametrize(("cls", "shown"), [
    ("Ninety", "returned 99"), ("Float", ".0: must be an action"),
    ("Raises", "end_trial raised KeyError")])
def test_a_users_learner_that_misbehaves_is_one_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        cls: str, shown: str) -> None:
    (tmp_path / "broken_learner.py").write_text(BROKEN)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(ROOT / "tests" / "learning"))
    assert main(["run", "--method", f"broken_learner:{cls}", *TINY, "--out",
                 str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"broken_learner:{cls}." in err and shown in err, err
    assert not [p for p in (tmp_path / "o").iterdir() if not p.name.startswith(".")]
    monkeypatch.setenv("PURSUIT_BN_TRACEBACK", "1")
    assert main(["run", "--method", f"broken_learner:{cls}", *TINY, "--out",
                 str(tmp_path / "o")]) == 1
    assert "Traceback" in capsys.readouterr().err or cls != "Raises"
