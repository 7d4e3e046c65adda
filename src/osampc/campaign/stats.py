"""Statistics of a campaign: every number of summary.json and report.html.

Everything is computed from the dataset alone (DIR/runs/, one row per run and
controller), so `osampc campaign-report DIR` rebuilds the same summary from
the same dataset: the bootstrap's generator is seeded from the campaign seed.

Definitions (docs/decisions.md, "Campaign statistics"):
- Percentiles are numpy's default ("linear") quantiles of the finite values.
- 95 % confidence intervals of the mean, the percentiles and the median
  paired difference are percentile-bootstrap intervals (resamples of the runs
  with replacement, the statistic recomputed on each, the 2.5 % and 97.5 %
  quantiles of those): for the mean with B = N_RESAMPLES resamples; for the
  percentiles and the median, exactly (the bootstrap distribution of an
  order statistic is binomial, quantile_interval), with no resampling error.
- Paired comparisons pair the two controllers' rows of the same run (same
  drawn parameters, same noise); a smaller magnitude is better for every
  metric (errors, effort, violations; a signed error such as the delivery
  error counts by its size). A win is a run where the controller's |value| is
  strictly below the reference's, a loss strictly above; ties (equal values)
  are left out of the win rate and counted apart. The win rate's interval is
  Wilson's score interval. The median paired difference is of |value|.
- The success rate (delivered within the scenario's tolerance) counts every
  run of the campaign, a failed run (no delivery error) as not delivered, and
  has a Wilson score interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

CONFIDENCE = 0.95
N_RESAMPLES = 2000
PERCENTILES = (5, 50, 95, 99)


@dataclass(frozen=True)
class Estimate:
    value: float
    low: float
    high: float

    def as_dict(self) -> dict:
        return {"value": self.value, "ci95": [self.low, self.high]}


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson's score interval of a binomial proportion (nan, nan for n = 0)."""
    if n <= 0:
        return math.nan, math.nan
    z = float(sps.norm.ppf(0.5 + confidence / 2))
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # at 0 or n successes the bound is exactly 0 or 1 (centre - half cancels to ~1e-17)
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


class Resamples:
    """B bootstrap resamples of n runs, as counts: counts[b, i] = how often run i
    is drawn in resample b. One set serves every controller and metric (so a
    paired difference is resampled by pairs); a resample's mean is a product
    of its counts with the values, without materialising the resample."""

    def __init__(self, n: int, rng: np.random.Generator, n_resamples: int = N_RESAMPLES):
        self.n, self.B = n, n_resamples
        idx = rng.integers(0, n, size=(n_resamples, n)) if n else np.zeros((n_resamples, 0), np.int64)
        offsets = (np.arange(n_resamples, dtype=np.int64) * n)[:, None]
        self.counts = np.bincount((idx + offsets).ravel(), minlength=n_resamples * n
                                  ).reshape(n_resamples, n).astype(np.float64)

    def means(self, values: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """The mean of the masked values each resample drew (B values)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return (self.counts @ np.where(mask, values, 0.0)) / (self.counts @ mask.astype(np.float64))


def quantile_interval(sorted_values: np.ndarray, p: float,
                      confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile-bootstrap interval of the p-quantile, computed exactly (as if
    with infinitely many resamples): the quantile's order statistic of rank r
    = round((n - 1) p) of a resample is <= s_j exactly when at least r + 1 of
    its n draws are <= s_j, so P(x*_(r) <= s_j) = P(Bin(n, c_j / n) >= r + 1)
    with c_j the number of values <= s_j."""
    s = sorted_values
    n = s.size
    r = int(round((n - 1) * p))
    c = np.searchsorted(s, s, side="right")          # values <= s_j, ties included
    cdf = sps.binom.sf(r, n, c / n)
    a = (1 - confidence) / 2
    lo = int(np.searchsorted(cdf, a, side="left"))
    hi = int(np.searchsorted(cdf, 1 - a, side="left"))
    return float(s[min(lo, n - 1)]), float(s[min(hi, n - 1)])


def _interval(boot: np.ndarray, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    a = (1 - confidence) / 2
    return float(np.nanquantile(boot, a)), float(np.nanquantile(boot, 1 - a))


def distribution(values, resamples: Resamples, confidence: float = CONFIDENCE) -> dict:
    """Mean and percentiles of the finite values, each with its bootstrap interval."""
    v = np.asarray(values, dtype=np.float64)
    mask = np.isfinite(v)
    names = ("mean",) + tuple(f"p{p}" for p in PERCENTILES)
    if not mask.any():
        return {"n": 0, **{k: Estimate(math.nan, math.nan, math.nan).as_dict() for k in names}}
    f = np.sort(v[mask])
    out = {"n": int(f.size), "mean": Estimate(float(f.mean()), *_interval(resamples.means(v, mask),
                                                                          confidence)).as_dict()}
    for p in PERCENTILES:
        out[f"p{p}"] = Estimate(float(np.percentile(f, p)), *quantile_interval(f, p / 100, confidence)).as_dict()
    return out


def paired(values, reference, resamples: Resamples, confidence: float = CONFIDENCE) -> dict:
    """A controller against the reference on the same runs (smaller |value| is
    better): median of the paired difference |controller| - |reference| with
    its bootstrap interval, and the win rate with Wilson's interval."""
    a = np.abs(np.asarray(values, dtype=np.float64))
    b = np.abs(np.asarray(reference, dtype=np.float64))
    d = a - b
    mask = np.isfinite(a) & np.isfinite(b)
    dd = d[mask]
    wins, losses = int(np.sum(dd < 0)), int(np.sum(dd > 0))
    ties = int(dd.size - wins - losses)
    decided = wins + losses
    lo, hi = wilson_interval(wins, decided, confidence)
    out = {"n_pairs": int(dd.size),
           "win_rate": {"value": wins / decided if decided else math.nan, "ci95": [lo, hi],
                        "wins": wins, "losses": losses, "ties": ties}}
    if dd.size == 0:
        out["median_difference"] = Estimate(math.nan, math.nan, math.nan).as_dict()
        return out
    out["median_difference"] = Estimate(float(np.median(dd)), *quantile_interval(np.sort(dd), 0.5,
                                                                               confidence)).as_dict()
    return out


def success(delivered, confidence: float = CONFIDENCE) -> dict:
    """Delivered-within-tolerance rate with Wilson's interval (runs with a release)."""
    d = np.asarray(delivered, dtype=bool)
    k, n = int(d.sum()), int(d.size)
    lo, hi = wilson_interval(k, n, confidence)
    return {"delivered": k, "n": n, "rate": k / n if n else math.nan, "ci95": [lo, hi]}
