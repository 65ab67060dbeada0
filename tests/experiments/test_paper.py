"""`pursuit-bn paper` and `report`: the fork equals separate runs, every executor gives the
same bytes, a killed command resumes to the same result, and the report's numbers are the
per-run files' numbers."""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from experiments.cli import main
from experiments.config import load_config
from experiments.paper import run_paper
from experiments.results import mean_steps_success, success_rate
from experiments.run import set_summary
from experiments.stats import format_estimate, mean_ci
from experiments.store import load_trials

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
def test_a_dask_cluster_gives_the_same_bytes(serial: Path, tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        config = load_config(None, ["experiment.trials=200", "sim.e_ca0=400"])
        outcome = run_paper(config, SEEDS, tmp_path, workers=2,
                            scheduler=cluster.scheduler_address, quiet=True)
    assert len(outcome.ran) == 3 * 2 * SEEDS
    assert _snapshot(tmp_path) == _snapshot(serial)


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


def test_the_flat_csv_and_the_report_match_the_trials(serial: Path, tmp_path: Path) -> None:
    with open(serial / "sets.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 3 * 2 * SEEDS * 2  # runs x sets
    for row in rows:
        records = load_trials(serial / row["run"])
        s = set_summary(records)[int(row["set"]) - 1]
        assert float(row["success_rate"]) == s["success_rate"]
        assert float(row["mean_steps_all"]) == s["mean_steps_all"]
        cell = row["mean_steps_success"]
        assert (cell == "") == (s["mean_steps_success"] is None)
        if cell:
            assert float(cell) == s["mean_steps_success"]
        assert (row["edges_at_r"] == "") == (row["method"] == "ps")
    report = (serial / "report.md").read_text()
    for task in "abc":
        for method, column in (("ps", 2), ("ps+bn", 4)):
            folders = sorted(serial.glob(f"{task}-{method}-s*"))
            for half, label in ((0, "set 1 (trials 1–100)"), (1, "set 2 (trials 101–200)")):
                values = [mean_steps_success([r for r in load_trials(f)
                                              if (r.trial > 100) == bool(half)])
                          for f in folders]
                line = next(ln for ln in report.splitlines()
                            if ln.startswith(f"| ({task}) | {label} |"))
                assert line.split(" | ")[column] == format_estimate(mean_ci(values))
        ps = [success_rate(load_trials(f)[100:]) for f in sorted(serial.glob(f"{task}-ps-s*"))]
        bn = [success_rate(load_trials(f)[100:])
              for f in sorted(serial.glob(f"{task}-ps+bn-s*"))]
        line = next(ln for ln in report.splitlines()
                    if ln.startswith(f"| ({task}) | {SEEDS} |"))
        mean = float(re.split(r" \| ", line)[2])
        expected = mean_ci([b - a for a, b in zip(ps, bn, strict=True)]).mean
        assert expected is not None and mean == pytest.approx(expected, abs=5e-5)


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
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert "no complete run folders" in capsys.readouterr().err


def test_run_pairs_runs_continuations_before_more_prefixes(tmp_path: Path) -> None:
    """With one slot, each (task, seed) is finished (both runs on disk) before the next
    prefix starts, so an interrupted command loses at most the job in flight."""
    from experiments.batch import run_pairs
    from experiments.config import to_dict
    from experiments.executors import SerialExecutor

    order: list[str] = []

    class Recording(SerialExecutor):
        def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
            order.append(fn.__name__)
            return super().submit(fn, *args, **kwargs)

    config = to_dict(load_config(overrides=["experiment.trials=4"]))
    jobs = [(config, seed, str(tmp_path), ("ps", "ps+bn")) for seed in (0, 1)]
    outcomes = run_pairs(Recording(), jobs, desc="t", slots=1, quiet=True)
    assert order == ["pair_job", "continue_job", "continue_job"] * 2
    assert [len(o["ran"]) for o in outcomes] == [2, 2]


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
    shutil.copytree(first, tmp_path / (first.name[:-10] + "0123456789"))  # as older code
    assert main(["report", str(tmp_path), "--no-figures"]) == 2
    assert "two runs of task a, ps, seed 0" in capsys.readouterr().err
