/* The attitude filter of the sensing model "imu+position" (MEKF,
 * core/src/attitude_filter.c):
 *  1. consistency: a rotating body whose gyro, bias walk, accelerometer and
 *     yaw follow exactly the filter's assumed noises, 100 seeds: the
 *     run-averaged NEES (6 dof) and accelerometer NIS (3 dof) lie in their
 *     chi-square 95 % bands;
 *  2. convergence from a 20 deg attitude error with an unknown gyro bias;
 *  3. the Euler angles and rates for the controller against finite differences;
 *  4. robustness: non-finite input keeps the estimate and raises a bit. */
#include <math.h>
#include <string.h>
#include "check.h"
#include "stats.h"
#include "osampc/attitude_filter.h"

/* ---------- double-precision truth ---------- */

static void dquat_mul(const double a[4], const double b[4], double c[4])
{
    double r[4];
    r[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    r[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    r[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    r[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    memcpy(c, r, sizeof r);
}

static void dquat_exp(const double v[3], double q[4])
{
    double a = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double s = a > 1e-12 ? sin(0.5 * a) / a : 0.5;
    q[0] = cos(0.5 * a);
    q[1] = s * v[0];
    q[2] = s * v[1];
    q[3] = s * v[2];
}

static void dquat_normalise(double q[4])
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    int i;
    for (i = 0; i < 4; i++) q[i] /= n;
}

/* Body-frame specific force of a body at rest in gravity: R' g e3. */
static void gravity_in_body(const double q[4], double g, double f[3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    f[0] = g * 2.0 * (x * z - w * y);
    f[1] = g * 2.0 * (y * z + w * x);
    f[2] = g * (1.0 - 2.0 * (x * x + y * y));
}

static double yaw_of(const double q[4])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    return atan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z));
}

/* Attitude error in body axes: 2 vec(q_hat^-1 (x) q_true), sign of the short way. */
static void attitude_error(const osa_real qh[4], const double qt[4], double e[3])
{
    double inv[4] = { (double)qh[0], -(double)qh[1], -(double)qh[2], -(double)qh[3] }, d[4];
    dquat_mul(inv, qt, d);
    if (d[0] < 0.0) {
        d[0] = -d[0];
        d[1] = -d[1];
        d[2] = -d[2];
        d[3] = -d[3];
    }
    e[0] = 2.0 * d[1];
    e[1] = 2.0 * d[2];
    e[2] = 2.0 * d[3];
}

/* e' P^-1 e for a symmetric positive definite n x n (n <= 6), by Cholesky. */
static double quad_inv(int n, const double *P, const double *e)
{
    double L[6][6] = { { 0 } }, y[6], s = 0.0;
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++) {
            double t = P[i * n + j];
            for (k = 0; k < j; k++) t -= L[i][k] * L[j][k];
            if (i == j) {
                if (!(t > 0.0)) return INFINITY;
                L[i][i] = sqrt(t);
            } else {
                L[i][j] = t / L[j][j];
            }
        }
    for (i = 0; i < n; i++) {
        double t = e[i];
        for (k = 0; k < i; k++) t -= L[i][k] * y[k];
        y[i] = t / L[i][i];
        s += y[i] * y[i];
    }
    return s;
}

/* ---------- 1. consistency over 100 seeds ---------- */

#define N_RUNS  100
#define N_STEPS 2000 /* 4 s at 500 Hz */
#define EVERY   10   /* NEES / NIS at every 10th sample */

