/* The reference filter's discretisation against the continuous solution
 * (model.md §2d): r'' = w^2 (u - r) - 2 zeta w r' with u held over the tick.
 * The reference solution is computed here independently, by the eigen
 * decomposition in long double complex arithmetic (distinct roots) or the
 * repeated-root formula (zeta = 1), so it shares no code with the filter. */
#include <complex.h>
#include "check.h"
#include "osampc/ref_filter.h"

#ifdef OSA_SINGLE
#define ROUND 64 * 1.1920929e-7
#else
#define ROUND 64 * 2.220446049250313e-16
#endif

/* e(t), e'(t) of e'' + 2 zeta w e' + w^2 e = 0 from e(0) = e0, e'(0) = v0. */
static void continuous(long double zeta, long double w, long double t, long double e0,
                       long double v0, long double *e, long double *v)
{
    if (zeta == 1.0L) {
        long double E = expl(-w * t);
        *e = (e0 + (v0 + w * e0) * t) * E;
        *v = (v0 - w * (v0 + w * e0) * t) * E;
        return;
    }
    {
        long double complex d = csqrtl((long double complex)(zeta * zeta - 1.0L));
        long double complex l1 = w * (-zeta + d), l2 = w * (-zeta - d);
        /* e = c1 e^(l1 t) + c2 e^(l2 t), c1 + c2 = e0, l1 c1 + l2 c2 = v0 */
        long double complex c1 = (v0 - l2 * e0) / (l1 - l2), c2 = e0 - c1;
        long double complex x1 = cexpl(l1 * t), x2 = cexpl(l2 * t);
        *e = creall(c1 * x1 + c2 * x2);
        *v = creall(l1 * c1 * x1 + l2 * c2 * x2);
    }
}

static const double zetas[] = { 0.05, 0.3, 0.7071, 0.999999, 1.0, 1.000001, 1.5, 5.0 };
static const double dts[] = { 1e-3, 1e-2 };

/* One step from a generic state, w dt over eight decades. */
static void one_step_equals_the_continuous_solution(void)
{
    double worst = 0;
    int iz, id, k;
    for (iz = 0; iz < (int)(sizeof zetas / sizeof zetas[0]); iz++)
        for (id = 0; id < 2; id++)
            for (k = -40; k <= 40; k++) {
                double w = pow(10.0, k / 10.0) / dts[id], dt = dts[id];
                double e0 = 0.37, v0 = -1.3 * (w < 1 ? 1 : w) * 0.1, u = 2.0;
                long double e, v;
                osa_ref_filter f;
                double err_e, err_v, scale_e, scale_v;
                osa_ref_filter_init(&f, (osa_real)zetas[iz], (osa_real)w, (osa_real)(u + e0));
                f.rate = (osa_real)v0;
                /* the state as stored, so the comparison sees only the step's error */
                e0 = (double)f.value - u;
                v0 = (double)f.rate;
                osa_ref_filter_step(&f, (osa_real)u, (osa_real)dt);
                continuous(zetas[iz], (long double)(osa_real)w, (long double)(osa_real)dt, e0, v0,
                           &e, &v);
                /* round-off of the state itself: |e0| + |v0|/w, and the rate's w|e0| + |v0| */
                scale_e = fabs(e0) + fabs(v0) / w + fabs(u);
                scale_v = w * fabs(e0) + fabs(v0);
                err_e = fabs((double)f.value - (u + (double)e)) / scale_e;
                err_v = fabs((double)f.rate - (double)v) / scale_v;
                if (err_e > worst) worst = err_e;
                if (err_v > worst) worst = err_v;
                CHECK(err_e <= ROUND && err_v <= ROUND,
                      "zeta %g, w dt %g: value error %.3g, rate error %.3g (relative to the state)",
                      zetas[iz], w * dt, err_e, err_v);
            }
    printf("worst error of one step over w dt in [1e-4, 1e4]: %.3g of the state's scale\n", worst);
}

/* Exactness: n steps of dt/n equal one step of dt (one RK4 step does not). */
static void steps_compose(void)
{
    int iz;
    for (iz = 0; iz < (int)(sizeof zetas / sizeof zetas[0]); iz++) {
        osa_ref_filter a, b;
        int n;
        osa_ref_filter_init(&a, (osa_real)zetas[iz], OSA_R(40.0), OSA_R(0.0));
        b = a;
        osa_ref_filter_step(&a, OSA_R(1.0), OSA_R(0.05));
        for (n = 0; n < 50; n++) osa_ref_filter_step(&b, OSA_R(1.0), OSA_R(0.001));
        CHECK_NEAR(a.value, b.value, 50 * ROUND, "semigroup: value");
        CHECK_NEAR(a.rate, b.rate, 50 * ROUND * 40, "semigroup: rate");
    }
}

/* Any omega the scenario schema allows (up to 1000 rad/s) passes a step with
 * zeta >= 1 without overshoot, at 100 Hz and 1 kHz, and is where the continuous
 * filter is after 20 s; RK4 diverged above 278 rad/s. */
static void steps_pass_without_overshoot(void)
{
    int id;
    {
        static const double omegas[] = { 0.5, 2.0, 100.0, 278.0, 290.0, 1000.0 };
        static const double zs[] = { 1.0, 1.2, 3.0 };
        int io, jz;
        for (io = 0; io < 6; io++)
            for (jz = 0; jz < 3; jz++)
                for (id = 0; id < 2; id++) {
                    osa_ref_filter f;
                    double peak = 0;
                    int n;
                    osa_ref_filter_init(&f, (osa_real)zs[jz], (osa_real)omegas[io], OSA_R(0.0));
                    for (n = 0; n < 20000 && n * dts[id] < 20.0; n++) {
                        osa_ref_filter_step(&f, OSA_R(0.1), (osa_real)dts[id]);
                        if ((double)f.value > peak) peak = (double)f.value;
                        CHECK(isfinite((double)f.value) && isfinite((double)f.rate), "finite");
                    }
                    CHECK(peak <= 0.1 * (1 + ROUND), "w %g zeta %g dt %g: peak %.17g > 0.1",
                          omegas[io], zs[jz], dts[id], peak);
                    {
                        long double e, v;
                        continuous(zs[jz], (long double)(osa_real)omegas[io],
                                   n * (long double)(osa_real)dts[id], -0.1L, 0.0L, &e, &v);
                        CHECK(fabs((double)f.value - (0.1 + (double)e)) <= 0.1 * 100 * ROUND,
                              "w %g zeta %g dt %g: after %d steps %.17g, continuous %.17g",
                              omegas[io], zs[jz], dts[id], n, (double)f.value, 0.1 + (double)e);
                    }
                }
    }
}

static const check_case cases[] = {
    CASE(one_step_equals_the_continuous_solution),
    CASE(steps_compose),
    CASE(steps_pass_without_overshoot),
};

int main(void) { return check_run("test_core_ref_filter", cases, CHECK_NCASES(cases)); }
