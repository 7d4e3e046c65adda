/* The translational filter of the sensing model "imu+position"
 * (core/src/position_filter.c):
 *  1. consistency against mathematics: truth generated from the filter's own
 *     model (discretised here independently, by Van Loan), the accelerometer
 *     at 500 Hz, motion capture at 100 Hz with 10 ms latency, 100 seeds: the
 *     run-averaged NEES (9 dof) and NIS (3 dof) lie in their chi-square 95 %
 *     bands;
 *  2. latency compensation: a delayed measurement applied through the ring
 *     buffer gives the estimate of a filter that had it on time; GNSS-like
 *     positions 100 ms late on a fast trajectory: the compensated filter's
 *     position RMSE is well below a filter that takes them as current, and
 *     its NEES stays in band;
 *  3. physics: a hovering vehicle flown on the estimate, a 6 N payload
 *     hooked on and dropped: the force estimate from the accelerometer and
 *     U1 reaches -6 N within 5 % in at most 2 s and 0 after the drop;
 *  3b. landed: on the ground, the accelerometer reading the ground's
 *     reaction, the force estimate stays exactly 0 (also through delayed
 *     position fixes re-propagated over landed samples); airborne again, a
 *     6 N payload is learned within 5 % in <= 1 s;
 *  4. robustness: non-finite, huge, out-of-range inputs raise a status bit
 *     and keep the estimate bit for bit; accepted inputs never give a
 *     non-finite estimate. */
#include <math.h>
#include <string.h>
#include "check.h"
#include "stats.h"
#include "van_loan.h"
#include "osampc/position_filter.h"

#define IMU_DT 0.002 /* 500 Hz */

/* Body -> world rotation of the unit quaternion (w, x, y, z). */
static void rotation(const double q[4], double R[3][3])
{
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0][0] = 1 - 2 * (y * y + z * z);
    R[0][1] = 2 * (x * y - w * z);
    R[0][2] = 2 * (x * z + w * y);
    R[1][0] = 2 * (x * y + w * z);
    R[1][1] = 1 - 2 * (x * x + z * z);
    R[1][2] = 2 * (y * z - w * x);
    R[2][0] = 2 * (x * z - w * y);
    R[2][1] = 2 * (y * z + w * x);
    R[2][2] = 1 - 2 * (x * x + y * y);
}

/* The attitude and thrust of a multirotor whose thrust gives the world
 * acceleration a: body z along a + g e3, U1 = M |a + g e3| (the shortest
 * rotation from e3). */
static void thrust_for(double M, double g, const double a[3], double q[4], double *U1)
{
    double z[3] = { a[0], a[1], a[2] + g }, n = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]), m;
    int i;
    for (i = 0; i < 3; i++) z[i] /= n;
    *U1 = M * n;
    q[0] = 1.0 + z[2];
    q[1] = -z[1];
    q[2] = z[0];
    q[3] = 0.0;
    m = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    for (i = 0; i < 4; i++) q[i] /= m;
}

/* The accelerometer of a body at attitude q with thrust U1 when the external
 * force gives the world specific force r = d/M + noise: f_m = e3 U1/M + R' r. */
static void accelerometer(double M, const double q[4], double U1, const double r[3], double f_m[3])
{
    double R[3][3];
    int i;
    rotation(q, R);
    for (i = 0; i < 3; i++) f_m[i] = R[0][i] * r[0] + R[1][i] * r[1] + R[2][i] * r[2];
    f_m[2] += U1 / M;
}

static unsigned feed_imu(osa_posfilter *f, const double q[4], const double f_m[3], double U1)
{
    osa_real qr[4], fr[3];
    int i;
    for (i = 0; i < 4; i++) qr[i] = (osa_real)q[i];
    for (i = 0; i < 3; i++) fr[i] = (osa_real)f_m[i];
    return osa_posfilter_imu(f, qr, fr, (osa_real)U1, (osa_real)IMU_DT);
}

static unsigned feed_position(osa_posfilter *f, const double z[3], double latency)
{
    osa_real zr[3] = { (osa_real)z[0], (osa_real)z[1], (osa_real)z[2] };
    return osa_posfilter_position(f, zr, (osa_real)latency);
}

/* NEES of the 9-dim state (the axes are independent: block-diagonal P). */
static double nees9(const osa_posfilter *f, const double x[3][3])
{
    double s = 0.0;
    int a, i, j;
    for (a = 0; a < 3; a++) {
        osa_real xh[3], P[3][3];
        double e[3], Pd[3][3];
        osa_posfilter_axis(f, a, xh, P);
        for (i = 0; i < 3; i++) {
            e[i] = x[a][i] - (double)xh[i];
            for (j = 0; j < 3; j++) Pd[i][j] = (double)P[i][j];
        }
        s += quad_inv3(Pd, e);
    }
    return s;
}

static double nis3(const osa_posfilter *f)
{
    double s = 0.0;
    int a;
    for (a = 0; a < 3; a++) {
        osa_real nu, S;
        osa_posfilter_innovation(f, a, &nu, &S);
        s += (double)nu * (double)nu / (double)S;
    }
    return s;
}

