/* The shared angle wrap osa_wrap_angle (osampc/angle.h) against libm's
 * remainder(a, 2 pi) in double, the independent reference: the result lies
 * in (-pi, pi], differs from a by a whole number of turns, is a itself when a
 * is already in range, and a non-finite a stays non-finite. */
#include "check.h"
#include "osampc/angle.h"

#ifdef OSA_SINGLE
#define EPS 1.1920929e-7
#else
#define EPS 2.220446049250313e-16
#endif

static unsigned long long rng_state = 0x2545F4914F6CDD1DULL;

static double uniform(double lo, double hi)
{
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * ((double)(rng_state >> 11) / 9007199254740992.0);
}

/* Distance of x and y on the circle (period 2 pi), in [0, pi]. */
static double circle_distance(double x, double y)
{
    return fabs(remainder(x - y, 2.0 * 3.14159265358979323846));
}

static void in_range_angles_are_unchanged(void)
{
    int k, changed = 0;
    for (k = 0; k < 100000; k++) {
        osa_real a = (osa_real)uniform(-3.14159, 3.14159);
        if (osa_wrap_angle(a) != a) changed++;
    }
    CHECK(changed == 0, "%d of 100000 angles in (-pi, pi] were changed", changed);
    CHECK(osa_wrap_angle(OSA_PI) == OSA_PI, "pi stays pi");
    CHECK(osa_wrap_angle(OSA_R(0.0)) == OSA_R(0.0), "0 stays 0");
}

static void minus_pi_maps_to_pi(void)
{
    CHECK(osa_wrap_angle(-OSA_PI) == OSA_PI, "-pi -> %.17g", (double)osa_wrap_angle(-OSA_PI));
}

/* Out of range: the result is in (-pi, pi] and a whole number of turns from
 * a, to the rounding of a + pi (a few ulps of |a| + pi). */
static void out_of_range_angles_wrap_by_whole_turns(void)
{
    int k, outside = 0, off = 0;
    double worst = 0.0;
    for (k = 0; k < 200000; k++) {
        double scale = k % 2 ? 20.0 : 2000.0;
        osa_real a = (osa_real)uniform(-scale, scale);
        osa_real r = osa_wrap_angle(a);
        double d = circle_distance((double)r, (double)a), tol = 4.0 * EPS * (fabs((double)a) + 4.0);
        if (!(r > -OSA_PI && r <= OSA_PI)) outside++;
        if (d > tol) off++;
        if (d / tol > worst) worst = d / tol;
    }
    printf("worst distance to a on the circle: %.3g of its tolerance\n", worst);
    CHECK(outside == 0, "%d results outside (-pi, pi]", outside);
    CHECK(off == 0, "%d results not a whole number of turns from a", off);
}

static void odd_multiples_of_pi(void)
{
    osa_real r3 = osa_wrap_angle(OSA_R(3.0) * OSA_PI), rm3 = osa_wrap_angle(-OSA_R(3.0) * OSA_PI);
    CHECK(r3 > -OSA_PI && r3 <= OSA_PI, "3 pi -> %.17g in range", (double)r3);
    CHECK(rm3 > -OSA_PI && rm3 <= OSA_PI, "-3 pi -> %.17g in range", (double)rm3);
    CHECK(circle_distance((double)r3, 3.0 * (double)OSA_PI) <= 16.0 * EPS,
          "3 pi is pi on the circle");
    CHECK(circle_distance((double)rm3, -3.0 * (double)OSA_PI) <= 16.0 * EPS,
          "-3 pi is pi on the circle");
    CHECK_NEAR(osa_wrap_angle(OSA_R(2.0) * OSA_PI + OSA_R(0.5)), 0.5, 8.0 * EPS * 7.0,
               "2 pi + 0.5");
    CHECK_NEAR(osa_wrap_angle(-OSA_R(2.0) * OSA_PI - OSA_R(0.5)), -0.5, 8.0 * EPS * 7.0,
               "-2 pi - 0.5");
}

static void non_finite_stays_non_finite(void)
{
    CHECK(!osa_isfinite(osa_wrap_angle((osa_real)NAN)), "NaN");
    CHECK(!osa_isfinite(osa_wrap_angle((osa_real)INFINITY)), "+inf");
    CHECK(!osa_isfinite(osa_wrap_angle(-(osa_real)INFINITY)), "-inf");
}

static const check_case cases[] = {
    CASE(in_range_angles_are_unchanged),
    CASE(minus_pi_maps_to_pi),
    CASE(out_of_range_angles_wrap_by_whole_turns),
    CASE(odd_multiples_of_pi),
    CASE(non_finite_stays_non_finite),
};

int main(void) { return check_run("test_core_angle", cases, CHECK_NCASES(cases)); }
