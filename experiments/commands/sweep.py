"""``pursuit-bn sweep``: the grid of every combination of the swept values (``expand_grid``,
a pure function), run for each task, method and seed like the paper's jobs; a flat CSV with
the swept keys as columns, a Markdown table, and plots of the success rate after
``improve_at`` against each swept key (and a heatmap when two are swept)."""

from __future__ import annotations

import csv
import itertools
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.config import (
    Config,
    ConfigPaths,
    load_config,
    parse_assignment,
    to_dict,
    toml_value,
    with_method,
)
from experiments.config.methods import MethodSpec, Task
from experiments.execute.backends import open_backend
from experiments.execute.jobs import Job, JobOutcome
from experiments.execute.resume import prepare_out
from experiments.report.build import set_rows
from experiments.report.figures import FIGURES
from experiments.report.sweep_tables import METRICS, same_value_key, sweep_table
from experiments.store.rundata import load_head, load_runs, run_folders
from experiments.store.rundir import run_dir_name, run_problem
from experiments.store.workspace import output_folder
from experiments.util.atomic import write_atomic
from experiments.util.errors import ArgumentError
from experiments.util.preload import REPORT_LIBRARIES
from experiments.util.text_tables import csv_text

__all__ = ["DEFINITION_FILE", "SWEEP_FILE", "TABLE_FILE", "SweepPoint", "claim_folder",
           "expand_grid", "parse_sweeps", "read_definition", "run_sweep", "sweep_command",
           "sweep_definition", "sweep_points"]

SWEEP_FILE = "sweep.csv"
TABLE_FILE = "sweep.md"
#: What the folder's sweep is over: its swept keys and its fixed config (``sweep_definition``).
DEFINITION_FILE = "sweep.json"
#: Keys that have their own options (--task, --method) instead of --sweep.
NOT_SWEPT = ("experiment.task", "experiment.method")


def expand_grid(sweeps: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """Every combination of the values, the first key varying slowest.

    >>> expand_grid({"sim.vr": [60, 100], "sim.e_run": [2, 3]})
    [{'sim.vr': 60, 'sim.e_run': 2}, {'sim.vr': 60, 'sim.e_run': 3}, \
{'sim.vr': 100, 'sim.e_run': 2}, {'sim.vr': 100, 'sim.e_run': 3}]
    >>> expand_grid({})
    [{}]
    """
    keys = list(sweeps)
    return [dict(zip(keys, combo, strict=True))
            for combo in itertools.product(*(list(sweeps[k]) for k in keys))]


def parse_sweeps(texts: Sequence[str], fixed: Sequence[str] = ()) -> dict[str, list[Any]]:
    """``KEY=TOML_ARRAY`` texts as {key: values}; ``ArgumentError`` (a ValueError) names what
    is wrong. ``fixed`` holds the overrides' ``KEY=VALUE`` texts (a key cannot be both fixed
    and swept)."""
    fixed_keys = {t.partition("=")[0].strip() for t in fixed}
    sweeps: dict[str, list[Any]] = {}
    for text in texts:
        key, values = parse_assignment(text)
        if key in NOT_SWEPT:
            raise ArgumentError("sweep", key, f"give several {key.split('.')[1]}s (a list) to "
                                "run several")
        if not isinstance(values, list) or not values:
            raise ArgumentError("sweep", text, "the values must be a non-empty TOML array, "
                                f"e.g. {key}=[60, 100, 140]")
        if key in sweeps:
            raise ArgumentError("sweep", key, f"{key} is given twice", show_value=False)
        if key in fixed_keys:
            raise ArgumentError("sweep", key, f"{key} is both fixed by an override and swept",
                                show_value=False)
        if len({same_value_key(v) for v in values}) != len(values):
            raise ArgumentError("sweep", key, "the values repeat")
        sweeps[key] = values
    return sweeps


@dataclass(frozen=True)
class SweepPoint:
    """One grid point for one task: the swept values and the validated config."""

    params: dict[str, Any]
    config: Config


def sweep_points(sweeps: Mapping[str, Sequence[Any]], tasks: Sequence[Task | str],
                 config_path: ConfigPaths = None, overrides: Sequence[str] = (),
                 defaults: Mapping[str, Any] | None = None,
                 options: Mapping[str, tuple[str, Any]] | None = None) -> list[SweepPoint]:
    """The validated config of every grid point x task (ValueError on a bad value, before
    anything runs)."""
    for key in sweeps:
        if key in (options or {}):
            raise ArgumentError("sweep", key, f"{key} and {(options or {})[key][0]} both set "
                                f"{key}; give one of them", show_value=False)
    points = []
    for params in expand_grid(sweeps):
        for task in tasks:
            swept = {k: (f"sweep {k}", v) for k, v in params.items()}
            try:
                config = load_config(config_path, overrides, defaults=defaults, options={
                    **(options or {}), **swept,
                    "experiment.task": (f"task {task}", Task.parse(task))})
            except ValueError as exc:
                shown = ", ".join(f"{k}={toml_value(v)}" for k, v in params.items())
                raise ValueError(f"sweep point {shown}: {exc}") from None
            points.append(SweepPoint(params, config))
    return points


def sweep_definition(points: Sequence[SweepPoint]) -> dict[str, Any]:
    """What makes a sweep's table: the swept keys and the config every point shares (the
    swept keys, task and method left out). Another grid of the same keys, other seeds or
    methods extend the same sweep; other keys or another fixed config are another sweep."""
    keys = list(points[0].params)
    fixed = to_dict(points[0].config)
    for key in (*keys, *NOT_SWEPT):
        section, name = key.split(".")
        fixed[section].pop(name, None)
    return {"keys": keys, "fixed": fixed}


def read_definition(path: Path) -> dict[str, Any]:
    """A folder's sweep.json; ValueError naming the file when it is not one."""
    try:
        held = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"{path} cannot be read ({exc.strerror})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path} is not JSON ({exc}); remove it to start the sweep in this "
                         "folder afresh, or give another output folder") from None
    if not (isinstance(held, dict) and isinstance(held.get("keys"), list)
            and isinstance(held.get("fixed"), dict)):
        raise ValueError(f"{path} is not a sweep definition (it holds {json.dumps(held)[:40]}, "
                         "not {\"keys\": [...], \"fixed\": {...}}); remove it to start the "
                         "sweep in this folder afresh, or give another output folder")
    return held


