"""The paper's tables regenerated from run folders (DESIGN §5): Tables 2-4 as mean ± 95% CI
over seeds beside the paper's numbers, success rate per set, the paired comparison
ps+bn - ps, and the config used. ``build_report`` writes report.md, sets.csv and the
figures; ``pursuit-bn paper`` and ``pursuit-bn report`` both call it."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments.config import SECTIONS, TASKS
from experiments.results import (
    RunData,
    check_one_config,
    flat_csv,
    load_runs,
    mean_steps_success,
    set_rows,
    success_rate,
)
from experiments.run import SET_SIZE, set_summary
from experiments.stats import format_estimate, format_p, mean_ci, paired_comparison
from experiments.store import package_version, write_atomic

__all__ = ["PAPER_EDGES_AT_R", "PAPER_STEPS", "REPORT_FILE", "SETS_FILE", "build_report",
           "render_report"]

REPORT_FILE = "report.md"
SETS_FILE = "sets.csv"

#: The paper's Tables 2 and 3: task -> method -> (sets 1-10, sets 11-20) mean steps.
PAPER_STEPS: dict[str, dict[str, tuple[float, float]]] = {
    "a": {"ps": (492.93, 475.95), "ps+bn": (494.05, 473.20)},
    "b": {"ps": (235.44, 315.07), "ps+bn": (236.75, 280.38)},
    "c": {"ps": (281.93, 272.60), "ps+bn": (285.81, 271.90)},
}
#: The paper's Table 4: edges at R (of 26 nodes); task (b) is not given.
PAPER_EDGES_AT_R: dict[str, int] = {"a": 8, "c": 1}

NAMES = {"ps": "PM (ps)", "ps+bn": "PM1 (ps+bn)"}


def _runs_of(runs: Sequence[RunData], task: str, method: str) -> dict[int, RunData]:
    return {r.seed: r for r in runs if r.task == task and r.method == method}


def _halves(trials: int, split: int) -> tuple[str, str]:
    if split % SET_SIZE == 0 and trials % SET_SIZE == 0:
        k, n = split // SET_SIZE, trials // SET_SIZE
        first = "set 1" if k == 1 else f"sets 1–{k}"
        second = f"set {n}" if k + 1 == n else f"sets {k + 1}–{n}"
        return f"{first} (trials 1–{split})", f"{second} (trials {split + 1}–{trials})"
    return f"trials 1–{split}", f"trials {split + 1}–{trials}"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def _steps_table(runs: Sequence[RunData], tasks: Sequence[str], trials: int,
                 split: int) -> list[str]:
    labels = _halves(trials, split)
    rows = []
    for task in tasks:
        for half, label in enumerate(labels):
            row = [f"({task})", label]
            for method in ("ps", "ps+bn"):
                by_seed = _runs_of(runs, task, method)
                values = [mean_steps_success(r.before() if half == 0 else r.after())
                          for r in by_seed.values()]
                row.append(format_estimate(mean_ci(values)))
                row.append(f"{PAPER_STEPS[task][method][half]:.2f}")
            rows.append(row)
    return _table(["task", "sets", "PM (ps), ours", "PM, paper", "PM1 (ps+bn), ours",
                   "PM1, paper"], rows)


def _edges_table(runs: Sequence[RunData], tasks: Sequence[str]) -> list[str]:
    ours, total, paper = ["edges at R, ours"], ["all edges, ours"], ["edges at R, paper"]
    for task in tasks:
        bn_runs = _runs_of(runs, task, "ps+bn").values()
        ours.append(format_estimate(mean_ci([r.edges_at_r for r in bn_runs])))
        total.append(format_estimate(mean_ci([len(r.edges) for r in bn_runs])))
        paper.append(str(PAPER_EDGES_AT_R.get(task, "—")))
    return _table(["(26 nodes)", *[f"task ({t})" for t in tasks]], [ours, total, paper])


def _success_table(runs: Sequence[RunData], task: str, split: int) -> list[str]:
    per_method = {m: [set_summary(r.records) for r in _runs_of(runs, task, m).values()]
                  for m in ("ps", "ps+bn")}
    n_sets = max((len(s) for sets in per_method.values() for s in sets), default=0)
    rows = []
    for i in range(n_sets):
        first = i * SET_SIZE + 1
        row = [f"{i + 1}" + (" (after improve_at)" if first == split + 1 else "")]
        for method in ("ps", "ps+bn"):
            values = [s[i]["success_rate"] if i < len(s) else None for s in per_method[method]]
            row.append(format_estimate(mean_ci(values), 3))
        rows.append(row)
    return _table(["set", "PM (ps) success rate", "PM1 (ps+bn) success rate"], rows)


def _paired_table(runs: Sequence[RunData], tasks: Sequence[str]) -> list[str]:
    rows, details = [], []
    for task in tasks:
        ps, bn = _runs_of(runs, task, "ps"), _runs_of(runs, task, "ps+bn")
        seeds = sorted(set(ps) | set(bn))
        a = [success_rate(ps[s].after()) if s in ps else None for s in seeds]
        b = [success_rate(bn[s].after()) if s in bn else None for s in seeds]
        test = paired_comparison(a, b)
        e = test.estimate
        ci = "n/a" if e.low is None or e.high is None else f"[{e.low:+.4f}, {e.high:+.4f}]"
        mean = "" if e.mean is None else f"{e.mean:+.4f}"
        rows.append([f"({task})", str(e.n), mean, ci, format_p(test.p_value),
                     test.note or "—"])
        paired = [s for s in seeds if s in ps and s in bn]
        if paired:
            details.append(f"- task ({task}): " + ", ".join(
                f"s{s} {d:+.3f}" for s, d in zip(paired, test.differences, strict=True)))
    return [*_table(["task", "paired seeds", "mean difference", "95% t-interval",
                     "Wilcoxon p", "note"], rows),
            "", "Per-seed differences (ps+bn − ps, success rate after improve_at):", "",
            *details]


def _config_section(run: RunData) -> list[str]:
    rows = []
    for name, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            if name == "experiment" and f.name in ("task", "method"):
                continue
            doc = str(f.metadata.get("doc", ""))
            value = run.config[name][f.name]
            default = f.default if f.default is not dataclasses.MISSING else None
            default = getattr(default, "value", default)
            if isinstance(default, tuple):
                default = list(default)
            changed = "" if default is None or default == value else f" (default {default})"
            mark = "**yes**" if "(reconstruction" in doc else ""
            rows.append([f"`{name}.{f.name}`", f"`{_show(value)}`{changed}", mark,
                         doc.replace("|", "/")])
    return _table(["key", "value", "reconstruction", "meaning"], rows)


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def render_report(runs: Sequence[RunData], figures: Sequence[str] = ()) -> str:
    """The report as Markdown (no timings, so it is the same bytes for the same runs)."""
    first = runs[0]
    trials, split = first.trials, first.split
    tasks = [t for t in TASKS if any(r.task == t for r in runs)]
    seeds = sorted({r.seed for r in runs})
    paper_scale = trials == 2000 and split == 1000
    lines = [
        "# pursuit-bn: the paper's results regenerated",
        "",
        f"{len(runs)} runs: tasks {', '.join(tasks)}; methods "
        f"{', '.join(sorted({r.method for r in runs}))}; seeds {', '.join(map(str, seeds))}; "
        f"{trials} trials per run, BN improvement after trial {split}; "
        f"pursuit-bn {package_version()}.",
        "",
        "Every number is a mean over seeds ± the half-width of its 95% t-interval, with the "
        "number of seeds that have a value (n). A set or half with no successful trial has "
        "no mean step count: it is left out (an empty cell when no seed has one), never 0.",
    ]
    if not paper_scale:
        lines += ["", f"Note: the paper ran 2000 trials split at 1000; these runs have "
                      f"{trials} split at {split}, so their numbers are not directly "
                      "comparable with the paper's columns."]
    ab = [t for t in tasks if t in ("a", "b")]
    if ab:
        lines += ["", "## Table 2: mean time steps of the successful trials, tasks (a), (b)",
                  "", *_steps_table(runs, ab, trials, split)]
    if "c" in tasks:
        lines += ["", "## Table 3: mean time steps of the successful trials, task (c)", "",
                  *_steps_table(runs, ["c"], trials, split)]
    lines += ["", "Per seed: the mean steps over all successful trials of that half; then "
                  "the mean over seeds.",
              "", "## Table 4: edges at R (stochastic relations with the reward)", "",
              *_edges_table(runs, tasks)]
    lines += ["", "## Paired comparison: ps+bn − ps, success rate after improve_at", "",
              f"Per seed, the success rate over trials {split + 1}–{trials} of ps+bn minus "
              "that of ps (same seed: identical up to improve_at); the mean with a 95% "
              "t-interval (scipy.stats.t) and a two-sided Wilcoxon signed-rank p-value "
              "(scipy.stats.wilcoxon).", "", *_paired_table(runs, tasks)]
    lines += ["", "## Success rate per set (100 trials)"]
    for task in tasks:
        lines += ["", f"### Task ({task}): {TASKS[task]} EA", "",
                  *_success_table(runs, task, split)]
    if figures:
        lines += ["", "## Figures", ""]
        for name in figures:
            lines += [f"![{name}](figures/{name})", ""]
    lines += ["", "## Config used", "",
              "All runs share this config (apart from task and method); keys marked "
              "reconstruction are choices the paper leaves open (docs/reconstruction.md).", "",
              *_config_section(first), "",
              "Per-run files: one folder per run (trials.csv, run.json, strengths*.csv, "
              f"timing.json); every run × set in {SETS_FILE}."]
    return "\n".join(lines) + "\n"


def build_report(out: Path, names: Sequence[str] | None = None, *,
                 figures: bool = True) -> list[Path]:
    """Write report.md, sets.csv and (optionally) the figures from the run folders in
    ``out`` (all of them, or those named). Raises ValueError when there is nothing to
    report or the runs do not share one config."""
    runs = load_runs(out, names)
    if not runs:
        raise ValueError(f"no complete run folders in {out}")
    check_one_config(runs, out)
    written = []
    sets_path = out / SETS_FILE
    write_atomic(sets_path, flat_csv(set_rows(runs)))
    written.append(sets_path)
    figure_names: list[str] = []
    if figures:
        from experiments.plots import paper_figures

        paths = paper_figures(runs, out)
        figure_names = [p.name for p in paths]
        written += paths
    report_path = out / REPORT_FILE
    write_atomic(report_path, render_report(runs, figure_names))
    written.append(report_path)
    return written
