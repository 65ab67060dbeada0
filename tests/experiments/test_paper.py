"""`pursuit-bn paper` and `report`: the fork equals separate runs, every executor gives the
same bytes, a killed command resumes to the same result, and the report's numbers are the
per-run files' numbers."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from experiments.cli.parser import main
from experiments.commands.paper import run_paper
from experiments.config import load_config
from experiments.store.manifest import write_manifest

ROOT = Path(__file__).resolve().parents[2]
# Small and quick: short trials (little energy) and few of them.
SMALL = ["--trials", "200", "--set", "sim.e_ca0=400"]
SEEDS = 2


def _paper(out: Path, *extra: str) -> int:
    return main(["paper", "--seeds", str(SEEDS), *SMALL, "--quiet", "--out", str(out), *extra])


def _run_folders(out: Path) -> list[Path]:
    return sorted(p for p in out.iterdir() if p.is_dir() and p.name[0] in "abc")


def _snapshot(out: Path) -> dict[str, bytes]:
    """Every file of every run folder but timing.json, plus the report's tables."""
    files = {f"{d.name}/{f.name}": f.read_bytes() for d in _run_folders(out)
             for f in sorted(d.iterdir()) if f.name != "timing.json"}
    files["report.md"] = (out / "report.md").read_bytes()
    files["sets.csv"] = (out / "sets.csv").read_bytes()
    return files


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    assert _paper(out, "--workers", "1") == 0
    return out


def test_paper_writes_every_run_the_report_and_figures(serial: Path) -> None:
    names = [d.name for d in _run_folders(serial)]
    assert len(names) == 3 * 2 * SEEDS
    assert {n.split("-s")[0] for n in names} == {f"{t}-{m}" for t in "abc"
                                                 for m in ("ps", "ps+bn")}
    figures = {p.name for p in (serial / "figures").iterdir()}
    assert {"fig2_success_task_a.png", "fig3_success_task_b.png", "fig5_success_task_c.png",
            "fig4_network.png", "edges_at_r.png", "strengths_heatmap.png"} <= figures
    report = (serial / "report.md").read_text()
    for text in ("Table 2", "Table 3", "Table 4", "492.93", "280.38", "Wilcoxon",
                 "`sim.hold_limit`", "reconstruction"):
        assert text in report
    assert not list(serial.glob(".*.tmp"))


@pytest.mark.slow
def test_the_fork_equals_separate_run_commands(serial: Path, tmp_path: Path) -> None:
    for method in ("ps", "ps+bn"):
        assert main(["run", "--task", "b", "--method", method, "--seed", "1", *SMALL,
                     "--quiet", "--out", str(tmp_path)]) == 0
    for separate in sorted(tmp_path.iterdir()):
        forked = serial / separate.name
        names = sorted(f.name for f in separate.iterdir())
        assert names == sorted(f.name for f in forked.iterdir())
        for name in names:
            if name != "timing.json":
                assert (separate / name).read_bytes() == (forked / name).read_bytes(), name


@pytest.mark.slow
def test_worker_processes_give_the_same_bytes(serial: Path, tmp_path: Path) -> None:
    assert _paper(tmp_path, "--workers", "2") == 0
    assert _snapshot(tmp_path) == _snapshot(serial)


