"""Statistics over seeds (docs/design.md §5, §7): a mean with a 95% t-interval that uses only the
seeds that have a value (and says how many), and the paired comparison ps+bn - ps per seed
with a t-interval, a Wilcoxon signed-rank p-value, a percentile bootstrap interval (from
``BOOTSTRAP_MIN_SEEDS`` seeds up) and the probability of improvement. A missing value is
None, never 0."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

# scipy is imported inside the functions that use it: it takes ~0.6 s, and commands import
# this module at their start, long before (or without ever) computing a statistic.

__all__ = ["BOOTSTRAP_MIN_SEEDS", "Estimate", "PairedTest", "bootstrap_ci", "format_estimate",
           "format_p", "mean_ci", "paired_comparison", "probability_of_improvement",
           "proportion_ci"]

#: Fewer paired seeds give a bootstrap interval too narrow to trust (it can only resample
#: the few values there are).
BOOTSTRAP_MIN_SEEDS = 10
#: The bootstrap's resampling stream is fixed, so a report is the same bytes every time.
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class Estimate:
    """A mean over the seeds that have a value, with its confidence interval.

    ``n`` seeds had a value out of ``n_total``; with ``n == 0`` there is no mean, with
    ``n == 1`` no interval (both None)."""

    mean: float | None
    low: float | None
    high: float | None
    n: int
    n_total: int

    @property
    def half_width(self) -> float | None:
        if self.mean is None or self.high is None:
            return None
        return self.high - self.mean


def mean_ci(values: Sequence[float | None], confidence: float = 0.95) -> Estimate:
    """Mean and t-interval of the values that are not None.

    >>> e = mean_ci([1.0, 2.0, None, 3.0])
    >>> (e.mean, e.n, e.n_total, round(e.high - e.mean, 4))
    (2.0, 3, 4, 2.4841)
    >>> mean_ci([None, None]).mean is None
    True
    """
    from scipy import stats as sps
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence!r}: must be in (0, 1)")
    present = [float(v) for v in values if v is not None]
    n = len(present)
    if n == 0:
        return Estimate(None, None, None, 0, len(values))
    mean = math.fsum(present) / n
    if n == 1:
        return Estimate(mean, None, None, 1, len(values))
    sd = math.sqrt(math.fsum((v - mean) ** 2 for v in present) / (n - 1))
    half = float(sps.t.ppf((1.0 + confidence) / 2.0, n - 1)) * sd / math.sqrt(n)
    return Estimate(mean, mean - half, mean + half, n, len(values))


def proportion_ci(successes: int, n: int, confidence: float = 0.95) -> Estimate:
    """A success rate over ``n`` independent episodes with its Wilson score interval
    (scipy.stats.binomtest), which stays inside [0, 1] and is not zero-width at 0 or 1.

    >>> e = proportion_ci(8, 10)
    >>> (e.mean, round(e.low, 4), round(e.high, 4))
    (0.8, 0.4902, 0.9433)
    """
    from scipy import stats as sps
    if not 0 <= successes <= n:
        raise ValueError(f"successes = {successes!r}: must be in 0..n = {n}")
    if n == 0:
        return Estimate(None, None, None, 0, 0)
    ci = sps.binomtest(successes, n).proportion_ci(confidence, method="wilson")
    return Estimate(successes / n, float(ci.low), float(ci.high), n, n)


def bootstrap_ci(values: Sequence[float], confidence: float = 0.95,
                 seed: int = BOOTSTRAP_SEED) -> tuple[float, float] | None:
    """Percentile bootstrap interval of the mean (scipy.stats.bootstrap, 9999 resamples of
    a stream seeded by ``seed``); None below ``BOOTSTRAP_MIN_SEEDS`` values.

    >>> bootstrap_ci([0.1] * 12)
    (0.1, 0.1)
    >>> bootstrap_ci([0.1, 0.2]) is None
    True
    """
    from scipy import stats as sps
    if len(values) < BOOTSTRAP_MIN_SEEDS:
        return None
    if len(set(values)) == 1:  # every resample has the same mean
        return (float(values[0]), float(values[0]))
    import numpy as np

    result = sps.bootstrap((np.asarray(values, dtype=float),), np.mean,
                           confidence_level=confidence, method="percentile",
                           n_resamples=9999, rng=np.random.default_rng(seed))
    return (float(result.confidence_interval.low), float(result.confidence_interval.high))


def probability_of_improvement(a: Sequence[float], b: Sequence[float]) -> float | None:
    """P(b > a) over paired seeds, a tie counting one half; None without pairs.

    >>> probability_of_improvement([0.1, 0.2, 0.3, 0.4], [0.2, 0.2, 0.1, 0.5])
    0.625
    """
    if not a:
        return None
    return sum(1.0 if y > x else 0.5 if y == x else 0.0 for x, y in zip(a, b, strict=True)) \
        / len(a)


@dataclass(frozen=True)
class PairedTest:
    """Per-seed differences ``b - a`` (seeds with both values), their mean with a
    t-interval, a two-sided Wilcoxon signed-rank p-value, a percentile bootstrap interval of
    the mean difference, and the probability of improvement P(b > a) over those seeds. A
    statistic that cannot be computed is None and ``note`` says why."""

    differences: tuple[float, ...]
    estimate: Estimate
    p_value: float | None
    note: str
    bootstrap: tuple[float, float] | None = None
    p_improvement: float | None = None


def paired_comparison(a: Sequence[float | None], b: Sequence[float | None],
                      confidence: float = 0.95) -> PairedTest:
    """Compare paired values seed by seed (``a[i]`` and ``b[i]`` come from seed i).

    >>> t = paired_comparison([0.5, 0.6, 0.7], [0.5, 0.6, 0.7])
    >>> t.p_value is None, t.note
    (True, 'Wilcoxon n/a: all differences are zero')
    """
    from scipy import stats as sps
    if len(a) != len(b):
        raise ValueError(f"paired values need equal lengths, got {len(a)} and {len(b)}")
    pairs = [(float(x), float(y)) for x, y in zip(a, b, strict=True)
             if x is not None and y is not None]
    diffs = tuple(y - x for x, y in pairs)
    estimate = mean_ci(diffs, confidence)
    notes = []
    if len(diffs) < 2:
        notes.append(f"CI n/a: needs at least 2 paired seeds, has {len(diffs)}")
    p_value: float | None = None
    if len(diffs) < 2:
        notes.append("Wilcoxon n/a: needs at least 2 paired seeds")
    elif all(d == 0.0 for d in diffs):
        notes.append("Wilcoxon n/a: all differences are zero")
    else:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # scipy warns about ties/zeros at small n
                result = sps.wilcoxon(diffs)
            p_value = float(result.pvalue)
            if math.isnan(p_value):
                p_value = None
                notes.append("Wilcoxon n/a: undefined for these differences")
        except ValueError as exc:
            notes.append(f"Wilcoxon n/a: {exc}")
    return PairedTest(diffs, estimate, p_value, "; ".join(notes),
                      bootstrap_ci(diffs, confidence),
                      probability_of_improvement([x for x, _ in pairs], [y for _, y in pairs]))


def format_estimate(e: Estimate, digits: int = 2, *, show_n: bool = True) -> str:
    """``mean ± half-width (n=k)``; an empty string when no seed has a value.

    >>> format_estimate(mean_ci([1.0, 2.0, 3.0]), 1)
    '2.0 ± 2.5 (n=3)'
    >>> format_estimate(mean_ci([None]))
    ''
    """
    if e.mean is None:
        return ""
    text = f"{e.mean:.{digits}f}"
    if e.half_width is not None:
        text += f" ± {e.half_width:.{digits}f}"
    if show_n:
        text += f" (n={e.n})" if e.n == e.n_total else f" (n={e.n} of {e.n_total})"
    return text


def format_p(p: float | None) -> str:
    """A p-value with three significant digits, or ``n/a``."""
    return "n/a" if p is None else f"{p:.3g}"
