"""The main process of a command ends, for any reason (SIGKILL, SIGTERM, Ctrl-C to the
process group, Ctrl-C during the report): its worker processes end within a few seconds and
write nothing more, no traceback is printed, and a rerun gives every output file's bytes of
an uninterrupted run (issue 11, items 3 and 15). Real subprocesses. A moment is one the
command's observable progress says is inside the step to interrupt (its workers up and runs
left, or every run folder there and the report's files not all written), never a fixed delay
that could outlast it; which moment, and a short wait after it, are drawn from a seed that is
printed (set KILL_SEED to replay one)."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import tempfile
import time
import weakref
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from experiments_helpers import children, command, linux, snapshot, start, wait_group_gone

from experiments.cli.parser import main
from experiments.util.interrupts import Interrupted, check, handle_signals

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not linux(), reason="reads processes from /proc")]

#: Short trials, but enough of them that each half of a run (its prefix, shared by ps and
#: ps+bn, or one run's continuation from it; a run folder is complete at the end of its
#: continuation) takes 0.15-0.25 s alone and 0.4-0.9 s on each of two workers on a 2-core
#: machine with another job on both cores (0.2-0.6 s with one core free), about half of the
#: least of that on a quiet one. The file takes 30-40 s there (27 s with one core free).
CONFIG = "[experiment]\ntrials = 1200\n\n[sim]\ne_ca0 = 400\n"
RUNS = 12  # 3 tasks x 2 methods x 2 seeds
#: Signals to the runs come once the workers are up and at least k run folders (k drawn from
#: 0..LAST_TARGET) are complete. A poll (POLL s, far less than a continuation) sees at most
#: one more folder per worker, so at most LAST_TARGET + 2 = RUNS - 5 are complete: with two
#: continuations in flight, three more are still to start, and one worker has two of them
#: ahead, at least two half runs (>= 0.16 s on a quiet machine) that JITTER cannot outlast.
LAST_TARGET = RUNS - 7
#: The longest seeded wait between a moment and its signal.
JITTER = 0.05
POLL = 0.02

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


def during_runs(out: Path, rng: random.Random) -> Moment:
    """The workers are up and at least k of the run folders in ``out`` are complete, k drawn
    from 0..LAST_TARGET (already so when a resumed command has them: then the workers'
    start)."""
    target = rng.randint(0, LAST_TARGET)
    print(f"moment: the workers up and >= {target} run folders complete")
    return lambda proc: workers_up(proc) and len(_run_folders(out)) >= target


def _report_steps(reference: dict[str, bytes]) -> list[str]:
    """The files the report writes before report.md and report.html, one after the other:
    sets.csv and the figures."""
    return [name for name in reference if name == "sets.csv" or name.startswith("figures/")]


def during_report(out: Path, steps: list[str], rng: random.Random) -> Moment:
    """Every run folder in ``out`` is complete and at least j of the report's ``steps`` are
    written, j drawn from 0..len(steps) - 3: a poll sees at most one more, so at least one
    whole step (a figure), report.md, report.html and the summary are still to come."""
    target = rng.randint(0, len(steps) - 3)
    print(f"moment: every run folder complete and >= {target} of {steps} written")
    return lambda proc: (len(_run_folders(out)) == RUNS
                         and sum((out / name).exists() for name in steps) >= target)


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
                time.sleep(POLL)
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
    done, at_kill = _interrupt(_argv(config_file, tmp_path), signal.SIGKILL,
                               during_runs(tmp_path, rng), rng.uniform(0.0, JITTER),
                               group=False)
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
    done, at_signal = _interrupt(argv, signal.SIGTERM, during_runs(tmp_path, rng),
                                 rng.uniform(0.0, JITTER), group=False)
    _clean_exit(done, 128 + signal.SIGTERM)
    assert len(at_signal) < RUNS  # it landed while runs were left
    assert not list(tmp_path.glob(".pursuit-bn-*.tmp"))  # it removed its own temporaries
    # Ctrl-C: SIGINT to the whole process group while the workers run.
    done, at_signal = _interrupt(argv, signal.SIGINT, during_runs(tmp_path, rng),
                                 rng.uniform(0.0, JITTER), group=True)
    _clean_exit(done, 128 + signal.SIGINT)
    assert len(at_signal) < RUNS
    # Ctrl-C while the report is written (every run folder is there, the report is not).
    done, _ = _interrupt(_argv(config_file, tmp_path, workers="1"), signal.SIGINT,
                         during_report(tmp_path, _report_steps(reference), rng),
                         rng.uniform(0.0, JITTER), group=True)
    _clean_exit(done, 128 + signal.SIGINT)
    assert main(_argv(config_file, tmp_path, workers="1")) == 0
    assert snapshot(tmp_path) == reference


class _Box:
    """An object whose weak reference calls back when it goes."""


def test_an_interrupt_a_finalizer_swallows_is_not_printed_and_still_ends_the_command(
        capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """A signal that lands while a finalizer runs (a weakref callback, a cffi ffi.gc callback:
    the report's matplotlib and the runs' pymunk objects have many) raises in it, and Python
    swallows that: nothing is printed, and ``check()`` raises it. Any other exception a
    finalizer swallows is printed as before."""
    monkeypatch.setattr(sys, "unraisablehook", sys.__unraisablehook__)  # not pytest's
    with handle_signals():
        box = _Box()
        ref = weakref.ref(box, lambda _: signal.raise_signal(signal.SIGINT))
        del box  # the callback runs here, and the signal's Interrupted is swallowed in it
        assert ref() is None
        assert capfd.readouterr().err == ""
        with pytest.raises(Interrupted) as caught:
            check()
        assert caught.value.exit_code == 128 + signal.SIGINT

        def fail(_: object) -> None:
            raise ValueError("a finalizer's own error")

        box = _Box()
        ref = weakref.ref(box, fail)
        del box
        assert "ValueError: a finalizer's own error" in capfd.readouterr().err
    assert sys.unraisablehook is sys.__unraisablehook__
