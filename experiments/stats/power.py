"""How many seeds a pre-registered paired comparison needs (issue 15): the power of the
two-sided paired t-test at a true difference of +Δ, and of TOST's equivalence at a true
difference of 0, both at a given level (the Bonferroni level α/m, a lower bound for Holm's
power); computed exactly (noncentral t; an integral over the sample SD), never simulated."""

from __future__ import annotations

import math

# scipy is imported inside the functions that use it: it takes ~0.6 s, and commands import
# this module at their start, long before (or without ever) computing a statistic.

__all__ = ["power_helps", "power_no_effect", "seeds_needed"]


def power_helps(n: int, sd: float, delta: float, level: float) -> float:
    """P(the two-sided paired t-test at ``level`` rejects) when the true mean difference is
    ``delta`` and the per-seed SD ``sd``, with ``n`` seeds.

    >>> round(power_helps(20, 0.05, 0.05, 0.05), 3)
    0.989
    """
    from scipy import stats as sps
    df = n - 1
    nc = abs(delta) / (sd / math.sqrt(n))  # the power is symmetric in the sign of delta
    crit = float(sps.t.ppf(1 - level / 2, df))
    right = float(sps.nct.sf(crit, df, nc))
    # Rejections on the wrong side: P(T < -crit), below P(Z < -nc). scipy's noncentral t
    # returns nan that far in its lower tail (n = 5, nc = 9), where the value is ~0; the
    # right side, never that far out at the levels used, keeps its exact value.
    wrong = float(sps.nct.cdf(-crit, df, nc))
    if not math.isfinite(wrong):
        wrong = 0.0
    if not math.isfinite(right):  # beyond anything seen: the normal limit
        right = float(sps.norm.sf(crit - nc))
    return right + wrong


def power_no_effect(n: int, sd: float, delta: float, level: float) -> float:
    """P(TOST at ``level`` shows equivalence within ±``delta``) when the true difference is
    0: P(|mean| < delta - t_crit * S / sqrt(n)), integrated over the sample SD S.

    >>> round(power_no_effect(20, 0.05, 0.05, 0.05), 3)
    0.992
    """
    from scipy import integrate
    from scipy import stats as sps
    df = n - 1
    crit = float(sps.t.ppf(1 - level, df))
    se = sd / math.sqrt(n)

    def given_s(s: float) -> float:
        margin = delta - crit * s / math.sqrt(n)
        if margin <= 0:
            return 0.0
        density = sps.chi2.pdf(df * s * s / (sd * sd), df) * 2 * df * s / (sd * sd)
        return float((2 * sps.norm.cdf(margin / se) - 1) * density)

    s_max = delta * math.sqrt(n) / crit  # beyond it the margin is negative
    value, _ = integrate.quad(given_s, 0.0, s_max, limit=200)
    return float(value)


def seeds_needed(sd: float, delta: float, level: float, power: float = 0.8,
                 at_least: int = 2) -> tuple[int, int]:
    """The smallest numbers of seeds (>= ``at_least``) giving ``power`` for "helps" at +delta
    and for "no effect" at 0.

    >>> seeds_needed(0.05, 0.05, 0.05 / 6)
    (16, 17)
    """
    def first(fn: object) -> int:
        n = max(at_least, 2)
        while fn(n, sd, delta, level) < power:  # type: ignore[operator]
            n += 1
        return n

    return first(power_helps), first(power_no_effect)