/* ---------- truth from the filter's own model ---------- */

typedef struct {
    int n_steps;      /* IMU samples */
    int pos_every;    /* a position measurement every this many samples */
    int delay_steps;  /* its latency in samples */
    int told_latency; /* 1: the filter is told the latency; 0: it takes it as current */
    double acc_amp;   /* amplitude of the commanded (known) acceleration [m/s^2] */
    double acc_omega; /* its angular frequency [rad/s] */
    int eval_every;   /* NEES every this many samples */
    double rmse_from; /* position RMSE over t >= this [s] */
} scenario;

#define MAX_EVAL 1000
#define MAX_POS  1000
#define PENDING  64

typedef struct {
    double nees[MAX_EVAL], nis[MAX_POS], se_pos, n_se;
    int n_eval, n_nis;
} tally;

/* One run: the truth x' = Phi x + Gam a + w per axis (a the thrust's known
 * world acceleration), the accelerometer measuring d/M with the filter's
 * noise density, positions with sigma_pos, delivered delay_steps late. */
static void model_run(const osa_posfilter_params *p, const scenario *sc, unsigned seed, tally *t)
{
    const double M = (double)p->mass, g = (double)p->gravity, dt = IMU_DT;
    const double sig_a = (double)p->accel_noise_density / sqrt(dt);
    double Phi[3][3], Gam[3], Qd[3][3], Lq[3][3], x[3][3];
    double pend[PENDING][3];
    int pend_at[PENDING], n_pend = 0, k, a, i, j, n_nis = 0, n_eval = 0;
    osa_posfilter f;
    osa_real pos0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    rng r;

    discretise(1.0 / M, (double)p->q_accel, (double)p->q_force, dt, Phi, Gam, Qd);
    chol3(Qd, Lq);
    rng_seed(&r, seed);
    osa_posfilter_init(&f, p);
    osa_posfilter_reset(&f, pos0);
    /* The truth starts as the filter's prior says. */
    for (a = 0; a < 3; a++) {
        x[a][0] = (double)p->sigma_pos[a] * rng_normal(&r);
        x[a][1] = (double)p->sigma0_vel * rng_normal(&r);
        x[a][2] = (double)p->sigma0_force[a] * rng_normal(&r);
    }
    for (k = 1; k <= sc->n_steps; k++) {
        double tk = k * dt, acc[3], q[4], U1, res[3], f_m[3];
        acc[0] = sc->acc_amp * -cos(sc->acc_omega * tk);
        acc[1] = sc->acc_amp * -sin(sc->acc_omega * tk);
        acc[2] = 0.3 * sc->acc_amp * sin(2.0 * sc->acc_omega * tk);
        for (a = 0; a < 3; a++) {
            double n[3], xn[3];
            for (i = 0; i < 3; i++) n[i] = rng_normal(&r);
            for (i = 0; i < 3; i++) {
                xn[i] = Gam[i] * acc[a];
                for (j = 0; j < 3; j++) xn[i] += Phi[i][j] * x[a][j] + Lq[i][j] * n[j];
            }
            memcpy(x[a], xn, sizeof xn);
            res[a] = x[a][2] / M + sig_a * rng_normal(&r);
        }
        thrust_for(M, g, acc, q, &U1);
        accelerometer(M, q, U1, res, f_m);
        CHECK(feed_imu(&f, q, f_m, U1) == 0, "imu sample %d refused", k);
        if (k % sc->pos_every == 0 && n_pend < PENDING) {
            for (a = 0; a < 3; a++)
                pend[n_pend][a] = x[a][0] + (double)p->sigma_pos[a] * rng_normal(&r);
            pend_at[n_pend++] = k + sc->delay_steps;
        }
        while (n_pend > 0 && pend_at[0] == k) {
            unsigned st = feed_position(&f, pend[0], sc->told_latency ? sc->delay_steps * dt : 0.0);
            CHECK(st == 0, "position at sample %d: status %u", k, st);
            if (n_nis < MAX_POS) t->nis[n_nis++] += nis3(&f);
            memmove(pend, pend + 1, (size_t)(n_pend - 1) * sizeof pend[0]);
            memmove(pend_at, pend_at + 1, (size_t)(n_pend - 1) * sizeof pend_at[0]);
            n_pend--;
        }
        if (k % sc->eval_every == 0 && n_eval < MAX_EVAL) t->nees[n_eval++] += nees9(&f, x);
        if (tk >= sc->rmse_from) {
            osa_real ph[3];
            osa_posfilter_get(&f, ph, 0, 0, 0);
            for (a = 0; a < 3; a++)
                t->se_pos += (x[a][0] - (double)ph[a]) * (x[a][0] - (double)ph[a]);
            t->n_se += 1.0;
        }
    }
    t->n_eval = n_eval;
    t->n_nis = n_nis;
}

#define N_RUNS 100

/* The run-averaged NEES (9 dof) and NIS (3 dof) against their chi-square
 * 95 % bands; each sample is inside with probability 0.95 for a consistent
 * filter, the test asks at least min_in of them. */
