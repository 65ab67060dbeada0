"""`pursuit-bn tune`: a planted objective finds the better value, best.toml reruns the point,
a seed proposes the same points, a bad space file is refused before anything runs, pruned
points leave no run folders, and a killed study resumes without computing a run twice. Every
study here is ps only, with short trials (little energy)."""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.config import build_config
from experiments.run.runner import run
from experiments.store.rundir import write_run
from experiments.store.workspace import output_folder
from experiments.tune.study import JOURNAL_FILE

ROOT = Path(__file__).resolve().parents[2]
#: Energy decides success at these sizes: 150 hardly ever catches the static EA, 600 often.
PLANTED = "[sim.e_ca0]\nchoices = [150.0, 600.0]\n"
NEAR = ["--set", "sim.ca_start=[270,250]"]
RANGES = "[sim.e_run]\nlow = 1.5\nhigh = 4.0\n\n[sim.hold_limit]\nlow = 5\nhigh = 40\n"


def _tune(tmp_path: Path, space: str, out: Path, *extra: str) -> int:
    path = tmp_path / "space.toml"
    path.write_text(space)
    return main(["tune", "--space", str(path), "--workers", "1", "--quiet", "--out", str(out),
                 *extra])


def _points(out: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO((out / "points.csv").read_text())))


def _run_folders(out: Path) -> list[Path]:
    """The complete run folders: pathlib's glob also matches the temporary folders
    (``.pursuit-bn-*.tmp``) a run is written in before its rename, which a kill leaves behind
    and the next command removes."""
    return sorted(p for p in (out / "points").glob("*/*")
                  if not p.name.startswith(".") and (p / "run.json").exists())


def test_a_planted_objective_finds_the_better_value_and_best_toml_reruns_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    # Every key has choices: the grid, each point once (a budget of 4 stops at its 2).
    assert _tune(tmp_path, PLANTED, out, "--objective", "success", "--budget", "4",
                 "--seeds", "2", "--trials", "200", *NEAR) == 0
    assert "2 of 2 points; 4 runs computed, 0 reused" in capsys.readouterr().out
    rows = _points(out)
    assert [r["state"] for r in rows] == ["complete"] * 2
    assert {r["sim.e_ca0"] for r in rows} == {"150.0", "600.0"}
    best = tomllib.loads((out / "best.toml").read_text())
    assert best["sim"]["e_ca0"] == 600.0
    assert best["experiment"] == {"trials": 200} and "task" not in best["experiment"]
    assert {p.name for p in (out / "figures").iterdir()} >= {"history.png", "slice.png"}
    # The last intermediate value (the first 2 sets = all) is the objective.
    import optuna

    study = optuna.load_study(study_name="tune", storage=optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(out / JOURNAL_FILE))))
    for trial in study.trials:
        assert sorted(trial.intermediate_values) == [1, 2]
        assert trial.intermediate_values[2] == trial.value
    # best.toml is a config file run --config takes: the same config, the same run.
    rerun = tmp_path / "rerun"
    assert main(["run", "--config", str(out / "best.toml"), "--task", "a", "--seed", "1",
                 "--quiet", "--out", str(rerun)]) == 0
    (folder,) = rerun.iterdir()
    (twin,) = [f for f in _run_folders(out) if f.name == folder.name]
    assert (folder / "trials.csv").read_bytes() == (twin / "trials.csv").read_bytes()
    assert main(["report", str(twin.parent), "--no-figures"]) == 0  # a point is reportable
    # TPE goes on in the same study: its repeats replay their point, nothing runs again.
    capsys.readouterr()
    assert _tune(tmp_path, PLANTED, out, "--sampler", "tpe", "--budget", "4", "--seeds", "2",
                 "--trials", "200", "--no-figures", *NEAR) == 0
    assert "4 of 4 points; 0 runs computed, 0 reused" in capsys.readouterr().out
    rows = _points(out)
    assert [r["same_as"] != "" for r in rows] == [False, False, True, True]
    assert all(rows[int(r["same_as"])]["value"] == r["value"] for r in rows[2:])


