"""The run folder (DESIGN §5b): ``<task>-<method>-s<seed>-<hash>`` holding ``trials.csv``,
``strengths*.csv``, with the BN ``samples.csv``, ``network.bif`` and ``network.json``,
``run.json`` and ``timing.json``; written whole into a temporary folder and renamed into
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

import networkx as nx
import numpy as np

from experiments.atomic import atomic_folder
from experiments.config import Config, build_config, config_hash, to_dict
from experiments.methods import MethodSpec, Task
from experiments.metrics import set_summary
from experiments.provenance import result_version, versions
from experiments.runner import Improvement, RunResult, TrialRecord, sample_data
from experiments.tables import csv_text
from learning import REWARD_NODE, SampleRows
from sim import ACTION_NAMES, STATE_NAMES

__all__ = [
    "NETWORK_FILES",
    "RUN_FILE",
    "BnSummary",
    "RunData",
    "check_one_config",
    "is_complete",
    "load_run",
    "load_runs",
    "load_strengths",
    "run_dir_name",
    "write_run",
]

RUN_FILE = "run.json"
TRIALS_FILE = "trials.csv"
TIMING_FILE = "timing.json"
#: The network of a run with the improvement.
NETWORK_FILES = ("network.bif", "network.json")


def run_dir_name(config: Config, seed: int) -> str:
    """``<task>-<method>-s<seed>-<hash of the resolved config, package version and code>``."""
    exp = config.experiment
    return (f"{exp.task}-{exp.method.folder_name}-s{seed}-"
            f"{config_hash(config, result_version())}")


def is_complete(folder: Path) -> bool:
    """A run folder exists only once complete (it is renamed into place whole)."""
    return (folder / RUN_FILE).is_file()


def trials_csv(records: Sequence[TrialRecord]) -> str:
    """One row per trial (success as 0/1)."""
    names = [f.name for f in dataclasses.fields(TrialRecord)]
    rows = [[int(v) if isinstance(v, bool) else v for v in dataclasses.astuple(r)]
            for r in records]
    return csv_text(names, rows)


def strengths_csv(strengths: np.ndarray) -> str:
    """The strength table: one row per state, one column per action."""
    rows = [[state, *(float(v) for v in row)]
            for state, row in zip(STATE_NAMES, strengths, strict=True)]
    return csv_text(["state", *ACTION_NAMES], rows)


def samples_csv(columns: dict[str, list[str]]) -> str:
    """The BN's sample rows, one column per node."""
    return csv_text(list(columns), zip(*columns.values(), strict=True))


def network_files(improvement: Improvement) -> dict[str, str]:
    """The learned network with its maximum-likelihood CPTs (those ``bayes.query`` uses) as
    ``network.bif`` (pgmpy, pyAgrum, GeNIe, Netica read it) and ``network.json``."""
    from bayes import to_bif, to_json

    data = sample_data(improvement.samples)
    dag = nx.DiGraph()
    dag.add_nodes_from(data.names)
    dag.add_edges_from(improvement.edges)
    return {NETWORK_FILES[0]: to_bif(dag, data), NETWORK_FILES[1]: to_json(dag, data)}


