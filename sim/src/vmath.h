/* Branch-free sin, cos and log for the vector path of the simulator
 * (docs/design.md, "The simulator's vector path"). Each function computes one
 * double with no branch, no call and no table, so that a loop over the lanes
 * of a block calling it is vectorised by the compiler, and every lane (and
 * the scalar tail, if there were one) runs the same IEEE operations.
 *
 * The algorithms and coefficients are those of fdlibm (Sun Microsystems,
 * 1993, freely redistributable; as kept in musl): Cody-Waite reduction by
 * pi/2 in three rounds (__rem_pio2's medium case, all rounds always taken),
 * the minimax kernels __sin/__cos on [-pi/4, pi/4] (core/src/trig.h), and the
 * log of e_log.c.
 * Error: at most 2 ulp against the correctly rounded result (fdlibm's
 * kernels < 1 ulp, the reduction exact to ~2^-100 relative for |x| below
 * OSA_VM_TRIG_MAX); tests/c/test_sim_vmath.c measures it against libm over
 * the ranges the simulator uses. Needs round-to-nearest and no contraction
 * into FMA (-ffp-contract=off: the same result on every instruction set). */
#ifndef OSAMPC_SIM_VMATH_H
#define OSAMPC_SIM_VMATH_H

#include <math.h>
#include <stdint.h>
#include <string.h>
/* the kernels on [-pi/4, pi/4], the core's (the OSA tick computes them too) */
#include "../../core/src/trig.h"

/* Inlined into every caller, so that each instruction-set build of a kernel has its own. */
#define OSA_VM_INLINE static inline __attribute__((always_inline))

/* sin/cos are exact to the bound above for |x| <= this (n = x / (pi/2) < 2^20, so that
 * n times each 33-bit part of pi/2 is exact); callers send larger |x| to libm. */
#define OSA_VM_TRIG_MAX 1.0e6

OSA_VM_INLINE uint64_t osa_vm_bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

OSA_VM_INLINE double osa_vm_double(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}

/* sin(x) and cos(x) for |x| <= OSA_VM_TRIG_MAX. */
OSA_VM_INLINE void osa_vm_sincos(double x, double *s, double *c)
{
    const double toint = 0x1.8p52, invpio2 = 0x1.45f306dc9c883p-1;
    const double pio2_1 = 0x1.921fb54400000p+0, pio2_1t = 0x1.0b4611a626331p-34;
    const double pio2_2 = 0x1.0b4611a600000p-34, pio2_2t = 0x1.3198a2e037073p-69;
    const double pio2_3 = 0x1.3198a2e000000p-69, pio2_3t = 0x1.b839a252049c1p-104;
    /* n = rint(x / (pi/2)); its low bits are the low mantissa bits of toint + n */
    double shifted = x * invpio2 + toint;
    double fn = shifted - toint;
    uint64_t q = osa_vm_bits(shifted) & 3u;
    double r = x - fn * pio2_1, w = fn * pio2_1t, t, y0, y1, ks, kc, s0, c0;
    t = r; /* rounds 2 and 3 of __rem_pio2, unconditionally: good to 151 bits */
    w = fn * pio2_2;
    r = t - w;
    w = fn * pio2_2t - ((t - r) - w);
    t = r;
    w = fn * pio2_3;
    r = t - w;
    w = fn * pio2_3t - ((t - r) - w);
    y0 = r - w;
    y1 = (r - y0) - w;
    ks = osa_trig_kernel_sin(y0, y1);
    kc = osa_trig_kernel_cos(y0, y1);
    /* quadrant q: sin = (ks, kc, -ks, -kc)[q], cos = (kc, -ks, -kc, ks)[q] */
    s0 = (q & 1u) ? kc : ks;
    c0 = (q & 1u) ? ks : kc;
    *s = (q & 2u) ? -s0 : s0;
    *c = ((q + 1u) & 2u) ? -c0 : c0;
}

/* sin(2 pi u) and cos(2 pi u) for u in [0, 1] (the Box-Muller angle): reduced in u, where
 * it is exact (u - q/4 by Sterbenz), so that no Cody-Waite rounds are needed, then the
 * kernels on 2 pi r, |r| <= 1/8. Error: at most 2 ulp against sin and cos of the exact
 * 2 pi u (2 pi r's rounding 0.5 ulp, the kernels < 1 ulp); tests/c/test_sim_vmath.c
 * measures it against a long double reference. */
