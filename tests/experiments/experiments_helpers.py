"""What the experiments tests share (imported as ``experiments_helpers``, from this folder):
the commands as real subprocesses, the processes of a process group (from /proc: zombies,
which no init may ever reap here, count as gone), a folder's bytes, the golden run's digests
(the golden test's, and .ci/run's through it) and a sample memory with a planted
dependency."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType

from learning import SampleMemory, SampleRows
from sim import N_STATES, STATE_NAMES

ROOT = Path(__file__).resolve().parents[2]


def load_script(relative: str) -> ModuleType:
    """A script of the checkout (under docs/ or benchmarks/, not a package) loaded by its
    path, as its tests call its functions."""
    path = ROOT / relative
    name = "docs_script_" + relative.replace("/", "_").removesuffix(".py")
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    sys.modules[name] = script  # dataclasses look their module up while the script loads
    spec.loader.exec_module(script)
    return script


#: Files that differ from run to run by design.
TIMINGS = {"timing.json", "paper_timing.json", "study_timing.json"}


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


DATA_FILES = ("trials.csv", "strengths.csv", "strengths_before.csv", "strengths_after.csv",
              "samples.csv")
SEEDS = 2
_HASHED_NAME = re.compile(r"\b([abc]-[^,\s]+?-s\d+)-[0-9a-f]{10}\b")


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def run_key(folder: Path) -> str:
    """``<task>-<method>-s<seed>`` of a run folder (its name without the hash)."""
    return _HASHED_NAME.sub(r"\1", folder.name)


def digests(out: Path) -> dict[str, dict[str, str]]:
    """sha256 of every data file of every run folder in ``out`` and of its sets.csv."""
    found: dict[str, dict[str, str]] = {}
    for folder in sorted(p for p in out.iterdir() if p.is_dir() and p.name[0] in "abc"):
        files = {name: _sha((folder / name).read_bytes()) for name in DATA_FILES
                 if (folder / name).exists()}
        info = json.loads((folder / "run.json").read_text())
        info.pop("versions")
        files["run.json"] = _sha(json.dumps(info, indent=2, sort_keys=True).encode())
        found[run_key(folder)] = files
    sets = _HASHED_NAME.sub(r"\1", (out / "sets.csv").read_text())
    found["paper"] = {"sets.csv": _sha(sets.encode())}
    return found


def planted_memory(n: int = 200, names: tuple[str, ...] = STATE_NAMES) -> SampleMemory:
    """Rows where state 3 decides the outcome: action 5 always wins, action 2 always loses,
    and every other state is never selected (none). MDL must link state 3 to R: with 200
    rows the likelihood gains 200 ln 2 = 138.6 nats for 17 more parameters, a penalty of
    17/2 ln 200 = 45.0; constant columns gain nothing."""
    memory = SampleMemory(SampleRows.TRIAL, names)
    for i in range(n):
        row = [-1] * N_STATES
        row[3] = 5 if i % 2 == 0 else 2
        memory.add_trial(row, success=i % 2 == 0)
        memory.add([(3, row[3])], positive=i % 2 == 0)
    return memory