static void check_bands(const char *name, const tally *t, double min_in)
{
    double nees_lo = chi2_quantile(0.025, 9.0 * N_RUNS) / N_RUNS,
           nees_hi = chi2_quantile(0.975, 9.0 * N_RUNS) / N_RUNS;
    double nis_lo = chi2_quantile(0.025, 3.0 * N_RUNS) / N_RUNS,
           nis_hi = chi2_quantile(0.975, 3.0 * N_RUNS) / N_RUNS;
    double nees_mean = 0.0;
    int k, nees_in = 0, nis_in = 0;
    for (k = 0; k < t->n_eval; k++) {
        double v = t->nees[k] / N_RUNS;
        nees_in += v >= nees_lo && v <= nees_hi;
        nees_mean += v / t->n_eval;
    }
    for (k = 0; k < t->n_nis; k++) {
        double v = t->nis[k] / N_RUNS;
        nis_in += v >= nis_lo && v <= nis_hi;
    }
    printf("%s: run-averaged NEES in [%.3f, %.3f] at %d of %d samples (mean %.2f, 9 expected), "
           "NIS in [%.3f, %.3f] at %d of %d\n",
           name, nees_lo, nees_hi, nees_in, t->n_eval, nees_mean, nis_lo, nis_hi, nis_in, t->n_nis);
    CHECK(nees_in >= min_in * t->n_eval, "%s: NEES in band at only %d of %d", name, nees_in,
          t->n_eval);
    CHECK(nis_in >= min_in * t->n_nis, "%s: NIS in band at only %d of %d", name, nis_in, t->n_nis);
}

/* ---------- 1. consistency ---------- */

static void test_consistency(void)
{
    static tally t; /* big: not on the stack */
    osa_posfilter_params p;
    scenario sc = { 1000, 5, 5, 1, 2.0, 1.3, 5, 1.0 };
    unsigned run;
    /* The band bounds against scipy.stats.chi2.ppf (independent software). */
    CHECK_NEAR(chi2_quantile(0.025, 900.0), 818.75597901, 1e-4, "chi2 2.5 % quantile, 900 dof");
    CHECK_NEAR(chi2_quantile(0.975, 900.0), 985.03202694, 1e-4, "chi2 97.5 % quantile, 900 dof");
    memset(&t, 0, sizeof t);
    osa_posfilter_params_default(&p); /* motion capture, 1 mm */
    for (run = 0; run < N_RUNS; run++) model_run(&p, &sc, 1000u + run, &t);
    check_bands("mocap 100 Hz, 10 ms late", &t, 0.90);
}

/* ---------- 2. latency compensation ---------- */

/* Re-propagation is exact: the filter told its measurements late, and out
 * of order (the one taken first arrives last), ends where a filter that had
 * them on time is. */
static void test_late_equals_on_time(void)
{
    osa_posfilter_params p;
    osa_posfilter on_time, late;
    osa_real pos0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) }, a[3][3], b[3][3], Pa[3][3], Pb[3][3];
    double z[3] = { 0.3, -0.2, 0.1 }, z2[3] = { -0.1, 0.25, 0.05 }, worst_x = 0.0, worst_P = 0.0;
    const int n_late = 40;
    rng r;
    int k, ax, i, j;
    osa_posfilter_params_default(&p);
    osa_posfilter_params_sensor(&p, OSA_PF_SENSOR_GNSS);
    osa_posfilter_init(&on_time, &p);
    osa_posfilter_init(&late, &p);
    osa_posfilter_reset(&on_time, pos0);
    osa_posfilter_reset(&late, pos0);
    rng_seed(&r, 5u);
    for (k = 1; k <= 200; k++) {
        double acc[3] = { 0.5 * rng_normal(&r), 0.5 * rng_normal(&r), 0.2 * rng_normal(&r) }, q[4],
               U1, res[3] = { 0.1 * rng_normal(&r), 0.1 * rng_normal(&r), -1.0 }, f_m[3];
        thrust_for((double)p.mass, (double)p.gravity, acc, q, &U1);
        accelerometer((double)p.mass, q, U1, res, f_m);
        feed_imu(&on_time, q, f_m, U1);
        feed_imu(&late, q, f_m, U1);
        if (k == 100) feed_position(&on_time, z, 0.0);
        if (k == 120) feed_position(&on_time, z2, 0.0);
        if (k == 130) CHECK(feed_position(&late, z2, 10 * IMU_DT) == 0, "late measurement refused");
        if (k == 100 + n_late)
            CHECK(feed_position(&late, z, n_late * IMU_DT) == 0, "late measurement refused");
    }
    for (ax = 0; ax < 3; ax++) {
        osa_posfilter_axis(&on_time, ax, a[ax], Pa);
        osa_posfilter_axis(&late, ax, b[ax], Pb);
        for (i = 0; i < 3; i++) {
            worst_x = fmax(worst_x, fabs((double)a[ax][i] - (double)b[ax][i]) /
                                        (1.0 + fabs((double)a[ax][i])));
            for (j = 0; j < 3; j++)
                worst_P = fmax(worst_P, fabs((double)Pa[i][j] - (double)Pb[i][j]) /
                                            sqrt((double)Pa[i][i] * (double)Pa[j][j]));
        }
    }
    printf("late by 10 and %d samples, out of order, vs on time: worst state difference %.2e "
           "(relative), covariance "
           "%.2e (of sigma_i sigma_j)\n",
           n_late, worst_x, worst_P);
    CHECK(worst_x < 1e3 * (double)OSA_REAL_EPS, "state differs by %.3g", worst_x);
    CHECK(worst_P < 1e3 * (double)OSA_REAL_EPS, "covariance differs by %.3g", worst_P);
}

