"""The statistics of the report: paired differences with 95 % confidence intervals, Wilson
intervals for success rates, and a three-way verdict for a claim.

Episodes are paired by task: the bench gives every method the same seed for the same scene,
entropy, noise and run, so a method's advantage is measured on the differences, task by task.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass
from typing import Sequence

MIN_PAIRS = 5  # fewer paired tasks than this: "not enough data"

# Two-sided 95 % quantiles of Student's t by degrees of freedom (standard tables); between
# the listed values the next smaller df is used (a slightly wider, conservative interval).
_T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
         9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131,
         16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086, 21: 2.080, 22: 2.074,
         23: 2.069, 24: 2.064, 25: 2.060, 26: 2.056, 27: 2.052, 28: 2.048, 29: 2.045,
         30: 2.042, 40: 2.021, 60: 2.000, 120: 1.980}
Z975 = 1.959964


def t975(df: int) -> float:
    if df < 1:
        raise ValueError("a t quantile needs at least one degree of freedom")
    if df > 120:
        return Z975
    return _T975[max(k for k in _T975 if k <= df)]


@dataclass(frozen=True)
class Interval:
    mean: float
    low: float
    high: float
    n: int

    def __str__(self) -> str:
        # two decimals, or four when everything would round to +0.00 but is not zero (a
        # millisecond difference in seconds)
        tiny = 0 < max(abs(self.mean), abs(self.low), abs(self.high)) < 0.005
        d = 4 if tiny else 2
        return f"{self.mean:+.{d}f} [{self.low:+.{d}f}, {self.high:+.{d}f}], n = {self.n}"


def mean_ci(values: Sequence[float]) -> Interval:
    """The mean and its two-sided 95 % t interval (a zero-width one for constant values)."""
    n = len(values)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    mean = statistics.fmean(values)
    if n == 1:
        return Interval(mean, -math.inf, math.inf, 1)
    half = t975(n - 1) * statistics.stdev(values) / math.sqrt(n)
    return Interval(mean, mean - half, mean + half, n)


def wilson(successes: int, n: int) -> tuple[float, float]:
    """The Wilson score interval (95 %) of a success rate."""
    if n == 0:
        return math.nan, math.nan
    p, z = successes / n, Z975
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def verdict_less(diff: Interval) -> bool | None:
    """Does "A is less than B" hold, given the paired differences A - B?  True when the whole
    95 % interval is below 0, False when it is not (no difference, or the other way), None
    with fewer than MIN_PAIRS pairs."""
    if diff.n < MIN_PAIRS:
        return None
    return diff.high < 0
