"""A report built from run folders (``pursuit-bn report``, and the last step of ``paper``):
the paper's tables regenerated from run folders (docs/design.md §5) — Tables 2-4 as mean ± 95%
CI over seeds beside the paper's numbers, success rate per set, the paired comparison with and
without the improvement, and the config used — written as report.md, sets.csv and the
figures."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from experiments.config.methods import Task
from experiments.execute.resume import check_one_config
from experiments.report.family import definitions, family_section, main_runs
from experiments.report.tables import (
    config_table,
    edges_table,
    learners_table,
    paired_table,
    phases_table,
    steps_table,
    success_table,
)
from experiments.run.metrics import (
    set_summary,
)
from experiments.stats.intervals import (
    BOOTSTRAP_MIN_SEEDS,
)
from experiments.store.provenance import package_version
from experiments.store.rundata import RunData, load_runs
from experiments.util.atomic import write_atomic
from experiments.util.text_tables import csv_text

__all__ = ["HTML_FILE", "REPORT_FILE", "SETS_FILE", "build_report", "render_report", "set_rows",
           "sets_csv"]

REPORT_FILE = "report.md"
HTML_FILE = "report.html"
SETS_FILE = "sets.csv"
#: Fewer seeds than this make the paired table an illustration (the bootstrap's minimum).
ILLUSTRATION_SEEDS = 10
SET_COLUMNS = ("run", "task", "method", "seed", "set", "trials", "success_rate",
               "mean_steps_success", "mean_steps_all", "edges_at_r")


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


def _caveats(runs: Sequence[RunData]) -> list[str]:
    """What the paired table cannot say: with few seeds it is an illustration; a run whose
    improvement boosted nothing is the run without it, trial for trial."""
    lines = []
    seeds = len({r.seed for r in runs})
    if seeds < ILLUSTRATION_SEEDS:
        lines += ["", f"With {seeds} seed{'s' if seeds != 1 else ''} this comparison is an "
                      "illustration, too few seeds for a verdict; the pre-registered test "
                      "(docs/preregistration.md) decides on fresh seeds."]
    idle = sorted(r.name for r in runs if r.bn is not None and not r.bn.boosted)
    if idle:
        n_bn = sum(1 for r in runs if r.bn is not None)
        lines += ["", f"{len(idle)} of {n_bn} runs with the improvement boosted nothing (no "
                      "edge at R, or no neighbour of R with p > 0): after improve_at each "
                      "is its run without the improvement, trial for trial: "
                      + ", ".join(idle) + "."]
    return lines


def render_report(runs: Sequence[RunData], figures: Sequence[str] = (),
                  videos: Sequence[str] = (), family: Sequence[str] = ()) -> str:
    """The report as Markdown (no timings, so it is the same bytes for the same runs);
    ``videos`` are the lines of its video section (``experiments.report.videos``), ``family`` of
    the pre-registered family's (``experiments.report.family``)."""
    tasks = [t for t in Task if any(r.task == t for r in runs)]
    split = runs[0].split
    lines = _intro(runs, tasks)
    ab = [t for t in tasks if t in (Task.A, Task.B)]
    if ab:
        lines += ["", "## Table 2: mean time steps of the successful trials, tasks (a), (b)",
                  "", *steps_table(runs, ab)]
    if Task.C in tasks:
        lines += ["", "## Table 3: mean time steps of the successful trials, task (c)", "",
                  *steps_table(runs, [Task.C])]
    lines += ["", "Per seed: the mean steps over all successful trials of that half; then "
                  "the mean over seeds.",
              "", "## Phases: where the steps of the successful trials go", "",
              "Per seed, over the successful trials of each half: the mean steps before the "
              "CA first has the EA within Vr (its first detection) and from there to the "
              "capture (phases.csv); then the mean over seeds, with the paper's total "
              "(Tables 2-3) beside ours.", "", *phases_table(runs, tasks),
              "", "## Table 4: edges at R (stochastic relations with the reward)", "",
              *edges_table(runs, tasks)]
    lines += ["", "## Paired comparison: with − without the improvement, success rate after "
                  "improve_at", "",
              f"Per seed, the success rate over trials {split + 1}–{runs[0].trials} with the "
              "improvement minus that without (same seed: identical up to improve_at); the "
              "mean with a 95% t-interval (scipy.stats.t) and a two-sided Wilcoxon "
              "signed-rank p-value (scipy.stats.wilcoxon); beside them a percentile bootstrap "
              "interval of the mean (scipy.stats.bootstrap, 9999 resamples, seeded; from "
              f"{BOOTSTRAP_MIN_SEEDS} seeds up) and the probability of improvement, the "
              "share of seeds whose run with the improvement did better (ties count ½).", "",
              *paired_table(runs, tasks), *_caveats(runs), *family]
    if len({r.method.learner for r in runs}) > 1:
        lines += ["", "## Learners: success rate after improve_at, without and with the "
                      "improvement", "", *learners_table(runs, tasks)]
    lines += ["", "## Success rate per set (100 trials)"]
    for task in tasks:
        lines += ["", f"### Task ({task}): {task.escape} EA", "",
                  *success_table(runs, task, split)]
    if figures:
        lines += ["", "## Figures", ""]
        for name in figures:
            lines += [f"![{name}](figures/{name})", ""]
    lines += [*videos, "", "## Config used", "",
              "All runs share this config (apart from task and method); keys marked "
              "reconstruction are choices the paper leaves open (docs/reconstruction.md).", "",
              *config_table(runs[0]), "",
              "Per-run files: one folder per run (trials.csv, phases.csv, run.json, "
              f"strengths*.csv, timing.json); every run × set in {SETS_FILE}."]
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
    from experiments.report.html import report_html
    from experiments.report.videos import video_section

    all_runs = load_runs(out, names)
    if not all_runs:
        raise ValueError(f"no complete run folders in {out}")
    check_one_config(all_runs, out)
    runs, family = main_runs(all_runs), len(definitions(all_runs)) > 1
    written = [out / SETS_FILE]
    write_atomic(written[0], sets_csv(all_runs, {r.name: {"learning.sample_rows": str(
        r.sample_rows)} for r in all_runs} if family else None))
    figure_names: list[str] = []
    if figures:
        from experiments.report.figures import paper_figures

        paths = paper_figures(runs, out)
        figure_names = [p.name for p in paths]
        written += paths
    markdown = render_report(runs, figure_names, video_section(runs, out),
                             family_section(all_runs) if family else [])
    write_atomic(out / REPORT_FILE, markdown)
    write_atomic(out / HTML_FILE, report_html(markdown, out, "pursuit-bn report"))
    return [*written, out / REPORT_FILE, out / HTML_FILE]
