/* Error in units of the last place, and the uniform arguments the function-accuracy tests
 * draw (test_sim_vmath.c, test_core_trig.c). */
#ifndef OSAMPC_TEST_ULP_H
#define OSAMPC_TEST_ULP_H

#include <math.h>
#include <stdint.h>

static uint64_t lcg = 0x2545F4914F6CDD1Dull;

static double uniform01(void) /* (0, 1], 53 bits */
{
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return ((double)(lcg >> 11) + 1.0) * 0x1p-53;
}

/* |a - b| in units of the last place of b (libm's value). */
static double ulps(double a, double b)
{
    double ulp_b;
    if (a == b) return 0.0;
    ulp_b = nextafter(fabs(b), INFINITY) - fabs(b);
    if (b == 0.0) ulp_b = 0x1p-1074; /* the smallest subnormal */
    return fabs(a - b) / ulp_b;
}

#endif
