"""The study report's statistics: a proportion's Wilson interval, a mean's normal interval,
an empirical CDF."""
import math

import numpy as np

Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple:
    """(low, high): the Wilson score interval of a proportion, successes of n (nan, nan for n 0)."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def mean_interval(values, z: float = Z95) -> tuple:
    """(mean, low, high): the mean and its normal 95 % interval (the half-width 0 for one value)."""
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return math.nan, math.nan, math.nan
    half = z * x.std(ddof=1) / math.sqrt(len(x)) if len(x) > 1 else 0.0
    return float(x.mean()), float(x.mean() - half), float(x.mean() + half)


def ecdf(values) -> tuple:
    """(x sorted, F(x)): the empirical CDF's steps."""
    x = np.sort(np.asarray(values, dtype=float))
    return x, np.arange(1, len(x) + 1) / len(x)
