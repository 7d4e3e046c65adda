/* One real type for the whole controller core, chosen at compile time.
 *
 * Build with -DOSA_SINGLE for float (Cortex-M4F), default is double.
 * Every literal in the core is written OSA_R(1.5) so that the float build
 * never promotes to double (-Wdouble-promotion stays clean). */
#ifndef OSAMPC_REAL_H
#define OSAMPC_REAL_H

#include <math.h>

#ifdef OSA_SINGLE
typedef float osa_real;
#define OSA_R(x)        x##f
#define osa_sqrt        sqrtf
#define osa_sin         sinf
#define osa_cos         cosf
#define osa_exp         expf
#define osa_expm1       expm1f
#define osa_asin        asinf
#define osa_atan2       atan2f
#define osa_fabs        fabsf
#define osa_fmod        fmodf
#define osa_isfinite(x) isfinite(x)
#define OSA_REAL_MAX    3.0e38f
#define OSA_REAL_EPS    1.1920929e-7f
#else
typedef double osa_real;
#define OSA_R(x)        x
#define osa_sqrt        sqrt
#define osa_sin         sin
#define osa_cos         cos
#define osa_exp         exp
#define osa_expm1       expm1
#define osa_asin        asin
#define osa_atan2       atan2
#define osa_fabs        fabs
#define osa_fmod        fmod
#define osa_isfinite(x) isfinite(x)
#define OSA_REAL_MAX    1.0e300
#define OSA_REAL_EPS    2.220446049250313e-16
#endif

/* v held to [lo, hi] (lo <= hi): lo below it, hi above, v between, and NaN stays NaN. The
 * inner select is spelled as x86's min (hi < v ? hi : v, the same value for every input, NaN
 * and signed zeros too): in a lane loop GCC makes it one vminpd and one blend. The one clamp
 * of the core and the baselines (the simulator's plant, double in every build, has its own). */
static inline osa_real osa_clamp(osa_real v, osa_real lo, osa_real hi)
{
    const osa_real below_hi = hi < v ? hi : v;
    return v < lo ? lo : below_hi;
}

#endif