static void test_consistency(void)
{
    const double dt = 0.002;
    osa_att_params p;
    double nees[N_STEPS / EVERY] = { 0 }, nis[N_STEPS / EVERY] = { 0 };
    double nees_lo = chi2_quantile(0.025, 6.0 * N_RUNS) / N_RUNS,
           nees_hi = chi2_quantile(0.975, 6.0 * N_RUNS) / N_RUNS;
    double nis_lo = chi2_quantile(0.025, 3.0 * N_RUNS) / N_RUNS,
           nis_hi = chi2_quantile(0.975, 3.0 * N_RUNS) / N_RUNS;
    int run, k, i, j, nees_in = 0, nis_in = 0, n_eval = N_STEPS / EVERY;
    double late_sum = 0.0, late_sq = 0.0, mean,
           se; /* over runs of each run's mean NEES in its last 2 s */
    osa_att_params_default(&p);
    /* Prior errors of a few degrees, where the EKF's linearisation holds
     * (from 0.2 rad the first second is overconfident: NEES 15 at 20 ms,
     * 7 at 0.5 s; test_convergence covers large errors). */
    p.sigma0_angle = OSA_R(0.05);
    CHECK_NEAR(chi2_quantile(0.025, 600.0), 534.01855047, 1e-4,
               "chi2 2.5 % quantile, 600 dof (scipy)");
    CHECK_NEAR(chi2_quantile(0.975, 600.0), 669.76915222, 1e-4,
               "chi2 97.5 % quantile, 600 dof (scipy)");
    for (run = 0; run < N_RUNS; run++) {
        osa_att_filter f;
        rng r;
        double qt[4] = { 1.0, 0.0, 0.0, 0.0 }, bt[3], e0[3], dq[4], run_late = 0.0;
        int run_late_n = 0;
        osa_real q0[4] = { OSA_R(1.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) },
                 zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
        rng_seed(&r, 5000u + (unsigned)run);
        osa_att_init(&f, &p);
        osa_att_reset(&f, q0);
        /* Truth drawn from the filter's prior. */
        for (i = 0; i < 3; i++) {
            e0[i] = (double)p.sigma0_angle * rng_normal(&r);
            bt[i] = (double)p.sigma0_bias * rng_normal(&r);
        }
        dquat_exp(e0, dq);
        dquat_mul(qt, dq, qt);
        for (k = 0; k < N_STEPS; k++) {
            double t = k * dt, w[3], wm[3], step[3], fb[3];
            osa_real wm_r[3], fm[3];
            w[0] = 0.5 * sin(1.1 * t);
            w[1] = 0.4 * cos(0.7 * t);
            w[2] = 0.3 * sin(0.5 * t);
            for (i = 0; i < 3; i++) {
                wm[i] = w[i] + bt[i] + (double)p.sigma_gyro / sqrt(dt) * rng_normal(&r);
                wm_r[i] = (osa_real)wm[i];
                step[i] = w[i] * dt;
            }
            /* Truth over the sample: w held, bias walks. */
            dquat_exp(step, dq);
            dquat_mul(qt, dq, qt);
            dquat_normalise(qt);
            for (i = 0; i < 3; i++) bt[i] += (double)p.sigma_bias_walk * sqrt(dt) * rng_normal(&r);
            CHECK(osa_att_predict(&f, wm_r, (osa_real)dt) == 0, "predict refused");
            gravity_in_body(qt, (double)p.gravity, fb);
            for (i = 0; i < 3; i++)
                fm[i] = (osa_real)(fb[i] + (double)p.sigma_accel * rng_normal(&r));
            CHECK(osa_att_correct_accel(&f, fm, zero) == 0, "accel update refused");
            if (k % 5 == 4) /* yaw at 100 Hz */
                CHECK(osa_att_correct_yaw(
                          &f, (osa_real)(yaw_of(qt) + (double)p.sigma_yaw * rng_normal(&r))) == 0,
                      "yaw update refused");
            if (k % EVERY == EVERY - 1) {
                double e[6], P[36], S[9], nu[3];
                attitude_error(f.q, qt, e);
                for (i = 0; i < 3; i++) e[3 + i] = bt[i] - (double)f.bias[i];
                for (i = 0; i < 6; i++)
                    for (j = 0; j < 6; j++) P[i * 6 + j] = (double)f.P[i][j];
                for (i = 0; i < 3; i++) {
                    nu[i] = (double)f.innov_accel[i];
                    for (j = 0; j < 3; j++) S[i * 3 + j] = (double)f.S_accel[i][j];
                }
                {
                    double q = quad_inv(6, P, e);
                    nees[k / EVERY] += q / N_RUNS;
                    if (k >= N_STEPS / 2) {
                        run_late += q;
                        run_late_n++;
                    }
                }
                nis[k / EVERY] += quad_inv(3, S, nu) / N_RUNS;
            }
        }
        late_sum += run_late / run_late_n;
        late_sq += (run_late / run_late_n) * (run_late / run_late_n);
    }
    mean = late_sum / N_RUNS;
    se = sqrt((late_sq / N_RUNS - mean * mean) / (N_RUNS - 1));
    for (k = 0; k < n_eval; k++) {
        nees_in += nees[k] >= nees_lo && nees[k] <= nees_hi;
        nis_in += nis[k] >= nis_lo && nis[k] <= nis_hi;
    }
    printf("MEKF: run-averaged NEES in [%.3f, %.3f] at %d of %d samples (mean of the last: %.3f), "
           "accelerometer NIS in [%.3f, %.3f] at %d of %d\n",
           nees_lo, nees_hi, nees_in, n_eval, nees[n_eval - 1], nis_lo, nis_hi, nis_in, n_eval);
    printf("MEKF: mean NEES over the last 2 s, across runs: %.3f +- %.3f (standard error; 6 if "
           "consistent)\n",
           mean, se);
    /* Each sample is inside with probability 0.95 for a consistent filter;
     * the bias error decorrelates over seconds, so neighbouring samples are
     * far from independent and the fraction scatters more than for the
     * channel filters: 85 %. */
    CHECK(nees_in >= 0.85 * n_eval, "NEES inside its 95 %% band at only %d of %d samples", nees_in,
          n_eval);
    CHECK(nis_in >= 0.85 * n_eval, "NIS inside its 95 %% band at only %d of %d samples", nis_in,
          n_eval);
    /* The runs are independent: their mean is within 3 standard errors of 6. */
    CHECK(fabs(mean - 6.0) < 3.0 * se, "mean NEES %.3f +- %.3f, 6 expected", mean, se);
}