@pytest.mark.slow
def test_a_dask_cluster_gives_the_same_bytes(serial: Path, tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """Also: a prefix never reaches the client (a Runner cannot be unpickled here; the
    cluster's spawned workers can), the jobs in flight are bounded by the cluster's workers,
    and the timing's ideal uses their number."""
    import json

    distributed = pytest.importorskip("distributed")
    from experiments.execute.dask_jobs import run_pairs_on_dask
    from experiments.execute.jobs import Job
    from experiments.run.runner import Runner

    def refuse(self: Runner, state: dict) -> None:  # type: ignore[type-arg]
        raise AssertionError("a Runner (a forked prefix) reached the client")

    monkeypatch.setattr(Runner, "__setstate__", refuse, raising=False)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        config = load_config(None, ["experiment.trials=200", "sim.e_ca0=400"])
        outcome = run_paper(config, SEEDS, tmp_path, workers=7,
                            scheduler=cluster.scheduler_address, quiet=True)
        with distributed.Client(cluster) as client:
            in_flight: list[int] = []
            submitted: list[distributed.Future] = []

            class Counting:
                def submit(self, fn, *args, **kwargs):  # type: ignore[no-untyped-def]
                    future = client.submit(fn, *args, **kwargs)
                    if fn.__name__ != "summary_of":
                        submitted.append(future)
                        in_flight.append(sum(not f.done() for f in submitted))
                    return future

                def nthreads(self) -> dict:  # type: ignore[type-arg]
                    return client.nthreads()

            quick = load_config(None, ["experiment.trials=6", "sim.e_ca0=100"])
            run_pairs_on_dask(Counting(), [Job(quick, s, tmp_path / "q") for s in range(4)],
                              desc="t", quiet=True)
    assert len(outcome.ran) == 3 * 2 * SEEDS
    assert _snapshot(tmp_path) == _snapshot(serial)
    assert outcome.timing["workers"] == 2  # the cluster's, not --workers
    assert json.loads((tmp_path / "paper_timing.json").read_text())["workers"] == 2
    assert len(submitted) == 4 * 3 and 1 <= max(in_flight) <= 2


def test_seed_start_splits_the_seeds_of_paper_sweep_and_structure(tmp_path: Path) -> None:
    from experiments.commands.paper import paper_jobs

    base = load_config(None, ["experiment.trials=4"])
    assert [j.seed for j in paper_jobs(base, 2, tmp_path, seed_start=3)] == [3, 3, 3, 4, 4, 4]
    assert main(["structure", "--task", "c", "--seeds", "1", "--seed-start", "7", "--trials",
                 "10", "--set", "sim.e_ca0=150", "--set", "sim.ca_start=[300,250]",
                 "--workers", "1", "--quiet", "--out",
                 str(tmp_path / "st")]) == 0
    with open(tmp_path / "st" / "structure.csv", newline="") as handle:
        assert {row["seed"] for row in csv.DictReader(handle)} == {"7"}
    assert main(["sweep", "--task", "a", "--method", "ps", "--sweep", "sim.vr=[100,120]",
                 "--seeds", "1", "--seed-start", "5", "--trials", "4", "--set",
                 "sim.e_ca0=100", "--workers", "1", "--quiet", "--out",
                 str(tmp_path / "sw")]) == 0
    assert {p.name.split("-")[2] for p in (tmp_path / "sw").glob("a-*")} == {"s5"}
    assert main(["paper", "--seed-start", "-1", "--out", str(tmp_path / "p")]) == 2


def test_a_missing_dask_says_how_to_install_it(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails
    out = tmp_path / "out"
    assert _paper(out, "--scheduler", "tcp://127.0.0.1:1") == 2
    assert "pip install 'pursuit-bn[cluster]'" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("argv", [["--seeds", "0"], ["--workers", "0"],
                                  ["--set", "sim.vr=-1"], ["--trials", "1"]])
def test_bad_paper_options_exit_2_and_write_nothing(tmp_path: Path, argv: list[str],
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["paper", "--quiet", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err
    assert not out.exists()


@pytest.mark.slow
def test_a_killed_paper_command_resumes_to_the_same_result(serial: Path,
                                                            tmp_path: Path) -> None:
    argv = [sys.executable, "-m", "experiments.cli", "paper", "--seeds", str(SEEDS), *SMALL,
            "--workers", "1", "--quiet", "--out", str(tmp_path)]
    proc = subprocess.Popen(argv, cwd=ROOT, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not any((d / "run.json").exists() for d in tmp_path.glob("[abc]-*")):
            assert proc.poll() is None, "the command ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    done = [d for d in _run_folders(tmp_path) if (d / "run.json").exists()]
    assert 0 < len(done) < 3 * 2 * SEEDS
    assert not (tmp_path / "report.md").exists()
    result = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=True)
    assert f"{len(done)} already complete" in result.stdout
    assert not list(tmp_path.glob(".*.tmp"))
    assert _snapshot(tmp_path) == _snapshot(serial)


def _synthetic_runs() -> list:  # type: ignore[type-arg]
    """Two seeds x ps, ps+bn of 4 trials split at 2, with numbers worked out by hand."""
    from experiments.config import with_method
    from experiments.run.runner import TrialRecord
    from experiments.store.rundata import BnSummary, RunData

    base = load_config(overrides=["experiment.trials=4"])
    plan = {  # (method, seed): (success, steps) of trials 1..4
        ("ps", 0): [(1, 10), (0, 50), (1, 30), (1, 40)],
        ("ps", 1): [(1, 20), (1, 40), (0, 50), (0, 50)],
        ("ps+bn", 0): [(1, 10), (0, 50), (1, 20), (0, 50)],
        ("ps+bn", 1): [(1, 20), (1, 40), (1, 10), (1, 30)],
    }
    bn = BnSummary(2, [("other_near_N", "R"), ("R", "wall_far_S"), ("nothing", "wall_far_N")],
                   [])
    return [RunData(f"a-{m}-s{seed}-0123456789", with_method(base, m), seed,
                    [TrialRecord(t, bool(ok), steps, 0.0, 0, 0, 0)
                     for t, (ok, steps) in enumerate(trials, start=1)],
                    bn if m == "ps+bn" else None)
            for (m, seed), trials in plan.items()]


def test_the_report_and_the_flat_csv_of_hand_worked_runs() -> None:
    from experiments.report.build import render_report, sets_csv

    runs = _synthetic_runs()
    lines = render_report(runs).splitlines()
    # Table 2, per seed the mean steps of the successful trials of a half, then over seeds:
    # ps (10, 30) and (35, none), ps+bn (10, 30) and (20, 20); t(0.975, 1) = 12.7062.
    assert "| (a) | trials 1–2 | 20.00 ± 127.06 (n=2) | 492.93 | 20.00 ± 127.06 (n=2) | " \
           "494.05 |" in lines
    assert "| (a) | trials 3–4 | 35.00 (n=1 of 2) | 475.95 | 20.00 ± 0.00 (n=2) | 473.20 |" \
        in lines
    # Table 4: two of the three edges touch R, in both seeds.
    assert "| edges at R, ours | 2.00 ± 0.00 (n=2) |" in lines
    # Paired: success after improve_at, ps 1.0 and 0.0, ps+bn 0.5 and 1.0.
    assert "| (a) | 2 | +0.2500 | [-9.2797, +9.7797] | too few seeds (n < 10) | 1 | 0.500 | — |" \
        in lines
    assert "- task (a): s0 -0.500, s1 +1.000" in lines
    # One set of 4 trials: success 0.75 and 0.5 for ps, 0.5 and 1.0 for ps+bn.
    assert "| 1 | 0.625 ± 1.588 (n=2) | 0.750 ± 3.177 (n=2) |" in lines
    rows = list(csv.DictReader(sets_csv(runs).splitlines()))
    assert rows[0] == {"run": "a-ps-s0-0123456789", "task": "a", "method": "ps", "seed": "0",
                       "set": "1", "trials": "4", "success_rate": "0.75",
                       "mean_steps_success": repr(80 / 3), "mean_steps_all": "32.5",
                       "edges_at_r": ""}
    assert [r["edges_at_r"] for r in rows] == ["", "", "2", "2"]


def test_report_rebuilds_the_same_files(serial: Path, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(serial, copy)
    (copy / "report.md").unlink()
    (copy / "sets.csv").unlink()
    (copy / ".a-ps-s9-junk.tmp").mkdir()  # an interrupted write is never read
    assert main(["report", str(copy)]) == 0
    assert (copy / "report.md").read_bytes() == (serial / "report.md").read_bytes()
    assert (copy / "sets.csv").read_bytes() == (serial / "sets.csv").read_bytes()
    assert (copy / "report.html").read_bytes() == (serial / "report.html").read_bytes()
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert "no complete run folders" in capsys.readouterr().err


def test_run_pairs_runs_continuations_before_more_prefixes(tmp_path: Path) -> None:
    """With one slot, each (task, seed) is finished (both runs on disk) before the next
    prefix starts, so an interrupted command loses at most the job in flight."""
    from experiments.execute.executors import SerialExecutor
    from experiments.execute.jobs import Job
    from experiments.execute.pairs import run_pairs

    order: list[str] = []

    class Recording(SerialExecutor):
        def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
            order.append(fn.__name__)
            return super().submit(fn, *args, **kwargs)

    config = load_config(overrides=["experiment.trials=4"])
    jobs = [Job(config, seed, tmp_path) for seed in (0, 1)]
    outcomes = run_pairs(Recording(), jobs, desc="t", slots=1, quiet=True)
    assert order == ["pair_job", "continue_job", "continue_job"] * 2
    assert [len(o.ran) for o in outcomes] == [2, 2]


def test_report_refuses_mixed_configs_and_twin_runs(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    for vr in (100, 120):
        assert main(["run", "--trials", "3", "--set", f"sim.vr={vr}", "--out", str(tmp_path),
                     "--quiet"]) == 0
    assert main(["report", str(tmp_path), "--no-figures"]) == 2
    assert "different configs" in capsys.readouterr().err
    first = sorted(p for p in tmp_path.iterdir() if p.is_dir())[0]
    shutil.rmtree(sorted(p for p in tmp_path.iterdir() if p.is_dir())[1])
    older = tmp_path / (first.name[:-10] + "0123456789")
    shutil.copytree(first, older)  # as older code made it
    info = json.loads((older / "run.json").read_text())
    info["versions"]["code"] = "0123456789ab"
    (older / "run.json").write_text(json.dumps(info))
    write_manifest(older)
    assert main(["report", str(tmp_path), "--no-figures"]) == 2
    assert "two runs of task a, ps, seed 0" in capsys.readouterr().err


def test_paper_with_learners_runs_each_with_and_without_the_improvement(
        tmp_path: Path) -> None:
    """Two learners x two methods x one task's worth of tiny runs: the report pairs each
    learner's runs and gains the learners table (tests under 100 trials)."""
    code = main(["paper", "--learners", "ps,q", "--seeds", "1", "--trials", "20", "--set",
                 "sim.e_ca0=150", "--workers", "1", "--quiet", "--out", str(tmp_path)])
    assert code == 0
    names = sorted(d.name.rsplit("-", 1)[0] for d in _run_folders(tmp_path))
    assert names == sorted(f"{t}-{m}-s0" for t in "abc" for m in ("ps", "ps+bn", "q",
                                                                    "q+bn"))
    report = (tmp_path / "report.md").read_text()
    assert "## Learners: success rate after improve_at" in report
    for learner in ("ps", "q"):
        for task in "abc":
            assert f"| {learner} ({task}) | 1 |" in report  # the paired table's rows
    assert main(["paper", "--learners", "ps,nope", "--quiet", "--out",
                 str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_a_family_shares_its_runs_without_the_improvement(tmp_path: Path) -> None:
    """paper --sample-rows trial,episode_newest: per task and seed one ps run and one ps+bn
    run per definition (from one prefix, the same bytes as separate runs), and the report
    judges the six comparisons together (tests under 100 trials)."""
    out = tmp_path / "family"
    tiny = ["--trials", "20", "--set", "sim.e_ca0=150", "--quiet"]
    assert main(["paper", "--sample-rows", "trial,episode_newest", "--seeds", "2", *tiny,
                 "--workers", "1", "--out", str(out)]) == 0
    names = sorted(d.name.rsplit("-", 1)[0] for d in _run_folders(out))
    assert names == sorted([f"{t}-ps-s{s}" for t in "abc" for s in (0, 1)]
                           + [f"{t}-ps+bn-s{s}" for t in "abc" for s in (0, 1)] * 2)
    report = (out / "report.md").read_text()
    assert "## The family: every task × sample-row definition, Holm-adjusted" in report
    for task in "abc":
        for rows in ("trial", "episode_newest"):
            assert f"| ({task}) {rows} | 2 |" in report
    with open(out / "sets.csv", newline="") as handle:
        rows_of = {r["run"]: r["learning.sample_rows"] for r in csv.DictReader(handle)}
    assert sorted(set(rows_of.values())) == ["episode_newest", "trial"]
    # The episode_newest run continued from the shared prefix is the separate run's bytes.
    assert main(["run", "--task", "b", "--method", "ps+bn", "--seed", "1", *tiny, "--set",
                 'learning.sample_rows="episode_newest"', "--out", str(tmp_path / "one")]) == 0
    (separate,) = (tmp_path / "one").iterdir()
    forked = out / separate.name
    for name in ("trials.csv", "strengths.csv", "samples.csv", "run.json"):
        assert (separate / name).read_bytes() == (forked / name).read_bytes(), name
