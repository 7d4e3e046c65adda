/* Seeded Gaussian numbers and chi-square quantiles for the statistical C
 * tests (consistency of the estimators, NEES / NIS bands). */
#ifndef OSAMPC_TEST_STATS_H
#define OSAMPC_TEST_STATS_H

#include <math.h>

/* splitmix64 + Box-Muller */
typedef struct {
    unsigned long long s;
    int has_spare;
    double spare;
} rng;

static unsigned long long mix64(unsigned long long z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* The seed is hashed: consecutive seeds must not give shifted copies of one
 * stream (the runs of the consistency test must be independent). */
static void rng_seed(rng *r, unsigned long long seed)
{
    r->s = mix64(mix64(seed) + 0x632BE59BD9B4E019ULL);
    r->has_spare = 0;
}

static double rng_uniform(rng *r)
{
    unsigned long long z = mix64(r->s += 0x9E3779B97F4A7C15ULL);
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0; /* (0, 1) */
}

static double rng_normal(rng *r)
{
    double u, v, rad;
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    u = rng_uniform(r);
    v = rng_uniform(r);
    rad = sqrt(-2.0 * log(u));
    r->spare = rad * sin(6.283185307179586 * v);
    r->has_spare = 1;
    return rad * cos(6.283185307179586 * v);
}

/* Regularised lower incomplete gamma P(a, x): series for x < a + 1, Lentz's
 * continued fraction for Q = 1 - P otherwise (Numerical Recipes 6.2). */
static double gamma_p(double a, double x)
{
    double gln = lgamma(a);
    int n;
    if (x <= 0.0) return 0.0;
    if (x < a + 1.0) {
        double ap = a, sum = 1.0 / a, del = sum;
        for (n = 0; n < 10000; n++) {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if (fabs(del) < fabs(sum) * 1e-15) break;
        }
        return sum * exp(-x + a * log(x) - gln);
    } else {
        double b = x + 1.0 - a, c = 1e300, d = 1.0 / b, h = d, an, del;
        for (n = 1; n < 10000; n++) {
            an = -n * (n - a);
            b += 2.0;
            d = an * d + b;
            if (fabs(d) < 1e-300) d = 1e-300;
            c = b + an / c;
            if (fabs(c) < 1e-300) c = 1e-300;
            d = 1.0 / d;
            del = d * c;
            h *= del;
            if (fabs(del - 1.0) < 1e-15) break;
        }
        return 1.0 - exp(-x + a * log(x) - gln) * h;
    }
}

/* The p-quantile of chi-square with k degrees of freedom, by bisection on
 * its CDF P(k/2, x/2). */
static double chi2_quantile(double p, double k)
{
    double lo = 0.0, hi = k + 20.0 * sqrt(2.0 * k) + 100.0;
    int it;
    for (it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (gamma_p(0.5 * k, 0.5 * mid) < p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

#endif
