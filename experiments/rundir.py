"""The run folder (docs/design.md §5b): ``<task>-<method>-s<seed>-<hash>`` holding ``trials.csv``,
``strengths*.csv``, with the BN ``samples.csv``, ``network.bif`` and ``network.json``,
``run.json``, ``timing.json`` and, written last, ``manifest.json`` (the size and sha256
of every other file but timing.json: the proof that the folder is complete and
unaltered); written whole into a temporary folder and renamed into
place, and read back into a typed ``RunData`` that holds a real ``Config``. Every file but
``timing.json`` is the same bytes for the same (config, seed, code)."""

from __future__ import annotations

import csv
import dataclasses
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from experiments.atomic import atomic_folder, remove_folder
from experiments.config import Config, build_config, config_hash, to_record
from experiments.manifest import MANIFEST_FILE, manifest_problem, write_manifest
from experiments.methods import MethodSpec, Task
from experiments.provenance import code_fingerprint, result_version, versions
from experiments.runner import RunResult
from experiments.samples import NETWORK_FILES, network_files, write_samples_csv
from experiments.strengths import strengths_csv
from experiments.trial_log import TrialRecord, read_record, trials_csv
from learning import REWARD_NODE, SampleRows
from sim import state_names

__all__ = ["NETWORK_FILES", "PHASES_FILE", "RUN_FILE", "BnSummary", "RunData", "RunHead",
           "check_folders", "is_complete", "is_run_folder", "load_head", "load_phases",
           "load_run", "load_runs", "phases_csv", "run_dir_name", "run_folders", "run_problem",
           "trials_csv", "write_run"]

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


def phases_csv(first_seen: Sequence[int]) -> str:
    """phases.csv's text: ``trial,first_seen``, one row per trial.

    >>> print(phases_csv([12, -1]), end="")
    trial,first_seen
    1,12
    2,-1
    """
    return "trial,first_seen\n" + "".join(f"{i},{t}\n" for i, t in enumerate(first_seen, 1))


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
