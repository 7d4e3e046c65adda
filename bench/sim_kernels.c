/* ns per call of the simulator's vector kernels (sim/src/plant_paper_block.c, rng.c) for a
 * block of OSA_SIM_LANES vehicles, beside the scalar step and draws they replace, measured
 * in the same run, and the core's clock while it runs them (the peak they are a fraction
 * of). Built and run by bench/bench_sim.py; prints "name value" lines.
 * Process CPU time: on a shared machine the figure is what the work costs, not how long
 * the scheduler left it waiting. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "../sim/src/plant.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The core's clock in cycles per CPU second, 0 where it cannot be measured (not x86-64
 * GCC/Clang). A chain of dependent register-register adds retires one add a cycle on
 * every x86-64 core (latency 1, and a register operand, which no renamer folds as it can
 * a small immediate); the loop's own counter runs beside it on another port. The nominal
 * "cpu MHz" of /proc/cpuinfo is the base clock: a core that boosts above it ran the
 * noise kernel at "120 % of peak" (2026-12-24, an EPYC at 2.60 GHz nominal). */
static double core_clock_hz(long n)
{
#if defined(__x86_64__) && defined(__GNUC__)
    unsigned long x = 0, one = 1;
    long i;
    double t0 = now();
    for (i = 0; i < n; i++)
        __asm__ volatile("add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\t"
                         "add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\t"
                         "add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\t"
                         "add %1, %0\n\tadd %1, %0\n\tadd %1, %0\n\tadd %1, %0"
                         : "+r"(x)
                         : "r"(one));
    return x == 16ul * (unsigned long)n ? 16.0 * (double)n / (now() - t0) : 0.0;
#else
    (void)n;
    return 0.0;
#endif
}

/* The core's peak in double-precision flops per CPU second without FMA (the simulator's
 * build contracts none), measured: independent chains of vector adds and of vector
 * multiplies, half each, at the widest width the simulator's kernels dispatch to
 * (OSA_SIM_CLONES: AVX-512, AVX2, else SSE2). Enough chains to keep every pipe busy
 * through its latency (on a 2026 EPYC, 7 of each gave 26 flops a cycle, 12 of each 32), as
 * many as the registers hold (32 with AVX-512, 16 without). Whatever the core's ports, this
 * is what it gives the kind of arithmetic the kernels do. */
#define PEAK_CHAINS(V, NC)                                                                         \
    const V zero = { 0 }, d = zero + *tiny, c = zero + *one; /* unknown: nothing folds */          \
    V a[NC], m[NC], s = zero;                                                                      \
    long i;                                                                                        \
    int k;                                                                                         \
    for (k = 0; k < NC; k++) a[k] = zero + k, m[k] = zero + k + 1;                                 \
    for (i = 0; i < n; i++)                                                                        \
        for (k = 0; k < NC; k++) a[k] += d, m[k] *= c;                                             \
    for (k = 0; k < NC; k++) s += a[k] + m[k];                                                     \
    *sink += s[0];                                                                                 \
    return 2 * NC

#if defined(__x86_64__) && defined(__GNUC__)
typedef double v8d __attribute__((vector_size(64)));
typedef double v4d __attribute__((vector_size(32)));
typedef double v2d __attribute__((vector_size(16)));
/* each returns the vector operations of one iteration */
__attribute__((target("avx512f"))) static int
peak_chains_8(long n, const volatile double *tiny, const volatile double *one, double *sink)
{
    PEAK_CHAINS(v8d, 12);
}
__attribute__((target("avx2"))) static int peak_chains_4(long n, const volatile double *tiny,
                                                         const volatile double *one, double *sink)
{
    PEAK_CHAINS(v4d, 7);
}
static int peak_chains_2(long n, const volatile double *tiny, const volatile double *one,
                         double *sink)
{
    PEAK_CHAINS(v2d, 7);
}
#endif

/* flops per CPU second, and the lanes of the width used; 0 where not x86-64 GCC/Clang */
static double core_peak_flops(long n, int *lanes, double *sink)
{
#if defined(__x86_64__) && defined(__GNUC__)
    const volatile double tiny = 1e-300, one = 1.0;
    double t0;
    int ops;
    __builtin_cpu_init();
    *lanes = __builtin_cpu_supports("avx512f") ? 8 : __builtin_cpu_supports("avx2") ? 4 : 2;
    t0 = now();
    if (*lanes == 8)
        ops = peak_chains_8(n, &tiny, &one, sink);
    else if (*lanes == 4)
        ops = peak_chains_4(n, &tiny, &one, sink);
    else
        ops = peak_chains_2(n, &tiny, &one, sink);
    return (double)ops * (double)*lanes * (double)n / (now() - t0);
#else
    (void)n, (void)sink;
    *lanes = 0;
    return 0.0;
#endif
}

