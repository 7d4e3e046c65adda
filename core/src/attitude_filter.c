/* Multiplicative EKF for the attitude (attitude_filter.h, docs/model.md §5b).
 *
 * Error state x = (dtheta, db), body-axes attitude error and gyro bias error.
 * Between gyro samples, with w = omega_m - b held over dt:
 *   q <- q (x) exp(w dt),   dtheta' = -[w]x dtheta - db - n_g,   db' = n_b
 *   Phi = [[exp(-[w dt]x), -dt I], [0, I]]
 *   Qd  = [[(sg^2 dt + sb^2 dt^3/3) I, -sb^2 dt^2/2 I], [-sb^2 dt^2/2 I, sb^2 dt I]]
 * Accelerometer: h = R' (a + g e3) =: v, and R_true' = (I - [dtheta]x) R' gives
 * H = [[v]x, 0]. Yaw: psi = atan2(R10, R00), H from dR = R [dtheta]x.
 * After each correction the error is moved into q and b and reset to 0. */
#include "osampc/attitude_filter.h"

#define OSA_ATT_MAX_RATE  OSA_R(1e3) /* |omega_m| [rad/s] beyond this is bad input */
#define OSA_ATT_MAX_ACCEL OSA_R(1e4) /* |f_m|, |a_world| [m/s^2] */
#define OSA_ATT_MAX_DT    OSA_R(1.0) /* [s] */

/* ---------- quaternions (w, x, y, z) ---------- */

