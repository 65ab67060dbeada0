"""The pre-registered test of a family of paired comparisons (docs/design.md §7, issue 15): per
member the paired t-test and t-intervals of the per-seed differences, the Wilcoxon test
(secondary), TOST for equivalence within ±Δ, Holm's adjustment across the whole family,
and the verdict, checked in order: helps, harms, no effect, inconclusive."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

# scipy is imported inside the functions that use it: it takes ~0.6 s, and commands import
# this module at their start, long before (or without ever) computing a statistic.

__all__ = ["DELTA", "Member", "Verdict", "holm", "judge_family", "paired_t", "tost_p"]

#: The margin: one set's binomial standard error, sqrt(0.25 / 100); the paper's per-set
#: figures cannot show less.
DELTA = 0.05


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values (in the input order).

    >>> [round(p, 3) for p in holm([0.01, 0.04, 0.03])]
    [0.03, 0.06, 0.06]
    """
    m = len(p_values)
    order = sorted(range(m), key=lambda i: p_values[i])
    adjusted = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted


@dataclass(frozen=True)
class TTest:
    """Mean of the differences, its two-sided p-value and t-intervals at 95% and 90%."""

    n: int
    mean: float
    sd: float
    p: float
    ci95: tuple[float, float]
    ci90: tuple[float, float]


def paired_t(differences: Sequence[float]) -> TTest:
    """The one-sample t-test of the differences against 0 (= the paired t-test).

    >>> t = paired_t([0.1, 0.2, 0.3])
    >>> round(t.mean, 3), round(t.p, 4), tuple(round(x, 4) for x in t.ci95)
    (0.2, 0.0742, (-0.0484, 0.4484))
    """
    from scipy import stats as sps
    n = len(differences)
    if n < 2:
        raise ValueError(f"differences: need at least 2 paired seeds, got {n}")
    mean = math.fsum(differences) / n
    sd = math.sqrt(math.fsum((d - mean) ** 2 for d in differences) / (n - 1))
    se = sd / math.sqrt(n)
    # All differences equal (se 0): certain, unless all are zero.
    p = float(mean == 0.0) if se == 0.0 else float(2 * sps.t.sf(abs(mean / se), n - 1))

    def ci(level: float) -> tuple[float, float]:
        half = float(sps.t.ppf((1 + level) / 2, n - 1)) * se
        return (mean - half, mean + half)

    return TTest(n, mean, sd, p, ci(0.95), ci(0.90))


def tost_p(differences: Sequence[float], delta: float = DELTA) -> float:
    """The p-value of the two one-sided tests of equivalence within ±delta: the larger of
    p(H0: mean <= -delta) and p(H0: mean >= +delta).

    >>> round(tost_p([0.01, -0.01, 0.0, 0.005, -0.005]), 7)
    7.26e-05
    """
    from scipy import stats as sps
    t = paired_t(differences)
    se = t.sd / math.sqrt(t.n)
    if se == 0.0:
        return 0.0 if abs(t.mean) < delta else 1.0
    lower = float(sps.t.sf((t.mean + delta) / se, t.n - 1))
    upper = float(sps.t.cdf((t.mean - delta) / se, t.n - 1))
    return max(lower, upper)


@dataclass(frozen=True)
class Member:
    """One comparison of the family: its name (e.g. task and row definition) and the
    per-seed differences (with − without the improvement), and the seeds they are of, in
    the same order (empty when not known); ``margin``: its own equivalence margin Δ (None:
    the family's ``delta``)."""

    name: str
    differences: tuple[float, ...]
    seeds: tuple[int, ...] = ()
    margin: float | None = None

    def delta(self, default: float = DELTA) -> float:
        """The member's margin, or ``default`` when it has none of its own."""
        return default if self.margin is None else self.margin


@dataclass(frozen=True)
class Verdict:
    """A member's tests, their Holm-adjusted p-values and the verdict."""

    member: Member
    t: TTest
    wilcoxon_p: float | None
    p_adjusted: float
    tost_p: float
    tost_p_adjusted: float
    verdict: str


def _wilcoxon(differences: Sequence[float]) -> float | None:
    from scipy import stats as sps
    if all(d == 0.0 for d in differences):
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ties and zeros at small n
        p = float(sps.wilcoxon(differences).pvalue)
    return None if math.isnan(p) else p


def _verdict(t: TTest, p_adjusted: float, tost_adjusted: float, alpha: float,
             delta: float) -> str:
    negligible = -delta < t.ci90[0] and t.ci90[1] < delta
    if p_adjusted < alpha and t.ci95[0] > 0:
        return "helps, negligibly" if negligible else "helps"
    if p_adjusted < alpha and t.ci95[1] < 0:
        return "harms, negligibly" if negligible else "harms"
    if tost_adjusted < alpha:
        return "no effect"
    return "inconclusive"


def judge_family(members: Sequence[Member], *, alpha: float = 0.05,
                 delta: float = DELTA) -> list[Verdict]:
    """Every member's tests, Holm-adjusted across the family (the t-tests' p-values as one
    family, the TOST p-values as another), and its verdict; TOST and "negligibly" at each
    member's own margin where it has one (``Member.margin``), else at ``delta``.

    >>> helps = Member("a", (0.10, 0.12, 0.09, 0.11, 0.10, 0.13))
    >>> flat = Member("b", (0.001, -0.002, 0.0, 0.002, -0.001, 0.001))
    >>> [v.verdict for v in judge_family([helps, flat])]
    ['helps', 'no effect']
    >>> [v.verdict for v in judge_family([helps, Member("c", helps.differences, margin=0.2)])]
    ['helps', 'helps, negligibly']
    """
    if not members:
        raise ValueError("members: the family is empty")
    for m in members:
        if m.margin is not None and not (isinstance(m.margin, float | int) and m.margin > 0):
            raise ValueError(f"member {m.name!r}: margin = {m.margin!r}; must be > 0")
    tests = [paired_t(m.differences) for m in members]
    tosts = [tost_p(m.differences, m.delta(delta)) for m in members]
    adjusted, tost_adjusted = holm([t.p for t in tests]), holm(tosts)
    return [Verdict(m, t, _wilcoxon(m.differences), pa, tp, ta,
                    _verdict(t, pa, ta, alpha, m.delta(delta)))
            for m, t, pa, tp, ta in zip(members, tests, adjusted, tosts, tost_adjusted,
                                        strict=True)]
