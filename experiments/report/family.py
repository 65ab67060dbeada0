"""The pre-registered family in a report (docs/preregistration.md): every task × sample-row
definition whose runs with the improvement sit beside the same runs without it, judged
together (``experiments.stats.verdicts``: paired t, TOST, Holm across the family), with the
observed SDs and the power the seeds achieved."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from pathlib import Path

from experiments.run.metrics import after, success_rate
from experiments.stats.intervals import format_p, paired_comparison
from experiments.stats.power import power_helps, power_no_effect
from experiments.stats.verdicts import DELTA, Member, Verdict, judge_family
from experiments.store.rundata import RunData
from experiments.util.text_tables import markdown_table
from learning import SampleRows

__all__ = ["DIFFERENCES_HEADER", "definitions", "family_members", "family_section",
           "family_table", "main_runs", "members_csv", "read_differences", "verdict_cells"]

#: The header of a family's per-seed differences as CSV (docs/prereg/differences*.csv, a
#: study's differences.csv).
DIFFERENCES_HEADER = ["member", "seed", "difference"]


def definitions(runs: Sequence[RunData]) -> list[SampleRows]:
    """The row definitions of the runs with the improvement, in SampleRows' order."""
    found = {r.sample_rows for r in runs if r.method.bn}
    return [d for d in SampleRows if d in found]


def main_runs(runs: Sequence[RunData]) -> list[RunData]:
    """The runs the main tables show: without the improvement, and with it under the
    definition the runs without it were configured with (``learning.sample_rows``, the
    family's first), else the first one (the family's others appear in its own section)."""
    found = definitions(runs)
    own = {r.sample_rows for r in runs if not r.method.bn} & set(found)
    shown = sorted(own)[:1] or found[:1]
    return [r for r in runs if not r.method.bn or r.sample_rows in shown]


def _second_half(run: RunData) -> float | None:
    return success_rate(after(run.records, run.split))


def family_members(runs: Sequence[RunData]) -> list[Member]:
    """One member per task × definition × learner: the per-seed differences with − without
    the improvement of the second-half success rate (seeds with both runs, in order)."""
    members = []
    for without in sorted({r.method for r in runs if not r.method.bn}):
        with_bn = without.with_bn(True)
        for task in sorted({r.task for r in runs}):
            plain = {r.seed: r for r in runs if r.task == task and r.method == without}
            for rows in definitions(runs):
                boosted = {r.seed: r for r in runs if r.task == task and r.method == with_bn
                           and r.sample_rows == rows}
                diffs, seeds = [], []
                for s in sorted(set(plain) & set(boosted)):
                    a, b = _second_half(plain[s]), _second_half(boosted[s])
                    if a is not None and b is not None:
                        diffs.append(b - a)
                        seeds.append(s)
                if len(diffs) >= 2:
                    learner = "" if without.learner == "ps" else f"{without.learner}, "
                    members.append(Member(f"{learner}({task}) {rows}", tuple(diffs),
                                          tuple(seeds)))
    return members


def _interval(low: float, high: float) -> str:
    return f"[{low:+.4f}, {high:+.4f}]"


def verdict_cells(v: Verdict, delta: float, level: float) -> list[str]:
    """A judged member's cells of a family table, after its name: n, the mean, the 95% and
    90% t-intervals, t's p and Holm p, TOST's p (at ``delta``) and Holm p, Wilcoxon's p,
    the bootstrap interval, P(with > without), the SD, the power (of the t-test at a true
    +delta and of TOST at a true 0, at ``level``) and the verdict."""
    # The differences against zero: the same bootstrap and P(with > without).
    extra = paired_comparison([0.0] * v.t.n, list(v.member.differences))
    boot = "too few seeds" if extra.bootstrap is None else _interval(*extra.bootstrap)
    better = "" if extra.p_improvement is None else f"{extra.p_improvement:.3f}"
    sd = v.t.sd
    power = ("" if sd == 0 else f"{power_helps(v.t.n, sd, delta, level):.2f} / "
             f"{power_no_effect(v.t.n, sd, delta, level):.2f}")
    return [str(v.t.n), f"{v.t.mean:+.4f}", _interval(*v.t.ci95), _interval(*v.t.ci90),
            format_p(v.t.p), format_p(v.p_adjusted), format_p(v.tost_p),
            format_p(v.tost_p_adjusted), format_p(v.wilcoxon_p), boot, better, f"{sd:.4f}",
            power, f"**{v.verdict}**"]


