/* Measurement-noise streams (model.md §1c): xoshiro256** (Blackman & Vigna),
 * one per vehicle, state in caller-owned words; normals by Box-Muller. */
#include <math.h>
#include "plant.h"
#include "vmath.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

OSA_VM_INLINE uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

void osa_sim_rng_seed(uint64_t st[4], uint64_t seed, uint64_t index)
{
    /* Mix seed and index through separate splitmix64 outputs so that vehicle
     * i+1's stream is not a shifted copy of vehicle i's. */
    uint64_t a = seed, b = index ^ 0x6A09E667F3BCC909ull;
    uint64_t x = splitmix64(&a) ^ rotl(splitmix64(&b), 17);
    int k;
    for (k = 0; k < 4; k++) st[k] = splitmix64(&x);
    if ((st[0] | st[1] | st[2] | st[3]) == 0) st[0] = 1; /* all-zero is a fixed point */
}

uint64_t osa_sim_rng_next(uint64_t st[4])
{
    const uint64_t result = rotl(st[1] * 5, 7) * 9;
    const uint64_t t = st[1] << 17;
    st[2] ^= st[0];
    st[3] ^= st[1];
    st[1] ^= st[2];
    st[0] ^= st[3];
    st[2] ^= t;
    st[3] = rotl(st[3], 45);
    return result;
}

double osa_sim_rng_uniform(uint64_t st[4])
{
    /* (k + 1) 2^-53 with k in [0, 2^53): never 0, so log() below is finite. */
    return ((double)(osa_sim_rng_next(st) >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

void osa_sim_rng_normal2(uint64_t st[4], double z[2])
{
    const double two_pi = 6.283185307179586476925286766559;
    double u1 = osa_sim_rng_uniform(st);
    double u2 = osa_sim_rng_uniform(st);
    double r = sqrt(-2.0 * log(u1));
    z[0] = r * cos(two_pi * u2);
    z[1] = r * sin(two_pi * u2);
}

/* osa_sim_rng_next on one lane's state words, held in locals. */
OSA_VM_INLINE uint64_t next_words(uint64_t *s0, uint64_t *s1, uint64_t *s2, uint64_t *s3)
{
    /* x 5 and x 9 as shifts and adds: AVX2 and AVX-512F have no 64-bit multiply */
    const uint64_t times5 = (*s1 << 2) + *s1, r = rotl(times5, 7), result = (r << 3) + r;
    const uint64_t t = *s1 << 17;
    *s2 ^= *s0;
    *s3 ^= *s1;
    *s1 ^= *s2;
    *s0 ^= *s3;
    *s2 ^= t;
    *s3 = rotl(*s3, 45);
    return result;
}

/* osa_sim_rng_uniform of a 64-bit draw without an integer-to-double instruction (AVX2 has
 * none): k = r >> 11 < 2^53 is 2^52 (k >> 52) plus a 52-bit mantissa, both exact. */
OSA_VM_INLINE double uniform_of(uint64_t r)
{
    const uint64_t k = r >> 11;
    const double low = osa_vm_double(0x4330000000000000ull | (k & 0xFFFFFFFFFFFFFull)) - 0x1p52;
    return (low + ((k >> 52) ? 0x1p52 : 0.0) + 1.0) * (1.0 / 9007199254740992.0);
}

OSA_VM_INLINE void normal_block(uint64_t (*st)[OSA_SIM_LANES], int pairs,
                                double (*z)[OSA_SIM_LANES], int lanes)
{
    /* the uniforms first (the streams' integer chain), then the pairs' arithmetic as
     * loops with no chain from pair to pair, which the core overlaps (each pair's log,
     * square root and sin/cos is a long chain of latencies) */
    double u[2 * OSA_SIM_NORMAL_PAIRS_MAX][OSA_SIM_LANES];
    int p, l;
    for (p = 0; p < pairs; p++)
        for (l = 0; l < lanes; l++) {
            uint64_t s0 = st[0][l], s1 = st[1][l], s2 = st[2][l], s3 = st[3][l];
            u[2 * p][l] = uniform_of(next_words(&s0, &s1, &s2, &s3));
            u[2 * p + 1][l] = uniform_of(next_words(&s0, &s1, &s2, &s3));
            st[0][l] = s0;
            st[1][l] = s1;
            st[2][l] = s2;
            st[3][l] = s3;
        }
    for (p = 0; p < pairs; p++)
        for (l = 0; l < lanes; l++) {
            const double r = sqrt(-2.0 * osa_vm_log(u[2 * p][l]));
            double sn, cs;
            osa_vm_sincos_2pi(u[2 * p + 1][l], &sn, &cs);
            z[2 * p][l] = r * cs;
            z[2 * p + 1][l] = r * sn;
        }
}

/* A short block as plain scalar loops (as plant_paper_block.c short_block). */
OSA_SIM_SCALAR_LOOPS static void short_normal_block(uint64_t (*st)[OSA_SIM_LANES], int pairs,
                                                    double (*z)[OSA_SIM_LANES], int lanes)
{
    normal_block(st, pairs, z, lanes);
}

OSA_SIM_CLONES
void osa_sim_rng_normal_block(uint64_t (*st)[OSA_SIM_LANES], int pairs, double (*z)[OSA_SIM_LANES],
                              int lanes)
{
    if (lanes == OSA_SIM_LANES) /* as osa_plant_paper_block_step */
        normal_block(st, pairs, z, OSA_SIM_LANES);
    else
        short_normal_block(st, pairs, z, lanes);
}