def test_a_value_learner_alone_is_tuned_on_its_own_keys(tmp_path: Path) -> None:
    """--method q: every run is Q-learning without the improvement, and the point's key is
    the learner's (learning.temperature), as docs/learners.md's calibration runs it."""
    out = tmp_path / "q"
    space = "[learning.temperature]\nchoices = [0.05, 0.5]\n"
    assert _tune(tmp_path, space, out, "--method", "q", "--seeds", "1", "--trials", "100",
                 "--budget", "2", "--no-figures") == 0
    runs = [json.loads((f / "run.json").read_text()) for f in _run_folders(out)]
    assert {r["config"]["experiment"]["method"] for r in runs} == {"q"}
    assert sorted(r["config"]["learning"]["temperature"] for r in runs) == [0.05, 0.5]
    assert "--method q " in (out / "best.toml").read_text()  # the hint; best.toml has no method


def test_the_same_seed_proposes_the_same_points(tmp_path: Path) -> None:
    common = ["--budget", "3", "--seeds", "1", "--trials", "100", "--set", "sim.e_ca0=200",
              "--no-figures"]
    texts = []
    for name, seed in (("one", "7"), ("two", "7"), ("three", "8")):
        assert _tune(tmp_path, RANGES, tmp_path / name, "--seed", seed, *common) == 0
        texts.append((tmp_path / name / "points.csv").read_text())
    assert texts[0] == texts[1]
    assert texts[2] != texts[0]
    assert (tmp_path / "one" / "tune.md").read_bytes() == (tmp_path / "two" /
                                                           "tune.md").read_bytes()


@pytest.mark.parametrize("space, extra, message", [
    ("[sim.vrr]\nchoices = [100.0]\n", [], "did you mean sim.vr"),
    ("[sim.vr]\nlow = 150.0\nhigh = 100.0\n", [], "empty range"),
    ("[sim.vr]\nlow = -10.0\nhigh = 100.0\n", [], "[sim.vr] low -10.0: sim.vr = -10"),
    ("[sim.vr]\nchoices = [100.0, 100.0]\n", [], "repeat"),
    ("[sim.vr]\nchoices = []\n", [], "non-empty"),
    ("[sim.vr]\nlow = 60.0\nhigh = 100.0\nstep = 30.0\n", [], "divide"),
    ("[sim.vr]\nlow = 0.0\nhigh = 100.0\nlog = true\n", [], "low > 0"),
    ("[sim.hold_limit]\nlow = 1.5\nhigh = 20\n", [], "integers"),
    ("[sim.reward_detect]\nlow = 0\nhigh = 1\n", [], "choices"),
    ("[sim]\nvr = 100.0\n", [], "must be a table"),
    ("[experiment.trials]\nchoices = [100, 200]\n", [], "tasks, methods, trials"),
    ("[simulation.vr]\nchoices = [100.0]\n", [], "unknown section"),
    ("[objective]\nw_s = 1.0\n", [], "no key to search"),
    ("[sim.vr]\nchoices = [100.0]\n", ["--set", "sim.vr=120"], "both fixed by an override"),
    ("[sim.vr]\nchoices = [100.0]\n[objective]\nw_s = 2.0\n", [], "takes none"),
    ("[sim.vr]\nchoices = [100.0]\n", ["--objective", "paper-pm", "--trials", "600"],
     "2000 trials"),
    ("[sim.vr]\nchoices = [100.0]\n", ["--objective", "paper-pm", "--method", "ps+bn"],
     "never the improvement"),
    ("[sim.vr]\nchoices = [100.0]\n[objective]\nw_x = 1.0\n", ["--objective", "paper-pm"],
     "w_x"),
    ("[sim.vr]\nchoices = [100.0]\n", ["--objective", "nosuch.module:f"], "cannot load"),
    ("[sim.vr]\nchoices = [100.0]\n", ["--objective", "best"], "must be one of"),
    ("[sim.vr\n", [], "not valid TOML"),
    ("[sim.vr]\nchoices = [100.0]\n", ["--method", "qq"], "experiment.method"),
])
def test_a_bad_space_or_objective_is_refused_before_anything_runs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], space: str, extra: list[str],
        message: str) -> None:
    out = tmp_path / "out"
    assert _tune(tmp_path, space, out, "--trials", "100", *extra) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert message in err
    assert not out.exists()


