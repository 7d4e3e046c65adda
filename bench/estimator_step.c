/* ns per estimator step (osa_estimator_update) against osa_update measured
 * in the same run, the whole tick (estimator, then OSA on the estimate), the
 * osa-flight tick's distribution (estimator, then OSA in rotor mode with the
 * shared allocation and the offset-free prediction; median, p99, max), and
 * one IMU sample of the attitude filter (predict + accelerometer correction),
 * and of the translational filter (position_filter.h) one IMU sample and the
 * worst case of a position measurement (latency the whole ring buffer).
 * Built and run by bench/bench_estimator.py; prints "name ns_per_call" lines. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "osampc/osa.h"
#include "osampc/estimator.h"
#include "osampc/attitude_filter.h"
#include "osampc/position_filter.h"

/* CPU time of this process: on a shared machine the time the process waits
 * for a core is not counted (the wall clock would count it). */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define N_INPUTS 1024

/* Every case flies toward the same set-point, near the inputs' hover point. */
static const osa_setpoint SETPOINT = { { OSA_R(-1.0), OSA_R(-1.0), OSA_R(4.0) }, OSA_R(0.0) };
#define N_TIMED 100000 /* osa-flight ticks timed one by one */

/* Wall clock for one tick (the CPU-time clock is a system call, ~10x a tick). */
static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The osa-flight tick, one tick at a time: estimator on the measurement, then
 * osa_update in rotor mode (OSA_ALLOC_SHARED, offset_free, altitude first) on the estimate,
 * which carries the disturbance. U1_max and omega_max as given (per rotor
 * U1_max / 4 at omega_max); full_covariance: the estimator's covariance
 * recursion at every tick, as in the first seconds of a flight, before its
 * fixed point. */
typedef struct {
    const char *name;
    int full_covariance;
    osa_controller c;
    osa_estimator e;
    osa_output out;
    double dt[N_TIMED];
} flight_case;

static void flight_case_init(flight_case *f, const char *name, const osa_measurement *meas,
                             osa_real u1_max, osa_real omega_max, int full_covariance)
{
    osa_params p;
    osa_estimator_params ep;
    f->name = name;
    f->full_covariance = full_covariance;
    osa_params_default(&p);
    p.constraints = OSA_CONSTRAINTS_ROTOR;
    p.allocation = OSA_ALLOC_SHARED;
    p.offset_free = 1;
    p.altitude_priority = 1;
    p.U_max[0] = u1_max;
    p.omega_max = omega_max;
    osa_init(&f->c, &p);
    osa_estimator_params_default(&ep);
    osa_estimator_init(&f->e, &ep);
    osa_estimator_reset(&f->e, &meas[0]);
    osa_update(&f->c, &meas[0], &SETPOINT, OSA_R(0.01), &f->out);
}

/* Tick k of case f, timed. */
static void flight_case_tick(flight_case *f, const osa_measurement *m, long k)
{
    osa_estimate est;
    double t0;
    int ch;
    if (f->full_covariance) /* as before the covariance's fixed point (model.md §5a) */
        for (ch = 0; ch < OSA_N_CHANNELS; ch++) f->e.steady[ch] = 0;
    t0 = wall();
    osa_estimator_update(&f->e, m, f->out.U, OSA_R(0.01), &est);
    osa_update(&f->c, &est.state, &SETPOINT, OSA_R(0.01), &f->out);
    f->dt[k] = wall() - t0;
}

/* The cases tick in turn, tick by tick, so that a change of the host's load
 * falls on all of them alike (run one after the other, the last case took
 * what the host did last). Prints "<name>_median|_p99|_max ns" for each, with
 * the clock's own cost (median of empty intervals) subtracted. */