static void quat_mul(const osa_real a[4], const osa_real b[4], osa_real c[4])
{
    osa_real r[4];
    r[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    r[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    r[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    r[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    c[0] = r[0];
    c[1] = r[1];
    c[2] = r[2];
    c[3] = r[3];
}

/* Normalises q; returns 0 (and leaves q) if its norm is not usable. */
static int quat_normalise(osa_real q[4])
{
    osa_real n = osa_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    int i;
    if (!(n > OSA_R(1e-6)) || !osa_isfinite(n)) return 0;
    for (i = 0; i < 4; i++) q[i] /= n;
    return 1;
}

/* exp of a rotation vector r [rad]: (cos |r|/2, sin(|r|/2) r/|r|). */
static void quat_exp(const osa_real r[3], osa_real q[4])
{
    osa_real a = osa_sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    osa_real s = a > OSA_R(1e-6) ? osa_sin(OSA_R(0.5) * a) / a : OSA_R(0.5) - a * a / OSA_R(48.0);
    q[0] = osa_cos(OSA_R(0.5) * a);
    q[1] = s * r[0];
    q[2] = s * r[1];
    q[3] = s * r[2];
}

void osa_att_rotation(const osa_real q[4], osa_real R[3][3])
{
    osa_real w = q[0], x = q[1], y = q[2], z = q[3];
    R[0][0] = OSA_R(1.0) - OSA_R(2.0) * (y * y + z * z);
    R[0][1] = OSA_R(2.0) * (x * y - w * z);
    R[0][2] = OSA_R(2.0) * (x * z + w * y);
    R[1][0] = OSA_R(2.0) * (x * y + w * z);
    R[1][1] = OSA_R(1.0) - OSA_R(2.0) * (x * x + z * z);
    R[1][2] = OSA_R(2.0) * (y * z - w * x);
    R[2][0] = OSA_R(2.0) * (x * z - w * y);
    R[2][1] = OSA_R(2.0) * (y * z + w * x);
    R[2][2] = OSA_R(1.0) - OSA_R(2.0) * (x * x + y * y);
}

static int finite_bounded(const osa_real *v, int n, osa_real bound)
{
    int i;
    for (i = 0; i < n; i++)
        if (!osa_isfinite(v[i]) || osa_fabs(v[i]) > bound) return 0;
    return 1;
}

/* ---------- parameters and life cycle ---------- */

void osa_att_params_default(osa_att_params *p)
{
    /* InvenSense MPU-6000 datasheet (PS-MPU-6000A-00 rev 3.4): rate noise
     * spectral density 0.005 deg/s/sqrt(Hz), accelerometer noise power
     * spectral density 400 ug/sqrt(Hz). The bias random walk is not in the
     * datasheet: 1e-4 rad/s^2/sqrt(Hz) is ours (a drift of 0.006 deg/s in
     * a minute). Accelerometer std at 500 Hz: 400e-6 g sqrt(500). */
    p->sigma_gyro = OSA_R(8.7266e-5);
    p->sigma_bias_walk = OSA_R(1e-4);
    p->sigma_accel = OSA_R(0.0877);
    p->sigma_yaw = OSA_R(0.01);
    p->sigma0_angle = OSA_R(0.2);
    p->sigma0_bias = OSA_R(0.02);
    p->gravity = OSA_R(9.81);
}

int osa_att_params_check(const osa_att_params *p)
{
    const osa_real *v = &p->sigma_gyro;
    int i;
    /* the filter works with the squares (variances): they must be finite too
     * (sigma0_angle = 1e200 gave P = inf, fuzz/fuzz_attitude_filter.c) */
    for (i = 0; i < 7; i++)
        if (!(v[i] > OSA_R(0.0)) || !osa_isfinite(v[i] * v[i])) return i + 1;
    return 0;
}

void osa_att_init(osa_att_filter *f, const osa_att_params *p)
{
    const osa_real identity[4] = { OSA_R(1.0), OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    f->p = *p;
    f->params_bad = (unsigned)osa_att_params_check(p);
    osa_att_reset(f, identity);
}

void osa_att_reset(osa_att_filter *f, const osa_real q0[4])
{
    osa_real a = f->p.sigma0_angle * f->p.sigma0_angle, b = f->p.sigma0_bias * f->p.sigma0_bias;
    int i, j;
    for (i = 0; i < 4; i++) f->q[i] = q0[i];
    if (!finite_bounded(q0, 4, OSA_R(2.0)) || !quat_normalise(f->q)) {
        f->q[0] = OSA_R(1.0);
        f->q[1] = f->q[2] = f->q[3] = OSA_R(0.0);
    }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) f->P[i][j] = (i != j) ? OSA_R(0.0) : (i < 3 ? a : b);
    for (i = 0; i < 3; i++) {
        f->bias[i] = f->omega[i] = f->innov_accel[i] = OSA_R(0.0);
        for (j = 0; j < 3; j++) f->S_accel[i][j] = OSA_R(0.0);
    }
}

/* An update whose result is not finite (parameters at the edge of their
 * range: sigma0_bias = 1e136 makes P overflow, then q NaN,
 * fuzz/fuzz_attitude_filter.c) is undone: the estimate before it is kept,
 * with OSA_ATT_STATUS_NUMERIC. */
static unsigned undo_if_not_finite(osa_att_filter *f, const osa_att_filter *before, unsigned status)
{
    int i, j, ok = 1;
    for (i = 0; i < 4; i++) ok &= osa_isfinite(f->q[i]);
    for (i = 0; i < 3; i++) ok &= osa_isfinite(f->bias[i]) && osa_isfinite(f->omega[i]);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) ok &= osa_isfinite(f->P[i][j]);
    if (ok) return status;
    *f = *before;
    return status | OSA_ATT_STATUS_NUMERIC;
}

/* ---------- prediction ---------- */

unsigned osa_att_predict(osa_att_filter *f, const osa_real omega_m[3], osa_real dt)
{
    const osa_real sg2 = f->p.sigma_gyro * f->p.sigma_gyro,
                   sb2 = f->p.sigma_bias_walk * f->p.sigma_bias_walk;
    osa_real w[3], r[3], dq[4], A[3][3], Phi[6][6], FP[6][6];
    osa_att_filter before;
    int i, j, k;
    if (f->params_bad) return OSA_ATT_STATUS_BAD_PARAMS;
    if (!finite_bounded(omega_m, 3, OSA_ATT_MAX_RATE) || !osa_isfinite(dt) || !(dt > OSA_R(0.0)) ||
        dt > OSA_ATT_MAX_DT)
        return OSA_ATT_STATUS_BAD_INPUT;
    before = *f;

    for (i = 0; i < 3; i++) {
        w[i] = omega_m[i] - f->bias[i];
        f->omega[i] = w[i];
        r[i] = w[i] * dt;
    }
    quat_exp(r, dq);
    quat_mul(f->q, dq, f->q);
    quat_normalise(f->q);

    /* exp(-[w dt]x) = R(dq)'. */
    osa_att_rotation(dq, A);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) Phi[i][j] = OSA_R(0.0);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) Phi[i][j] = A[j][i];
        Phi[i][3 + i] = -dt;
        Phi[3 + i][3 + i] = OSA_R(1.0);
    }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            osa_real s = OSA_R(0.0);
            for (k = 0; k < 6; k++) s += Phi[i][k] * f->P[k][j];
            FP[i][j] = s;
        }
    for (i = 0; i < 6; i++)
        for (j = i; j < 6; j++) {
            osa_real s = OSA_R(0.0);
            for (k = 0; k < 6; k++) s += FP[i][k] * Phi[j][k];
            f->P[i][j] = s;
        }
    for (i = 0; i < 3; i++) {
        f->P[i][i] += sg2 * dt + sb2 * dt * dt * dt / OSA_R(3.0);
        f->P[i][3 + i] -= sb2 * dt * dt / OSA_R(2.0);
        f->P[3 + i][3 + i] += sb2 * dt;
    }
    for (i = 0; i < 6; i++)
        for (j = 0; j < i; j++) f->P[i][j] = f->P[j][i];
    return undo_if_not_finite(f, &before, 0);
}

