"""A run folder read back (docs/design.md §5b): its run.json into a typed ``RunHead`` or
``RunData`` that holds a real ``Config``, its trials and phases, every folder of an output
folder checked against its manifest first; and a folder checked to be this code's before its
trials are replayed."""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from experiments.config import Config, build_config
from experiments.config.methods import MethodSpec, Task
from experiments.run.trial_log import TrialRecord, read_record
from experiments.store.provenance import code_fingerprint
from experiments.store.rundir import (
    PHASES_FILE,
    RUN_FILE,
    TRIALS_FILE,
    is_run_folder,
    run_dir_name,
    run_problem,
)
from learning import REWARD_NODE, SampleRows

__all__ = ["BnSummary", "RunData", "RunHead", "arm", "check_folders", "check_same_code",
           "load_head", "load_phases", "load_run", "load_runs", "load_trials", "read_folder",
           "run_folders"]


@dataclass(frozen=True)
class BnSummary:
    """The network a run learned (run.json's ``bn`` block)."""

    n_samples: int
    edges: list[tuple[str, str]]
    boosted: list[dict[str, Any]]

    @property
    def edges_at_r(self) -> int:
        """Edges with R at either end."""
        return sum(1 for u, v in self.edges if REWARD_NODE in (u, v))


def arm(config: Config) -> tuple[MethodSpec, SampleRows | None]:
    """What a run compares as: its method, and with the improvement its row definition
    (runs without it are the same trials under any definition)."""
    method = config.experiment.method
    return (method, config.learning.sample_rows if method.bn else None)


@dataclass(frozen=True)
class RunHead:
    """A run folder's name, config and seed (its run.json only), and what follows from the
    config."""

    name: str
    config: Config
    seed: int

    @property
    def task(self) -> Task:
        return self.config.experiment.task

    @property
    def method(self) -> MethodSpec:
        return self.config.experiment.method

    @property
    def trials(self) -> int:
        return self.config.experiment.trials

    @property
    def split(self) -> int:
        return self.config.experiment.split

    @property
    def sample_rows(self) -> SampleRows:
        return self.config.learning.sample_rows

    @property
    def arm(self) -> tuple[MethodSpec, SampleRows | None]:
        """What the run compares as (``arm``)."""
        return arm(self.config)



@dataclass(frozen=True)
class RunData(RunHead):
    """One complete run folder read back: its name, config, seed, trials, network (``bn``:
    the improvement applied), the versions that made it (run.json's ``versions``: ``code``
    is the code fingerprint), and ``shadow_bn``: the network a run without the BN learned at
    improve_at and never applied, which tables never count as the BN's."""

    records: list[TrialRecord]
    bn: BnSummary | None
    versions: dict[str, str] = field(default_factory=dict)
    shadow_bn: BnSummary | None = None
    #: phases.csv's first detection per trial (None: a folder written before it existed).
    first_seen: list[int] | None = None

    @property
    def edges(self) -> list[tuple[str, str]]:
        return [] if self.bn is None else self.bn.edges

    @property
    def edges_at_r(self) -> int | None:
        return None if self.bn is None else self.bn.edges_at_r


