"""Aggregate statistics of training runs across seeds, as the RL literature reports them (Agarwal et al.,
"Deep RL at the edge of the statistical precipice", 2021): the interquartile mean (IQM) and its 95 %
stratified-bootstrap confidence interval.

`iqm(x)` is the mean of the middle half of the values: with n values, `int(0.25 n)` are dropped from each
end (scipy.stats.trim_mean(x, 0.25), the rliable definition). `bootstrap_ci` resamples the runs of each
task (the strata) with replacement, computes the statistic of each resample, and returns the percentile
interval.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np


def iqm(values: Sequence[float]) -> float:
    """Interquartile mean: the mean of the values left after dropping int(0.25 n) from each end."""
    x = np.sort(np.asarray(values, dtype=float).ravel())
    if x.size == 0:
        raise ValueError("iqm of no values")
    k = int(0.25 * x.size)
    return float(x[k : x.size - k].mean())


def bootstrap_ci(
    scores: dict[str, Sequence[float]] | Sequence[float],
    statistic: Callable = iqm,
    n_resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float, float]:
    """(statistic, low, high): the statistic of all runs and its percentile bootstrap interval. `scores` is a
    list of per-run values (one stratum) or a dict task -> per-run values (stratified: each task's runs
    are resampled within the task, then pooled)."""
    strata = {"all": list(scores)} if not isinstance(scores, dict) else {k: list(v) for k, v in scores.items()}
    if any(len(v) == 0 for v in strata.values()):
        raise ValueError("bootstrap_ci: a stratum has no runs")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence={confidence}: must be in (0, 1)")
    pooled = np.concatenate([np.asarray(v, dtype=float) for v in strata.values()])
    rng = np.random.default_rng(seed)
    stats = np.empty(n_resamples)
    arrays = [np.asarray(v, dtype=float) for v in strata.values()]
    for b in range(n_resamples):
        sample = np.concatenate([a[rng.integers(0, a.size, a.size)] for a in arrays])
        stats[b] = statistic(sample)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(stats, [alpha, 1.0 - alpha])
    return float(statistic(pooled)), float(low), float(high)
