"""Every figure, drawn off-screen (matplotlib's Agg canvas, no pyplot state) and written
atomically: the paper's success-rate curves (Figs. 2, 3, 5), the network of one seed
(Fig. 4), how often each edge at R appears over seeds, the strength table as heatmaps, and
a sweep's metric against each swept key (and a heatmap when two keys are swept)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.config import toml_value
from experiments.config.methods import MethodSpec, Task
from experiments.run.metrics import SET_SIZE, set_summary
from experiments.stats.intervals import mean_ci
from experiments.store.rundata import RunData
from experiments.store.strengths import load_strengths
from experiments.util.atomic import atomic_path
from learning import REWARD_NODE
from sim import ACTION_NAMES, state_names

__all__ = ["FIGURES", "Metric", "draw_network", "paper_figures", "relations_at_r",
           "sweep_figures"]

FIGURES = "figures"
FIGURE_NUMBER = {Task.A: 2, Task.B: 3, Task.C: 5}
LINESTYLES = {Task.A: "-", Task.B: "--", Task.C: ":"}
#: A sweep's per-run metric (None where a run has no value).
Metric = Callable[[RunData], float | None]


#: Per learner, its colour without and with the improvement (profit sharing: blue, red).
COLORS = {"ps": ("tab:blue", "tab:red"), "q": ("tab:green", "tab:olive"),
          "sarsa": ("tab:purple", "tab:pink")}


def color(method: MethodSpec) -> str:
    """The method's colour: by learner (a user's learner grey and brown), then by whether
    the improvement is applied."""
    return COLORS.get(method.learner, ("tab:gray", "tab:brown"))[method.bn]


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


def success_curves(runs: Sequence[RunData], task: Task, path: Path) -> Path:
    """Figs. 2, 3, 5: success rate per set of each method, mean ± 95% CI over seeds."""
    fig = new_figure()
    ax = fig.add_subplot()
    split = runs[0].split
    for method in sorted({r.method for r in runs if r.task == task}):
        sets = [set_summary(r.records) for r in runs if r.task == task and r.method == method]
        n_sets = max(len(s) for s in sets)
        values = [[s[i].success_rate if i < len(s) else None for s in sets]
                  for i in range(n_sets)]
        band(ax, list(range(1, n_sets + 1)), values, color(method), method.label)
    ax.axvline(split / SET_SIZE + 0.5, color="gray", linestyle="--",
               label=f"improve_at = {split}")
    return save_success_figure(
        fig, ax, f"Fig. {FIGURE_NUMBER[task]}: success rate, task ({task}), mean ± 95% CI", path)


def save_success_figure(fig: Any, ax: Any, title: str, path: Path) -> Path:
    """Finish a figure of success per set (``success_curves``' axes, title and legend) and
    save it to ``path``."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # sets are whole numbers
    ax.set_xlabel(f"set ({SET_SIZE} trials)")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def draw_network(graph: Any, target: str | None, title: str, path: Path) -> Path:
    """A network (``networkx.DiGraph``) in shells: ``target`` in the middle (red), its
    parents and children around it (orange), the other nodes outside."""
    import networkx as nx

    near = set() if target is None else set(graph.predecessors(target)) | set(
        graph.successors(target))
    others = [n for n in graph if n != target and n not in near]
    shells = [s for s in ([target] if target else [], sorted(near), others) if s]
    pos = nx.shell_layout(graph, shells) if len(shells) > 1 else nx.circular_layout(graph)
    colors = ["tab:red" if n == target else "tab:orange" if n in near else "lightgray"
              for n in graph]
    fig = new_figure(8.0, 8.0)
    ax = fig.add_subplot()
    nx.draw_networkx(graph, pos, ax=ax, node_color=colors, node_size=500, font_size=6,
                     arrowsize=10, edge_color="dimgray")
    ax.set_title(title)
    ax.set_axis_off()
    fig.tight_layout()
    return save_figure(fig, path)


def network_figure(run: RunData, path: Path) -> Path:
    """Fig. 4: the learned network of one run, R and its neighbours highlighted."""
    import networkx as nx

    graph = nx.DiGraph()
    graph.add_nodes_from([*state_names(run.config.sim), REWARD_NODE])
    graph.add_edges_from(run.edges)
    return draw_network(graph, REWARD_NODE, f"Fig. 4: learned network, task ({run.task}) "
                        f"seed {run.seed}: {len(run.edges)} edges, "
                        f"{len(relations_at_r(run.edges))} at R", path)


def relations_at_r(edges: Sequence[tuple[str, str]]) -> set[str]:
    """The nodes joined to R, whichever way the edge points (R→X and X→R are one
    stochastic relation).

    >>> sorted(relations_at_r([("R", "x"), ("y", "R"), ("x", "y")]))
    ['x', 'y']
    """
    return {v if u == REWARD_NODE else u for u, v in edges if REWARD_NODE in (u, v)}


def edges_at_r_figure(runs: Sequence[RunData], path: Path) -> Path:
    """For each task: in how many seeds each node was joined to R (either direction)."""
    from matplotlib.ticker import MaxNLocator

    tasks = sorted({r.task for r in runs if r.method.bn})
    fig = new_figure(4.0 * len(tasks), 5.0)
    for i, task in enumerate(tasks):
        ax = fig.add_subplot(1, len(tasks), i + 1)
        bn_runs = [r for r in runs if r.task == task and r.method.bn]
        counts = Counter(f"R–{x}" for r in bn_runs for x in relations_at_r(r.edges))
        items = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
        ax.barh([k for k, _ in items][::-1], [v for _, v in items][::-1], color="tab:orange")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel(f"seeds with the relation (of {len(bn_runs)})")
        ax.set_title(f"edges at R, task ({task})")
        ax.tick_params(axis="y", labelsize=6)
    fig.tight_layout()
    return save_figure(fig, path)


def strengths_figure(folder: Path, run: RunData, path: Path) -> Path:
    """The strength table (state x action, log scale) before and after the boost and at
    the end of one run with the improvement."""
    from matplotlib.colors import LogNorm

    panels = [("before the boost", "strengths_before.csv"),
              ("after the boost", "strengths_after.csv"), ("end of the run", "strengths.csv")]
    states, actions = state_names(run.config.sim), ACTION_NAMES
    tables = [(title, np.array(load_strengths(folder / name, states))) for title, name in panels]
    high = max(float(t[1].max()) for t in tables)
    low = max(min(float(t[1].min()) for t in tables), 1e-9)
    fig = new_figure(18.0, 7.0)
    fig.subplots_adjust(left=0.07, right=0.88, bottom=0.14, top=0.93, wspace=0.3)
    image = None
    for i, (title, values) in enumerate(tables):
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
    """All figures of the report of the run folders in ``out`` into ``out/figures``."""
    folder = out / FIGURES
    paths = [success_curves(runs, task, folder / f"fig{FIGURE_NUMBER[task]}_success_task_"
                                                 f"{task}.png")
             for task in sorted({r.task for r in runs})]
    bn_runs = [r for r in runs if r.method.bn]
    if bn_runs:
        # The paper's Fig. 4 shows task (b); take its lowest seed when there is one.
        shown = min(bn_runs, key=lambda r: (r.task != Task.B, r.task, r.seed))
        paths.append(network_figure(shown, folder / "fig4_network.png"))
        paths.append(edges_at_r_figure(runs, folder / "edges_at_r.png"))
        paths.append(strengths_figure(out / shown.name, shown,
                                      folder / "strengths_heatmap.png"))
    return paths


# -- sweeps ---------------------------------------------------------------------------------

def _axis(params_of: Mapping[str, Mapping[str, Any]], key: str) -> tuple[list[Any], bool]:
    """A swept key's distinct values in order, and whether they are all numbers (then the
    axis is numeric: positions are the values, not their ranks)."""
    values: list[Any] = []
    for params in params_of.values():
        if params[key] not in values:
            values.append(params[key])
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    return (sorted(values) if numeric else values), numeric


def _by_value(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
              metric: Metric, task: Task, method: MethodSpec,
              key: str) -> list[tuple[Any, float | None]]:
    return [(params_of[r.name][key], metric(r)) for r in runs
            if r.task == task and r.method == method]


def line_figure(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
                key: str, metric: Metric, ylabel: str, path: Path,
                others: Sequence[str]) -> Path:
    """The metric (mean ± 95% CI over the runs at a value) against one swept key."""
    values, numeric = _axis(params_of, key)
    x = [float(v) for v in values] if numeric else list(range(len(values)))
    fig = new_figure()
    ax = fig.add_subplot()
    for task, method in sorted({(r.task, r.method) for r in runs}):
        found = _by_value(runs, params_of, metric, task, method, key)
        if all(m is None for _, m in found):
            continue  # e.g. edges at R of runs without the BN
        band(ax, x, [[m for v, m in found if v == value] for value in values], color(method),
             f"task {task}, {method}")
        ax.lines[-1].set_linestyle(LINESTYLES[task])
    if not numeric:
        ax.set_xticks(x, [toml_value(v) for v in values])
    ax.set_xlabel(key)
    ax.set_ylabel(ylabel)
    pooled = f", pooled over {', '.join(others)}" if others else ""
    ax.set_title(f"mean ± 95% CI over seeds{pooled}", fontsize="small")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def heatmap_figure(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
                   keys: Sequence[str], metric: Metric, ylabel: str, path: Path) -> Path:
    """The metric's mean over seeds on the grid of two swept keys, per task and method."""
    ky, kx = keys
    ys, xs = _axis(params_of, ky)[0], _axis(params_of, kx)[0]
    groups = sorted({(r.task, r.method) for r in runs if metric(r) is not None})
    fig = new_figure(4.5 * max(len(groups), 1), 4.0)
    for i, (task, method) in enumerate(groups):
        ax = fig.add_subplot(1, len(groups), i + 1)
        grid = np.full((len(ys), len(xs)), np.nan)
        for r_, vy in enumerate(ys):
            for c_, vx in enumerate(xs):
                mean = mean_ci([metric(r) for r in runs if r.task == task
                                and r.method == method and params_of[r.name][ky] == vy
                                and params_of[r.name][kx] == vx]).mean
                if mean is not None:
                    grid[r_, c_] = mean
        image = ax.imshow(grid, cmap="viridis", origin="lower", aspect="auto")
        for (r_, c_), v in np.ndenumerate(grid):
            if not np.isnan(v):
                ax.text(c_, r_, f"{v:.2f}", ha="center", va="center", fontsize=7,
                        color="white")
        ax.set_xticks(range(len(xs)), [toml_value(v) for v in xs])
        ax.set_yticks(range(len(ys)), [toml_value(v) for v in ys])
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        ax.set_title(f"task {task}, {method}", fontsize="small")
        fig.colorbar(image, ax=ax, shrink=0.8)
    fig.suptitle(f"{ylabel}, mean over seeds", fontsize="small")
    fig.tight_layout()
    return save_figure(fig, path)


def sweep_figures(runs: Sequence[RunData], params_of: Mapping[str, Mapping[str, Any]],
                  keys: Sequence[str], folder: Path, metric: Metric,
                  ylabel: str) -> list[Path]:
    """One line plot per swept key, and a heatmap when two keys are swept."""
    paths = [line_figure(runs, params_of, key, metric, ylabel, folder / f"sweep_{key}.png",
                         [k for k in keys if k != key]) for key in keys]
    if len(keys) == 2:
        paths.append(heatmap_figure(runs, params_of, keys, metric, ylabel,
                                    folder / "sweep_heatmap.png"))
    return paths