def load_trials(folder: Path) -> list[TrialRecord]:
    """``trials.csv`` of a run folder as records; ValueError naming the file."""
    path = folder / TRIALS_FILE
    try:
        with open(path, newline="") as handle:
            return [read_record(row) for row in csv.DictReader(handle)]
    except OSError as exc:
        raise ValueError(f"{path} cannot be read ({exc.strerror})") from None
    except (ValueError, KeyError, TypeError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{path} is not a trials table ({exc})") from None


def _run_info(folder: Path) -> tuple[RunHead, dict[str, Any]]:
    path = folder / RUN_FILE
    try:
        info = json.loads(path.read_text())
        seed = info["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(f"seed = {seed!r}, not an integer >= 0")
        head = RunHead(folder.name, build_config(info["config"]), seed)
    except OSError as exc:
        raise ValueError(f"{path} cannot be read ({exc.strerror})") from None
    except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not a run's description ({exc}); remove the folder or "
                         "rerun the command that wrote it") from None
    _check_name(head, info, path)
    return head, info


def _check_name(head: RunHead, info: dict[str, Any], path: Path) -> None:
    """ValueError when the folder's name disagrees with its run.json: task, method and
    seed always; the config hash when this code made it (older code hashed other keys)."""
    exp = head.config.experiment
    prefix = f"{exp.task}-{exp.method.folder_name}-s{head.seed}-"
    made_by = info.get("versions")
    name = head.name
    if isinstance(made_by, dict) and made_by.get("code") == code_fingerprint():
        expected = run_dir_name(head.config, head.seed)
        if name != expected:
            raise ValueError(f"{path} describes run {expected}, not {name}: the folder was "
                             "renamed or its run.json altered; remove it or rerun the command "
                             "that wrote it")
    elif not name.startswith(prefix):
        raise ValueError(f"{path} describes task {exp.task}, {exp.method}, seed {head.seed} "
                         f"({prefix}...), not {name}: the folder was renamed or its run.json "
                         "altered; remove it or rerun the command that wrote it")


def load_head(folder: Path) -> RunHead:
    """A run folder's name, config and seed; ValueError naming the file it cannot read."""
    return _run_info(folder)[0]


def _bn_summary(block: dict[str, Any] | None) -> BnSummary | None:
    if block is None:
        return None
    return BnSummary(int(block["n_samples"]), [(str(u), str(v)) for u, v in block["edges"]],
                     list(block["boosted"]))


def load_run(folder: Path) -> RunData:
    """Read a complete run folder; ValueError naming the file when it cannot be read."""
    head, info = _run_info(folder)
    try:
        bn, shadow = (_bn_summary(info.get(key)) for key in ("bn", "shadow_bn"))
        made_by = {str(k): str(v) for k, v in info.get("versions", {}).items()}
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise ValueError(f"{folder / RUN_FILE}: its bn or versions block cannot be read "
                         f"({exc})") from None
    return RunData(folder.name, head.config, head.seed, load_trials(folder), bn, made_by,
                   shadow_bn=shadow, first_seen=load_phases(folder))


def load_phases(folder: Path) -> list[int] | None:
    """phases.csv's first detection per trial, or None when the folder has none (older
    code); ValueError naming the file when it cannot be read."""
    path = folder / PHASES_FILE
    if not path.is_file():
        return None
    try:
        with open(path, newline="") as handle:
            rows = list(csv.DictReader(handle))
        if [int(r["trial"]) for r in rows] != list(range(1, len(rows) + 1)):
            raise ValueError("trials not numbered 1, 2, ...")
        return [int(r["first_seen"]) for r in rows]
    except OSError as exc:
        raise ValueError(f"{path} cannot be read ({exc.strerror})") from None
    except (ValueError, KeyError, TypeError, UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{path} is not a phases table ({exc})") from None


def check_folders(out: Path, folders: Sequence[Path]) -> None:
    """ValueError naming every one of ``folders`` that is not a complete, unaltered run
    folder, and what is wrong with it."""
    problems = [f"{f.name} ({problem})" for f in folders
                if (problem := run_problem(f)) is not None]
    if problems:
        raise ValueError(f"{out} has incomplete or altered run folders: {'; '.join(problems)}"
                         " -- rerun the command that wrote them (it redoes them) or remove "
                         "them")


def run_folders(out: Path) -> list[Path]:
    """Every run folder in ``out`` (complete or not; see ``is_run_folder``), by name."""
    return [p for p in sorted(out.iterdir()) if is_run_folder(p)] if out.is_dir() else []


def load_runs(out: Path, names: Iterable[str] | None = None) -> list[RunData]:
    """The run folders in ``out`` (all, or those named), sorted by task, method, seed; every
    one is checked against its manifest first (ValueError naming each bad one). Hidden
    folders (an interrupted write) are never read."""
    folders = run_folders(out) if names is None else [out / n for n in names]
    check_folders(out, folders)
    runs = [load_run(f) for f in folders]
    return sorted(runs, key=lambda r: (r.task, r.method, r.seed, r.name))


def check_same_code(run: RunData, folder: Path) -> None:
    """ValueError, naming both fingerprints, when ``folder`` was made by other code than
    this (its trials would not replay the same)."""
    made_by = run.versions.get("code", "unknown")
    if made_by != code_fingerprint():
        raise ValueError(f"{folder} was made by code {made_by}, this is code "
                         f"{code_fingerprint()}: its trials cannot be replayed; run it again "
                         "with this code, or check out the code that made it")


def read_folder(folder: Path) -> RunData:
    """A run folder read back, checked as ``report`` checks it (its manifest, its name
    against its run.json); ValueError when it is none or not as written."""
    if not (folder / RUN_FILE).is_file():
        raise ValueError(f"{folder} is not a run folder (no {RUN_FILE})")
    problem = run_problem(folder)
    if problem is not None:
        raise ValueError(f"{folder} is not a complete, unaltered run folder ({problem}); "
                         "rerun the command that wrote it (it redoes it)")
    return load_run(folder)
