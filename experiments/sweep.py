"""Parameter sweeps for tuning: the grid of every combination of the swept values
(``expand_grid``, a pure function), run for each task, method and seed like the paper's
jobs, a flat CSV with the swept keys as columns, and plots of the success rate after
``improve_at`` against each swept key (and a heatmap when two are swept)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.batch import clean_stray_temp, run_pairs, slots_for, with_method
from experiments.config import Config, _toml_value, load_config, parse_assignment, to_dict
from experiments.executors import open_executor
from experiments.results import RunData, flat_csv, load_runs, set_rows, success_rate
from experiments.stats import format_estimate, mean_ci
from experiments.store import write_atomic

__all__ = ["SWEEP_FILE", "TABLE_FILE", "SweepPoint", "expand_grid", "parse_sweeps", "run_sweep",
           "sweep_points"]

SWEEP_FILE = "sweep.csv"
TABLE_FILE = "sweep.md"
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
    """``KEY=TOML_ARRAY`` texts as {key: values}; ValueError names what is wrong. ``fixed``
    holds the ``--set`` texts (a key cannot be both fixed and swept)."""
    fixed_keys = {t.partition("=")[0].strip() for t in fixed}
    sweeps: dict[str, list[Any]] = {}
    for text in texts:
        section, name, values = parse_assignment(text)
        key = f"{section}.{name}"
        if key in NOT_SWEPT:
            option = key.split(".")[1]
            raise ValueError(f"--sweep {key}: use --{option} a,b to run several")
        if not isinstance(values, list) or not values:
            raise ValueError(f"--sweep {text!r}: the values must be a non-empty TOML array, "
                             f"e.g. {key}=[60, 100, 140]")
        if key in sweeps:
            raise ValueError(f"--sweep {key} is given twice")
        if key in fixed_keys:
            raise ValueError(f"{key} is both fixed by --set and swept by --sweep")
        if len({_toml_value(v) for v in values}) != len(values):
            raise ValueError(f"--sweep {key}: the values repeat")
        sweeps[key] = values
    return sweeps


@dataclass(frozen=True)
class SweepPoint:
    """One grid point for one task: the swept values and the validated config."""

    params: dict[str, Any]
    config: Config


def sweep_points(sweeps: Mapping[str, Sequence[Any]], tasks: Sequence[str],
                 config_path: Path | None = None,
                 overrides: Sequence[str] = ()) -> list[SweepPoint]:
    """The validated config of every grid point x task (ValueError on a bad value, before
    anything runs)."""
    points = []
    for params in expand_grid(sweeps):
        for task in tasks:
            assignments = [*overrides, f'experiment.task="{task}"',
                           *(f"{k}={_toml_value(v)}" for k, v in params.items())]
            try:
                config = load_config(config_path, assignments)
            except ValueError as exc:
                shown = ", ".join(f"{k}={_toml_value(v)}" for k, v in params.items())
                raise ValueError(f"sweep point {shown}: {exc}") from None
            points.append(SweepPoint(params, config))
    return points


def _metric(run: RunData) -> float | None:
    return success_rate(run.after())


def sweep_table(rows: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> str:
    """A Markdown table per task: one line per method and grid point, with the success rate of
    each set (mean over seeds), the mean steps of successful trials over all sets (mean over
    the seeds that have one, with a 95% CI) and the number of seeds."""
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    order: dict[tuple[Any, ...], tuple[Any, ...]] = {}
    for row in rows:
        group = (row["task"], row["method"], *(_toml_value(row[k]) for k in keys))
        groups.setdefault(group, []).append(row)
        # Numbers sort as numbers (20 before 100), anything else by its text.
        order[group] = (row["method"], *((0, v, "") if isinstance(v, int | float)
                                         and not isinstance(v, bool) else (1, 0, str(v))
                                         for v in (row[k] for k in keys)))
    n_sets = max((int(r["set"]) for r in rows), default=0)
    lines: list[str] = []
    for task in sorted({g[0] for g in groups}):
        header = ["method", *keys, *(f"set {i}" for i in range(1, n_sets + 1)),
                  "steps (success)", "seeds"]
        lines += [f"\n**task {task}**\n", "| " + " | ".join(header) + " |",
                  "|" + "---|" * len(header)]
        for group in sorted((g for g in groups if g[0] == task), key=order.__getitem__):
            members = groups[group]
            rates = []
            for i in range(1, n_sets + 1):
                values = [float(r["success_rate"]) for r in members if int(r["set"]) == i]
                rates.append(f"{sum(values) / len(values):.2f}" if values else "")
            per_seed: dict[Any, list[float]] = {}
            for r in members:
                if r["mean_steps_success"] is not None:
                    per_seed.setdefault(r["seed"], []).append(float(r["mean_steps_success"]))
            steps = mean_ci([sum(v) / len(v) for v in per_seed.values()])
            seeds = len({r["seed"] for r in members})
            lines.append("| " + " | ".join([str(group[1]), *group[2:], *rates,
                                             format_estimate(steps, 0, show_n=False),
                                             str(seeds)]) + " |")
    return "\n".join(lines).lstrip("\n") + "\n"


def run_sweep(points: Sequence[SweepPoint], methods: Sequence[str], seeds: int, out: Path,
              *, workers: int, scheduler: str | None = None,
              quiet: bool = False) -> list[Path]:
    """Run (or resume) every point x method x seed into ``out``; write sweep.csv and the
    plots; return the files written."""
    for point in points:  # validate every (point, method) before anything runs
        for method in methods:
            with_method(point.config, method)
    out = out.resolve()
    with open_executor(workers, scheduler) as executor:
        out.mkdir(parents=True, exist_ok=True)
        clean_stray_temp(out)
        serial = workers == 1 and scheduler is None
        jobs = [(to_dict(p.config), seed, str(out), tuple(methods), serial and not quiet)
                for p in points for seed in range(seeds)]
        outcomes = run_pairs(executor, jobs, desc="sweep runs", slots=slots_for(workers, scheduler),
                             quiet=quiet)
    # The folder names the jobs wrote (not recomputed here: they carry the code fingerprint
    # of the process that ran them).
    job_points = [p for p in points for _ in range(seeds)]
    params_of = {name: point.params
                 for point, outcome in zip(job_points, outcomes, strict=True)
                 for name in outcome["folders"]}
    runs = load_runs(out, sorted(params_of))
    rows = set_rows(runs, {name: dict(params) for name, params in params_of.items()})
    written = [out / SWEEP_FILE, out / TABLE_FILE]
    write_atomic(written[0], flat_csv(rows))
    write_atomic(written[1], sweep_table(rows, list(points[0].params)))
    from experiments.sweep_plots import sweep_figures

    written += sweep_figures(runs, params_of, list(points[0].params), out / "figures",
                             _metric)
    return written
