"""Progress written to a file or a pipe (issue 11, item 16): plain lines, at most one every
``LINE_SECONDS`` and one at the end, never a bar's redraws."""

from __future__ import annotations

import io
import subprocess
import time
from pathlib import Path

import pytest
from experiments_helpers import ROOT, command

from experiments.util import progress


def test_a_line_bar_prints_at_most_one_line_per_interval(
        monkeypatch: pytest.MonkeyPatch) -> None:
    clock = [100.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    bar = progress.LineBar(1000, "paper runs", "run", interval=10.0, file=out)
    for _ in range(1000):
        clock[0] += 0.05  # 50 s in all
        bar.update(1)
    bar.close()
    lines = out.getvalue().splitlines()
    assert len(lines) == 4 + 1  # at 10, 20, 30, 40 s, and the last
    assert lines[-1] == "paper runs: 1000/1000 runs (100%), 50 s"
    quiet = progress.LineBar(5, "t", "trial", leave=False, file=out)
    quiet.update(5)
    quiet.close()
    assert out.getvalue().splitlines() == lines  # a transient bar leaves no line


@pytest.mark.parametrize("argv", [
    ["run", "--trials", "300", "--set", "sim.e_ca0=60"],
    ["structure", "--seeds", "2", "--workers", "1", "--trials", "40", "--set",
     "sim.e_ca0=60"],
])
def test_progress_into_a_pipe_is_a_few_plain_lines(argv: list[str], tmp_path: Path) -> None:
    started = time.monotonic()
    done = subprocess.run(command(*argv, "--out", str(tmp_path)), cwd=ROOT,
                          capture_output=True, text=True, check=True)
    elapsed = time.monotonic() - started
    assert "\r" not in done.stderr and "\x1b" not in done.stderr, done.stderr[:300]
    assert len(done.stderr.splitlines()) <= 1 + elapsed / progress.LINE_SECONDS, done.stderr


def test_a_killed_command_s_bar_leaves_no_semaphore_to_warn_about() -> None:
    """tqdm's default lock is a multiprocessing semaphore; under forkserver (Python 3.14's
    default on Linux) a SIGKILL left it to the resource tracker, which warned of a leak."""
    import subprocess
    import sys

    code = ("import multiprocessing as mp, os, signal, sys\n"
            "mp.set_start_method('forkserver')\n"
            "from experiments.util.progress import tqdm_class\n"
            "bar = tqdm_class()(total=3, file=sys.stderr)\n"
            "os.kill(os.getpid(), signal.SIGKILL)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == -9
    assert "leaked semaphore" not in done.stderr, done.stderr
