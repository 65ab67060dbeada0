"""The main process of a command ends, for any reason (SIGKILL, SIGTERM, Ctrl-C to the
process group, Ctrl-C during the report): its worker processes end within a few seconds and
write nothing more, no traceback is printed, and a rerun gives every output file's bytes of
an uninterrupted run (issue 11, items 3 and 15). Real subprocesses; the moments are drawn
from a seed that is printed (set KILL_SEED to replay one)."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from procs import children, command, linux, snapshot, start, wait_group_gone

from experiments.cli import main

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not linux(), reason="reads processes from /proc")]

#: Short trials, but enough of them that the runs take a few seconds on two workers.
CONFIG = "[experiment]\ntrials = 300\n\n[sim]\ne_ca0 = 400\n"  # runs of a few seconds
RUNS = 12  # 3 tasks x 2 methods x 2 seeds

Moment = Callable[[subprocess.Popen[str]], bool]


@pytest.fixture(scope="module")
def config_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("config") / "short.toml"
    path.write_text(CONFIG)
    return path


def _argv(config_file: Path, out: Path, workers: str = "2") -> list[str]:
    return ["paper", "--config", str(config_file), "--seeds", "2", "--workers", workers,
            "--quiet", "--out", str(out)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory, config_file: Path) -> dict[str, bytes]:
    """Every file of an uninterrupted run (serial: the bytes do not depend on the executor)."""
    out = tmp_path_factory.mktemp("reference")
    assert main(_argv(config_file, out, workers="1")) == 0
    return snapshot(out)


@pytest.fixture
def rng() -> Iterator[random.Random]:
    seed = int(os.environ.get("KILL_SEED", random.SystemRandom().randrange(1 << 30)))
    print(f"KILL_SEED={seed}")  # shown with a failure; rerun with it to replay
    yield random.Random(seed)


def _run_folders(out: Path) -> list[str]:
    return sorted(p.name for p in out.glob("[abc]-*") if (p / "manifest.json").exists())


def workers_up(proc: subprocess.Popen[str]) -> bool:
    """The main process has its two workers and the resource tracker."""
    return len(children(proc.pid)) >= 3


def _interrupt(argv: list[str], sig: int, moment: Moment, delay: float, *, group: bool,
               ) -> tuple[subprocess.CompletedProcess[str], list[str]]:
    """Start the command; ``delay`` s after ``moment`` holds send ``sig`` to its main
    process (to its whole process group when ``group``); return its exit code and output
    once it ended, and the complete run folders at the signal. Fails when a process of the
    command is alive 5 s after the main process ended."""
    out = Path(argv[argv.index("--out") + 1])
    # Files, not pipes: workers that outlive the main process would hold pipes open.
    with tempfile.TemporaryFile("w+") as stdout, tempfile.TemporaryFile("w+") as stderr:
        proc = start(command(*argv), stdout=stdout, stderr=stderr)
        try:
            deadline = time.monotonic() + 60
            while not moment(proc):
                assert proc.poll() is None, "the command ended before the moment to interrupt"
                assert time.monotonic() < deadline, "the moment to interrupt never came"
                time.sleep(0.02)
            time.sleep(delay)
            assert proc.poll() is None, f"the command ended within {delay:.2f} s"
            (os.killpg if group else os.kill)(proc.pid, sig)
            at_signal = _run_folders(out)
            proc.wait(timeout=60)
            survivors = wait_group_gone(proc.pid, 5.0)
            assert not survivors, f"alive 5 s after the main process ended: {survivors}"
        finally:
            if proc.poll() is None or wait_group_gone(proc.pid, 0.0):
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        stdout.seek(0)
        stderr.seek(0)
        done = subprocess.CompletedProcess(argv, proc.returncode, stdout.read(), stderr.read())
    return done, at_signal


def test_kill_9_of_paper_ends_every_worker_and_a_rerun_gives_the_same_bytes(
        reference: dict[str, bytes], config_file: Path, tmp_path: Path,
        rng: random.Random) -> None:
    done, at_kill = _interrupt(_argv(config_file, tmp_path), signal.SIGKILL, workers_up,
                               rng.uniform(0.0, 1.5), group=False)
    assert done.returncode == -signal.SIGKILL
    assert _run_folders(tmp_path) == at_kill  # nothing more was written after the kill
    assert len(at_kill) < RUNS and not (tmp_path / "report.md").exists()
    assert main(_argv(config_file, tmp_path, workers="1")) == 0
    assert snapshot(tmp_path) == reference


def _clean_exit(done: subprocess.CompletedProcess[str], code: int) -> None:
    assert done.returncode == code, done.stderr
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, \
        done.stderr
    assert done.stderr.strip().splitlines()[-1].endswith(
        "interrupted; nothing incomplete was kept"), done.stderr


def test_sigterm_ctrl_c_and_ctrl_c_in_the_report_end_cleanly_and_resume(
        reference: dict[str, bytes], config_file: Path, tmp_path: Path,
        rng: random.Random) -> None:
    argv = _argv(config_file, tmp_path)
    # SIGTERM to the main process while the workers run.
    done, _ = _interrupt(argv, signal.SIGTERM, workers_up, rng.uniform(0.0, 1.0),
                         group=False)
    _clean_exit(done, 128 + signal.SIGTERM)
    assert not list(tmp_path.glob(".pursuit-bn-*.tmp"))  # it removed its own temporaries
    # Ctrl-C: SIGINT to the whole process group while the workers run.
    done, _ = _interrupt(argv, signal.SIGINT, workers_up, rng.uniform(0.0, 1.0), group=True)
    _clean_exit(done, 128 + signal.SIGINT)
    # Ctrl-C while the report is written (every run folder is there).
    done, _ = _interrupt(_argv(config_file, tmp_path, workers="1"), signal.SIGINT,
                         lambda proc: len(_run_folders(tmp_path)) == RUNS,
                         rng.uniform(0.0, 1.0), group=True)
    if done.returncode != 0:  # 0 only when the report was done before the signal landed
        _clean_exit(done, 128 + signal.SIGINT)
    assert main(_argv(config_file, tmp_path, workers="1")) == 0
    assert snapshot(tmp_path) == reference