static void flight_ticks(flight_case *cases, int n_cases, const osa_measurement *meas)
{
    static double dt_empty[N_TIMED];
    double t0, clock_cost;
    long k;
    int i;
    for (k = 0; k < N_TIMED; k++) {
        for (i = 0; i < n_cases; i++) flight_case_tick(&cases[i], &meas[k & (N_INPUTS - 1)], k);
        t0 = wall();
        dt_empty[k] = wall() - t0;
    }
    qsort(dt_empty, N_TIMED, sizeof dt_empty[0], by_value);
    clock_cost = dt_empty[N_TIMED / 2];
    for (i = 0; i < n_cases; i++) {
        double *dt = cases[i].dt;
        qsort(dt, N_TIMED, sizeof dt[0], by_value);
        printf("%s_median %.2f\n", cases[i].name, 1e9 * (dt[N_TIMED / 2] - clock_cost));
        printf("%s_p99 %.2f\n", cases[i].name, 1e9 * (dt[N_TIMED - N_TIMED / 100] - clock_cost));
        printf("%s_max %.2f\n", cases[i].name, 1e9 * (dt[N_TIMED - 1] - clock_cost));
    }
}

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
    static flight_case flight[3];
    osa_params p;
    osa_controller c;
    osa_estimator_params ep;
    osa_estimator e;
    osa_estimate est;
    osa_output out;
    osa_real sink = 0, U[4] = { OSA_R(6.4), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    double t0, t, t_osa, t_est, t_tick, t_att, t_pf_imu, t_pf_pos;
    osa_posfilter_params pp;
    static osa_posfilter pf;
    const osa_real q_level[4] = { OSA_R(1.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    const osa_real latency_max = (osa_real)OSA_PF_MAX_DELAY_STEPS * OSA_R(0.002);
    long n_pos = n / 200 > 0 ? n / 200 : 1;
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
    osa_posfilter_params_default(&pp);
    osa_posfilter_init(&pf, &pp);
    osa_posfilter_reset(&pf, meas[0].pos);

    /* Five rounds, interleaved, the fastest of each kept: on a shared
     * machine the minimum is the figure least disturbed by other load. */
    t_osa = t_est = t_tick = t_att = t_pf_imu = t_pf_pos = 1e30;
    for (round = 0; round < 5; round++) {
        t0 = now();
        for (k = 0; k < n; k++) {
            osa_update(&c, &meas[k & (N_INPUTS - 1)], &SETPOINT, OSA_R(0.01), &out);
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
            osa_update(&c, &est.state, &SETPOINT, OSA_R(0.01), &out);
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

        t0 = now();
        for (k = 0; k < n; k++) {
            const osa_measurement *m = &meas[k & (N_INPUTS - 1)];
            osa_real f_m[3];
            f_m[0] = m->euler[1];
            f_m[1] = m->euler[0];
            f_m[2] = OSA_R(9.81) + m->vel[2];
            osa_posfilter_imu(&pf, q_level, f_m, OSA_R(6.4), OSA_R(0.002));
            sink += pf.axis[2].x[2];
        }
        t = now() - t0;
        if (t < t_pf_imu) t_pf_imu = t;

        /* The ring is full (n > OSA_PF_MAX_DELAY_STEPS samples above): each
         * call re-propagates all of it. */
        t0 = now();
        for (k = 0; k < n_pos; k++) {
            osa_posfilter_position(&pf, meas[k & (N_INPUTS - 1)].pos, latency_max);
            sink += pf.axis[0].x[0];
        }
        t = now() - t0;
        if (t < t_pf_pos) t_pf_pos = t;
    }

    printf("osa_update_box %.2f\n", 1e9 * t_osa / (double)n);
    printf("osa_estimator_update %.2f\n", 1e9 * t_est / (double)n);
    printf("tick_estimator_then_osa %.2f\n", 1e9 * t_tick / (double)n);
    printf("attitude_filter_imu_sample %.2f\n", 1e9 * t_att / (double)n);
    printf("position_filter_imu_sample %.2f\n", 1e9 * t_pf_imu / (double)n);
    printf("position_filter_position_worst %.2f\n", 1e9 * t_pf_pos / (double)n_pos);
    /* nominal: the feasible mission's limits; tight: 10 % above the hover thrust (6.38 N),
     * where the noise's roll/pitch demand makes the allocation bind */
    flight_case_init(&flight[0], "osa_flight_tick_nominal", meas, OSA_R(15.0), OSA_R(346.2), 0);
    flight_case_init(&flight[1], "osa_flight_tick_tight", meas, OSA_R(7.0), OSA_R(236.5), 0);
    flight_case_init(&flight[2], "osa_flight_tick_unconverged", meas, OSA_R(15.0), OSA_R(346.2), 1);
    flight_ticks(flight, 3, meas);
    fprintf(stderr, "(checksum %g)\n", (double)sink);
    return 0;
}
