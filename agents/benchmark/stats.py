"""Bootstrap confidence intervals over independent scenarios (road realisations).

* :func:`mean_ci`: the mean of per-scenario paired differences (controller minus reference on the
  same road), with a BCa interval from :func:`scipy.stats.bootstrap`;
* :func:`resample_ci`: any statistic of the scenarios' indices (e.g. a gain against a passive
  front recomputed on every resample), with a percentile interval over the same seeded
  resamples.

Both are seeded (``seed``): the same data give the same interval. Non-finite values (a failed
episode) are left out and counted.
"""

from __future__ import annotations

import inspect
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

#: resamples of every interval; the seed of the benchmark's intervals
N_RESAMPLES = 2000
SEED = 12
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its ``confidence`` interval ``[lo, hi]`` over ``n`` scenarios."""

    mean: float
    lo: float
    hi: float
    n: int
    confidence: float = CONFIDENCE
    method: str = "BCa"

    @property
    def excludes_zero(self) -> bool:
        return math.isfinite(self.lo) and math.isfinite(self.hi) and (self.lo > 0 or self.hi < 0)

    def fmt(self, spec: str = "+.1f") -> str:
        """``mean [lo, hi]``, or ``n/a``."""
        if not math.isfinite(self.mean):
            return "n/a"
        if not (math.isfinite(self.lo) and math.isfinite(self.hi)):
            return f"{self.mean:{spec}} [n/a]"
        return f"{self.mean:{spec}} [{self.lo:{spec}}, {self.hi:{spec}}]"

    def as_dict(self) -> dict:
        return {"mean": self.mean, "ci_lo": self.lo, "ci_hi": self.hi, "n": self.n, "confidence": self.confidence,
                "method": self.method}


NAN = Estimate(math.nan, math.nan, math.nan, 0)


def _rng_kw() -> str:
    from scipy import stats

    return "rng" if "rng" in inspect.signature(stats.bootstrap).parameters else "random_state"


def mean_ci(values: Sequence[float], *, seed: int = SEED, n_resamples: int = N_RESAMPLES,
            confidence: float = CONFIDENCE, method: str = "BCa") -> Estimate:
    """Mean of ``values`` with a bootstrap interval (``scipy.stats.bootstrap``, BCa by default).

    One value: its mean with no interval (NaN bounds); identical values: a zero-width interval; where
    BCa is undefined (near-degenerate data, e.g. one non-zero count), the percentile interval."""
    from scipy import stats

    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return NAN
    mean = float(x.mean())
    if x.size == 1:
        return Estimate(mean, math.nan, math.nan, 1, confidence, method)
    if np.ptp(x) == 0.0:
        return Estimate(mean, mean, mean, int(x.size), confidence, method)
    for m in dict.fromkeys((method, "percentile")):  # BCa is undefined on near-degenerate data
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = stats.bootstrap((x,), np.mean, n_resamples=n_resamples, confidence_level=confidence, method=m,
                                  vectorized=True, **{_rng_kw(): np.random.default_rng(seed)})
        lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
        if math.isfinite(lo) and math.isfinite(hi):
            return Estimate(mean, lo, hi, int(x.size), confidence, m)
    return Estimate(mean, math.nan, math.nan, int(x.size), confidence, method)


def resample_indices(n: int, *, seed: int = SEED, n_resamples: int = N_RESAMPLES) -> np.ndarray:
    """``(n_resamples, n)`` indices drawn with replacement from ``range(n)``."""
    return np.random.default_rng(seed).integers(0, n, size=(n_resamples, n))


def resample_ci(statistic: Callable[[np.ndarray], float], n: int, *, seed: int = SEED,
                n_resamples: int = N_RESAMPLES, confidence: float = CONFIDENCE,
                indices: np.ndarray | None = None) -> Estimate:
    """``statistic(arange(n))`` with the percentile interval of ``statistic(idx)`` over resamples
    ``idx`` of the ``n`` scenarios (paired: one index set for every controller it compares)."""
    point = float(statistic(np.arange(n)))
    if n < 2 or not math.isfinite(point):
        return Estimate(point, math.nan, math.nan, n, confidence, "percentile")
    idx = resample_indices(n, seed=seed, n_resamples=n_resamples) if indices is None else indices
    reps = np.array([statistic(row) for row in idx], dtype=float)
    reps = reps[np.isfinite(reps)]
    if reps.size < 0.9 * idx.shape[0]:
        return Estimate(point, math.nan, math.nan, n, confidence, "percentile")
    alpha = 0.5 * (1.0 - confidence)
    lo, hi = np.quantile(reps, [alpha, 1.0 - alpha])
    return Estimate(point, float(lo), float(hi), n, confidence, "percentile")