/* ---------- corrections ---------- */

/* One scalar measurement with row h (6), innovation y (of the prior), variance
 * r, into the running error estimate dx: the sequential form of the batch
 * update (same linearisation point). Returns 0, or 1 if not positive. */
static int scalar_update(osa_att_filter *f, const osa_real h[6], osa_real y, osa_real r,
                         osa_real dx[6])
{
    osa_real Ph[6], s = r, K[6], resid = y;
    int i, j;
    for (i = 0; i < 6; i++) {
        Ph[i] = OSA_R(0.0);
        for (j = 0; j < 6; j++) Ph[i] += f->P[i][j] * h[j];
        s += h[i] * Ph[i];
        resid -= h[i] * dx[i];
    }
    if (!(s > OSA_R(0.0)) || !osa_isfinite(s)) return 1;
    for (i = 0; i < 6; i++) {
        K[i] = Ph[i] / s;
        dx[i] += K[i] * resid;
    }
    for (i = 0; i < 6; i++)
        for (j = i; j < 6; j++) f->P[i][j] = f->P[j][i] = f->P[i][j] - K[i] * Ph[j];
    return 0;
}

/* Moves the error estimate into q and b. */
static void inject(osa_att_filter *f, const osa_real dx[6])
{
    osa_real dq[4];
    int i;
    quat_exp(dx, dq);
    quat_mul(f->q, dq, f->q);
    quat_normalise(f->q);
    for (i = 0; i < 3; i++) f->bias[i] += dx[3 + i];
}

unsigned osa_att_correct_accel(osa_att_filter *f, const osa_real f_m[3], const osa_real a_world[3])
{
    osa_real R[3][3], g_w[3], v[3], H[3][6], dx[6] = { OSA_R(0.0) },
                                             r = f->p.sigma_accel * f->p.sigma_accel;
    osa_att_filter before;
    int i, j, k;
    unsigned status = 0;
    if (f->params_bad) return OSA_ATT_STATUS_BAD_PARAMS;
    if (!finite_bounded(f_m, 3, OSA_ATT_MAX_ACCEL) ||
        !finite_bounded(a_world, 3, OSA_ATT_MAX_ACCEL))
        return OSA_ATT_STATUS_BAD_INPUT;
    before = *f;
    osa_att_rotation(f->q, R);
    g_w[0] = a_world[0];
    g_w[1] = a_world[1];
    g_w[2] = a_world[2] + f->p.gravity;
    for (i = 0; i < 3; i++) v[i] = R[0][i] * g_w[0] + R[1][i] * g_w[1] + R[2][i] * g_w[2];
    for (i = 0; i < 3; i++)
        for (j = 0; j < 6; j++) H[i][j] = OSA_R(0.0);
    /* [v]x */
    H[0][1] = -v[2];
    H[0][2] = v[1];
    H[1][0] = v[2];
    H[1][2] = -v[0];
    H[2][0] = -v[1];
    H[2][1] = v[0];
    /* Innovation and its covariance H P H' + r I for NIS (the prior's). */
    for (i = 0; i < 3; i++) {
        f->innov_accel[i] = f_m[i] - v[i];
        for (j = 0; j < 3; j++) {
            osa_real s = (i == j) ? r : OSA_R(0.0);
            for (k = 0; k < 3; k++) {
                int l;
                for (l = 0; l < 3; l++) s += H[i][k] * f->P[k][l] * H[j][l];
            }
            f->S_accel[i][j] = s;
        }
    }
    for (i = 0; i < 3; i++)
        if (scalar_update(f, H[i], f->innov_accel[i], r, dx)) status = OSA_ATT_STATUS_NUMERIC;
    inject(f, dx);
    return undo_if_not_finite(f, &before, status);
}

