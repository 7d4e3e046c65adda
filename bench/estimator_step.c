/* ns per estimator step (osa_estimator_update) against osa_update measured
 * in the same run, the whole tick (estimator, then OSA on the estimate), and
 * one IMU sample of the attitude filter (predict + accelerometer correction).
 * Built and run by bench/bench_estimator.py; prints "name ns_per_call" lines. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "osampc/osa.h"
#include "osampc/estimator.h"
#include "osampc/attitude_filter.h"

/* CPU time of this process: on a shared machine the time the process waits
 * for a core is not counted (the wall clock would count it). */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define N_INPUTS 1024

/* A stream of noisy hover measurements (slow sinusoids plus a fixed
 * pseudo-random wobble of 0.1, the paper's sigma). */
static void make_inputs(osa_measurement *meas)
{
    unsigned long long s = 12345;
    int i, j;
    for (i = 0; i < N_INPUTS; i++) {
        double t = 0.01 * i, w[12];
        for (j = 0; j < 12; j++) {
            s = s * 6364136223846793005ULL + 1442695040888963407ULL;
            w[j] = 0.2 * ((double)(s >> 11) / 9007199254740992.0 - 0.5) * 1.7320508;
        }
        meas[i].pos[0] = (osa_real)(-1.0 + 0.3 * sin(0.7 * t) + w[0]);
        meas[i].pos[1] = (osa_real)(-1.0 + 0.3 * cos(0.5 * t) + w[1]);
        meas[i].pos[2] = (osa_real)(4.0 + 0.1 * sin(1.3 * t) + w[2]);
        meas[i].vel[0] = (osa_real)(0.2 * cos(0.7 * t) + w[3]);
        meas[i].vel[1] = (osa_real)(-0.15 * sin(0.5 * t) + w[4]);
        meas[i].vel[2] = (osa_real)(0.13 * cos(1.3 * t) + w[5]);
        meas[i].euler[0] = (osa_real)(0.05 * sin(3.1 * t) + w[6]);
        meas[i].euler[1] = (osa_real)(0.04 * cos(2.9 * t) + w[7]);
        meas[i].euler[2] = (osa_real)(0.02 * sin(0.9 * t) + w[8]);
        meas[i].euler_rate[0] = (osa_real)(0.155 * cos(3.1 * t) + w[9]);
        meas[i].euler_rate[1] = (osa_real)(-0.116 * sin(2.9 * t) + w[10]);
        meas[i].euler_rate[2] = (osa_real)(0.018 * cos(0.9 * t) + w[11]);
    }
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 400000, k;
    static osa_measurement meas[N_INPUTS];
    osa_params p;
    osa_controller c;
    osa_estimator_params ep;
    osa_estimator e;
    osa_estimate est;
    osa_setpoint sp = { { OSA_R(-1.0), OSA_R(-1.0), OSA_R(4.0) }, OSA_R(0.0) };
    osa_output out;
    osa_real sink = 0, U[4] = { OSA_R(6.4), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    double t0, t, t_osa, t_est, t_tick, t_att;
    osa_att_params ap;
    osa_att_filter af;
    const osa_real a_world[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    int round;

    make_inputs(meas);
    osa_params_default(&p);
    p.U_max[0] = OSA_R(15.0);
    osa_init(&c, &p);
    osa_estimator_params_default(&ep);
    osa_estimator_init(&e, &ep);
    osa_estimator_reset(&e, &meas[0]);
    osa_att_params_default(&ap);
    osa_att_init(&af, &ap);

    /* Five rounds, interleaved, the fastest of each kept: on a shared
     * machine the minimum is the figure least disturbed by other load. */
    t_osa = t_est = t_tick = t_att = 1e30;
    for (round = 0; round < 5; round++) {
        t0 = now();
        for (k = 0; k < n; k++) {
            osa_update(&c, &meas[k & (N_INPUTS - 1)], &sp, OSA_R(0.01), &out);
            sink += out.U[1];
        }
        t = now() - t0;
        if (t < t_osa) t_osa = t;

        t0 = now();
        for (k = 0; k < n; k++) {
            U[1] = meas[k & (N_INPUTS - 1)].euler[0]; /* the command varies as in flight */
            osa_estimator_update(&e, &meas[k & (N_INPUTS - 1)], U, OSA_R(0.01), &est);
            sink += est.state.force_ext[2];
        }
        t = now() - t0;
        if (t < t_est) t_est = t;

        osa_estimator_reset(&e, &meas[0]);
        t0 = now();
        for (k = 0; k < n; k++) {
            osa_estimator_update(&e, &meas[k & (N_INPUTS - 1)], out.U, OSA_R(0.01), &est);
            osa_update(&c, &est.state, &sp, OSA_R(0.01), &out);
            sink += out.U[1];
        }
        t = now() - t0;
        if (t < t_tick) t_tick = t;

        t0 = now();
        for (k = 0; k < n; k++) {
            const osa_measurement *m = &meas[k & (N_INPUTS - 1)];
            osa_real f_m[3];
            f_m[0] = m->euler[1];
            f_m[1] = m->euler[0];
            f_m[2] = OSA_R(9.81) + m->vel[2];
            osa_att_predict(&af, m->euler_rate, OSA_R(0.002));
            osa_att_correct_accel(&af, f_m, a_world);
            sink += af.q[1];
        }
        t = now() - t0;
        if (t < t_att) t_att = t;
    }

    printf("osa_update_box %.2f\n", 1e9 * t_osa / (double)n);
    printf("osa_estimator_update %.2f\n", 1e9 * t_est / (double)n);
    printf("tick_estimator_then_osa %.2f\n", 1e9 * t_tick / (double)n);
    printf("attitude_filter_imu_sample %.2f\n", 1e9 * t_att / (double)n);
    fprintf(stderr, "(checksum %g)\n", (double)sink);
    return 0;
}