/* ---------- 2. convergence from a large error ---------- */

static void test_convergence(void)
{
    const double dt = 0.002, deg = 3.141592653589793 / 180.0;
    osa_att_params p;
    osa_att_filter f;
    rng r;
    double qt[4], e0[3] = { 20.0 * deg, -15.0 * deg, 30.0 * deg }, bt[3] = { 0.02, -0.015, 0.01 };
    double e[3], err_deg, worst_bias = 0.0;
    osa_real q0[4] = { OSA_R(1.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) },
             zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    int k, i;
    osa_att_params_default(&p);
    osa_att_init(&f, &p);
    osa_att_reset(&f, q0);
    dquat_exp(e0, qt);
    rng_seed(&r, 77u);
    for (k = 0; k < 5000; k++) { /* 10 s hovering, turning slowly in yaw */
        double w[3] = { 0.0, 0.0, 0.2 }, step[3], dq[4], fb[3];
        osa_real wm[3], fm[3];
        for (i = 0; i < 3; i++) {
            wm[i] = (osa_real)(w[i] + bt[i] + (double)p.sigma_gyro / sqrt(dt) * rng_normal(&r));
            step[i] = w[i] * dt;
        }
        dquat_exp(step, dq);
        dquat_mul(qt, dq, qt);
        osa_att_predict(&f, wm, (osa_real)dt);
        gravity_in_body(qt, (double)p.gravity, fb);
        for (i = 0; i < 3; i++) fm[i] = (osa_real)(fb[i] + (double)p.sigma_accel * rng_normal(&r));
        osa_att_correct_accel(&f, fm, zero);
        if (k % 5 == 4)
            osa_att_correct_yaw(&f, (osa_real)(yaw_of(qt) + (double)p.sigma_yaw * rng_normal(&r)));
    }
    attitude_error(f.q, qt, e);
    err_deg = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / deg;
    for (i = 0; i < 3; i++) worst_bias = fmax(worst_bias, fabs((double)f.bias[i] - bt[i]));
    printf("MEKF from a 20/-15/30 deg error and a 0.02 rad/s bias: after 10 s %.3f deg, bias off "
           "by %.2e rad/s\n",
           err_deg, worst_bias);
    CHECK(err_deg < 0.5, "attitude error after 10 s: %.3f deg", err_deg);
    CHECK(worst_bias < 2e-3, "bias error after 10 s: %.2e rad/s", worst_bias);
}

/* ---------- 3. Euler angles and rates ---------- */

static void test_euler(void)
{
    const double h = 1e-3;
    double q[4], axis[3] = { 0.3, -0.5, 1.2 }, w[3] = { 0.7, -0.4, 0.9 }, step[3], dq[4], qa[4],
                 qb[4];
    osa_real qr[4], wr[3], eu[3], rate[3], ea[3], eb[3], dummy[3];
    int i;
    dquat_exp(axis, q);
    for (i = 0; i < 3; i++) {
        step[i] = w[i] * h;
        wr[i] = (osa_real)w[i];
    }
    dquat_exp(step, dq);
    dquat_mul(q, dq, qb); /* q(t + h), body rate w */
    step[0] = -step[0];
    step[1] = -step[1];
    step[2] = -step[2];
    dquat_exp(step, dq);
    dquat_mul(q, dq, qa); /* q(t - h) */
    for (i = 0; i < 4; i++) qr[i] = (osa_real)q[i];
    osa_att_euler(qr, wr, eu, rate);
    for (i = 0; i < 4; i++) qr[i] = (osa_real)qa[i];
    osa_att_euler(qr, wr, ea, dummy);
    for (i = 0; i < 4; i++) qr[i] = (osa_real)qb[i];
    osa_att_euler(qr, wr, eb, dummy);
    for (i = 0; i < 3; i++)
        CHECK_NEAR(rate[i], ((double)eb[i] - (double)ea[i]) / (2.0 * h), 1e-3,
                   "Euler rate against central difference");
    /* Angles against the ZYX convention of docs/design.md: R = Rz(psi) Ry(theta) Rx(phi). */
    {
        double phi = (double)eu[0], th = (double)eu[1], ps = (double)eu[2], gb[3];
        gravity_in_body(q, 1.0, gb); /* third row of R */
        CHECK_NEAR(gb[0], -sin(th), 1e-5, "R20 = -sin(theta)");
        CHECK_NEAR(gb[1], cos(th) * sin(phi), 1e-5, "R21 = cos(theta) sin(phi)");
        CHECK_NEAR(yaw_of(q), ps, 1e-5, "psi");
    }
}