static void test_latency_gnss(void)
{
    static tally comp, naive;
    osa_posfilter_params p;
    /* 10 s at 500 Hz, GNSS at 10 Hz 100 ms late, a 5 m/s^2 circle-like
     * acceleration (speeds up to 10 m/s): the lag is up to 1 m. */
    scenario sc = { 5000, 50, 50, 1, 5.0, 1.0, 50, 5.0 };
    double rmse_comp, rmse_naive;
    unsigned run;
    memset(&comp, 0, sizeof comp);
    memset(&naive, 0, sizeof naive);
    osa_posfilter_params_default(&p);
    osa_posfilter_params_sensor(&p, OSA_PF_SENSOR_GNSS);
    /* A prior force of the filter's default 10 N on z would, as the truth's
     * initial force, fly the truth at 100 m/s: 0.5 N for both, every axis. */
    p.sigma0_force[0] = p.sigma0_force[1] = p.sigma0_force[2] = OSA_R(0.5);
    for (run = 0; run < N_RUNS; run++) model_run(&p, &sc, 5000u + run, &comp);
    sc.told_latency = 0;
    for (run = 0; run < N_RUNS; run++) model_run(&p, &sc, 5000u + run, &naive);
    rmse_comp = sqrt(comp.se_pos / comp.n_se);
    rmse_naive = sqrt(naive.se_pos / naive.n_se);
    printf("GNSS sigma %.1f m, 100 ms late, t in [5, 10] s, 100 seeds: position RMSE (3-D) "
           "compensated %.3f m, taken as current %.3f m\n",
           (double)p.sigma_pos[0], rmse_comp, rmse_naive);
    /* 85 %, not 90 %: at 10 Hz with sigma 1 m an error lasts seconds, so the
     * 100 samples of a run are few independent ones and the fraction inside
     * scatters more (88 to 96 % over four seed bases; means 8.8 to 9.2). */
    check_bands("GNSS 10 Hz, 100 ms late, compensated", &comp, 0.85);
    CHECK(rmse_comp < 0.6 * rmse_naive, "compensation: RMSE %.3f m not well below %.3f m",
          rmse_comp, rmse_naive);
}

/* ---------- 3. payload force from the accelerometer and U1 ---------- */

static void test_payload_force(void)
{
    osa_posfilter_params p;
    osa_posfilter f;
    osa_real pos0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(1.0) };
    const double dt = IMU_DT, t_hook = 1.0, t_drop = 5.0, t_end = 8.0, band = 0.3;
    const double q_level[4] = { 1.0, 0.0, 0.0, 0.0 };
    double M, g, sig_a, pz = 1.0, vz = 0.0, U1, last_out_on = t_hook, last_out_off = t_drop,
                        fxy_max = 0.0;
    double pend[PENDING][3];
    int pend_at[PENDING], n_pend = 0, k, steps = (int)(t_end / dt + 0.5), a;
    rng r;
    osa_posfilter_params_default(&p); /* motion capture at 100 Hz, 10 ms late */
    M = (double)p.mass;
    g = (double)p.gravity;
    sig_a = (double)p.accel_noise_density / sqrt(dt);
    U1 = M * g;
    osa_posfilter_init(&f, &p);
    osa_posfilter_reset(&f, pos0);
    rng_seed(&r, 11u);
    for (k = 1; k <= steps; k++) {
        double t = k * dt, dz = (t > t_hook && t <= t_drop) ? -6.0 : 0.0, az, res[3], f_m[3];
        osa_real ph[3], vh[3], Fh[3];
        /* The plant over the last interval, U1 held (exact for a constant acceleration). */
        az = (U1 + dz) / M - g;
        pz += vz * dt + 0.5 * az * dt * dt;
        vz += az * dt;
        res[0] = sig_a * rng_normal(&r);
        res[1] = sig_a * rng_normal(&r);
        res[2] = dz / M + sig_a * rng_normal(&r);
        accelerometer(M, q_level, U1, res, f_m);
        feed_imu(&f, q_level, f_m, U1);
        if (k % 5 == 0) {
            for (a = 0; a < 3; a++) pend[n_pend][a] = (a == 2 ? pz : 0.0) + 1e-3 * rng_normal(&r);
            pend_at[n_pend++] = k + 5;
        }
        if (n_pend > 0 && pend_at[0] == k) {
            feed_position(&f, pend[0], 5 * dt);
            memmove(pend, pend + 1, (size_t)(n_pend - 1) * sizeof pend[0]);
            memmove(pend_at, pend_at + 1, (size_t)(n_pend - 1) * sizeof pend_at[0]);
            n_pend--;
        }
        osa_posfilter_get(&f, ph, vh, Fh, 0);
        if (t > t_hook && t <= t_drop && fabs((double)Fh[2] + 6.0) > band) last_out_on = t;
        if (t > t_drop && fabs((double)Fh[2]) > band) last_out_off = t;
        if (t > t_hook + 2.0)
            fxy_max = fmax(fxy_max, fmax(fabs((double)Fh[0]), fabs((double)Fh[1])));
        /* Altitude hold at 1 m on the estimate, the force estimate fed forward:
         * the command of this sample is held over the next interval. */
        U1 = M * (g + 4.0 * (1.0 - (double)ph[2]) - 4.0 * (double)vh[2]) - (double)Fh[2];
        if (U1 < 0.0) U1 = 0.0;
    }
    printf("payload 6 N at %.0f s, dropped at %.0f s: Fz_hat within 5 %% of -6 N %.3f s after the "
           "hook, within 0.3 N of 0 %.3f s after the drop; max |Fx_hat|, |Fy_hat| %.4f N; z %.3f "
           "m\n",
           t_hook, t_drop, last_out_on - t_hook + dt, last_out_off - t_drop + dt, fxy_max, pz);
    CHECK(last_out_on - t_hook + dt <= 2.0,
          "Fz_hat reached -6 N +- 5 %% only %.2f s after the hook", last_out_on - t_hook + dt);
    CHECK(last_out_off - t_drop + dt <= 2.0, "Fz_hat back to 0 only %.2f s after the drop",
          last_out_off - t_drop + dt);
    CHECK(fxy_max < band, "no force on x, y: %.3f N", fxy_max);
    CHECK(fabs(pz - 1.0) < 0.1, "the vehicle held its altitude on the estimate (z = %.3f m)", pz);
}

