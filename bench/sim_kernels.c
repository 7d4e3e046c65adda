/* ns per call of the simulator's vector kernels (sim/src/plant_paper_block.c, rng.c) for a
 * block of OSA_SIM_LANES vehicles, beside the scalar step and draws they replace, measured
 * in the same run. Built and run by bench/bench_sim.py; prints "name ns_per_call" lines.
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
    fprintf(stderr, "(checksum %g)\n", sink);
    return 0;
}
