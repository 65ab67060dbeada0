"""Helpers of the reliability tests: the commands as real subprocesses, the processes of a
process group (from /proc: zombies, which no init may ever reap here, count as gone), and a
folder's bytes."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: Files that differ from run to run by design.
TIMINGS = {"timing.json", "paper_timing.json"}


def command(*argv: str) -> list[str]:
    """``pursuit-bn ARGV`` as this checkout's code (not the installed package)."""
    return [sys.executable, "-m", "experiments.cli", *argv]


def start(argv: list[str], **kwargs: object) -> subprocess.Popen[str]:
    """Start a command in a session of its own (its pid is its process group)."""
    return subprocess.Popen(argv, cwd=ROOT, start_new_session=True, text=True,
                            **kwargs)  # type: ignore[call-overload]


def group_alive(pgid: int) -> list[int]:
    """The pids of the living (not zombie) processes of process group ``pgid``."""
    alive = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # after "pid (comm) "
        state, pgrp = fields[0], int(fields[2])
        if pgrp == pgid and state not in ("Z", "X"):
            alive.append(int(entry.name))
    return alive


def wait_group_gone(pgid: int, timeout: float) -> list[int]:
    """Wait up to ``timeout`` s for every process of the group to end; the survivors."""
    deadline = time.monotonic() + timeout
    while (alive := group_alive(pgid)) and time.monotonic() < deadline:
        time.sleep(0.05)
    return alive


def children(pid: int) -> list[int]:
    """The living child processes of ``pid``."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat[stat.rindex(")") + 2:].split()
            if int(fields[1]) == pid and fields[0] not in ("Z", "X"):
                found.append(int(entry.name))
    return found


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` by relative path, but the timings."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name not in TIMINGS}


def linux() -> bool:
    return sys.platform.startswith("linux") and os.path.isdir("/proc")


def leave_temporary_or_fail(kind: str, folder: str) -> None:
    """A job for process workers: ``write`` leaves a temporary in ``folder`` as a worker
    stopped while writing would, then waits; ``fail`` raises once that temporary exists."""
    temporary = Path(folder) / ".pursuit-bn-video.k3j_9x0a.tmp"
    if kind == "write":
        temporary.write_text("half a file")
        time.sleep(60)
        return
    deadline = time.monotonic() + 30
    while not temporary.exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    raise RuntimeError("a job failed")