static void test_landed(void)
{
    osa_posfilter_params p;
    osa_posfilter f;
    osa_real pos0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    const double q_level[4] = { 1.0, 0.0, 0.0, 0.0 }, payload = 6.0;
    double M, g, sig_a, U1, vel_max = 0.0, t_learned = -1.0;
    int k, a, force_zero = 1;
    rng r;
    osa_posfilter_params_default(&p); /* motion capture, 10 ms late */
    M = (double)p.mass;
    g = (double)p.gravity;
    sig_a = (double)p.accel_noise_density / sqrt(IMU_DT);
    osa_posfilter_init(&f, &p);
    osa_posfilter_reset(&f, pos0);
    rng_seed(&r, 5u);
    /* 1 s on the ground with half the hover thrust: the ground's reaction
     * M g - U1 is what the accelerometer sees beyond the thrust. */
    U1 = 0.5 * M * g;
    osa_posfilter_set_landed(&f, 1);
    for (k = 1; k <= 1000; k++) {
        double res[3], f_m[3], z[3];
        osa_real vh[3], Fh[3];
        if (k == 501) { /* airborne, hovering with the payload on exactly its thrust */
            osa_posfilter_set_landed(&f, 0);
            U1 = M * g + payload;
        }
        for (a = 0; a < 3; a++) res[a] = sig_a * rng_normal(&r);
        res[2] += k <= 500 ? (M * g - U1) / M : -payload / M;
        accelerometer(M, q_level, U1, res, f_m);
        feed_imu(&f, q_level, f_m, U1);
        if (k % 5 == 0 && k > 5) { /* the truth stays at the origin; 5 samples late */
            for (a = 0; a < 3; a++) z[a] = 1e-3 * rng_normal(&r);
            CHECK(feed_position(&f, z, 5 * IMU_DT) == 0, "position fix at sample %d", k);
        }
        osa_posfilter_get(&f, 0, vh, Fh, 0);
        if (k <= 500) {
            for (a = 0; a < 3; a++) {
                if (Fh[a] != OSA_R(0.0)) force_zero = 0;
                if (k > 100) vel_max = fmax(vel_max, fabs((double)vh[a])); /* past the start */
            }
        } else if (fabs((double)Fh[2] + payload) > 0.05 * payload) {
            t_learned = -1.0;
        } else if (t_learned < 0.0) {
            t_learned = (k - 500) * IMU_DT;
        }
    }
    printf("landed 1 s: max |v_hat| %.4f m/s after 0.2 s; airborne: Fz_hat within 5 %% of -6 N "
           "from %.3f s on\n",
           vel_max, t_learned);
    CHECK(force_zero, "landed: force estimate exactly 0 at every sample");
    CHECK(vel_max < 0.05, "landed: |v_hat| up to %.4f m/s", vel_max);
    CHECK(t_learned > 0.0 && t_learned <= 1.0, "6 N payload learned only at %.3f s", t_learned);
}

/* After 30 s without a position fix P00 / r is ~1e10, beyond 1 / eps of
 * float: the first fix must still be taken (Joseph form) and bring the
 * position back. */
