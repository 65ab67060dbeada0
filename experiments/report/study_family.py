"""A study's family (``pursuit-bn study``; docs/study-command.md): per rung × learner ×
improve_at × window the per-seed paired differences of the success rate over the window
(with the improvement minus without), judged together at each member's own margin
(``experiments.stats.verdicts``); the differences as a CSV, and the family table again from
that CSV alone (with the study file's margins), byte for byte as report.md has it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from experiments.config.study_spec import StudyMember, StudySpec
from experiments.report.family import members_csv, read_differences, verdict_cells
from experiments.run.metrics import success_rate
from experiments.stats.verdicts import Member, judge_family
from experiments.store.rundata import RunData
from experiments.util.text_tables import markdown_table

__all__ = ["ALPHA", "DIFFERENCES_FILE", "RunKey", "members_csv", "read_members",
           "study_members", "study_table", "table_from_csv", "window_success"]

ALPHA = 0.05
DIFFERENCES_FILE = "differences.csv"
#: A study's run: rung index, learner (method without +bn), improve_at (None: the
#: baseline), seed.
RunKey = tuple[int, str, int | None, int]


def window_success(run: RunData, window: tuple[int, int]) -> float:
    """The run's success rate over trials ``window[0]..window[1]``."""
    first, last = window
    rate = success_rate([r for r in run.records if first <= r.trial <= last])
    if rate is None:
        raise ValueError(f"{run.name}: no trials in {first}..{last}")
    return rate


def study_members(spec: StudySpec, runs: Mapping[RunKey, RunData]) -> list[Member]:
    """The family's members in the study's order, each with its margin: per seed the
    window's success rate with the improvement minus that of the baseline."""
    members = []
    for m in spec.members():
        i, name = m.rung_index, m.learner.name
        diffs = tuple(window_success(runs[(i, name, m.improve_at, s)], m.window)
                      - window_success(runs[(i, name, None, s)], m.window)
                      for s in spec.seed_range)
        members.append(Member(m.name, diffs, tuple(spec.seed_range), m.margin))
    return members


def read_members(path: Path, spec: StudySpec) -> list[Member]:
    """The members of a ``members_csv`` file, in the study's order and with its margins;
    ValueError naming the file when a member is missing, unknown or has other seeds."""
    rows = read_differences(path)
    planned: dict[str, StudyMember] = {m.name: m for m in spec.members()}
    unknown = sorted(set(rows) - set(planned))
    if unknown:
        raise ValueError(f"{path}: member {unknown[0]!r} is not one of {spec.path}'s")
    members = []
    for name, m in planned.items():
        if name not in rows:
            raise ValueError(f"{path}: no rows for member {name!r} of {spec.path}")
        pairs = rows[name]
        if [s for s, _ in pairs] != list(spec.seed_range):
            raise ValueError(f"{path}: member {name!r} has seeds other than "
                             f"{spec.seed_start}..{spec.seed_start + spec.seeds - 1}")
        members.append(Member(name, tuple(d for _, d in pairs), tuple(s for s, _ in pairs),
                              m.margin))
    return members


def study_table(spec: StudySpec, members: Sequence[Member]) -> list[str]:
    """The family's section (Markdown lines): heading, what it computes, and per member the
    registered b, its margin, the tests (``verdict_cells``) and the verdict."""
    verdicts = judge_family(members, alpha=ALPHA)
    level = ALPHA / len(members)
    b = {m.name: m.baseline for m in spec.members()}
    rows = [[v.member.name, f"{b[v.member.name]:g}", f"{v.member.delta():.4f}",
             *verdict_cells(v, v.member.delta(), level)] for v in verdicts]
    return ["## The family: every rung × learner × improve_at × window, Holm-adjusted", "",
            f"Per seed, the success rate over the window with the improvement minus that "
            f"without (the same seed: identical up to improve_at); {len(members)} comparisons "
            f"judged together: the two-sided paired t-test (primary) and TOST for equivalence "
            f"within ±Δ, Δ = max({spec.floor:g}, {spec.relative:g} · (1 − b)) with b the "
            "registered baseline success, each Holm-adjusted across the family; the verdict, "
            f"checked in this order: helps (adjusted p < {ALPHA:g}, 95% CI above 0; "
            "'negligibly' if the 90% CI lies inside ±Δ), harms (the mirror), no effect "
            f"(TOST's adjusted p < {ALPHA:g}), else inconclusive. Wilcoxon (secondary), the "
            "percentile bootstrap interval (seeded) and P(with > without) beside. Power: of "
            "the t-test at a true +Δ and of TOST at a true 0, at the observed SD and the "
            f"Bonferroni level {ALPHA:g}/{len(members)}.", "",
            *markdown_table(["comparison", "b", "Δ", "n", "mean", "95% t-interval",
                             "90% t-interval", "t p", "Holm p", "TOST p", "Holm TOST p",
                             "Wilcoxon p", "95% bootstrap", "P(with > without)", "SD",
                             "power helps / no effect", "verdict"], rows)]


def table_from_csv(path: Path, spec: StudySpec) -> list[str]:
    """``study_table`` from a differences CSV and its study file alone."""
    return study_table(spec, read_members(path, spec))
