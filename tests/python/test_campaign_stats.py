"""Campaign statistics against independent software (scipy) and against
their definitions: Wilson's interval, bootstrap intervals (coverage and
agreement with scipy.stats.bootstrap), paired win counts, success rate."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats as sps

from osampc.campaign import stats


@pytest.mark.parametrize("n", [1, 7, 50, 1000, 10_000])
def test_wilson_equals_scipy(n):
    for k in sorted({0, 1, n // 3, n // 2, n - 1, n}):
        if not 0 <= k <= n:
            continue
        ref = sps.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        lo, hi = stats.wilson_interval(k, n)
        assert lo == pytest.approx(ref.low, abs=1e-12)
        assert hi == pytest.approx(ref.high, abs=1e-12)


def test_distribution_point_estimates_are_numpys():
    rng = np.random.default_rng(1)
    v = rng.lognormal(size=2001)
    v[::100] = np.nan  # non-finite values are left out
    d = stats.distribution(v, stats.Resamples(v.size, np.random.default_rng(2), 200))
    f = v[np.isfinite(v)]
    assert d["n"] == f.size
    assert d["mean"]["value"] == pytest.approx(f.mean(), rel=1e-15)
    for p in stats.PERCENTILES:
        assert d[f"p{p}"]["value"] == pytest.approx(np.percentile(f, p), rel=1e-15)
        lo, hi = d[f"p{p}"]["ci95"]
        assert lo <= d[f"p{p}"]["value"] <= hi


def test_bootstrap_interval_agrees_with_scipy():
    rng = np.random.default_rng(3)
    v = rng.gamma(2.0, size=500)
    ours = stats.distribution(v, stats.Resamples(v.size, np.random.default_rng(4), 4000))
    for key, fn in (("mean", np.mean), ("p50", np.median), ("p95", lambda x, axis: np.percentile(x, 95, axis=axis))):
        ref = sps.bootstrap((v,), fn, n_resamples=4000, method="percentile", confidence_level=0.95,
                            random_state=np.random.default_rng(5)).confidence_interval
        width = ref.high - ref.low
        lo, hi = ours[key]["ci95"]
        # two independent sets of resamples: the ends agree to a tenth of the width
        assert abs(lo - ref.low) < 0.1 * width and abs(hi - ref.high) < 0.1 * width, (key, lo, hi, ref)


def test_bootstrap_mean_interval_covers_the_true_mean():
    """Over 300 samples of 200 normals the 95 % interval of the mean covers the
    true mean in a fraction inside the 99.9 % binomial band around 0.95."""
    rng = np.random.default_rng(6)
    covered = 0
    reps = 300
    for _ in range(reps):
        v = rng.normal(1.0, 2.0, size=200)
        lo, hi = stats.distribution(v, stats.Resamples(v.size, rng, 400))["mean"]["ci95"]
        covered += lo <= 1.0 <= hi
    band = sps.binom.interval(0.999, reps, 0.95)
    assert band[0] <= covered <= band[1], covered


def test_paired_counts_and_shift():
    rng = np.random.default_rng(7)
    ref = rng.normal(size=3000)                       # signed errors: compared by magnitude
    ctl = np.sign(ref) * np.maximum(np.abs(ref) - 0.2, 0) + 0.01 * rng.normal(size=3000)
    ctl[:10] = -ref[:10]                              # ten ties (same magnitude)
    ref[10] = np.nan                                  # one pair left out
    p = stats.paired(ctl, ref, stats.Resamples(ref.size, np.random.default_rng(8), 500))
    d = np.abs(ctl) - np.abs(ref)
    d = d[np.isfinite(d)]
    assert p["n_pairs"] == d.size == 2999
    w = p["win_rate"]
    assert (w["wins"], w["losses"], w["ties"]) == (int(np.sum(d < 0)), int(np.sum(d > 0)), 10)
    assert w["value"] == pytest.approx(w["wins"] / (w["wins"] + w["losses"]))
    assert w["ci95"][0] > 0.5
    lo, hi = p["median_difference"]["ci95"]
    assert p["median_difference"]["value"] == pytest.approx(np.median(d), rel=1e-15)
    assert lo <= np.median(d) <= hi < 0


def test_success_rate():
    s = stats.success([True] * 97 + [False] * 3)
    assert (s["delivered"], s["n"], s["rate"]) == (97, 100, 0.97)
    lo, hi = stats.wilson_interval(97, 100)
    assert s["ci95"] == [lo, hi]


def test_exact_quantile_interval_equals_brute_force_bootstrap():
    """The exact interval of an order statistic against 40,000 materialised
    resamples: the ends land on the same sorted values, give or take one rank."""
    rng = np.random.default_rng(9)
    v = np.sort(rng.standard_t(3, size=201))
    for p in (0.05, 0.5, 0.95, 0.99):
        r = int(round(200 * p))
        idx = rng.integers(0, v.size, size=(40_000, v.size))
        boot = np.sort(v[idx], axis=1)[:, r]
        lo_ref, hi_ref = np.quantile(boot, [0.025, 0.975], method="inverted_cdf")
        lo, hi = stats.quantile_interval(v, p)
        rank = lambda x: int(np.searchsorted(v, x))  # noqa: E731
        assert abs(rank(lo) - rank(lo_ref)) <= 1 and abs(rank(hi) - rank(hi_ref)) <= 1, (p, lo, lo_ref, hi, hi_ref)


def test_median_interval_covers_the_true_median():
    rng = np.random.default_rng(12)
    reps, covered = 400, 0
    for _ in range(reps):
        lo, hi = stats.quantile_interval(np.sort(rng.normal(1.0, 2.0, size=150)), 0.5)
        covered += lo <= 1.0 <= hi
    band = sps.binom.interval(0.999, reps, 0.95)
    assert band[0] <= covered <= reps, covered   # the order-statistic interval may over-cover