def run_json(result: RunResult) -> dict[str, Any]:
    """run.json: the resolved config, seed, versions, the split, per-set summary, the BN."""
    data: dict[str, Any] = {
        "config": to_dict(result.config),
        "seed": result.seed,
        "versions": versions(),
        "improve_at": result.config.experiment.split,
        "sets": [dataclasses.asdict(s) for s in set_summary(result.records)],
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
    """Write a run's files into ``out/<run folder>`` atomically; returns the folder. When the
    folder already exists (another worker finished the same run) it is left as it is."""
    files = {
        TRIALS_FILE: trials_csv(result.records),
        "strengths.csv": strengths_csv(result.strengths),
        TIMING_FILE: json.dumps(result.timing, indent=2) + "\n",
    }
    imp = result.improvement
    if imp is not None:
        if imp.applied:
            files["strengths_before.csv"] = strengths_csv(imp.strengths_before)
            files["strengths_after.csv"] = strengths_csv(imp.strengths_after)
            files.update(network_files(imp))
        files["samples.csv"] = samples_csv(imp.samples)
    files[RUN_FILE] = json.dumps(run_json(result), indent=2) + "\n"
    final = out / run_dir_name(result.config, result.seed)
    with atomic_folder(final) as tmp:
        for name, text in files.items():
            (tmp / name).write_text(text)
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


@dataclass(frozen=True)
class RunData:
    """One complete run folder read back: its name, config, seed, trials, network (``bn``:
    the improvement applied), the versions that made it (run.json's ``versions``: ``code``
    is the code fingerprint), and ``shadow_bn``: the network a run without the BN learned at
    improve_at and never applied, which tables never count as the BN's."""

    name: str
    config: Config
    seed: int
    records: list[TrialRecord]
    bn: BnSummary | None
    versions: dict[str, str] = field(default_factory=dict)
    shadow_bn: BnSummary | None = None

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
        """What the run compares as: its method, and with the improvement its row
        definition (runs without it are the same trials under any definition)."""
        return (self.method, self.sample_rows if self.method.bn else None)

    @property
    def edges(self) -> list[tuple[str, str]]:
        return [] if self.bn is None else self.bn.edges

    @property
    def edges_at_r(self) -> int | None:
        return None if self.bn is None else self.bn.edges_at_r


def load_trials(folder: Path) -> list[TrialRecord]:
    """``trials.csv`` of a run folder as records."""
    with open(folder / TRIALS_FILE, newline="") as handle:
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


def _bn_summary(block: dict[str, Any] | None) -> BnSummary | None:
    if block is None:
        return None
    return BnSummary(int(block["n_samples"]), [(str(u), str(v)) for u, v in block["edges"]],
                     list(block["boosted"]))


def load_strengths(path: Path) -> list[list[float]]:
    """A strength table as ``strengths_csv`` writes it (rows = states, columns = actions, in
    sim's order); ValueError naming the file when it is not one."""
    try:
        with open(path, newline="") as handle:
            rows = list(csv.reader(handle))
        if not rows or rows[0] != ["state", *ACTION_NAMES] or \
                [r[0] for r in rows[1:]] != list(STATE_NAMES) or \
                any(len(r) != len(rows[0]) for r in rows):
            raise ValueError("its states or actions are not sim's")
        return [[float(v) for v in row[1:]] for row in rows[1:]]
    except (OSError, ValueError, IndexError) as exc:
        raise ValueError(f"{path} is not a strength table: {exc}") from None


def load_run(folder: Path) -> RunData:
    """Read a complete run folder; ValueError naming the folder when it cannot be read."""
    try:
        info = json.loads((folder / RUN_FILE).read_text())
        config = build_config(info["config"])
        bn, shadow = (_bn_summary(info.get(key)) for key in ("bn", "shadow_bn"))
        return RunData(folder.name, config, int(info["seed"]), load_trials(folder), bn,
                       {str(k): str(v) for k, v in info.get("versions", {}).items()},
                       shadow_bn=shadow)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"run folder {folder} cannot be read: {exc}") from None


def load_runs(out: Path, names: Iterable[str] | None = None) -> list[RunData]:
    """The complete run folders in ``out`` (all, or those named), sorted by task, method,
    seed. Hidden and ``.tmp`` folders (an interrupted write) are never read."""
    if names is None:
        folders = [p for p in sorted(out.iterdir()) if p.is_dir()
                   and not p.name.startswith(".") and is_complete(p)] if out.is_dir() else []
    else:
        folders = [out / n for n in names]
        missing = [f.name for f in folders if not is_complete(f)]
        if missing:
            raise ValueError(f"incomplete run folders in {out}: {', '.join(missing)}")
    runs = [load_run(f) for f in folders]
    return sorted(runs, key=lambda r: (r.task, r.method, r.seed, r.name))


def _shared_part(config: Config) -> dict[str, dict[str, Any]]:
    """The config without task, method and sample-row definition (what the runs of one
    report share: a family compares definitions on the same runs without the BN)."""
    plain = to_dict(config)
    plain["experiment"] = {k: v for k, v in plain["experiment"].items()
                           if k not in ("task", "method")}
    plain["learning"] = {k: v for k, v in plain["learning"].items() if k != "sample_rows"}
    return plain


def check_one_config(runs: Sequence[RunData], out: Path) -> None:
    """ValueError when the runs differ in anything but task, method and seed, or when two
    runs share task, method and seed (e.g. folders left by older code)."""
    shared = [_shared_part(r.config) for r in runs]
    if any(s != shared[0] for s in shared):
        differ = sorted({f"{section}.{key}" for s in shared for section, table in s.items()
                         for key, value in table.items() if shared[0][section][key] != value})
        n = len({json.dumps(s, sort_keys=True) for s in shared})
        raise ValueError(f"{out} holds runs of {n} different configs (they differ in "
                         f"{', '.join(differ)}); give each config its own --out folder")
    seen: dict[tuple[Task, MethodSpec, SampleRows | None, int], str] = {}
    for r in runs:
        twin = seen.setdefault((r.task, *r.arm, r.seed), r.name)
        if twin != r.name:
            raise ValueError(f"{out} holds two runs of task {r.task}, {r.method}, seed "
                             f"{r.seed}: {twin} and {r.name} (from different code "
                             "versions?); give each its own --out folder")