def family_section(runs: Sequence[RunData], alpha: float = 0.05,
                   delta: float = DELTA) -> list[str]:
    """The family's section (Markdown lines) of the runs' ``family_members``: its heading,
    what it computes and its ``family_table``; none when there is no member."""
    return family_table(family_members(runs), alpha, delta)


def family_table(members: Sequence[Member], alpha: float = 0.05,
                 delta: float = DELTA) -> list[str]:
    """The family's table (Markdown lines, with its heading): per member n, the mean
    difference, its 95% and 90% t-intervals, the paired t-test's p and its Holm-adjusted p,
    TOST's (±delta) p and its Holm-adjusted p, Wilcoxon's p, the bootstrap interval and
    P(with > without), the observed SD, the power achieved, and the verdict."""
    if not members:
        return []
    verdicts = judge_family(members, alpha=alpha, delta=delta)
    level = alpha / len(members)
    rows = [[v.member.name, *verdict_cells(v, delta, level)] for v in verdicts]
    return ["", "## The family: every task × sample-row definition, Holm-adjusted", "",
            f"Per seed, the success rate over the trials after improve_at with the "
            f"improvement minus that without; {len(members)} comparisons judged together "
            f"(docs/preregistration.md): the two-sided paired t-test (primary) and TOST for "
            f"equivalence within ±{delta:g}, each Holm-adjusted across the family; the "
            "verdict, checked in this order: helps (adjusted p < 0.05, 95% CI above 0; "
            f"'negligibly' if the 90% CI lies inside ±{delta:g}), harms (the mirror), no "
            "effect (TOST's adjusted p < 0.05), else inconclusive. Wilcoxon (secondary), the "
            "bootstrap interval and P(with > without) are shown beside. Power: of the t-test "
            f"at a true +{delta:g} and of TOST at a true 0, at the observed SD and the "
            f"Bonferroni level {alpha:g}/{len(members)}.", "",
            *markdown_table(["comparison", "n", "mean", "95% t-interval", "90% t-interval",
                             "t p", "Holm p", "TOST p", "Holm TOST p", "Wilcoxon p",
                             "95% bootstrap", "P(with > without)", "SD",
                             "power helps / no effect", "verdict"], rows)]


def members_csv(members: Sequence[Member]) -> str:
    """The members' per-seed differences as CSV (``member,seed,difference``), in the
    family's order, each difference as Python's shortest exact float text (``repr``), so
    the table recomputes from the file to the same bytes."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(DIFFERENCES_HEADER)
    for m in members:
        writer.writerows([m.name, seed, repr(d)] for seed, d in zip(m.seeds, m.differences,
                                                                     strict=True))
    return text.getvalue()


def read_differences(path: Path) -> dict[str, list[tuple[int, float]]]:
    """A ``members_csv`` file's rows: per member (in the file's order) its (seed,
    difference) pairs; ValueError naming the file and line of a malformed row."""
    rows: dict[str, list[tuple[int, float]]] = {}
    with Path(path).open(newline="") as f:
        reader = csv.reader(f)
        if next(reader, None) != DIFFERENCES_HEADER:
            raise ValueError(f"{path}: the header is not {','.join(DIFFERENCES_HEADER)}")
        for line, row in enumerate(reader, start=2):
            if len(row) != 3:
                raise ValueError(f"{path}:{line}: expected 3 fields, got {len(row)}")
            try:
                rows.setdefault(row[0], []).append((int(row[1]), float(row[2])))
            except ValueError:
                raise ValueError(f"{path}:{line}: seed {row[1]!r} or difference "
                                 f"{row[2]!r} is not a number") from None
    return rows