OSA_VM_INLINE void osa_vm_sincos_2pi(double u, double *s, double *c)
{
    const double toint = 0x1.8p52, two_pi = 0x1.921fb54442d18p+2;
    const double shifted = 4.0 * u + toint, fq = shifted - toint;
    const uint64_t q = osa_vm_bits(shifted) & 3u;
    const double r = u - 0.25 * fq, x = two_pi * r;
    const double ks = osa_trig_kernel_sin(x, 0.0), kc = osa_trig_kernel_cos(x, 0.0);
    /* quadrant q: as osa_vm_sincos */
    const double s0 = (q & 1u) ? kc : ks, c0 = (q & 1u) ? ks : kc;
    *s = (q & 2u) ? -s0 : s0;
    *c = ((q + 1u) & 2u) ? -c0 : c0;
}

/* 1 unless |x| < 0.785 < pi/4 (NaN included): below it n = rint(x / (pi/2)) is 0, so
 * osa_vm_sincos's rounds subtract exact zeros and hand the kernels (x, 0), and
 * osa_vm_sincos_small gives the same bits; between 0.785 and pi/4 the reduction runs and
 * gives them too. */
OSA_VM_INLINE int64_t osa_vm_needs_reduction(double x) { return (int64_t)!(fabs(x) < 0.785); }

/* osa_vm_sincos of an x that needs no reduction: the kernels alone. */
OSA_VM_INLINE void osa_vm_sincos_small(double x, double *s, double *c)
{
    *s = osa_trig_kernel_sin(x, 0.0);
    *c = osa_trig_kernel_cos(x, 0.0);
}

/* sin and cos of x[l] for the n lanes: osa_vm_sincos, with the reduction skipped when no
 * lane needs it (as for a level vehicle's angles). Returns 0 when it was skipped (then every
 * |x| <= OSA_VM_TRIG_MAX). */
OSA_VM_INLINE int osa_vm_sincos_lanes(const double *x, double *s, double *c, int n)
{
    int64_t reduced = 0; /* some lane needs it: an OR, vector code, unlike a sum */
    int l;
    for (l = 0; l < n; l++) reduced |= osa_vm_needs_reduction(x[l]);
    if (!reduced) {
        for (l = 0; l < n; l++) osa_vm_sincos_small(x[l], &s[l], &c[l]);
        return 0;
    }
    for (l = 0; l < n; l++) osa_vm_sincos(x[l], &s[l], &c[l]);
    return 1;
}

/* log(x) for finite normal x > 0 (fdlibm e_log.c without its special cases). */
OSA_VM_INLINE double osa_vm_log(double x)
{
    const double ln2_hi = 0x1.62e42fee00000p-1, ln2_lo = 0x1.a39ef35793c76p-33;
    const double Lg1 = 0x1.5555555555593p-1, Lg2 = 0x1.999999997fa04p-2, Lg3 = 0x1.2492494229359p-2,
                 Lg4 = 0x1.c71c51d8e78afp-3, Lg5 = 0x1.7466496cb03dep-3, Lg6 = 0x1.39a09d078c69fp-3,
                 Lg7 = 0x1.2f112df3e5244p-3;
    uint64_t u = osa_vm_bits(x);
    /* x = 2^k (1 + f) with 1 + f in [sqrt(2)/2, sqrt(2)) */
    uint64_t hx = (u >> 32) + (0x3ff00000u - 0x3fe6a09eu);
    uint64_t k_biased = hx >> 20; /* k + 1023 */
    double dk = osa_vm_double(0x4330000000000000ull | k_biased) - (0x1p52 + 1023.0);
    double f, hfsq, s, z, w, t1, t2, R;
    hx = (hx & 0x000fffffu) + 0x3fe6a09eu;
    f = osa_vm_double((hx << 32) | (u & 0xffffffffu)) - 1.0;
    hfsq = 0.5 * f * f;
    s = f / (2.0 + f);
    z = s * s;
    w = z * z;
    t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
    t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
    R = t2 + t1;
    return s * (hfsq + R) + dk * ln2_lo - hfsq + f + dk * ln2_hi;
}

#endif