static void test_fix_after_outage(void)
{
    osa_posfilter_params p;
    osa_posfilter f;
    osa_real pos0[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) }, x[3], P[3][3], drift = OSA_R(0.0);
    const double q_level[4] = { 1.0, 0.0, 0.0, 0.0 };
    double M, sig_a, P00_before = 0.0, r;
    int k, a, worst_status = 0;
    rng rn;
    osa_posfilter_params_default(&p); /* motion capture, 1 mm */
    M = (double)p.mass;
    sig_a = (double)p.accel_noise_density / sqrt(IMU_DT);
    r = (double)p.sigma_pos[0] * (double)p.sigma_pos[0];
    osa_posfilter_init(&f, &p);
    osa_posfilter_reset(&f, pos0);
    rng_seed(&rn, 3u);
    for (k = 1; k <= 16000; k++) {
        double res[3] = { sig_a * rng_normal(&rn), sig_a * rng_normal(&rn),
                          sig_a * rng_normal(&rn) },
               f_m[3];
        accelerometer(M, q_level, M * (double)p.gravity, res, f_m);
        feed_imu(&f, q_level, f_m, M * (double)p.gravity);
        if (k == 15000) {
            osa_posfilter_axis(&f, 0, x, P);
            P00_before = (double)P[0][0];
            drift = x[0];
        }
        if (k >= 15000 && k % 5 == 0) {
            double z[3] = { 1e-3 * rng_normal(&rn), 1e-3 * rng_normal(&rn),
                            1e-3 * rng_normal(&rn) };
            unsigned st = feed_position(&f, z, 0.0);
            if (st) worst_status = (int)st;
            if (k == 15000) {
                osa_posfilter_axis(&f, 0, x, P);
                printf(
                    "after 30 s without a fix: P00 = %.3g m^2 (r = %.1g), drift %.3f m; after the "
                    "first fix P00 = %.4g m^2, x = %.4f m\n",
                    P00_before, r, (double)drift, (double)P[0][0], (double)x[0]);
                CHECK(fabs((double)P[0][0] - r) < 0.05 * r, "P00 after the fix %.3g, not ~r = %.3g",
                      (double)P[0][0], r);
                CHECK(fabs((double)x[0]) < 5e-3, "the fix did not bring x back: %.4f m",
                      (double)x[0]);
            }
        }
    }
    CHECK(P00_before / r > 1e8, "the outage made P00 / r large (%.3g)", P00_before / r);
    CHECK(worst_status == 0, "a fix after the outage was refused: status %d", worst_status);
    for (a = 0; a < 3; a++) {
        osa_posfilter_axis(&f, a, x, P);
        CHECK(P[0][0] > 0 && P[1][1] > 0 && P[2][2] > 0 && fabs((double)x[0]) < 5e-3,
              "axis %d after 2 s of fixes: P diag %.3g %.3g %.3g, x %.4f", a, (double)P[0][0],
              (double)P[1][1], (double)P[2][2], (double)x[0]);
    }
}

/* ---------- 4. robustness ---------- */

static int filter_finite(const osa_posfilter *f)
{
    osa_real x[3][3], P[3][3], acc[3];
    int ax, i, j;
    osa_posfilter_get(f, x[0], x[1], x[2], acc);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (!isfinite((double)x[i][j])) return 0;
    for (i = 0; i < 3; i++)
        if (!isfinite((double)acc[i])) return 0;
    for (ax = 0; ax < 3; ax++) {
        osa_real xa[3], nu, S;
        osa_posfilter_axis(f, ax, xa, P);
        osa_posfilter_innovation(f, ax, &nu, &S);
        if (!isfinite((double)nu) || !isfinite((double)S)) return 0;
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++)
                if (!isfinite((double)P[i][j])) return 0;
    }
    return 1;
}

/* The estimate: state, covariance, innovations and world acceleration. */
static int same_estimate(const osa_posfilter *a, const osa_posfilter *b)
{
    return memcmp(a->axis, b->axis, sizeof a->axis) == 0 &&
           memcmp(a->acc_world, b->acc_world, sizeof a->acc_world) == 0 &&
           memcmp(a->pos_innov, b->pos_innov, sizeof a->pos_innov) == 0 &&
           memcmp(a->pos_S, b->pos_S, sizeof a->pos_S) == 0 && a->head == b->head &&
           a->count == b->count;
}

static osa_real nasty(rng *r, double typical)
{
    double u = rng_uniform(r);
    if (u < 0.05) return (osa_real)NAN;
    if (u < 0.08) return (osa_real)INFINITY;
    if (u < 0.11) return (osa_real)-INFINITY;
    if (u < 0.16) return (osa_real)((rng_uniform(r) - 0.5) * 2e30);
    if (u < 0.21) return (osa_real)((rng_uniform(r) - 0.5) * 2e6); /* at the acceptance limit */
    return (osa_real)((rng_uniform(r) - 0.5) * 2.0 * typical);
}

