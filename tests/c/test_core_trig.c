/* The OSA tick's own sin, cos and arcsin (core/src/trig.h) against libm. The kernels on
 * their ranges (|x| <= pi/4; |x| < 1/2 for arcsin) within 1 ulp of libm's value; the tick's
 * functions over every argument: the kernel inside the range, libm's own value outside it,
 * NaN where libm gives NaN, and the sign of a zero. Float builds: the tick's functions are
 * libm's float ones (checked equal). The measured maxima are printed. */
#include <stdint.h>
#include <string.h>
#include "check.h"
#include "ulp.h"
#include "../../core/src/trig.h"

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* x in [-hi, hi]: half uniform, half log-spaced from 1e-300 (the small angles of hover). */
static double argument(double hi, long k)
{
    const double u = uniform01();
    if (k & 1) return hi * (2.0 * u - 1.0);
    return (u < 0.5 ? -1.0 : 1.0) * exp(log(1e-300) + (log(hi) - log(1e-300)) * uniform01());
}

static void kernels_within_1_ulp_of_libm(void)
{
    double ws = 0.0, wc = 0.0, wa = 0.0;
    long k;
    for (k = 0; k < 4000000; k++) {
        const double x = argument(OSA_TRIG_PIO4, k), a = argument(0.5, k);
        ws = fmax(ws, ulps(osa_trig_kernel_sin(x, 0.0), sin(x)));
        wc = fmax(wc, ulps(osa_trig_kernel_cos(x, 0.0), cos(x)));
        if (a > -0.5 && a < 0.5) wa = fmax(wa, ulps(osa_trig_kernel_asin(a), asin(a)));
    }
    printf("  kernels: sin on [-pi/4, pi/4] %.3f ulp, cos %.3f, asin on (-1/2, 1/2) %.3f\n", ws, wc,
           wa);
    CHECK(ws <= 1.0 && wc <= 1.0 && wa <= 1.0, "sin %.3f, cos %.3f, asin %.3f ulp", ws, wc, wa);
}

/* Exact where libm is: the zeros keep their sign, tiny arguments are their own sine and
 * arcsine, cos 0 = 1. */
static void kernels_exact_at_zero_and_tiny(void)
{
    const double tiny[] = { 0.0, -0.0, 1e-200, -3e-310, 0x1p-27, -0x1p-30 };
    size_t i;
    for (i = 0; i < sizeof tiny / sizeof tiny[0]; i++) {
        const double x = tiny[i];
        CHECK(same_bits(osa_trig_kernel_sin(x, 0.0), x), "sin(%g) = %.17g", x,
              osa_trig_kernel_sin(x, 0.0));
        CHECK(same_bits(osa_trig_kernel_asin(x), x), "asin(%g) = %.17g", x,
              osa_trig_kernel_asin(x));
        CHECK(osa_trig_kernel_cos(x, 0.0) == 1.0, "cos(%g) = %.17g", x,
              osa_trig_kernel_cos(x, 0.0));
    }
}

/* The tick's functions: the kernel's bits inside its range, libm's outside (and for NaN and
 * the infinities), over angles of any size and arcsines of [-1.5, 1.5]. */
static void tick_functions_are_kernel_or_libm(void)
{
    const double special[] = { NAN,
                               INFINITY,
                               -INFINITY,
                               1.0,
                               -1.0,
                               0.5,
                               -0.5,
                               OSA_TRIG_PIO4,
                               -OSA_TRIG_PIO4,
                               nextafter(OSA_TRIG_PIO4, 1.0),
                               1e300 };
    long k, wrong = 0, n = 0;
    double worst = 0.0;
    for (k = 0; k < 2000000 + (long)(sizeof special / sizeof special[0]); k++) {
        const double x = k < 2000000 ? argument((k & 2) ? 1e3 : 3.2, k) : special[k - 2000000];
        const double a = k < 2000000 ? 1.5 * (2.0 * uniform01() - 1.0) : special[k - 2000000];
        osa_real s, c;
        const osa_real cx = osa_trig_cos((osa_real)x), ax = osa_trig_asin((osa_real)a);
        osa_trig_sincos((osa_real)x, &s, &c);
#ifdef OSA_SINGLE
        wrong += !(same_bits(s, sinf((float)x)) && same_bits(c, cosf((float)x)) &&
                   same_bits(cx, cosf((float)x)) &&
                   (same_bits(ax, asinf((float)a)) || (isnan(ax) && isnan(asinf((float)a)))));
#else
        {
            const int in = fabs(x) <= OSA_TRIG_PIO4, a_in = fabs(a) < 0.5;
            const double es = in ? osa_trig_kernel_sin(x, 0.0) : sin(x);
            const double ec = in ? osa_trig_kernel_cos(x, 0.0) : cos(x);
            const double ea = a_in ? osa_trig_kernel_asin(a) : asin(a);
            wrong += !((same_bits(s, es) || (isnan(s) && isnan(es))) &&
                       (same_bits(c, ec) || (isnan(c) && isnan(ec))) && same_bits(cx, c) &&
                       (same_bits(ax, ea) || (isnan(ax) && isnan(ea))));
            if (isfinite(x)) worst = fmax(worst, fmax(ulps(s, sin(x)), ulps(c, cos(x))));
            if (fabs(a) <= 1.0) worst = fmax(worst, ulps(ax, asin(a)));
            n += in + a_in;
        }
#endif
    }
    printf("  tick functions: %ld of the arguments on a kernel, worst %.3f ulp from libm\n", n,
           worst);
    CHECK(wrong == 0, "%ld values are neither the kernel's nor libm's", wrong);
    CHECK(worst <= 1.0, "%.3f ulp", worst);
    CHECK(isnan(osa_trig_asin(OSA_R(1.5))) && isnan(osa_trig_cos((osa_real)NAN)), "NaN expected");
}

static const check_case cases[] = {
    CASE(kernels_within_1_ulp_of_libm),
    CASE(kernels_exact_at_zero_and_tiny),
    CASE(tick_functions_are_kernel_or_libm),
};

int main(void) { return check_run("test_core_trig", cases, CHECK_NCASES(cases)); }