def test_paper_pm_on_task_b_takes_e_c_from_task_c_at_the_fixed_config(tmp_path: Path) -> None:
    """Too little energy to ever catch the EA: each half of (b) counts 1, and with no edge at
    R in (b) or (c) the "(b) represented" term is max(0, 2 - 0, 0 - 0) = 2."""
    out = tmp_path / "study"
    assert _tune(tmp_path, "[sim.e_run]\nchoices = [3.0]\n", out, "--objective", "paper-pm",
                 "--task", "b", "--budget", "1", "--seeds", "1", "--set", "sim.e_ca0=60",
                 "--no-figures") == 0
    (row,) = _points(out)
    assert float(row["value"]) == 4.0
    # The point's value equals the fixed config's, so the reference runs share its folder.
    assert sorted(p.name[:4] for p in _run_folders(out)) == ["b-ps", "c-ps"]
    text = (out / "tune.md").read_text()
    assert "ē_c = 0.0" in text and "| (b) represented | 2.0000 |" in text


USER_OBJECTIVE = '''
def captures_per_1000_steps(runs):
    trials = [t for run in runs for t in run.records[len(run.records) // 2:]]
    return 1000 * sum(t.success for t in trials) / sum(t.steps for t in trials)

captures_per_1000_steps.direction = "maximize"
captures_per_1000_steps.partial = True
'''


def test_a_user_objective_is_called_with_the_point_s_runs(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "my_objectives.py").write_text(USER_OBJECTIVE)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "study"
    assert _tune(tmp_path, PLANTED, out, "--objective", "my_objectives:captures_per_1000_steps",
                 "--budget", "2", "--seeds", "1", "--trials", "100", "--no-figures",
                 *NEAR) == 0
    import my_objectives  # type: ignore[import-not-found]

    from experiments.store.rundata import load_run

    for row in _points(out):
        runs = [load_run(p) for p in (out / "points" / row["point"]).iterdir()]
        assert float(row["value"]) == my_objectives.captures_per_1000_steps(runs)
    assert "(maximize)" in (out / "tune.md").read_text()


