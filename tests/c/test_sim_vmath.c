/* The vector path's own sin, cos and log (sim/src/vmath.h) against libm, over the ranges the
 * simulator calls them on: Euler angles and yaw (any size up to OSA_VM_TRIG_MAX), the
 * Box-Muller angle 2 pi u in (0, 2 pi], log u for u = k 2^-53 in (0, 1], and sin and cos of
 * 2 pi u reduced in u (the noise's, against a long double reference). The bound is 2 ulp of
 * the libm value (vmath.h); the measured maximum is printed. */
#include <stdint.h>
#include <string.h>
#include "check.h"
#include "ulp.h"
#include "../../sim/src/vmath.h"

static double worst_trig(double lo, double hi, long count, int log_spaced)
{
    double worst = 0.0;
    long k;
    for (k = 0; k < count; k++) {
        double u = uniform01(), x, s, c;
        x = log_spaced ? (u < 0.5 ? -1.0 : 1.0) * exp(log(lo) + (log(hi) - log(lo)) * uniform01())
                       : lo + (hi - lo) * u;
        osa_vm_sincos(x, &s, &c);
        if (ulps(s, sin(x)) > worst) worst = ulps(s, sin(x));
        if (ulps(c, cos(x)) > worst) worst = ulps(c, cos(x));
    }
    return worst;
}

static void sincos_within_2_ulp_of_libm(void)
{
    static const struct {
        const char *what;
        double lo, hi;
        int log_spaced;
    } ranges[] = {
        { "attitude [-pi, pi]", -3.14159265358979, 3.14159265358979, 0 },
        { "Box-Muller (0, 2 pi]", 0.0, 6.28318530717959, 0 },
        { "wound-up yaw [-1e3, 1e3]", -1e3, 1e3, 0 },
        { "log-spaced 1e-300 .. OSA_VM_TRIG_MAX", 1e-300, OSA_VM_TRIG_MAX, 1 },
    };
    size_t r;
    for (r = 0; r < sizeof ranges / sizeof ranges[0]; r++) {
        double w = worst_trig(ranges[r].lo, ranges[r].hi, 2000000, ranges[r].log_spaced);
        printf("  sin/cos on %-38s max %.3f ulp\n", ranges[r].what, w);
        CHECK(w <= 2.0, "sin/cos on %s: %.3f ulp", ranges[r].what, w);
    }
}

static void sincos_exact_where_libm_is(void)
{
    double s, c;
    osa_vm_sincos(0.0, &s, &c);
    CHECK(s == 0.0 && c == 1.0, "sincos(0) = (%g, %g)", s, c);
    osa_vm_sincos(-0.0, &s, &c);
    CHECK(s == 0.0 && signbit(s) && c == 1.0, "sincos(-0) = (%g, %g)", s, c);
    osa_vm_sincos(1e-200, &s, &c);
    CHECK(s == 1e-200 && c == 1.0, "sincos(1e-200) = (%g, %g)", s, c);
}

static void log_within_2_ulp_of_libm(void)
{
    double worst = 0.0;
    long k;
    for (k = 0; k < 4000000; k++) {
        /* the uniforms of rng.c, and ones crowded near 1 (the worst case of fdlibm's log) */
        double u = uniform01(), x = (k & 1) ? u : 1.0 - ldexp(u, -20), e;
        if (x <= 0.0) continue;
        e = ulps(osa_vm_log(x), log(x));
        if (e > worst) worst = e;
    }
    CHECK(osa_vm_log(1.0) == 0.0, "log(1) = %g", osa_vm_log(1.0));
    CHECK(osa_vm_log(0x1p-53) == log(0x1p-53), "log(2^-53) = %.17g", osa_vm_log(0x1p-53));
    printf("  log on (0, 1]%-35s max %.3f ulp\n", "", worst);
    CHECK(worst <= 2.0, "log: %.3f ulp", worst);
}

/* The lanes' sincos skips the reduction when no lane needs it: the same bits as
 * osa_vm_sincos lane by lane, for blocks of small angles, blocks with one reduced lane, and
 * angles at the edge of the first quadrant (pi/4, where n turns 1). */
static void sincos_lanes_are_sincos_bit_for_bit(void)
{
    const double edge = 0x1.921fb54442d18p-1; /* pi/4 */
    long trial, differ = 0;
    int l;
    for (trial = 0; trial < 200000; trial++) {
        double x[8], s[8], c[8];
        for (l = 0; l < 8; l++) {
            const double u = uniform01();
            x[l] = (trial % 3 == 0)   ? (u - 0.5) * 1.5                          /* |x| < 0.75 */
                   : (trial % 3 == 1) ? edge * (1.0 + (u - 0.5) * 1e-15)         /* the edge */
                                      : (l == (int)(trial % 8) ? 3.0 : 0.1) * u; /* one reduced */
            if (trial % 7 == 0 && l == 3) x[l] = -0.0;
        }
        osa_vm_sincos_lanes(x, s, c, (int)(1 + trial % 8));
        for (l = 0; l < (int)(1 + trial % 8); l++) {
            double s1, c1;
            osa_vm_sincos(x[l], &s1, &c1);
            if (memcmp(&s1, &s[l], sizeof s1) != 0 || memcmp(&c1, &c[l], sizeof c1) != 0) differ++;
        }
    }
    CHECK(differ == 0, "%ld lanes differ", differ);
}

/* The Box-Muller angle's sincos, reduced in u: within 2 ulp of sin and cos of the exact
 * 2 pi u (in long double, from the exactly reduced u), over the uniforms of rng.c and u at
 * the quadrant edges. */
static void sincos_2pi_within_2_ulp_of_exact(void)
{
    const long double two_pi = 6.283185307179586476925286766559005768L;
    double worst = 0.0;
    long k;
    for (k = 0; k < 4000000; k++) {
        const double u = (k & 1)
                             ? uniform01()
                             : 0.25 * (double)(k % 5) + ldexp(uniform01() - 0.5, -(int)(k % 50));
        double s, c;
        long double q, r, sr, cr, se, ce;
        if (!(u >= 0.0 && u <= 1.0)) continue;
        osa_vm_sincos_2pi(u, &s, &c);
        /* the exact value: 2 pi u = 2 pi r + q pi/2 with r = u - q/4 exact, |2 pi r| <= pi/4,
         * where the long double sin and cos are good to ~2^-64 relative */
        q = rintl(4.0L * (long double)u);
        r = (long double)u - q / 4.0L;
        sr = sinl(two_pi * r);
        cr = cosl(two_pi * r);
        switch ((int)q % 4) {
            case 0:
                se = sr, ce = cr;
                break;
            case 1:
                se = cr, ce = -sr;
                break;
            case 2:
                se = -sr, ce = -cr;
                break;
            default:
                se = -cr, ce = sr;
                break;
        }
        worst = fmax(worst, ulps(s, (double)se));
        worst = fmax(worst, ulps(c, (double)ce));
    }
    printf("  sin/cos(2 pi u) on [0, 1]%-23s max %.3f ulp\n", "", worst);
    CHECK(worst <= 2.0, "sincos_2pi: %.3f ulp", worst);
}

static const check_case cases[] = {
    CASE(sincos_within_2_ulp_of_libm),      CASE(sincos_exact_where_libm_is),
    CASE(log_within_2_ulp_of_libm),         CASE(sincos_lanes_are_sincos_bit_for_bit),
    CASE(sincos_2pi_within_2_ulp_of_exact),

};

int main(void) { return check_run("test_sim_vmath", cases, CHECK_NCASES(cases)); }