int main(int argc, char **argv)
{
    const long n = argc > 1 ? atol(argv[1]) : 200000;
    osa_paper_block b;
    osa_sim_vehicle v;
    osa_sim_mixer mx;
    osa_sim_wind_ctx wind = osa_sim_wind_ctx_of(OSA_WIND_NONE);
    double x[OSA_SIM_NSTATE][OSA_SIM_LANES], z[12][OSA_SIM_LANES], xs[OSA_SIM_NSTATE] = { 0 };
    double U[4], zz[2], sink = 0.0, t0, t_block, t_scalar, t_noise_block, t_noise;
    uint64_t st[4][OSA_SIM_LANES], s1[4] = { 1, 2, 3, 4 };
    long j;
    int k, l;

    /* the OS4 at hover (tests/c/sim_vehicle.h's numbers), slightly tilted and turning */
    memset(&v, 0, sizeof v);
    v.mass = 0.65;
    v.inertia[0] = v.inertia[1] = 7.5e-3;
    v.inertia[2] = 13.3e-3;
    v.thrust_factor = 3.13e-5;
    v.drag_factor = 7.5e-7;
    v.rotor_inertia = 6e-5;
    v.arm_length = 0.23;
    v.gravity = 9.81;
    v.wind_scale = 1.0;
    v.payload_release_time = 1e9;
    osa_rotor_layout(OSA_LAYOUT_PLUS, v.arm_length, v.rotor);
    osa_sim_mixer_init(&mx, &v);
    U[0] = v.mass * v.gravity;
    U[1] = 1e-4;
    U[2] = -1e-4;
    U[3] = 1e-5;
    memset(&b, 0, sizeof b);
    for (l = 0; l < OSA_SIM_LANES; l++) {
        b.thrust_acc[l] = U[0] / v.mass;
        b.inv_mass[l] = 1.0 / v.mass;
        b.gravity[l] = v.gravity;
        b.release_time[l] = 1e9;
        b.torque_acc[0][l] = v.arm_length * U[1] / v.inertia[0];
        b.torque_acc[1][l] = v.arm_length * U[2] / v.inertia[1];
        b.torque_acc[2][l] = U[3] / v.inertia[2];
        for (k = 0; k < OSA_SIM_NSTATE; k++) x[k][l] = 0.0;
        x[OSA_S_Z][l] = 4.0;
        x[OSA_S_A0][l] = 0.01 * l;
        x[OSA_S_A2][l] = 0.3;
        for (k = 0; k < 4; k++) st[k][l] = 0x9E3779B97F4A7C15ull * (uint64_t)(4 * l + k + 1);
    }
    xs[OSA_S_Z] = 4.0;
    xs[OSA_S_A2] = 0.3;

    t0 = now();
    for (j = 0; j < n; j++)
        osa_plant_paper_block_step(&b, NULL, 0, 0.01 * (double)j, 0.01, x, OSA_SIM_LANES);
    t_block = now() - t0;
    t0 = now();
    for (j = 0; j < n; j++)
        osa_plant_paper_step_w(&v, &mx, &wind, 0, 0.01 * (double)j, 0.01, U, xs);
    t_scalar = now() - t0;
    t0 = now();
    for (j = 0; j < n; j++) osa_sim_rng_normal_block(st, 6, z, OSA_SIM_LANES);
    t_noise_block = now() - t0;
    t0 = now();
    for (j = 0; j < n; j++)
        for (k = 0; k < 6; k++) {
            osa_sim_rng_normal2(s1, zz);
            sink += zz[0] + zz[1];
        }
    t_noise = now() - t0;
    sink += x[OSA_S_X][0] + xs[OSA_S_X] + z[0][0];

    printf("paper_block_step %.2f\n", 1e9 * t_block / (double)n);
    printf("paper_step_scalar %.2f\n", 1e9 * t_scalar / (double)n);
    printf("noise_block_12 %.2f\n", 1e9 * t_noise_block / (double)n);
    printf("noise_scalar_12 %.2f\n", 1e9 * t_noise / (double)n);
    printf("lanes %d\n", OSA_SIM_LANES);
    printf("core_clock_hz %.6e\n", core_clock_hz(50 * n));
    {
        int peak_lanes;
        double peak = core_peak_flops(50 * n, &peak_lanes, &sink);
        printf("core_peak_flops %.6e\npeak_lanes %d\n", peak, peak_lanes);
    }
    fprintf(stderr, "(checksum %g)\n", sink);
    return 0;
}