def _earlier_points(out: Path, definition: Mapping[str, Any],
                    known: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """The swept values of the complete run folders of this sweep in ``out`` that the jobs
    did not name (earlier grids, tasks or methods), each value as the jobs spell it when
    they hold an equal one."""
    keys = list(definition["keys"])
    fixed = json.loads(json.dumps(definition["fixed"]))
    spelled = {(k, same_value_key(p[k])): p[k] for p in known.values() for k in keys}
    for p in _table_params(out / SWEEP_FILE, keys).values():  # as the earlier grid spelled them
        for k in keys:
            spelled.setdefault((k, same_value_key(p[k])), p[k])
    found = {}
    for folder in run_folders(out):
        if folder.name in known or run_problem(folder) is not None:
            continue
        try:
            head = load_head(folder)
        except ValueError:
            continue  # not a run of this sweep: report names it, the table leaves it out
        if folder.name != run_dir_name(head.config, head.seed):
            continue  # older code's run of the same point
        plain = to_dict(head.config)
        params = {k: plain[k.split(".")[0]][k.split(".")[1]] for k in keys}
        for key in (*keys, *NOT_SWEPT):
            section, name = key.split(".")
            plain[section].pop(name, None)
        if json.loads(json.dumps(plain)) == fixed:
            found[folder.name] = {k: spelled.get((k, same_value_key(v)), v)
                                  for k, v in params.items()}
    return found


def _table_params(path: Path, keys: Sequence[str]) -> dict[str, dict[str, Any]]:
    """The swept values of each run in an earlier sweep.csv (CSV cells read back as JSON
    values where they are one: ``cell``'s numbers, booleans and lists); {} when unreadable."""
    def value(text: str) -> Any:
        try:
            return json.loads(text)
        except ValueError:
            return text

    try:
        with open(path, newline="", encoding="utf-8") as handle:
            return {row["run"]: {k: value(row[k]) for k in keys}
                    for row in csv.DictReader(handle)}
    except (OSError, KeyError, TypeError, ValueError, csv.Error):
        return {}


def claim_folder(out: Path, definition: Mapping[str, Any]) -> None:
    """Refuse ``out`` when it holds another sweep (its sweep.json differs), so its table is
    never replaced by one of other keys or another fixed config; else record this one."""
    path = out / DEFINITION_FILE
    if path.exists():
        held = read_definition(path)
        if held != json.loads(json.dumps(definition)):
            what = ("over " + ", ".join(held["keys"]) if held["keys"] != definition["keys"]
                    else "of the same keys with another fixed config (overrides, config files "
                    "or trials)")
            raise ArgumentError("out", str(out), f"holds another sweep, {what}; give another "
                                "folder, or rerun that sweep there (its runs are reused)")
        return
    write_atomic(path, json.dumps(definition, indent=1, sort_keys=True) + "\n")


def run_sweep(points: Sequence[SweepPoint], methods: Sequence[MethodSpec], seeds: int,
              out: Path, *, workers: int, scheduler: str | None = None,
              quiet: bool = False, metric: str = "success", seed_start: int = 0) -> list[Path]:
    """Run (or resume) every point x method x seed (``seed_start`` on) into ``out``; write
    sweep.csv, sweep.md and the plots of ``metric`` (a key of ``METRICS``); return the files
    written."""
    if metric not in METRICS:
        raise ArgumentError("metric", metric, f"must be one of {', '.join(METRICS)}")
    for point in points:  # validate every (point, method) before anything runs
        for method in methods:
            with_method(point.config, method)
    out = out.resolve()
    with open_backend(workers, scheduler) as backend, output_folder(out, subfolders=[FIGURES]):
        jobs = [Job(p.config, seed, out, tuple(methods), backend.serial and not quiet)
                for p in points for seed in range(seed_start, seed_start + seeds)]
        claim_folder(out, sweep_definition(points))
        prepare_out(out, jobs)
        outcomes = backend.run_pairs(jobs, desc="sweep runs", quiet=quiet,
                                       preload=REPORT_LIBRARIES)
        return _write_sweep(out, points, seeds, outcomes, metric)


def _write_sweep(out: Path, points: Sequence[SweepPoint], seeds: int,
                 outcomes: Sequence[JobOutcome], metric: str) -> list[Path]:
    """sweep.csv, sweep.md and the figures of ``metric`` of the runs the jobs made."""
    # The folder names the jobs wrote (not recomputed here: they carry the code fingerprint
    # of the process that ran them).
    params_of = {name: job_point.params
                 for job_point, outcome in zip([p for p in points for _ in range(seeds)],
                                               outcomes, strict=True)
                 for name in outcome.folders}
    # The table is every complete point of the folder: an extension with fewer tasks,
    # methods or values keeps the rows of the earlier ones.
    params_of.update(_earlier_points(out, sweep_definition(points), params_of))
    runs = load_runs(out, sorted(params_of))
    keys = list(points[0].params)
    header, rows = set_rows(runs, {n: dict(p) for n, p in params_of.items()})
    written = [out / SWEEP_FILE, out / TABLE_FILE]
    write_atomic(written[0], csv_text(header, rows))
    write_atomic(written[1], sweep_table([dict(zip(header, r, strict=True)) for r in rows],
                                         keys))
    from experiments.report.figures import sweep_figures

    written += sweep_figures(runs, params_of, keys, out / FIGURES, *METRICS[metric])
    return written


def sweep_command(points: Sequence[SweepPoint], methods: Sequence[MethodSpec], seeds: int,
                  out: Path, *, workers: int, scheduler: str | None = None,
                  quiet: bool = False, metric: str = "success", seed_start: int = 0
                  ) -> list[Path]:
    """``run_sweep`` and a summary on the terminal."""
    written = run_sweep(points, methods, seeds, out, workers=workers, scheduler=scheduler,
                        quiet=quiet, metric=metric, seed_start=seed_start)
    figures = [p for p in written if p.suffix == ".png"]
    print(f"{len(points)} grid points x tasks, {len(points) * len(methods) * seeds} runs; "
          f"wrote {written[0]}, {written[1]} and {len(figures)} "
          f"figure{'s' if len(figures) != 1 else ''}")
    return written
