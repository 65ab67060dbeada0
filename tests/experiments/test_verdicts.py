"""The pre-registered family test and the seed count, each against an independent oracle:
scipy's own one-sample and one-sided t-tests, a Monte Carlo of the power, hand-worked Holm."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from experiments.stats.power import power_helps, power_no_effect, seeds_needed
from experiments.stats.verdicts import Member, holm, judge_family, paired_t, tost_p


def test_holm_by_hand() -> None:
    # Sorted 0.01, 0.02, 0.04, 0.30: times 4, 3, 2, 1 = 0.04, 0.06, 0.08, 0.30.
    assert holm([0.30, 0.04, 0.01, 0.02]) == pytest.approx([0.30, 0.08, 0.04, 0.06])
    assert holm([0.5, 0.9]) == [1.0, 1.0]  # capped at 1, never decreasing


def test_paired_t_and_tost_agree_with_scipy() -> None:
    rng = np.random.default_rng(3)
    d = list(rng.normal(0.01, 0.03, 25))
    t = paired_t(d)
    assert t.p == pytest.approx(stats.ttest_1samp(d, 0.0).pvalue, rel=1e-12)
    ci = stats.ttest_1samp(d, 0.0).confidence_interval(0.95)
    assert t.ci95 == pytest.approx((ci.low, ci.high), rel=1e-12)
    lower = stats.ttest_1samp(d, -0.05, alternative="greater").pvalue
    upper = stats.ttest_1samp(d, 0.05, alternative="less").pvalue
    assert tost_p(d, 0.05) == pytest.approx(max(lower, upper), rel=1e-12)


def _simulated(n: int, sd: float, mean: float, level: float, what: str) -> float:
    rng = np.random.default_rng(7)
    x = rng.normal(mean, sd, (100_000, n))
    mu, se = x.mean(1), x.std(1, ddof=1) / math.sqrt(n)
    if what == "helps":
        return float(np.mean(np.abs(mu / se) > stats.t.ppf(1 - level / 2, n - 1)))
    c = stats.t.ppf(1 - level, n - 1)
    return float(np.mean((mu - c * se > -0.05) & (mu + c * se < 0.05)))


@pytest.mark.parametrize(("n", "sd"), [(3, 0.0097), (3, 0.0063), (4, 0.02), (5, 0.0124),
                                       (10, 0.05), (30, 0.1), (68, 0.109)])
def test_power_matches_a_simulation(n: int, sd: float) -> None:
    level = 0.05 / 6
    assert power_helps(n, sd, 0.05, level) == pytest.approx(
        _simulated(n, sd, 0.05, level, "helps"), abs=0.006)
    assert power_no_effect(n, sd, 0.05, level) == pytest.approx(
        _simulated(n, sd, 0.0, level, "tost"), abs=0.006)


def test_seeds_needed_is_the_first_n_with_the_power() -> None:
    helps, no_effect = seeds_needed(0.1, 0.05, 0.05 / 6)
    assert power_helps(helps, 0.1, 0.05, 0.05 / 6) >= 0.8 > power_helps(helps - 1, 0.1, 0.05,
                                                                         0.05 / 6)
    assert power_no_effect(no_effect, 0.1, 0.05, 0.05 / 6) >= 0.8 > power_no_effect(
        no_effect - 1, 0.1, 0.05, 0.05 / 6)


def test_verdicts_in_their_order() -> None:
    big = (0.10, 0.12, 0.09, 0.11, 0.10, 0.13, 0.08, 0.12)
    small = tuple(0.004 + 0.001 * (i % 3) for i in range(8))  # real but inside ±0.05
    flat = (0.001, -0.002, 0.0, 0.002, -0.001, 0.001, -0.001, 0.0)
    noisy = (0.3, -0.2, 0.25, -0.3, 0.1, -0.15, 0.2, -0.1)
    members = [Member("big", big), Member("small", small), Member("flat", flat),
               Member("noisy", noisy), Member("worse", tuple(-d for d in big))]
    verdicts = {v.member.name: v.verdict for v in judge_family(members)}
    assert verdicts == {"big": "helps", "small": "helps, negligibly", "flat": "no effect",
                        "noisy": "inconclusive", "worse": "harms"}


@pytest.mark.parametrize("n", [3, 4, 5, 7, 10, 20, 50, 100])
@pytest.mark.parametrize("sd", [0.0063, 0.0097, 0.0124, 0.03, 0.06, 0.11])
def test_power_agrees_with_statsmodels(n: int, sd: float) -> None:
    """statsmodels' TTestPower wherever it gives a number (its noncentral t is scipy's, and
    gives nan far in the lower tail as ours did: there the simulation above decides)."""
    from statsmodels.stats.power import TTestPower

    level = 0.05 / 6
    theirs = TTestPower().power(effect_size=0.05 / sd, nobs=n, alpha=level,
                                alternative="two-sided")
    if math.isfinite(theirs):
        assert power_helps(n, sd, 0.05, level) == pytest.approx(theirs, abs=0.005)


def test_seeds_needed_at_small_sds() -> None:
    # At these SDs three seeds give 0.79-0.71 power for "helps": four are needed.
    for sd in (0.0063, 0.0067, 0.0071):
        assert seeds_needed(sd, 0.05, 0.05 / 6)[0] == 4


def test_power_far_out_is_one_not_nan() -> None:
    # A noncentrality of about 34, where scipy's noncentral t gives nan: power is 1.
    assert power_helps(67, 0.0119, 0.05, 0.05 / 6) == pytest.approx(1.0)


@pytest.mark.parametrize(("csv_name", "seeds"), [("differences.csv", 67),
                                                 ("differences-2.csv", 73)])
def test_the_registered_differences_recompute_the_published_family_table(
        csv_name: str, seeds: int) -> None:
    """docs/prereg/differences.csv and differences-2.csv (the registered runs' per-seed
    differences, rounds 2 and 3) give, row for row, the family tables docs/results.md
    publishes; and each is read back as written."""
    from experiments_helpers import ROOT as root
    from experiments_helpers import load_script

    script = load_script("docs/prereg/family_table.py")
    path = script.CSV.with_name(csv_name)
    members = script.read_members(path)
    assert [len(m.differences) for m in members] == [seeds] * 6
    assert script.members_csv(members) == path.read_text()
    rows = [line for line in script.family_table(members) if line.startswith("| (")]
    published = (root / "docs" / "results.md").read_text().splitlines()
    assert len(rows) == 6 and all(row in published for row in rows)