def test_a_second_tune_on_the_same_folder_is_refused(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    with output_folder(out):  # as another tune, or any other command, holds it
        assert _tune(tmp_path, PLANTED, out, "--trials", "100", "--budget", "1") == 2
    assert f"--out {out} is in use by pid {os.getpid()}" in capsys.readouterr().err
    assert not (out / JOURNAL_FILE).exists()


def test_pruned_points_leave_no_run_folders(tmp_path: Path) -> None:
    out = tmp_path / "study"
    space = "[sim.e_ca0]\nlow = 100.0\nhigh = 700.0\n"
    assert _tune(tmp_path, space, out, "--budget", "9", "--seeds", "1", "--trials", "300",
                 "--no-figures", *NEAR) == 0
    rows = _points(out)
    pruned = [r for r in rows if r["state"].startswith("pruned")]
    assert pruned, "the planted low-energy points should be pruned"
    assert all(r["state"] in ("pruned after set 2",) and r["value"] == "" for r in pruned)
    complete = {r["point"] for r in rows if r["state"] == "complete"}
    assert {p.name for p in (out / "points").iterdir()} == complete
    assert len(_run_folders(out)) == len(complete)


def test_a_broken_last_journal_line_is_cut_and_the_study_goes_on(tmp_path: Path) -> None:
    out = tmp_path / "study"
    common = ["--seeds", "1", "--trials", "100", "--no-figures", "--set", "sim.e_ca0=200"]
    assert _tune(tmp_path, RANGES, out, "--budget", "1", *common) == 0
    with open(out / JOURNAL_FILE, "ab") as handle:
        handle.write(b'{"op_code": 4, "worker_id": "x", "tri')  # a kill inside an append
    assert _tune(tmp_path, RANGES, out, "--budget", "2", *common) == 0
    assert [r["state"] for r in _points(out)] == ["complete", "complete"]


def test_another_setup_in_the_same_folder_is_refused(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    common = ["--budget", "1", "--seeds", "1", "--no-figures", "--set", "sim.e_ca0=200"]
    assert _tune(tmp_path, RANGES, out, "--trials", "100", *common) == 0
    assert _tune(tmp_path, RANGES, out, "--trials", "200", *common) == 2
    assert "holds a study with another config" in capsys.readouterr().err


@pytest.mark.slow
def test_worker_processes_run_points_set_by_set_to_the_same_runs(tmp_path: Path) -> None:
    """With pruning on, each run advances one set per job, its Runner shipped to a worker
    process and back: the run folder is the one a plain run writes."""
    out = tmp_path / "study"
    path = tmp_path / "space.toml"
    path.write_text("[sim.e_run]\nlow = 1.5\nhigh = 4.0\n")
    assert main(["tune", "--space", str(path), "--budget", "3", "--seeds", "2", "--trials",
                 "300", "--set", "sim.e_ca0=300", "--workers", "2", "--no-figures", "--quiet",
                 "--out", str(out)]) == 0
    assert [r["state"] for r in _points(out)] == ["complete"] * 3
    folders = _run_folders(out)
    assert len(folders) == 6
    stepped = folders[0]
    info = json.loads((stepped / "run.json").read_text())
    plain = write_run(run(build_config(info["config"]), info["seed"]), tmp_path / "plain")
    assert plain.name == stepped.name
    for name in ("trials.csv", "strengths.csv", "samples.csv", "run.json"):
        assert (plain / name).read_bytes() == (stepped / name).read_bytes(), name


@pytest.mark.slow
def test_a_dask_cluster_runs_a_study_with_the_same_runs(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    path = tmp_path / "space.toml"
    path.write_text(PLANTED)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        assert main(["tune", "--space", str(path), "--seeds", "1", "--trials", "200",
                     "--scheduler", cluster.scheduler_address, "--no-figures", "--quiet",
                     "--out", str(tmp_path / "dask"), *NEAR]) == 0
    assert _tune(tmp_path, PLANTED, tmp_path / "local", "--seeds", "1", "--trials", "200",
                 "--no-figures", *NEAR) == 0
    on_dask, local = _run_folders(tmp_path / "dask"), _run_folders(tmp_path / "local")
    assert [f.name for f in on_dask] == [f.name for f in local] and len(local) == 2
    for a, b in zip(on_dask, local, strict=True):
        assert (a / "trials.csv").read_bytes() == (b / "trials.csv").read_bytes()


@pytest.mark.slow
def test_a_killed_study_resumes_to_its_budget_and_computes_no_run_twice(
        tmp_path: Path) -> None:
    space = tmp_path / "space.toml"
    space.write_text("[sim.e_run]\nlow = 1.5\nhigh = 4.0\n")
    out = tmp_path / "study"
    argv = [sys.executable, "-m", "experiments.cli", "tune", "--space", str(space),
            "--budget", "4", "--seeds", "2", "--trials", "300", "--set", "sim.e_ca0=400",
            "--workers", "1", "--no-prune", "--no-figures", "--quiet", "--out", str(out)]
    proc = subprocess.Popen(argv, cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not _run_folders(out):  # the first point's first seed is done: kill it now
            assert proc.poll() is None, "the study ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    before = {p: (p / "run.json").stat().st_ino for p in _run_folders(out)}
    assert not (out / "points.csv").exists()
    result = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=True)
    after = _run_folders(out)
    timing = json.loads((out / "timing.json").read_text())
    assert timing["runs_computed"] == len(after) - len(before)  # nothing computed twice
    # The killed point's finished seed, unless the kill fell between two points.
    assert timing["runs_reused"] == len(before) % 2
    assert all((p / "run.json").stat().st_ino == ino for p, ino in before.items())
    assert f"{timing['runs_computed']} runs computed" in result.stdout
    rows = _points(out)
    counted = [r for r in rows if r["state"] == "complete"]
    assert len(counted) == 4
    (failed,) = [r for r in rows if r["state"].startswith("failed (interrupted)")]
    again = int(failed["state"].rpartition(" ")[2])
    assert rows[again]["sim.e_run"] == failed["sim.e_run"]
    assert rows[again]["state"] == "complete"
    assert len(after) == 2 * len({r["point"] for r in counted})


BAD_OBJECTIVES = '''
import numpy as np

def nan(runs):
    return float("nan")

def none(runs):
    return None

def text(runs):
    return "0.5"

def inf(runs):
    return float("inf")

def boom(runs):
    raise ZeroDivisionError("no runs")

def numpy(runs):
    return np.float32(0.25)

nan.partial = none.partial = True
'''


@pytest.mark.parametrize(("name", "shown"), [
    ("nan", "returned nan"), ("none", "returned None"), ("text", "returned '0.5'"),
    ("inf", "returned inf"), ("boom", "raised ZeroDivisionError: no runs")])
@pytest.mark.parametrize("space", [PLANTED, "[sim.e_ca0]\nlow = 150.0\nhigh = 600.0\n"])
def test_a_user_objective_that_fails_fails_its_point_and_ends_the_study(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        name: str, shown: str, space: str) -> None:
    """It used to be told to Optuna as a failure that never counted: points without end."""
    import optuna

    (tmp_path / "bad_objectives.py").write_text(BAD_OBJECTIVES)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "study"
    code = _tune(tmp_path, space, out, "--objective", f"bad_objectives:{name}", "--budget",
                 "3", "--seeds", "1", "--trials", "100", "--no-figures", *NEAR)
    err = capsys.readouterr().err.strip()
    assert code == 1 and len(err.splitlines()) == 1, err
    assert f"objective bad_objectives:{name} {shown}" in err
    study = optuna.load_study(study_name="tune", storage=optuna.storages.JournalStorage(
        optuna.storages.journal.JournalFileBackend(str(out / JOURNAL_FILE))))
    (trial,) = study.get_trials()
    assert trial.state.name == "FAIL" and shown in trial.user_attrs["objective_error"]
    assert len(list((out / "points").iterdir())) == 1


def test_a_user_objective_may_return_a_numpy_number(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "bad_objectives.py").write_text(BAD_OBJECTIVES)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "study"
    assert _tune(tmp_path, PLANTED, out, "--objective", "bad_objectives:numpy", "--budget",
                 "1", "--seeds", "1", "--trials", "100", "--no-figures", *NEAR) == 0
    assert [float(r["value"]) for r in _points(out)] == [0.25]


def test_a_damaged_journal_line_is_named(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    common = ["--seeds", "1", "--trials", "100", "--no-figures", "--set", "sim.e_ca0=200"]
    assert _tune(tmp_path, RANGES, out, "--budget", "1", *common) == 0
    lines = (out / JOURNAL_FILE).read_bytes().splitlines(keepends=True)
    lines.insert(1, b'{"op_code": 4, "worker_id\n')  # damaged, not the last line
    (out / JOURNAL_FILE).write_bytes(b"".join(lines))
    capsys.readouterr()
    assert _tune(tmp_path, RANGES, out, "--budget", "2", *common) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{out / JOURNAL_FILE} is damaged" in err, err


def test_a_file_where_the_figures_go_is_refused_before_the_study(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "study"
    out.mkdir()
    (out / "figures").write_text("the user's")
    assert _tune(tmp_path, PLANTED, out, "--budget", "1", "--seeds", "1",
                 "--trials", "100") == 2
    assert "figures is a file, not a folder" in capsys.readouterr().err
    assert not (out / JOURNAL_FILE).exists() and not (out / "points").exists()
