"""Trend fits against closed forms and numpy's polyfit."""

import numpy as np
import pytest

from experiments.trends import fit_trend, loglog_slope, relative_trend


def test_exact_line_has_a_zero_width_interval():
    x = np.arange(3, 11, dtype=float)
    t = fit_trend(x, 2.0 * x + 1.0)
    assert t.value == pytest.approx(2.0)
    assert t.ci_high - t.ci_low == pytest.approx(0.0, abs=1e-9)


def test_slope_matches_polyfit_and_interval_covers_the_truth():
    rng = np.random.default_rng(3)
    x = np.repeat(np.arange(3, 11, dtype=float), 5)
    y = 0.5 * x + rng.normal(0, 0.2, x.size)
    t = fit_trend(x, y)
    assert t.value == pytest.approx(np.polyfit(x, y, 1)[0], rel=1e-12)
    assert t.ci_low < 0.5 < t.ci_high and t.n == 40


def test_relative_trend_and_power_law():
    x = np.array([10.0, 20.0, 50.0, 100.0])
    flat = relative_trend(x, [5.0, 5.0, 5.0, 5.0])
    assert flat.value == pytest.approx(0.0) and flat.ci_low == pytest.approx(0.0)
    rising = relative_trend(x, 1.0 + 0.01 * x)  # from 1.1 to 2.0: +0.9 over a mean 1.45
    assert rising.value == pytest.approx(0.9 / 1.45)
    assert loglog_slope(x, 3.0 * x**1.5).value == pytest.approx(1.5)


def test_too_few_points_is_an_error():
    with pytest.raises(ValueError, match="at least three points"):
        fit_trend([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="two distinct x"):
        fit_trend([1.0, 1.0, 1.0], [1.0, 2.0, 3.0])
