/* Measurement-noise streams (model.md §1c): xoshiro256** (Blackman & Vigna),
 * one per vehicle, state in caller-owned words; normals by Box-Muller. */
#include <math.h>
#include "plant.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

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