unsigned osa_att_correct_yaw(osa_att_filter *f, osa_real psi_m)
{
    osa_real R[3][3], h[6] = { OSA_R(0.0) }, dx[6] = { OSA_R(0.0) }, n2, y;
    const osa_real pi = OSA_R(3.14159265358979323846);
    osa_att_filter before;
    if (f->params_bad) return OSA_ATT_STATUS_BAD_PARAMS;
    if (!osa_isfinite(psi_m) || osa_fabs(psi_m) > OSA_R(1e3)) return OSA_ATT_STATUS_BAD_INPUT;
    before = *f;
    osa_att_rotation(f->q, R);
    n2 = R[0][0] * R[0][0] + R[1][0] * R[1][0];
    if (!(n2 > OSA_R(1e-6))) return OSA_ATT_STATUS_NUMERIC; /* pitch at +-90 deg: no yaw */
    /* psi = atan2(R10, R00); dR = R [dtheta]x changes column 0 by
     * (R_i1 dth3 - R_i2 dth2). */
    h[1] = -(R[0][0] * R[1][2] - R[1][0] * R[0][2]) / n2;
    h[2] = (R[0][0] * R[1][1] - R[1][0] * R[0][1]) / n2;
    y = psi_m - osa_atan2(R[1][0], R[0][0]);
    y = osa_fmod(y + pi, OSA_R(2.0) * pi);
    if (y < OSA_R(0.0)) y += OSA_R(2.0) * pi;
    y -= pi;
    if (scalar_update(f, h, y, f->p.sigma_yaw * f->p.sigma_yaw, dx))
        return undo_if_not_finite(f, &before, OSA_ATT_STATUS_NUMERIC);
    inject(f, dx);
    return undo_if_not_finite(f, &before, 0);
}

/* ---------- for the controller ---------- */

void osa_att_euler(const osa_real q[4], const osa_real omega[3], osa_real euler[3],
                   osa_real euler_rate[3])
{
    osa_real R[3][3], s, cphi, sphi, ctheta, ttheta;
    const osa_real cmin = OSA_R(1.7453e-3); /* cos(89.9 deg) */
    osa_att_rotation(q, R);
    s = -R[2][0];
    s = s > OSA_R(1.0) ? OSA_R(1.0) : (s < OSA_R(-1.0) ? OSA_R(-1.0) : s);
    euler[0] = osa_atan2(R[2][1], R[2][2]);
    euler[1] = osa_asin(s);
    euler[2] = osa_atan2(R[1][0], R[0][0]);
    cphi = osa_cos(euler[0]);
    sphi = osa_sin(euler[0]);
    ctheta = osa_cos(euler[1]);
    if (ctheta < cmin) ctheta = cmin;
    ttheta = s / ctheta;
    /* Euler rates from body rates: W(phi, theta) omega. */
    euler_rate[0] = omega[0] + (sphi * omega[1] + cphi * omega[2]) * ttheta;
    euler_rate[1] = cphi * omega[1] - sphi * omega[2];
    euler_rate[2] = (sphi * omega[1] + cphi * omega[2]) / ctheta;
}
