"""The report's tables from run folders (docs/design.md §5): Tables 2-4 as mean ± 95% CI over seeds
beside the paper's numbers, the success rate per set, the paired comparison with and without
the improvement, a learner's results side by side, and the config used."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

from experiments.config import SECTIONS, plain, to_dict
from experiments.config.methods import MethodSpec, Task
from experiments.config.paper_reference import PAPER_EDGES_AT_R, paper_steps
from experiments.run.metrics import (
    SET_SIZE,
    after,
    before,
    mean_steps_success,
    paired_values,
    set_summary,
    success_rate,
)
from experiments.stats.intervals import (
    BOOTSTRAP_MIN_SEEDS,
    format_estimate,
    format_p,
    mean_ci,
    paired_comparison,
)
from experiments.store.rundata import RunData
from experiments.util.text_tables import markdown_table

__all__ = ["config_table", "edges_table", "learners_table", "paired_table", "phase_means",
           "phases_table", "steps_table", "success_table"]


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


def steps_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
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


def phase_means(run: RunData, half: int) -> tuple[float, float] | None:
    """A run's mean steps of its successful trials in a half (0: up to improve_at, 1: after)
    before the first detection (the step the CA first had the EA within Vr) and from it to
    the capture; None without phases.csv or without a success in the half."""
    if run.first_seen is None:
        return None
    pairs = [(t, r.steps) for r, t in zip(run.records, run.first_seen, strict=True)
             if r.success and (r.trial <= run.split) == (half == 0)]
    if not pairs:
        return None
    return (sum(t for t, _ in pairs) / len(pairs), sum(s - t for t, s in pairs) / len(pairs))


def phases_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    """Per task, half and method: the successful trials' mean steps before the first
    detection and from it to the capture (mean over seeds of each seed's mean), their total
    and the paper's total (issue 26 item 5)."""
    first = runs[0]
    rows = []
    for task in tasks:
        for half, label in enumerate(_halves(first.trials, first.split)):
            for method in sorted({r.method for r in runs}):
                found = [m for r in _by_seed(runs, task, method).values()
                         if (m := phase_means(r, half)) is not None]
                if not found:
                    continue
                pre, chase = ([m[i] for m in found] for i in (0, 1))
                paper = paper_steps(task, method, half)
                rows.append([f"({task})", label, method.label, format_estimate(mean_ci(pre)),
                             format_estimate(mean_ci(chase)),
                             f"{(sum(pre) + sum(chase)) / len(found):.1f}",
                             "—" if paper is None else f"{paper:.2f}", str(len(found))])
    if not rows:
        return ["No run folder has phases.csv (written by older code)."]
    return markdown_table(["task", "sets", "method", "before the first detection",
                           "detection to capture", "total, ours", "total, paper", "seeds"],
                          rows)


def edges_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    ours, total, paper = ["edges at R, ours"], ["all edges, ours"], ["edges at R, paper"]
    for task in tasks:
        bn_runs = [r for r in runs if r.task == task and r.method.bn]
        ours.append(format_estimate(mean_ci([r.edges_at_r for r in bn_runs])))
        total.append(format_estimate(mean_ci([len(r.edges) for r in bn_runs])))
        paper.append(str(PAPER_EDGES_AT_R.get(task, "—")))
    return markdown_table(["(26 nodes)", *[f"task ({t})" for t in tasks]],
                          [ours, total, paper])


def success_table(runs: Sequence[RunData], task: Task, split: int) -> list[str]:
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


def paired_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    rows, details = [], []
    pairs = _pairs(runs)
    for without, with_bn in pairs:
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
            label = f"({task})" if len(pairs) == 1 else f"{without.learner} ({task})"
            rows.append([label, str(e.n), mean, ci, boot, format_p(test.p_value),
                         better, test.note or "—"])
            paired = [s for s, x, y in zip(seeds, a, b, strict=True)
                      if x is not None and y is not None]
            if paired:
                details.append(f"- {'task' if len(pairs) == 1 else without.learner} "
                               f"({task}): " + ", ".join(
                    f"s{s} {d:+.3f}" for s, d in zip(paired, test.differences, strict=True)))
    return [*markdown_table(["task", "paired seeds", "mean difference", "95% t-interval",
                             "95% bootstrap", "Wilcoxon p", "P(with > without)", "note"],
                            rows),
            "", "Per-seed differences (with − without the improvement, success rate after "
                "improve_at):", "", *details]


def config_table(run: RunData) -> list[str]:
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


def learners_table(runs: Sequence[RunData], tasks: Sequence[Task]) -> list[str]:
    """Per learner and task: the success rate after improve_at without and with the
    improvement (mean ± 95% CI over seeds), their paired difference and the edges at R."""
    rows = []
    for without, with_bn in _pairs(runs):
        for task in tasks:
            plain_runs, bn_runs = _by_seed(runs, task, without), _by_seed(runs, task, with_bn)
            _, a, b = paired_values(plain_runs, bn_runs, _second_half_success)
            e = paired_comparison(a, b).estimate
            diff = "" if e.mean is None else f"{e.mean:+.4f}"
            if e.low is not None and e.high is not None:
                diff += f" [{e.low:+.4f}, {e.high:+.4f}]"
            rows.append([without.learner, f"({task})", format_estimate(mean_ci(a), 3),
                         format_estimate(mean_ci(b), 3), diff,
                         format_estimate(mean_ci([r.edges_at_r for r in bn_runs.values()]))])
    return markdown_table(["learner", "task", "without", "with the improvement",
                           "paired difference [95% t-interval]", "edges at R"], rows)
