"""agents.stats: the interquartile mean and its stratified bootstrap interval, against hand values."""

from __future__ import annotations

import numpy as np
import pytest

from agents.stats import bootstrap_ci, iqm


def test_iqm_drops_a_quarter_from_each_end():
    assert iqm([5, 1, 4, 2, 3]) == pytest.approx(3.0)  # n = 5: drop 1 each end -> mean(2, 3, 4)
    assert iqm([0, 10, 20, 30, 40, 50, 60, 100]) == pytest.approx(35.0)  # n = 8: drop 2 -> mean(20..50)
    assert iqm([1.0, 1.0, 1.0]) == 1.0  # n = 3: nothing dropped
    assert iqm([0.0, 0.0, 1.0, 1.0, 100.0]) == pytest.approx(2.0 / 3.0)  # an outlier does not move it
    with pytest.raises(ValueError):
        iqm([])


def test_bootstrap_interval_contains_the_statistic_and_collapses_without_spread():
    est, lo, hi = bootstrap_ci([0.9, 0.95, 1.0, 1.0, 0.85], n_resamples=500)
    assert lo <= est <= hi and 0.85 <= lo and hi <= 1.0
    assert bootstrap_ci([0.7] * 5, n_resamples=100) == pytest.approx((0.7, 0.7, 0.7))


def test_stratified_resamples_within_each_task():
    """Two tasks, each constant: every stratified resample pools 3 of each, so the IQM never moves."""
    est, lo, hi = bootstrap_ci({"a": [0.0, 0.0, 0.0], "b": [1.0, 1.0, 1.0]}, n_resamples=300)
    assert est == lo == hi == pytest.approx(iqm([0, 0, 0, 1, 1, 1]))
    # unstratified, the same six values resample into other mixes and the interval opens
    _, lo2, hi2 = bootstrap_ci([0.0, 0.0, 0.0, 1.0, 1.0, 1.0], n_resamples=300)
    assert lo2 < est < hi2
    rng_a = bootstrap_ci([0.1, 0.5, 0.9, 0.3, 0.7], seed=1)
    assert rng_a == bootstrap_ci([0.1, 0.5, 0.9, 0.3, 0.7], seed=1)  # seeded: reproducible
    assert np.isfinite(rng_a).all()
