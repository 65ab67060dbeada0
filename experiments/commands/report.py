"""``pursuit-bn report`` (and the last step of ``paper``): the paper's tables regenerated from
run folders (DESIGN §5) — Tables 2-4 as mean ± 95% CI over seeds beside the paper's numbers,
success rate per set, the paired comparison with and without the improvement, and the config
used — written as report.md, sets.csv and the figures."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments.atomic import write_atomic
from experiments.config import SECTIONS, plain, to_dict
from experiments.figures import FIGURES
from experiments.methods import MethodSpec, Task
from experiments.metrics import (
    SET_SIZE,
    after,
    before,
    mean_steps_success,
    paired_values,
    set_summary,
    success_rate,
)
from experiments.paper_reference import PAPER_EDGES_AT_R, paper_steps
from experiments.provenance import package_version
from experiments.resume import check_one_config
from experiments.rundir import RunData, load_runs
from experiments.stats import (
    BOOTSTRAP_MIN_SEEDS,
    format_estimate,
    format_p,
    mean_ci,
    paired_comparison,
)
from experiments.tables import csv_text, markdown_table
from experiments.workspace import output_folder

__all__ = ["HTML_FILE", "REPORT_FILE", "SETS_FILE", "build_report", "render_report",
           "report_command", "sets_csv"]

REPORT_FILE = "report.md"
HTML_FILE = "report.html"
SETS_FILE = "sets.csv"
SET_COLUMNS = ("run", "task", "method", "seed", "set", "trials", "success_rate",
               "mean_steps_success", "mean_steps_all", "edges_at_r")


def _by_seed(runs: Sequence[RunData], task: Task, method: MethodSpec) -> dict[int, RunData]:
    return {r.seed: r for r in runs if r.task == task and r.method == method}


def _pairs(runs: Sequence[RunData]) -> list[tuple[MethodSpec, MethodSpec]]:
    """(without, with) the improvement, for every learner that ran both."""
    methods = {r.method for r in runs}
    return sorted((m, m.with_bn(True)) for m in methods if not m.bn
                  and m.with_bn(True) in methods)


def _halves(trials: int, split: int) -> tuple[str, str]:
    if split % SET_SIZE == 0 and trials % SET_SIZE == 0:
        k, n = split // SET_SIZE, trials // SET_SIZE
        first = "set 1" if k == 1 else f"sets 1–{k}"
        second = f"set {n}" if k + 1 == n else f"sets {k + 1}–{n}"
        return f"{first} (trials 1–{split})", f"{second} (trials {split + 1}–{trials})"
    return f"trials 1–{split}", f"trials {split + 1}–{trials}"


def _steps_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    first = runs[0]
    methods = sorted({r.method for r in runs})
    rows = []
    for task in tasks:
        for half, label in enumerate(_halves(first.trials, first.split)):
            row = [f"({task})", label]
            for method in methods:
                values = [mean_steps_success((before if half == 0 else after)(r.records,
                                                                              r.split))
                          for r in _by_seed(runs, task, method).values()]
                paper = paper_steps(task, method, half)
                row += [format_estimate(mean_ci(values)),
                        "—" if paper is None else f"{paper:.2f}"]
            rows.append(row)
    header = ["task", "sets"]
    for method in methods:
        header += [f"{method.label}, ours", f"{method.label.split(' ')[0]}, paper"]
    return markdown_table(header, rows)


def _edges_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    ours, total, paper = ["edges at R, ours"], ["all edges, ours"], ["edges at R, paper"]
    for task in tasks:
        bn_runs = [r for r in runs if r.task == task and r.method.bn]
        ours.append(format_estimate(mean_ci([r.edges_at_r for r in bn_runs])))
        total.append(format_estimate(mean_ci([len(r.edges) for r in bn_runs])))
        paper.append(str(PAPER_EDGES_AT_R.get(task, "—")))
    return markdown_table(["(26 nodes)", *[f"task ({t})" for t in tasks]],
                          [ours, total, paper])


def _success_table(runs: Sequence[RunData], task: Task, split: int) -> list[str]:
    methods = sorted({r.method for r in runs})
    per_method = {m: [set_summary(r.records) for r in _by_seed(runs, task, m).values()]
                  for m in methods}
    n_sets = max((len(s) for sets in per_method.values() for s in sets), default=0)
    rows = []
    for i in range(n_sets):
        row = [f"{i + 1}" + (" (after improve_at)" if i * SET_SIZE == split else "")]
        for method in methods:
            values = [s[i].success_rate if i < len(s) else None for s in per_method[method]]
            row.append(format_estimate(mean_ci(values), 3))
        rows.append(row)
    return markdown_table(["set", *(f"{m.label} success rate" for m in methods)], rows)


def _second_half_success(run: Any) -> float | None:
    return success_rate(after(run.records, run.split))


def _paired_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    rows, details = [], []
    for without, with_bn in _pairs(runs):
        for task in tasks:
            seeds, a, b = paired_values(_by_seed(runs, task, without),
                                        _by_seed(runs, task, with_bn), _second_half_success)
            test = paired_comparison(a, b)
            e = test.estimate
            ci = "n/a" if e.low is None or e.high is None else f"[{e.low:+.4f}, {e.high:+.4f}]"
            mean = "" if e.mean is None else f"{e.mean:+.4f}"
            boot = (f"too few seeds (n < {BOOTSTRAP_MIN_SEEDS})" if test.bootstrap is None
                    else f"[{test.bootstrap[0]:+.4f}, {test.bootstrap[1]:+.4f}]")
            better = "" if test.p_improvement is None else f"{test.p_improvement:.3f}"
            rows.append([f"({task})", str(e.n), mean, ci, boot, format_p(test.p_value),
                         better, test.note or "—"])
            paired = [s for s, x, y in zip(seeds, a, b, strict=True)
                      if x is not None and y is not None]
            if paired:
                details.append(f"- task ({task}): " + ", ".join(
                    f"s{s} {d:+.3f}" for s, d in zip(paired, test.differences, strict=True)))
    return [*markdown_table(["task", "paired seeds", "mean difference", "95% t-interval",
                             "95% bootstrap", "Wilcoxon p", "P(with > without)", "note"],
                            rows),
            "", "Per-seed differences (with − without the improvement, success rate after "
                "improve_at):", "", *details]


def _config_section(run: RunData) -> list[str]:
    values = to_dict(run.config)
    rows = []
    for name, cls in SECTIONS.items():
        for f in dataclasses.fields(cls):
            if name == "experiment" and f.name in ("task", "method"):
                continue
            doc = str(f.metadata.get("doc", ""))
            value = values[name][f.name]
            default = None if f.default is dataclasses.MISSING else plain(f.default)
            changed = "" if default is None or default == value else f" (default {default})"
            mark = "**yes**" if "(reconstruction" in doc else ""
            rows.append([f"`{name}.{f.name}`", f"`{_show(value)}`{changed}", mark, doc])
    return markdown_table(["key", "value", "reconstruction", "meaning"], rows)


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def _intro(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    first = runs[0]
    trials, split = first.trials, first.split
    lines = [
        "# pursuit-bn: the paper's results regenerated",
        "",
        f"{len(runs)} runs: tasks {', '.join(tasks)}; methods "
        f"{', '.join(str(m) for m in sorted({r.method for r in runs}))}; seeds "
        f"{', '.join(map(str, sorted({r.seed for r in runs})))}; {trials} trials per run, BN "
        f"improvement after trial {split}; pursuit-bn {package_version()}.",
        "",
        "Every number is a mean over seeds ± the half-width of its 95% t-interval, with the "
        "number of seeds that have a value (n). A set or half with no successful trial has "
        "no mean step count: it is left out (an empty cell when no seed has one), never 0.",
    ]
    if (trials, split) != (2000, 1000):
        lines += ["", f"Note: the paper ran 2000 trials split at 1000; these runs have "
                      f"{trials} split at {split}, so their numbers are not directly "
                      "comparable with the paper's columns."]
    return lines


def render_report(runs: Sequence[RunData], figures: Sequence[str] = (),
                  videos: Sequence[str] = ()) -> str:
    """The report as Markdown (no timings, so it is the same bytes for the same runs);
    ``videos`` are the lines of its video section (``experiments.videos``)."""
    tasks = [t for t in Task if any(r.task == t for r in runs)]
    split = runs[0].split
    lines = _intro(runs, tasks)
    ab = [t for t in tasks if t in (Task.A, Task.B)]
    if ab:
        lines += ["", "## Table 2: mean time steps of the successful trials, tasks (a), (b)",
                  "", *_steps_table(runs, ab)]
    if Task.C in tasks:
        lines += ["", "## Table 3: mean time steps of the successful trials, task (c)", "",
                  *_steps_table(runs, [Task.C])]
    lines += ["", "Per seed: the mean steps over all successful trials of that half; then "
                  "the mean over seeds.",
              "", "## Table 4: edges at R (stochastic relations with the reward)", "",
              *_edges_table(runs, tasks)]
    lines += ["", "## Paired comparison: with − without the improvement, success rate after "
                  "improve_at", "",
              f"Per seed, the success rate over trials {split + 1}–{runs[0].trials} with the "
              "improvement minus that without (same seed: identical up to improve_at); the "
              "mean with a 95% t-interval (scipy.stats.t) and a two-sided Wilcoxon "
              "signed-rank p-value (scipy.stats.wilcoxon); beside them a percentile bootstrap "
              "interval of the mean (scipy.stats.bootstrap, 9999 resamples, seeded; from "
              f"{BOOTSTRAP_MIN_SEEDS} seeds up) and the probability of improvement, the "
              "share of seeds whose run with the improvement did better (ties count ½).", "",
              *_paired_table(runs, tasks)]
    lines += ["", "## Success rate per set (100 trials)"]
    for task in tasks:
        lines += ["", f"### Task ({task}): {task.escape} EA", "",
                  *_success_table(runs, task, split)]
    if figures:
        lines += ["", "## Figures", ""]
        for name in figures:
            lines += [f"![{name}](figures/{name})", ""]
    lines += [*videos, "", "## Config used", "",
              "All runs share this config (apart from task and method); keys marked "
              "reconstruction are choices the paper leaves open (docs/reconstruction.md).", "",
              *_config_section(runs[0]), "",
              "Per-run files: one folder per run (trials.csv, run.json, strengths*.csv, "
              f"timing.json); every run × set in {SETS_FILE}."]
    return "\n".join(lines) + "\n"


def set_rows(runs: Sequence[RunData], extra: dict[str, dict[str, Any]] | None = None,
             ) -> tuple[list[str], list[list[Any]]]:
    """The flat table: one row per run x set (``extra[run name]`` adds columns after
    ``seed``, e.g. a sweep's parameters)."""
    keys = list(next(iter(extra.values()))) if extra else []
    header = [*SET_COLUMNS[:4], *keys, *SET_COLUMNS[4:]]
    rows = []
    for run in runs:
        added = [(extra or {})[run.name][k] for k in keys]
        for s in set_summary(run.records):
            rows.append([run.name, str(run.task), str(run.method), run.seed, *added, s.set,
                         s.trials, s.success_rate, s.mean_steps_success, s.mean_steps_all,
                         run.edges_at_r])
    return header, rows


def sets_csv(runs: Sequence[RunData], extra: dict[str, dict[str, Any]] | None = None) -> str:
    """The flat table as CSV (loads straight into pandas; empty cells are NaN)."""
    return csv_text(*set_rows(runs, extra))


def build_report(out: Path, names: Sequence[str] | None = None, *,
                 figures: bool = True) -> list[Path]:
    """Write report.md, report.html (figures inlined, the videos in ``out/videos`` shown),
    sets.csv and (optionally) the figures from the run folders in ``out`` (all of them, or
    those named). Raises ValueError when there is nothing to report, a run folder is
    incomplete or altered, or the runs do not share one config; all of it is checked before
    anything is written."""
    from experiments.html_report import report_html
    from experiments.videos import video_section

    runs = load_runs(out, names)
    if not runs:
        raise ValueError(f"no complete run folders in {out}")
    check_one_config(runs, out)
    written = [out / SETS_FILE]
    write_atomic(written[0], sets_csv(runs))
    figure_names: list[str] = []
    if figures:
        from experiments.figures import paper_figures

        paths = paper_figures(runs, out)
        figure_names = [p.name for p in paths]
        written += paths
    markdown = render_report(runs, figure_names, video_section(runs, out))
    write_atomic(out / REPORT_FILE, markdown)
    write_atomic(out / HTML_FILE, report_html(markdown, out, "pursuit-bn report"))
    return [*written, out / REPORT_FILE, out / HTML_FILE]


def report_command(folder: Path, *, figures: bool = True) -> list[Path]:
    """``build_report`` of every run folder in ``folder``, holding it while it writes."""
    if not folder.exists():
        raise ValueError(f"no complete run folders in {folder} (it does not exist)")
    if not folder.is_dir():
        raise ValueError(f"DIR {folder} is a file, not a folder of run folders")
    with output_folder(folder, option="DIR", subfolders=[FIGURES]):
        return build_report(folder, figures=figures)
