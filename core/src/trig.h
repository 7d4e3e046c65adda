/* The OSA tick's sin, cos and arcsin (osa_tick.h, osa_batch.c), and the minimax kernels
 * the simulator's vector path reduces to (sim/src/vmath.h). Private to the core (not
 * installed).
 *
 * Why the core has its own: the tick batched across vehicles computes them as vector code
 * over the lanes, and a vehicle's bits must not depend on whether it ticks in a block or
 * alone (osa_update): both must compute the same function. Double precision: fdlibm's
 * kernels (Sun Microsystems, 1993, freely redistributable; as kept in musl) where the
 * argument needs no reduction, |x| <= pi/4 for sin and cos and |x| < 1/2 for arcsin, the
 * ranges of a flying vehicle's angles and tilt demand; libm's function elsewhere (the block
 * takes those lanes one by one). Error of the kernels: below 1 ulp of the correctly rounded
 * result (fdlibm's bounds); tests/c/test_core_trig.c measures it against libm (bound held
 * there: 1 ulp). Float builds (OSA_SINGLE, the embedded targets): libm's float functions,
 * as before. No contraction into FMA (the core is ISO C, -ffp-contract=off): every lane
 * and every instruction set gives the same bits. */
#ifndef OSAMPC_TRIG_H
#define OSAMPC_TRIG_H

#include "osampc/real.h"

#if defined(__GNUC__)
#define OSA_TRIG_INLINE static inline __attribute__((always_inline))
#else
#define OSA_TRIG_INLINE static inline
#endif

/* pi/4 rounded to double: the kernels' range for sin and cos */
#define OSA_TRIG_PIO4 0x1.921fb54442d18p-1

/* fdlibm __sin(x, y, 1): sin(x + y) for |x| <= pi/4, y the tail of a reduced argument. */
OSA_TRIG_INLINE double osa_trig_kernel_sin(double x, double y)
{
    const double S1 = -0x1.5555555555549p-3, S2 = 0x1.111111110f8a6p-7, S3 = -0x1.a01a019c161d5p-13,
                 S4 = 0x1.71de357b1fe7dp-19, S5 = -0x1.ae5e68a2b9cebp-26,
                 S6 = 0x1.5d93a5acfd57cp-33;
    double z = x * x, w = z * z, v = z * x;
    double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

/* fdlibm __cos(x, y): cos(x + y) for |x| <= pi/4. */
OSA_TRIG_INLINE double osa_trig_kernel_cos(double x, double y)
{
    const double C1 = 0x1.555555555554cp-5, C2 = -0x1.6c16c16c15177p-10, C3 = 0x1.a01a019cb1590p-16,
                 C4 = -0x1.27e4f809c52adp-22, C5 = 0x1.1ee9ebdb4b1c4p-29,
                 C6 = -0x1.8fae9be8838d4p-37;
    double z = x * x, w = z * z;
    double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    double hz = 0.5 * z, one_minus = 1.0 - hz;
    return one_minus + (((1.0 - one_minus) - hz) + (z * r - x * y));
}

/* fdlibm e_asin.c on |x| < 1/2: x + x R(x^2), R the rational fit of (asin x - x)/x^3
 * (its remez error < 2^-58.75). fdlibm returns x itself for |x| < 2^-26; this gives x
 * there too (x R(x^2) is below half an ulp of x), with the sign of a zero. */
OSA_TRIG_INLINE double osa_trig_kernel_asin(double x)
{
    const double pS0 = 0x1.5555555555555p-3, pS1 = -0x1.4d61203eb6f7dp-2,
                 pS2 = 0x1.9c1550e884455p-3, pS3 = -0x1.48228b5688f3bp-5,
                 pS4 = 0x1.9efe07501b288p-11, pS5 = 0x1.23de10dfdf709p-15;
    const double qS1 = -0x1.33a271c8a2d4bp+1, qS2 = 0x1.02ae59c598ac8p+1,
                 qS3 = -0x1.6066c1b8d0159p-1, qS4 = 0x1.3b8c5b12e9282p-4;
    const double t = x * x;
    const double p = t * (pS0 + t * (pS1 + t * (pS2 + t * (pS3 + t * (pS4 + t * pS5)))));
    const double q = 1.0 + t * (qS1 + t * (qS2 + t * (qS3 + t * qS4)));
    return x + x * (p / q);
}

/* Whether x is in the kernels' range (NaN is not). */
OSA_TRIG_INLINE int osa_trig_sincos_kernel_range(double x) { return fabs(x) <= OSA_TRIG_PIO4; }

OSA_TRIG_INLINE int osa_trig_asin_kernel_range(double x) { return fabs(x) < 0.5; }

#ifdef OSA_SINGLE
OSA_TRIG_INLINE osa_real osa_trig_cos(osa_real x) { return osa_cos(x); }
OSA_TRIG_INLINE osa_real osa_trig_asin(osa_real x) { return osa_asin(x); }
OSA_TRIG_INLINE void osa_trig_sincos(osa_real x, osa_real *s, osa_real *c)
{
    *s = osa_sin(x);
    *c = osa_cos(x);
}
#else
OSA_TRIG_INLINE osa_real osa_trig_cos(osa_real x)
{
    return osa_trig_sincos_kernel_range(x) ? osa_trig_kernel_cos(x, 0.0) : osa_cos(x);
}

OSA_TRIG_INLINE osa_real osa_trig_asin(osa_real x)
{
    return osa_trig_asin_kernel_range(x) ? osa_trig_kernel_asin(x) : osa_asin(x);
}

OSA_TRIG_INLINE void osa_trig_sincos(osa_real x, osa_real *s, osa_real *c)
{
    if (osa_trig_sincos_kernel_range(x)) {
        *s = osa_trig_kernel_sin(x, 0.0);
        *c = osa_trig_kernel_cos(x, 0.0);
    } else {
        *s = osa_sin(x);
        *c = osa_cos(x);
    }
}
#endif

#endif
