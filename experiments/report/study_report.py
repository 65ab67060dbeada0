"""A study's report (``pursuit-bn study``; docs/study-command.md): report.md with the family
table, the baselines' success before each improve_at beside the registered b, the edges at R
of the networks learned at each improve_at and a figure of success per set per rung ×
learner; differences.csv (the family's per-seed differences, from which ``pursuit-bn study
--table`` recomputes the table) and sets.csv (every run's success per set)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from experiments.config.study_spec import StudySpec
from experiments.report.build import HTML_FILE, REPORT_FILE, SETS_FILE
from experiments.report.figures import FIGURES, band, new_figure, save_success_figure
from experiments.report.html import report_html
from experiments.report.study_family import (
    DIFFERENCES_FILE,
    RunKey,
    members_csv,
    study_members,
    study_table,
    window_success,
)
from experiments.run.metrics import SET_SIZE, set_summary
from experiments.stats.intervals import format_estimate, mean_ci
from experiments.store.rundata import RunData
from experiments.util.atomic import write_atomic
from experiments.util.text_tables import csv_text, markdown_table

__all__ = ["HTML_FILE", "REPORT_FILE", "SETS_FILE", "write_study_report"]

#: Without the improvement, then one colour per improve_at.
CURVE_COLORS = ("tab:blue", "tab:red", "tab:orange", "tab:green", "tab:purple", "tab:brown")


def _arm(at: int | None) -> str:
    return "baseline" if at is None else f"+bn @{at}"


def _arms(spec: StudySpec) -> list[int | None]:
    return [None, *spec.improve_at]


def _figure(spec: StudySpec, runs: Mapping[RunKey, RunData], rung: int, learner: str,
            path: Path) -> Path:
    fig = new_figure()
    ax = fig.add_subplot()
    for k, at in enumerate(_arms(spec)):
        sets = [set_summary(runs[(rung, learner, at, s)].records) for s in spec.seed_range]
        n_sets = max(len(s) for s in sets)
        values = [[s[i].success_rate for s in sets] for i in range(n_sets)]
        label = learner if at is None else f"{learner}+bn, improve_at = {at}"
        band(ax, list(range(1, n_sets + 1)), values, CURVE_COLORS[k % len(CURVE_COLORS)],
             label)
        if at is not None:
            ax.axvline(at / SET_SIZE + 0.5, color=CURVE_COLORS[k % len(CURVE_COLORS)],
                       linestyle="--", linewidth=0.8)
    return save_success_figure(
        fig, ax, f"{spec.rungs[rung].label}, {learner}: success rate, mean ± 95% CI", path)


def _baselines_table(spec: StudySpec, runs: Mapping[RunKey, RunData]) -> list[str]:
    rows = []
    for i, rung in enumerate(spec.rungs):
        for learner in spec.learners:
            name = learner.method.name
            for k, at in enumerate(spec.improve_at):
                before = (max(1, at - SET_SIZE + 1), at)
                measured = mean_ci([window_success(runs[(i, name, None, s)], before)
                                    for s in spec.seed_range])
                b = rung.baseline[name][k]
                rows.append([rung.label, name, str(at), f"{before[0]}–{before[1]}",
                             f"{b:g}", format_estimate(measured, 3),
                             f"{max(spec.floor, spec.relative * (1 - b)):.4f}"])
    return ["## The baselines before each improve_at", "",
            f"Each learner alone: its success rate over the {SET_SIZE} trials up to "
            "improve_at (mean ± 95% t-interval over seeds) beside the baseline success b the "
            "study file registers, from which the margin Δ comes (the registered b, not the "
            "measured one).", "",
            *markdown_table(["rung", "learner", "improve_at", "trials", "registered b",
                             "measured", "Δ"], rows)]


def _edges_table(spec: StudySpec, runs: Mapping[RunKey, RunData]) -> list[str]:
    rows = []
    for i, rung in enumerate(spec.rungs):
        for learner in spec.learners:
            name = learner.method.name
            for at in spec.improve_at:
                boosted = [runs[(i, name, at, s)] for s in spec.seed_range]
                edges = mean_ci([r.edges_at_r for r in boosted])
                idle = sum(1 for r in boosted if r.bn is not None and not r.bn.boosted)
                rows.append([rung.label, name, str(at), format_estimate(edges, 2),
                             f"{idle} of {len(boosted)}"])
    return ["## The networks learned at each improve_at", "",
            "Edges at R (mean ± 95% t-interval over seeds) of the network each run with the "
            "improvement learned after improve_at, and how many boosted nothing (after "
            "improve_at those are their baselines, trial for trial).", "",
            *markdown_table(["rung", "learner", "improve_at", "edges at R",
                             "boosted nothing"], rows)]


def _sets_csv(spec: StudySpec, runs: Mapping[RunKey, RunData]) -> str:
    rows = []
    for i, rung in enumerate(spec.rungs):
        for learner in spec.learners:
            for at in _arms(spec):
                for s in spec.seed_range:
                    run = runs[(i, learner.method.name, at, s)]
                    rows += [[rung.scenario, rung.task.value, learner.method.name,
                              "" if at is None else at, s, x.set, x.success_rate]
                             for x in set_summary(run.records)]
    return csv_text(["scenario", "task", "learner", "improve_at", "seed", "set",
                     "success_rate"], rows)


def write_study_report(spec: StudySpec, runs: Mapping[RunKey, RunData], out: Path,
                       command: str) -> Path:
    """Write the study's report.md (and report.html), differences.csv, sets.csv and figures
    into ``out``."""
    members = study_members(spec, runs)
    write_atomic(out / DIFFERENCES_FILE, members_csv(members))
    write_atomic(out / SETS_FILE, _sets_csv(spec, runs))
    figures = []
    for i, rung in enumerate(spec.rungs):
        for learner in spec.learners:
            name = f"study-{rung.scenario}-{rung.task}-{learner.method.folder_name}.png"
            _figure(spec, runs, i, learner.method.name, out / FIGURES / name)
            figures.append(f"![{rung.label}, {learner.method}]({FIGURES}/{name})")
    learners = ", ".join(str(learner.method) for learner in spec.learners)
    lines = [f"# Study: {spec.path.name}", "",
             "```bash", command, "```", "",
             f"{len(spec.rungs)} rungs × {len(spec.learners)} learners ({learners}) × "
             f"{spec.seeds} seeds ({spec.seed_start}–{spec.seed_start + spec.seeds - 1}), "
             f"{spec.trials} trials a run; per rung, learner and seed one run of the learner "
             f"alone and one with the improvement after each improve_at "
             f"({', '.join(map(str, spec.improve_at))}), identical to it up to there. "
             f"Windows: the {spec.window} trials after improve_at, then the rest of the run. "
             f"The per-seed differences are {DIFFERENCES_FILE} (`pursuit-bn study --table "
             f"{DIFFERENCES_FILE} {spec.path.name}` recomputes the table from them and the "
             f"study file alone), every run's success per set {SETS_FILE}.", "",
             *study_table(spec, members), "",
             *_baselines_table(spec, runs), "",
             *_edges_table(spec, runs), "",
             "## Success per set", "",
             f"Per rung and learner: the learner alone and with the improvement after each "
             f"improve_at (dashed lines), success rate per set of {SET_SIZE} trials, mean ± "
             "95% CI over seeds.", "",
             *figures]
    markdown = "\n".join(lines) + "\n"
    path = out / REPORT_FILE
    write_atomic(path, markdown)
    # The same report as one page, figures inlined (as `paper`'s report.html).
    write_atomic(out / HTML_FILE, report_html(markdown, out, f"pursuit-bn study: {spec.path.name}"))
    return path
