"""Runs on disk (DESIGN §5b): a folder ``<task>-<method>-s<seed>-<hash>`` per run, written
whole into a temporary folder and renamed into place, so a crash or kill never leaves a run
folder that a rerun would trust. Every file but ``timing.json`` is the same bytes for the
same (config, seed, version)."""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import platform
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, fields
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from experiments.config import Config, config_hash, to_dict
from experiments.run import RunResult, TrialRecord, set_summary
from sim import ACTION_NAMES, STATE_NAMES

__all__ = [
    "RUN_FILE",
    "atomic_path",
    "code_fingerprint",
    "is_complete",
    "load_run_json",
    "load_trials",
    "package_version",
    "result_version",
    "run_dir_name",
    "versions",
    "write_atomic",
    "write_run",
]

RUN_FILE = "run.json"


@cache
def package_version() -> str:
    """The installed pursuit-bn version ("0+unknown" when run from a bare checkout)."""
    try:
        return metadata.version("pursuit-bn")
    except metadata.PackageNotFoundError:
        return "0+unknown"


#: The code a run's numbers depend on (the rest only formats or reports them).
_RESULT_CODE = ("sim", "learning", "bayes", "experiments/run.py", "experiments/config.py")


@cache
def code_fingerprint() -> str:
    """A short hash of the source that produces a run's numbers, so a rerun after a change
    of that code never reuses the older results (the version number alone would)."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for entry in _RESULT_CODE:
        path = root / entry
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for file in files:
            digest.update(file.relative_to(root).as_posix().encode())
            digest.update(file.read_bytes())
    return digest.hexdigest()[:12]


# Fixed when this module is imported: a process keys all its runs by the code it loaded,
# even if the files change while it runs.
code_fingerprint()


@cache
def result_version() -> str:
    """The package version and the code fingerprint: what run folders are keyed by."""
    return f"{package_version()}+{code_fingerprint()}"


@cache
def versions() -> dict[str, str]:
    """Versions of what a result depends on (stored in run.json)."""
    found = {"pursuit-bn": package_version(), "code": code_fingerprint(),
             "python": platform.python_version()}
    for name in ("pymunk", "numpy", "networkx"):
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "unknown"
    return found


def run_dir_name(config: Config, seed: int) -> str:
    """``<task>-<method>-s<seed>-<hash of the resolved config, package version and code>``."""
    exp = config.experiment
    return f"{exp.task}-{exp.method}-s{seed}-{config_hash(config, result_version())}"


def is_complete(folder: Path) -> bool:
    """A run folder exists only once complete (it is renamed into place whole)."""
    return (folder / RUN_FILE).is_file()


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary file beside ``path`` to write; renamed onto ``path`` (readable by all, as a
    plain file would be) only when the block ends without an error, removed otherwise."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        tmp.chmod(0o644)  # mkstemp makes it private to the user
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_atomic(path: Path, text: str) -> None:
    """Write a text file via a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def _csv(header: list[str], rows: list[list[Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buffer.getvalue()


def trials_csv(records: list[TrialRecord]) -> str:
    names = [f.name for f in fields(TrialRecord)]
    rows = [[int(v) if isinstance(v, bool) else v for v in asdict(r).values()] for r in records]
    return _csv(names, rows)


def strengths_csv(strengths: np.ndarray) -> str:
    """The strength table: one row per state, one column per action."""
    rows = [[state, *(repr(float(v)) for v in row)] for state, row in
            zip(STATE_NAMES, strengths, strict=True)]
    return _csv(["state", *ACTION_NAMES], rows)


def samples_csv(columns: dict[str, list[str]]) -> str:
    names = list(columns)
    return _csv(names, [list(row) for row in zip(*columns.values(), strict=True)])


def run_json(result: RunResult) -> dict[str, Any]:
    exp = result.config.experiment
    data: dict[str, Any] = {
        "config": to_dict(result.config),
        "seed": result.seed,
        "versions": versions(),
        "improve_at": exp.split,
        "sets": set_summary(result.records),
    }
    imp = result.improvement
    if imp is not None:
        data["bn"] = {
            "n_samples": imp.n_samples,
            "edges": [list(e) for e in imp.edges],
            "edges_at_r": imp.edges_at_r,
            "boosted": imp.boosted,
        }
    return data


def write_run(result: RunResult, out: Path) -> Path:
    """Write a run's files into ``out/<run folder>`` atomically; returns the folder. When the
    folder already exists (another worker finished the same run) it is left as it is."""
    out.mkdir(parents=True, exist_ok=True)
    final = out / run_dir_name(result.config, result.seed)
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=f".{final.name}.", suffix=".tmp"))
    try:
        tmp.chmod(0o755)
        files = {
            "trials.csv": trials_csv(result.records),
            "strengths.csv": strengths_csv(result.strengths),
            "timing.json": json.dumps(result.timing, indent=2) + "\n",
        }
        if result.improvement is not None:
            files["strengths_before.csv"] = strengths_csv(result.improvement.strengths_before)
            files["strengths_after.csv"] = strengths_csv(result.improvement.strengths_after)
            files["samples.csv"] = samples_csv(result.improvement.samples)
        files[RUN_FILE] = json.dumps(run_json(result), indent=2) + "\n"
        for name, text in files.items():
            (tmp / name).write_text(text)
        try:
            os.rename(tmp, final)
        except OSError:
            if not is_complete(final):
                raise
            shutil.rmtree(tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final


def load_run_json(folder: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((folder / RUN_FILE).read_text())
    return data


def load_trials(folder: Path) -> list[TrialRecord]:
    with open(folder / "trials.csv", newline="") as handle:
        return [
            TrialRecord(
                trial=int(row["trial"]),
                success=row["success"] == "1",
                steps=int(row["steps"]),
                energy_left=float(row["energy_left"]),
                wall_touches=int(row["wall_touches"]),
                positive_rewards=int(row["positive_rewards"]),
                negative_rewards=int(row["negative_rewards"]),
            )
            for row in csv.DictReader(handle)
        ]
