"""Interval estimates over seeds, the field's convention for RL results (Agarwal et al., 2021,
"Deep RL at the edge of the statistical precipice"): interquartile means, bootstrap confidence
intervals stratified by method, and the probability of improvement. Used by the toy's claims
report and by ``mujoco_exp.report``.

The resampling is scipy's (``scipy.stats.bootstrap``, percentile intervals): with 2 or 3 seeds
the intervals are wide, and they are shown as they are.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
RESAMPLES = 2000


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of the scores (25% trimmed each side)."""
    return float(stats.trim_mean(np.asarray(scores, dtype=float), 0.25))


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) + P(X = Y) / 2 for a random seed of X against a random seed of Y (the
    Mann-Whitney U statistic over all pairs, divided by their number)."""
    x, y = np.asarray(x, dtype=float)[:, None], np.asarray(y, dtype=float)[None, :]
    return float(np.mean((x > y) + 0.5 * (x == y)))


def interval(
    samples: tuple[np.ndarray, ...], statistic: Callable[..., float], seed: int = 0
) -> tuple[float, float]:
    """95% percentile-bootstrap interval of ``statistic(*samples)``, each sample (a method's
    seeds) resampled on its own: stratified by method. NaN with fewer than 2 seeds in a sample."""
    if min(len(s) for s in samples) < 2:
        return float("nan"), float("nan")
    with warnings.catch_warnings():  # a constant resampled statistic is a valid, narrow interval
        warnings.simplefilter("ignore")
        result = stats.bootstrap(
            samples,
            statistic,
            vectorized=False,
            paired=False,
            n_resamples=RESAMPLES,
            confidence_level=CONFIDENCE,
            method="percentile",
            rng=np.random.default_rng(seed),
        )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def seed_interval(
    n_seeds: int, statistic: Callable[[np.ndarray], float], seed: int = 0
) -> tuple[float, float]:
    """``interval`` for a statistic of a set of seeds given by their indices (for statistics of
    whole curves, such as the first iteration at which the mean curve reaches a level)."""
    return interval((np.arange(n_seeds),), lambda idx: statistic(idx.astype(int)), seed)


def show(value: float, lo: float, hi: float, digits: int = 2) -> str:
    """``value [lo, hi]``, or the value alone where there is no interval."""
    if np.isnan(lo):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
