"""A sweep's results: its Markdown table (``sweep_table``: per task, one line per method and
grid point) and what ``sweep --metric`` plots per run (``METRICS``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from experiments.config import toml_value
from experiments.run.metrics import after, mean_steps_success, success_rate
from experiments.stats.intervals import format_estimate, mean_ci
from experiments.store.rundata import RunData
from experiments.util.text_tables import markdown_table

if TYPE_CHECKING:
    from experiments.report.figures import Metric

__all__ = ["METRICS", "same_value_key", "sweep_table"]


def same_value_key(value: Any) -> Any:
    """A key under which values the config treats as equal coincide (100 and 100.0), while
    a boolean stays apart from 1."""
    if isinstance(value, bool):
        return ("bool", value)
    if isinstance(value, int | float):
        return ("number", float(value))
    if isinstance(value, list):
        return ("list", tuple(same_value_key(v) for v in value))
    return ("text", value)


def _order(value: Any) -> tuple[int, float, str]:
    """Numbers sort as numbers (20 before 100), anything else by its text."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return (0, float(value), "")
    return (1, 0.0, toml_value(value) if isinstance(value, list) else str(value))


def _pooled_steps(members: Sequence[Mapping[str, Any]]) -> list[float | None]:
    """Per seed, the mean steps over all its successful trials (each set's mean weighted by
    its number of successes); None for a seed without one."""
    steps: dict[Any, float] = {}
    wins: dict[Any, float] = {}
    for r in members:
        won = round(float(r["success_rate"]) * int(r["trials"]))
        steps[r["seed"]] = steps.get(r["seed"], 0.0) + (
            won * float(r["mean_steps_success"]) if won else 0.0)
        wins[r["seed"]] = wins.get(r["seed"], 0) + won
    return [steps[s] / wins[s] if wins[s] else None for s in steps]


def sweep_table(rows: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> str:
    """A Markdown table per task: one line per method and grid point, with the success rate of
    each set (mean over seeds), the mean steps of successful trials (per seed over all its
    successful trials, then the mean over the seeds that have one with a 95% CI and their
    number n) and the number of seeds."""
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for row in rows:
        group = (str(row["task"]), str(row["method"]),
                 *(same_value_key(row[k]) for k in keys))
        groups.setdefault(group, []).append(row)
    n_sets = max((int(r["set"]) for r in rows), default=0)
    lines: list[str] = []
    for task in sorted({g[0] for g in groups}):
        header = ["method", *keys, *(f"set {i}" for i in range(1, n_sets + 1)),
                  "steps (success)", "seeds"]
        table = []
        ordered = sorted((g for g in groups if g[0] == task), key=lambda g: (
            g[1], *(_order(groups[g][0][k]) for k in keys)))
        for group in ordered:
            members = groups[group]
            rates = []
            for i in range(1, n_sets + 1):
                values = [float(r["success_rate"]) for r in members if int(r["set"]) == i]
                rates.append(f"{sum(values) / len(values):.2f}" if values else "")
            steps = mean_ci(_pooled_steps(members))
            shown = [toml_value(members[0][k]) if isinstance(members[0][k], list)
                     else str(members[0][k]) for k in keys]
            table.append([group[1], *shown, *rates, format_estimate(steps, 0),
                          str(len({r["seed"] for r in members}))])
        lines += ["", f"**task {task}**", "", *markdown_table(header, table)]
    return "\n".join(lines).lstrip("\n") + "\n"


def _success_after(run: RunData) -> float | None:
    return success_rate(after(run.records, run.split))


def _steps_after(run: RunData) -> float | None:
    return mean_steps_success(after(run.records, run.split))


def _edges_at_r(run: RunData) -> float | None:
    return None if run.edges_at_r is None else float(run.edges_at_r)


#: What ``sweep --metric`` plots: a per-run value (None where a run has none) and its label.
METRICS: dict[str, tuple[Metric, str]] = {
    "success": (_success_after, "success rate after improve_at"),
    "steps": (_steps_after, "mean steps of the successful trials after improve_at"),
    "edges": (_edges_at_r, "edges at R (runs with the BN)"),
}