static void test_rejects_bad_input(void)
{
    static osa_posfilter f, before;
    osa_posfilter_params p;
    const osa_real q1[4] = { OSA_R(1.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) },
                   fm[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(9.81) }, z0[3] = { 0, 0, 0 };
    const osa_real bad[] = { (osa_real)NAN, (osa_real)INFINITY, (osa_real)-INFINITY, OSA_R(1e30),
                             OSA_R(-2e6) };
    const osa_real dt = OSA_R(0.002);
    int k, i, b;
    osa_posfilter_params_default(&p);
    osa_posfilter_init(&f, &p);
    osa_posfilter_reset(&f, z0);
    for (k = 0; k < 50; k++) osa_posfilter_imu(&f, q1, fm, p.mass * p.gravity, dt);
    osa_posfilter_position(&f, z0, OSA_R(0.01));
    before = f;
    for (b = 0; b < (int)(sizeof bad / sizeof bad[0]); b++) {
        for (i = 0; i < 4; i++) {
            osa_real q[4];
            memcpy(q, q1, sizeof q);
            q[i] = bad[b];
            CHECK(osa_posfilter_imu(&f, q, fm, OSA_R(6.0), dt) & OSA_PF_STATUS_BAD_INPUT,
                  "q[%d] = %g accepted", i, (double)bad[b]);
        }
        for (i = 0; i < 3; i++) {
            osa_real m[3], z[3];
            memcpy(m, fm, sizeof m);
            memcpy(z, z0, sizeof z);
            m[i] = z[i] = bad[b];
            CHECK(osa_posfilter_imu(&f, q1, m, OSA_R(6.0), dt) & OSA_PF_STATUS_BAD_INPUT,
                  "f_m[%d] = %g accepted", i, (double)bad[b]);
            CHECK(osa_posfilter_position(&f, z, OSA_R(0.01)) & OSA_PF_STATUS_BAD_INPUT,
                  "pos[%d] = %g accepted", i, (double)bad[b]);
        }
        CHECK(osa_posfilter_imu(&f, q1, fm, bad[b], dt) & OSA_PF_STATUS_BAD_INPUT,
              "U1 = %g accepted", (double)bad[b]);
        if (b < 2)
            CHECK(osa_posfilter_position(&f, z0, bad[b]) & OSA_PF_STATUS_BAD_INPUT,
                  "latency %g accepted", (double)bad[b]);
    }
    {
        const osa_real bad_dt[] = { OSA_R(0.0), OSA_R(-0.002), (osa_real)NAN, OSA_R(1.5),
                                    (osa_real)INFINITY };
        const osa_real q_small[4] = { OSA_R(0.1), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
        for (i = 0; i < 5; i++)
            CHECK(osa_posfilter_imu(&f, q1, fm, OSA_R(6.0), bad_dt[i]) & OSA_PF_STATUS_BAD_INPUT,
                  "dt = %g accepted", (double)bad_dt[i]);
        CHECK(osa_posfilter_imu(&f, q_small, fm, OSA_R(6.0), dt) & OSA_PF_STATUS_BAD_INPUT,
              "a quaternion of norm 0.1 accepted");
        CHECK(osa_posfilter_position(&f, z0, OSA_R(-0.001)) & OSA_PF_STATUS_BAD_INPUT,
              "negative latency accepted");
        /* 51 samples are in the ring: 0.1 s back is beyond them. */
        CHECK(osa_posfilter_position(&f, z0, OSA_R(0.2)) & OSA_PF_STATUS_TOO_OLD,
              "latency beyond the samples since the reset accepted");
    }
    CHECK(same_estimate(&f, &before), "a rejected input changed the estimate");

    /* A full ring: OSA_PF_MAX_DELAY_STEPS samples back is the oldest one. */
    for (k = 0; k < 2 * OSA_PF_MAX_DELAY_STEPS; k++)
        osa_posfilter_imu(&f, q1, fm, p.mass * p.gravity, dt);
    before = f;
    CHECK(osa_posfilter_position(&f, z0, (osa_real)(OSA_PF_MAX_DELAY_STEPS + 1) * dt) &
              OSA_PF_STATUS_TOO_OLD,
          "a latency beyond the buffer accepted");
    CHECK(same_estimate(&f, &before), "a too old measurement changed the estimate");
    CHECK(osa_posfilter_position(&f, z0, (osa_real)OSA_PF_MAX_DELAY_STEPS * dt) == 0,
          "the oldest sample in the buffer refused");

    /* Bad parameters, field by field: flagged, frozen, finite. */
    for (i = 1; i <= 8; i++) {
        osa_posfilter_params q = p;
        osa_real *fields[8] = {
            &q.mass,    &q.gravity, &q.accel_noise_density, &q.sigma_pos[1],
            &q.q_accel, &q.q_force, &q.sigma0_vel,          &q.sigma0_force[2]
        };
        *fields[i - 1] = i == 2 || i == 5 ? OSA_R(-1.0) : OSA_R(0.0);
        CHECK(osa_posfilter_params_check(&q) == i, "params field %d: check gives %d", i,
              osa_posfilter_params_check(&q));
        *fields[i - 1] = (osa_real)NAN;
        CHECK(osa_posfilter_params_check(&q) == i, "params field %d NaN: check gives %d", i,
              osa_posfilter_params_check(&q));
        osa_posfilter_init(&f, &q);
        CHECK(osa_posfilter_imu(&f, q1, fm, OSA_R(6.0), dt) == OSA_PF_STATUS_BAD_PARAMS,
              "bad params not flagged");
        CHECK(osa_posfilter_position(&f, z0, OSA_R(0.0)) == OSA_PF_STATUS_BAD_PARAMS,
              "bad params not flagged (position)");
        CHECK(filter_finite(&f), "bad params: estimate not finite");
    }
    for (i = 0; i < 2; i++) { /* the lateral priors too */
        osa_posfilter_params q = p;
        q.sigma0_force[i] = OSA_R(0.0);
        CHECK(osa_posfilter_params_check(&q) == 8, "sigma0_force[%d] = 0: check gives %d", i,
              osa_posfilter_params_check(&q));
    }
    CHECK(osa_posfilter_params_check(&p) == 0, "the defaults are usable");
}

static void test_never_non_finite(void)
{
    static osa_posfilter f, before;
    osa_posfilter_params p;
    rng r;
    long flagged = 0, wrong = 0, steps = 0;
    int trial, k, i;
    osa_posfilter_params_default(&p);
    rng_seed(&r, 77u);
    for (trial = 0; trial < 300; trial++) {
        osa_real z0[3] = { nasty(&r, 10.0), nasty(&r, 10.0), nasty(&r, 10.0) };
        if (trial % 2) osa_posfilter_params_sensor(&p, OSA_PF_SENSOR_GNSS);
        osa_posfilter_init(&f, &p);
        osa_posfilter_reset(&f, z0);
        CHECK(filter_finite(&f), "reset from a nasty position: not finite");
        for (k = 0; k < 200; k++) {
            osa_real q[4], fm[3], U1, dt, pos[3], lat;
            int bad_in = 0;
            unsigned st;
            for (i = 0; i < 4; i++) q[i] = k % 4 ? (osa_real)rng_normal(&r) : nasty(&r, 1.0);
            for (i = 0; i < 3; i++)
                fm[i] = k % 3 ? (osa_real)(20.0 * rng_normal(&r)) : nasty(&r, 50.0);
            U1 = k % 5 ? (osa_real)(20.0 * rng_uniform(&r)) : nasty(&r, 50.0);
            dt = k % 7 ? OSA_R(0.002) : nasty(&r, 0.01);
            before = f;
            st = osa_posfilter_imu(&f, q, fm, U1, dt);
            for (i = 0; i < 4; i++) bad_in |= !isfinite((double)q[i]) || fabs((double)q[i]) > 2.0;
            for (i = 0; i < 3; i++) bad_in |= !isfinite((double)fm[i]) || fabs((double)fm[i]) > 1e6;
            bad_in |= !isfinite((double)U1) || fabs((double)U1) > 1e6;
            bad_in |= !((double)dt >= 1e-6) || !((double)dt <= 1.0);
            if (bad_in) {
                flagged++;
                wrong += !(st & OSA_PF_STATUS_BAD_INPUT) || !same_estimate(&f, &before);
            }
            if (k % 5 == 4) {
                for (i = 0; i < 3; i++)
                    pos[i] = k % 3 ? (osa_real)(5.0 * rng_normal(&r)) : nasty(&r, 100.0);
                lat = k % 9 ? (osa_real)(0.2 * rng_uniform(&r)) : nasty(&r, 0.5);
                before = f;
                st = osa_posfilter_position(&f, pos, lat);
                bad_in = !(lat >= 0) || !isfinite((double)lat);
                for (i = 0; i < 3; i++)
                    bad_in |= !isfinite((double)pos[i]) || fabs((double)pos[i]) > 1e6;
                if (bad_in) {
                    flagged++;
                    wrong += !(st & OSA_PF_STATUS_BAD_INPUT) || !same_estimate(&f, &before);
                }
                if (st & OSA_PF_STATUS_TOO_OLD) wrong += !same_estimate(&f, &before);
            }
            steps++;
            if (!filter_finite(&f)) {
                CHECK(0, "trial %d sample %d: estimate not finite", trial, k);
                return;
            }
        }
    }
    printf("robustness: %ld calls, %ld with a bad input, %ld of them not flagged or not kept\n",
           steps, flagged, wrong);
    CHECK(flagged > 1000, "the nasty inputs were exercised (%ld)", flagged);
    CHECK(wrong == 0, "%ld bad inputs not flagged or changed the estimate", wrong);
}

static const check_case cases[] = {
    CASE(test_consistency),      CASE(test_late_equals_on_time),
    CASE(test_latency_gnss),     CASE(test_payload_force),
    CASE(test_fix_after_outage), CASE(test_rejects_bad_input),
    CASE(test_never_non_finite), CASE(test_landed),
};

int main(void) { return check_run("test_core_position_filter", cases, CHECK_NCASES(cases)); }
