"""Means, t-intervals and the paired comparison on hand-made numbers, against scipy."""

from __future__ import annotations

import math

import pytest
from scipy import stats as sps

from experiments.stats.intervals import format_estimate, mean_ci, paired_comparison


def test_mean_ci_matches_scipy_t_interval() -> None:
    values = [0.2, 0.35, 0.5, 0.41, 0.3]
    e = mean_ci(values)
    low, high = sps.t.interval(0.95, len(values) - 1, loc=sps.tmean(values),
                               scale=sps.sem(values))
    assert e.mean == pytest.approx(0.352)
    assert (e.low, e.high) == (pytest.approx(low), pytest.approx(high))
    assert (e.n, e.n_total) == (5, 5)


def test_mean_ci_by_hand_and_missing_values_are_left_out() -> None:
    # 1, 2, 3: mean 2, sd 1, t(0.975, 2) = 4.302653: half-width 4.302653 / sqrt(3).
    e = mean_ci([1.0, None, 2.0, 3.0, None])
    assert e.mean == 2.0 and (e.n, e.n_total) == (3, 5)
    assert e.half_width == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert format_estimate(e, 1) == "2.0 ± 2.5 (n=3 of 5)"


def test_mean_ci_with_one_or_no_value_has_no_interval() -> None:
    one = mean_ci([None, 7.0])
    assert (one.mean, one.low, one.high, one.n) == (7.0, None, None, 1)
    none = mean_ci([None, None])
    assert none.mean is None and format_estimate(none) == ""
    with pytest.raises(ValueError, match="confidence"):
        mean_ci([1.0], confidence=1.5)


def test_paired_comparison_matches_scipy() -> None:
    ps = [0.30, 0.42, 0.25, 0.50, 0.33, 0.41]
    bn = [0.35, 0.40, 0.31, 0.58, 0.36, 0.49]
    test = paired_comparison(ps, bn)
    diffs = [b - a for a, b in zip(ps, bn, strict=True)]
    assert test.differences == pytest.approx(diffs)
    assert test.estimate.mean == pytest.approx(sum(diffs) / 6)
    low, high = sps.t.interval(0.95, 5, loc=sum(diffs) / 6, scale=sps.sem(diffs))
    assert (test.estimate.low, test.estimate.high) == (pytest.approx(low), pytest.approx(high))
    assert test.p_value == pytest.approx(sps.wilcoxon(diffs).pvalue)
    # Exact signed-rank null, n = 6, one negative difference of rank 1: p = 2 * 2/64.
    assert test.p_value == pytest.approx(4 / 64)
    assert test.note == ""


def test_paired_comparison_uses_only_seeds_with_both_values() -> None:
    test = paired_comparison([0.1, None, 0.3, 0.2], [0.2, 0.5, None, 0.4])
    assert test.differences == pytest.approx((0.1, 0.2))
    assert test.estimate.n == 2


def test_paired_comparison_reports_why_it_cannot_test() -> None:
    zero = paired_comparison([0.2, 0.4, 0.6], [0.2, 0.4, 0.6])
    assert zero.p_value is None and "all differences are zero" in zero.note
    assert zero.estimate.mean == 0.0
    single = paired_comparison([0.2], [0.3])
    assert single.p_value is None and single.estimate.low is None
    assert "at least 2" in single.note
    empty = paired_comparison([], [])
    assert empty.estimate.mean is None and empty.p_value is None
    with pytest.raises(ValueError, match="equal lengths"):
        paired_comparison([0.1], [0.1, 0.2])


def test_bootstrap_interval_from_ten_seeds_seeded_and_near_a_plain_percentile_bootstrap(
) -> None:
    import numpy as np

    from experiments.stats.intervals import bootstrap_ci

    diffs = [0.05, -0.02, 0.11, 0.08, 0.0, 0.03, 0.14, -0.05, 0.07, 0.02, 0.09, 0.04]
    assert bootstrap_ci(diffs[:9]) is None  # too few seeds
    low, high = bootstrap_ci(diffs)  # type: ignore[misc]
    assert bootstrap_ci(diffs) == (low, high)  # seeded: the same bytes in every report
    rng = np.random.default_rng(123)
    means = rng.choice(diffs, size=(200_000, len(diffs))).mean(axis=1)
    assert low == pytest.approx(np.percentile(means, 2.5), abs=0.004)
    assert high == pytest.approx(np.percentile(means, 97.5), abs=0.004)
    assert low < sum(diffs) / len(diffs) < high


def test_probability_of_improvement_counts_ties_half() -> None:
    from experiments.stats.intervals import probability_of_improvement

    ps = [0.3, 0.5, 0.4, 0.2]
    bn = [0.4, 0.5, 0.1, 0.2]  # better, tie, worse, tie
    assert probability_of_improvement(ps, bn) == 0.5
    assert probability_of_improvement([0.1], [0.2]) == 1.0
    assert probability_of_improvement([], []) is None
    test = paired_comparison([0.1, None, *ps], [0.0, 0.9, *bn])  # seed 1 has no pair
    assert test.p_improvement == pytest.approx(2 / 5) and test.bootstrap is None
