"""The run folder (docs/design.md §5b): ``<task>-<method>-s<seed>-<hash>`` holding ``trials.csv``,
``strengths*.csv``, with the BN ``samples.csv``, ``network.bif`` and ``network.json``,
``run.json``, ``timing.json`` and, written last, ``manifest.json`` (the size and sha256
of every other file but timing.json: the proof that the folder is complete and
unaltered); written whole into a temporary folder and renamed into
place, and read back into a typed ``RunData`` that holds a real ``Config``. Every file but
``timing.json`` is the same bytes for the same (config, seed, code)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments.config import Config, config_hash, to_record
from experiments.run.runner import RunResult
from experiments.run.samples import NETWORK_FILES, network_files, write_samples_csv
from experiments.run.trial_log import trials_csv
from experiments.store.manifest import MANIFEST_FILE, manifest_problem, write_manifest
from experiments.store.provenance import result_version, versions
from experiments.store.strengths import strengths_csv
from experiments.util.atomic import atomic_folder, remove_folder
from sim import state_names

__all__ = ["NETWORK_FILES", "PHASES_FILE", "RUN_FILE", "TRIALS_FILE", "is_complete",
           "is_run_folder", "phases_csv", "run_dir_name", "run_json", "run_problem", "trials_csv",
           "write_run"]

RUN_FILE = "run.json"
TRIALS_FILE = "trials.csv"
#: Per trial, the step at which the CA first had the EA within Vr (-1: never; issue 26 item 5,
#: the phase breakdown): a file of its own, so trials.csv keeps its bytes.
PHASES_FILE = "phases.csv"
TIMING_FILE = "timing.json"


def run_dir_name(config: Config, seed: int) -> str:
    """``<task>-<method>-s<seed>-<hash of the resolved config, package version and code>``."""
    exp = config.experiment
    return (f"{exp.task}-{exp.method.folder_name}-s{seed}-"
            f"{config_hash(config, result_version())}")


def run_problem(folder: Path) -> str | None:
    """What makes ``folder`` not a complete, unaltered run folder, in words (None when it
    is one): missing, or its manifest disagrees with its files."""
    if not folder.is_dir():
        return "it does not exist"
    return manifest_problem(folder)


def is_complete(folder: Path) -> bool:
    """Whether ``folder`` is a complete run folder whose files are as written."""
    return run_problem(folder) is None


def is_run_folder(path: Path) -> bool:
    """A folder that is, or was meant to be, a run folder (not hidden: an interrupted write
    is never one): it holds a run.json, a manifest or a trials.csv."""
    return (path.is_dir() and not path.name.startswith(".")
            and any((path / n).exists() for n in (RUN_FILE, MANIFEST_FILE, TRIALS_FILE)))


def run_json(result: RunResult) -> dict[str, Any]:
    """run.json: the resolved config, seed, versions, the split, per-set summary, the BN."""
    data: dict[str, Any] = {
        "config": to_record(result.config),
        "seed": result.seed,
        "versions": versions(),
        "improve_at": result.config.experiment.split,
        "sets": [dataclasses.asdict(s) for s in result.sets],
    }
    imp = result.improvement
    if imp is not None:
        # A shadow network (a run without the BN) goes under its own key, so that nothing
        # that reads "bn" can take it for an improvement that was applied.
        data["bn" if imp.applied else "shadow_bn"] = {
            "n_samples": imp.n_samples,
            "edges": [list(e) for e in imp.edges],
            "edges_at_r": imp.edges_at_r,
            "boosted": [dataclasses.asdict(b) for b in imp.boosted],
        }
    return data


def write_run(result: RunResult, out: Path) -> Path:
    """Write a run's files into ``out/<run folder>`` atomically, the manifest last; returns
    the folder. When the folder already exists (another worker finished the same run) it is
    left as it is."""
    names = state_names(result.config.sim)
    files = {
        "strengths.csv": strengths_csv(result.strengths, names),
        TIMING_FILE: json.dumps(result.timing, indent=2) + "\n",
    }
    imp = result.improvement
    if imp is not None and imp.applied:
        files["strengths_before.csv"] = strengths_csv(imp.strengths_before, names)
        files["strengths_after.csv"] = strengths_csv(imp.strengths_after, names)
        files.update(network_files(imp))
    files[RUN_FILE] = json.dumps(run_json(result), indent=2) + "\n"
    final = out / run_dir_name(result.config, result.seed)
    if final.exists() and not is_complete(final):
        remove_folder(final)  # broken: made again
    with atomic_folder(final) as tmp:
        result.log.copy_to(tmp / TRIALS_FILE)
        if result.first_seen:
            (tmp / PHASES_FILE).write_text(phases_csv(result.first_seen))
        if result.improvement is not None:
            write_samples_csv(result.improvement.samples, tmp / "samples.csv")
        for name, text in files.items():
            (tmp / name).write_text(text)
        write_manifest(tmp)
    return final


def phases_csv(first_seen: Sequence[int]) -> str:
    """phases.csv's text: ``trial,first_seen``, one row per trial.

    >>> print(phases_csv([12, -1]), end="")
    trial,first_seen
    1,12
    2,-1
    """
    return "trial,first_seen\n" + "".join(f"{i},{t}\n" for i, t in enumerate(first_seen, 1))