/* ---------- 4. robustness ---------- */

static void test_robust(void)
{
    osa_att_params p;
    osa_att_filter f;
    osa_real q_before[4], good[3] = { OSA_R(0.1), OSA_R(0.0), OSA_R(0.0) },
                          acc[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(9.81) };
    osa_real zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) }, bad[3],
             nq[4] = { (osa_real)NAN, OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    rng r;
    int k, i;
    osa_att_params_default(&p);
    osa_att_init(&f, &p);
    rng_seed(&r, 3u);
    for (k = 0; k < 20000; k++) {
        double u = rng_uniform(&r);
        unsigned st;
        memcpy(q_before, f.q, sizeof q_before);
        for (i = 0; i < 3; i++) {
            double v = rng_uniform(&r);
            bad[i] = v < 0.3   ? (osa_real)NAN
                     : v < 0.5 ? (osa_real)INFINITY
                     : v < 0.7 ? (osa_real)-1e30
                               : (osa_real)((rng_uniform(&r) - 0.5) * 20.0);
        }
        if (u < 0.25)
            st = osa_att_predict(&f, bad, OSA_R(0.002));
        else if (u < 0.35)
            st = osa_att_predict(&f, good, u < 0.3 ? (osa_real)NAN : OSA_R(-1.0));
        else if (u < 0.6)
            st = osa_att_correct_accel(&f, bad, zero);
        else if (u < 0.7)
            st = osa_att_correct_yaw(&f, bad[0]);
        else if (u < 0.85)
            st = osa_att_predict(&f, good, OSA_R(0.002));
        else
            st = osa_att_correct_accel(&f, acc, zero);
        for (i = 0; i < 4; i++) CHECK(isfinite((double)f.q[i]), "quaternion finite (step %d)", k);
        for (i = 0; i < 6; i++)
            CHECK(isfinite((double)f.P[i][i]) && f.P[i][i] > 0, "covariance diagonal positive");
        if (st & OSA_ATT_STATUS_BAD_INPUT)
            CHECK(memcmp(q_before, f.q, sizeof q_before) == 0, "bad input keeps the attitude");
        {
            int gyro_bad = 0, expect_bad;
            for (i = 0; i < 3; i++) gyro_bad |= !(fabs((double)bad[i]) <= 1e3);
            expect_bad = (u < 0.25 && gyro_bad) || (u >= 0.25 && u < 0.35);
            if (expect_bad)
                CHECK(st & OSA_ATT_STATUS_BAD_INPUT, "bad gyro or dt flagged (step %d)", k);
        }
    }
    CHECK(
        fabs(sqrt((double)(f.q[0] * f.q[0] + f.q[1] * f.q[1] + f.q[2] * f.q[2] + f.q[3] * f.q[3])) -
             1.0) < 1e-5,
        "quaternion stays unit");
    osa_att_reset(&f, nq);
    CHECK(f.q[0] == OSA_R(1.0), "reset from a NaN quaternion gives the identity");
    p.sigma_accel = OSA_R(0.0);
    CHECK(osa_att_params_check(&p) == 3, "zero sigma_accel is field 3");
    osa_att_init(&f, &p);
    CHECK(osa_att_predict(&f, good, OSA_R(0.002)) == OSA_ATT_STATUS_BAD_PARAMS,
          "bad params flagged");
}

static const check_case cases[] = {
    CASE(test_consistency),
    CASE(test_convergence),
    CASE(test_euler),
    CASE(test_robust),
};

int main(void) { return check_run("test_core_attitude_filter", cases, CHECK_NCASES(cases)); }
