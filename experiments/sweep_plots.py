"""Plots of a sweep: the success rate after ``improve_at`` (per run; then mean and 95% CI
over the runs at a value, i.e. over seeds and over the other swept keys' values) against
each swept key, and a heatmap of its mean when exactly two keys are swept."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.config import _toml_value
from experiments.plots import COLORS, band, new_figure, save_figure
from experiments.results import RunData
from experiments.stats import mean_ci

__all__ = ["sweep_figures"]

Metric = Callable[[RunData], float | None]
LINESTYLES = {"a": "-", "b": "--", "c": ":"}


def _values(params_of: Mapping[str, Mapping[str, Any]], key: str) -> list[str]:
    seen: dict[str, None] = {}
    for params in params_of.values():
        seen.setdefault(_toml_value(params[key]), None)
    return list(seen)


def _groups(runs: Sequence[RunData]) -> list[tuple[str, str]]:
    return sorted({(r.task, r.method) for r in runs})


def _by_value(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
              metric: Metric, task: str, method: str,
              key: str) -> dict[str, list[float | None]]:
    found: dict[str, list[float | None]] = {}
    for run in runs:
        if run.task == task and run.method == method:
            found.setdefault(_toml_value(params_of[run.name][key]), []).append(metric(run))
    return found


def line_figure(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
                key: str, metric: Metric, path: Path, others: Sequence[str]) -> Path:
    values = _values(params_of, key)
    fig = new_figure()
    ax = fig.add_subplot()
    for task, method in _groups(runs):
        found = _by_value(runs, params_of, metric, task, method, key)
        x = list(range(len(values)))
        band(ax, x, [found.get(v, []) for v in values], COLORS.get(method, "black"),
             f"task {task}, {method}")
        ax.lines[-1].set_linestyle(LINESTYLES.get(task, "-"))
    ax.set_xticks(range(len(values)), values)
    ax.set_xlabel(key)
    ax.set_ylabel("success rate after improve_at")
    ax.set_ylim(-0.02, 1.02)
    pooled = f", pooled over {', '.join(others)}" if others else ""
    ax.set_title(f"mean ± 95% CI over seeds{pooled}", fontsize="small")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def heatmap_figure(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
                   keys: Sequence[str], metric: Metric, path: Path) -> Path:
    ky, kx = keys
    ys, xs = _values(params_of, ky), _values(params_of, kx)
    groups = _groups(runs)
    fig = new_figure(4.5 * len(groups), 4.0)
    for i, (task, method) in enumerate(groups):
        ax = fig.add_subplot(1, len(groups), i + 1)
        grid = np.full((len(ys), len(xs)), np.nan)
        cells: dict[tuple[str, str], list[float | None]] = {}
        for run in runs:
            if run.task == task and run.method == method:
                p = params_of[run.name]
                cells.setdefault((_toml_value(p[ky]), _toml_value(p[kx])), []).append(
                    metric(run))
        for (vy, vx), vals in cells.items():
            mean = mean_ci(vals).mean
            if mean is not None:
                grid[ys.index(vy), xs.index(vx)] = mean
        image = ax.imshow(grid, vmin=0.0, vmax=1.0, cmap="viridis", origin="lower",
                          aspect="auto")
        for (r, c), v in np.ndenumerate(grid):
            if not np.isnan(v):
                ax.text(c, r, f"{v:.2f}", ha="center", va="center", fontsize=7,
                        color="white" if v < 0.6 else "black")
        ax.set_xticks(range(len(xs)), xs)
        ax.set_yticks(range(len(ys)), ys)
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        ax.set_title(f"task {task}, {method}", fontsize="small")
        fig.colorbar(image, ax=ax, shrink=0.8)
    fig.suptitle("success rate after improve_at, mean over seeds", fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def sweep_figures(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
                  keys: Sequence[str], folder: Path, metric: Metric) -> list[Path]:
    """One line plot per swept key, and a heatmap when two keys are swept."""
    paths = []
    for key in keys:
        others = [k for k in keys if k != key]
        paths.append(line_figure(runs, params_of, key, metric,
                                 folder / f"sweep_{key}.png", others))
    if len(keys) == 2:
        paths.append(heatmap_figure(runs, params_of, keys, metric,
                                    folder / "sweep_heatmap.png"))
    return paths
