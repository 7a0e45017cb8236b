"""Trends with confidence intervals, for claims stated as "almost constant" or "linear".

The thesis states scaling results in words (Sec. 5.3.5: the number of SDP calls "remains almost
constant" with the number of contacts, the time per SDP "scales linearly"). A ratio of the
largest to the smallest of a few noisy medians cannot test such a statement; the least-squares
slope over every random start, with its 95 % confidence interval, can:

- ``relative_trend``: the fitted change over the whole range divided by the mean,
  ``slope * (x_max - x_min) / mean(y)``; "almost constant" means its interval lies near 0;
- ``loglog_slope``: the exponent ``b`` of ``y ~ x^b``; "linear" means its interval holds 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

__all__ = ["Trend", "fit_trend", "relative_trend", "loglog_slope"]


@dataclass(frozen=True)
class Trend:
    """A fitted slope and its two-sided confidence interval."""

    value: float
    ci_low: float
    ci_high: float
    n: int


def fit_trend(x: ArrayLike, y: ArrayLike, level: float = 0.95) -> Trend:
    """Least-squares slope of ``y`` on ``x`` with its Student-t confidence interval.

    Raises
    ------
    ValueError
        Fewer than three points or a single distinct ``x``.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3 or np.ptp(x) == 0:
        raise ValueError("a trend needs at least three points and two distinct x values")
    dx = x - x.mean()
    slope = float(dx @ (y - y.mean()) / (dx @ dx))
    resid = y - y.mean() - slope * dx
    stderr = np.sqrt(resid @ resid / (x.size - 2) / (dx @ dx))
    half = float(stats.t.ppf(0.5 + level / 2, x.size - 2) * stderr)
    return Trend(slope, slope - half, slope + half, x.size)


def relative_trend(x: ArrayLike, y: ArrayLike, level: float = 0.95) -> Trend:
    """The fitted change of ``y`` over the range of ``x``, relative to the mean of ``y``."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    t = fit_trend(x, y, level)
    scale = np.ptp(x) / np.mean(y)
    return Trend(t.value * scale, t.ci_low * scale, t.ci_high * scale, t.n)


def loglog_slope(x: ArrayLike, y: ArrayLike, level: float = 0.95) -> Trend:
    """The exponent of a power law ``y ~ x^b`` fitted in log-log coordinates."""
    return fit_trend(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), level)
