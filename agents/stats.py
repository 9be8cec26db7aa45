"""Aggregate statistics of training runs across seeds, as the RL literature reports them (Agarwal et al.,
"Deep RL at the edge of the statistical precipice", 2021): the interquartile mean (IQM) and its 95 %
stratified-bootstrap confidence interval.

`iqm(x)` is the mean of the middle half of the values: with n values, `int(0.25 n)` are dropped from each
end (scipy.stats.trim_mean(x, 0.25), the rliable definition). `bootstrap_ci` resamples the runs of each
task (the strata) with replacement, computes the statistic of each resample, and returns the percentile
interval. `aggregate` and `mean_band` apply them to the results of a sweep's runs (agents/report.py):
IQM and interval per metric, and the band of a learning curve across seeds.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

N_RESAMPLES = 2000
CONFIDENCE = 0.95
BOOTSTRAP_SEED = 0  # the summaries are reproducible: the same runs give the same intervals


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


def aggregate(values: Sequence[float] | dict[str, Sequence[float]]) -> dict[str, Any]:
    """n, mean, IQM and its 95 % (stratified, if a dict task -> values) bootstrap interval."""
    strata = values if isinstance(values, dict) else {"all": list(values)}
    pooled = [float(v) for vs in strata.values() for v in vs]
    est, low, high = bootstrap_ci({k: list(v) for k, v in strata.items()}, statistic=iqm, n_resamples=N_RESAMPLES,
                                  confidence=CONFIDENCE, seed=BOOTSTRAP_SEED)
    return {"n": len(pooled), "mean": float(np.mean(pooled)), "iqm": est, "ci_low": low, "ci_high": high,
            "values": pooled}


def mean_band(curves: list[dict[str, np.ndarray]], key: str) -> dict[str, list[float]]:
    """Mean and 95 % bootstrap interval of the mean across runs, at every evaluation step of any run
    (each run linearly interpolated, and used only inside the steps it covers)."""
    grid = np.unique(np.concatenate([c["timesteps"] for c in curves]))
    out: dict[str, list[float]] = {"timesteps": [], "mean": [], "low": [], "high": [], "n": []}
    for t in grid:
        vals = [float(np.interp(t, c["timesteps"], c[key])) for c in curves
                if c["timesteps"][0] <= t <= c["timesteps"][-1] and np.isfinite(c[key]).all()]
        if not vals:
            continue
        est, low, high = bootstrap_ci(vals, statistic=np.mean, n_resamples=N_RESAMPLES // 2, confidence=CONFIDENCE,
                                      seed=BOOTSTRAP_SEED)
        for k, v in (("timesteps", float(t)), ("mean", est), ("low", low), ("high", high), ("n", len(vals))):
            out[k].append(v)
    return out
