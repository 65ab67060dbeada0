"""The paper's figures from run folders, drawn off-screen (matplotlib's Agg canvas, no
pyplot state): success-rate curves (Figs. 2, 3, 5), the network of one seed (Fig. 4), how
often each edge at R appears over seeds, and the strength table as heatmaps."""

from __future__ import annotations

import csv
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.results import RunData
from experiments.run import SET_SIZE, set_summary
from experiments.stats import mean_ci
from experiments.store import atomic_path

__all__ = ["new_figure", "paper_figures", "save_figure"]

COLORS = {"ps": "tab:blue", "ps+bn": "tab:red"}
LABELS = {"ps": "PM (ps)", "ps+bn": "PM1 (ps+bn)"}
FIGURE_NUMBER = {"a": 2, "b": 3, "c": 5}
FIGURES = "figures"


def new_figure(width: float = 6.4, height: float = 4.0) -> Any:
    """A matplotlib Figure on an Agg canvas (no GUI, no global pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Any, path: Path) -> Path:
    """Save as PNG via a temporary file and a rename (never a half-written image)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", metadata={"Software": None})
    return path


def band(ax: Any, x: Sequence[float], values: Sequence[Sequence[float | None]], color: str,
         label: str) -> None:
    """Mean over seeds with its 95% CI band; ``values[i]`` holds the seeds' values at x[i]."""
    estimates = [mean_ci(v) for v in values]
    mean = np.array([np.nan if e.mean is None else e.mean for e in estimates])
    low = np.array([np.nan if e.low is None else e.low for e in estimates])
    high = np.array([np.nan if e.high is None else e.high for e in estimates])
    n = max((e.n for e in estimates), default=0)
    ax.plot(x, mean, color=color, marker="o", markersize=3, label=f"{label} (n={n})")
    if n > 1:
        ax.fill_between(x, low, high, color=color, alpha=0.2, linewidth=0)


def success_curves(runs: Sequence[RunData], task: str, path: Path) -> Path:
    fig = new_figure()
    ax = fig.add_subplot()
    split = runs[0].split
    for method in ("ps", "ps+bn"):
        sets = [set_summary(r.records) for r in runs if r.task == task and r.method == method]
        if not sets:
            continue
        n_sets = max(len(s) for s in sets)
        values = [[s[i]["success_rate"] if i < len(s) else None for s in sets]
                  for i in range(n_sets)]
        band(ax, list(range(1, n_sets + 1)), values, COLORS[method], LABELS[method])
    ax.axvline(split / SET_SIZE + 0.5, color="gray", linestyle="--",
               label=f"improve_at = {split}")
    ax.set_xlabel(f"set ({SET_SIZE} trials)")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"Fig. {FIGURE_NUMBER[task]}: success rate, task ({task}), mean ± 95% CI")
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def network_figure(run: RunData, path: Path) -> Path:
    """Fig. 4: the learned network of one run, R and its neighbours highlighted."""
    import networkx as nx

    from sim import STATE_NAMES

    graph = nx.DiGraph()
    graph.add_nodes_from([*STATE_NAMES, "R"])
    graph.add_edges_from(run.edges)
    neighbours = set(graph.predecessors("R")) | set(graph.successors("R"))
    others = [n for n in graph if n != "R" and n not in neighbours]
    shells = [["R"], sorted(neighbours), others] if neighbours else [["R"], others]
    pos = nx.shell_layout(graph, shells)
    colors = ["tab:red" if n == "R" else "tab:orange" if n in neighbours else "lightgray"
              for n in graph]
    fig = new_figure(8.0, 8.0)
    ax = fig.add_subplot()
    nx.draw_networkx(graph, pos, ax=ax, node_color=colors, node_size=500, font_size=6,
                     arrowsize=10, edge_color="dimgray")
    ax.set_title(f"Fig. 4: learned network, task ({run.task}) seed {run.seed}: "
                 f"{len(run.edges)} edges, {len(neighbours)} at R")
    ax.set_axis_off()
    fig.tight_layout()
    return save_figure(fig, path)


def edges_at_r_figure(runs: Sequence[RunData], path: Path) -> Path:
    """For each task: in how many seeds each edge at R was learned."""
    tasks = sorted({r.task for r in runs if r.method == "ps+bn"})
    fig = new_figure(4.0 * len(tasks), 5.0)
    for i, task in enumerate(tasks):
        ax = fig.add_subplot(1, len(tasks), i + 1)
        bn_runs = [r for r in runs if r.task == task and r.method == "ps+bn"]
        counts = Counter(f"{u}→{v}" for r in bn_runs for u, v in r.edges if "R" in (u, v))
        items = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
        ax.barh([k for k, _ in items][::-1], [v for _, v in items][::-1], color="tab:orange")
        ax.set_xlabel(f"seeds with the edge (of {len(bn_runs)})")
        ax.set_title(f"edges at R, task ({task})")
        ax.tick_params(axis="y", labelsize=6)
    fig.tight_layout()
    return save_figure(fig, path)


def _strengths(path: Path) -> tuple[list[str], list[str], np.ndarray]:
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    actions = rows[0][1:]
    states = [r[0] for r in rows[1:]]
    return states, actions, np.array([[float(v) for v in r[1:]] for r in rows[1:]])


def strengths_figure(folder: Path, run: RunData, path: Path) -> Path:
    """The strength table (state x action, log scale) before and after the boost and at
    the end of one ps+bn run."""
    from matplotlib.colors import LogNorm

    panels = [("before the boost", "strengths_before.csv"),
              ("after the boost", "strengths_after.csv"), ("end of the run", "strengths.csv")]
    tables = [(title, *_strengths(folder / name)) for title, name in panels]
    high = max(float(t[3].max()) for t in tables)
    low = max(min(float(t[3].min()) for t in tables), 1e-9)
    fig = new_figure(18.0, 7.0)
    fig.subplots_adjust(left=0.07, right=0.88, bottom=0.14, top=0.93, wspace=0.3)
    image = None
    for i, (title, states, actions, values) in enumerate(tables):
        ax = fig.add_subplot(1, 3, i + 1)
        image = ax.imshow(values, aspect="auto", cmap="viridis",
                          norm=LogNorm(vmin=low, vmax=max(high, low * 1.0001)))
        ax.set_xticks(range(len(actions)), actions, rotation=90, fontsize=6)
        ax.set_yticks(range(len(states)), states, fontsize=6)
        ax.set_title(f"task ({run.task}) seed {run.seed}: {title}")
    if image is not None:
        fig.colorbar(image, ax=fig.axes, shrink=0.8, label="strength")
    return save_figure(fig, path)


def paper_figures(runs: Sequence[RunData], out: Path) -> list[Path]:
    """All figures of the report of the run folders in ``out`` into ``out/figures``;
    returns their paths."""
    folder = out / FIGURES
    paths = []
    for task in sorted({r.task for r in runs}):
        paths.append(success_curves(runs, task, folder / f"fig{FIGURE_NUMBER[task]}_"
                                                         f"success_task_{task}.png"))
    bn_runs = [r for r in runs if r.method == "ps+bn"]
    if bn_runs:
        # The paper's Fig. 4 shows task (b); take its lowest seed when there is one.
        shown = min(bn_runs, key=lambda r: (r.task != "b", r.task, r.seed))
        paths.append(network_figure(shown, folder / "fig4_network.png"))
        paths.append(edges_at_r_figure(runs, folder / "edges_at_r.png"))
        paths.append(strengths_figure(out / shown.name, shown,
                                      folder / "strengths_heatmap.png"))
    return paths
