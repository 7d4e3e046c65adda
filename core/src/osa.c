/* The OSA cascade of model.md §2, one tick: altitude -> position -> attitude.
 *
 * Everything is written as one quadratic programme over U,
 *     e_bar(t+h) = c + B U,   minimise 1/2 |c + B U|^2_Qbar + 1/2 |U|^2_R,
 * with e_bar = (e_z0, e_z, e_phi, e_theta, e_psi) (model.md §2e) and each row
 * predicted with its own channel's h by the Taylor expansion of eq. 7/19:
 *     e_z0(t+h) = e_z0 + h e_z + h^2/2 de_z + h^3/6 (f_z + G_z U1 - ddz_ref)
 *     e_i(t+h)  = e_i + h de_i + h^2/2 (f_i + G_i U_i - ddZ_ref,i)
 * With Qbar = diag(0, q_z, q...) this is law 2a (eq. 8) channel by channel,
 * with Qbar = diag(q_z, 0, q...) law 2b (eq. 19) for the altitude. The
 * unconstrained optimum is U = -H^-1 g, H = B'Qbar B + R, g = B'Qbar c. */
#include "osampc/osa.h"
#include "osampc/model.h"
#include "osampc/angle.h"
#include "osampc/box_qp4.h"
#include "osampc/rotor_alloc.h"

/* ---------- small dense linear algebra (n <= 4) ---------- */

/* Cholesky H = L L'; returns 0 if H is not (numerically) positive definite. */
static int cholesky(int n, const osa_real H[4][4], osa_real L[4][4])
{
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++) {
            osa_real s = H[i][j];
            for (k = 0; k < j; k++) s -= L[i][k] * L[j][k];
            if (i == j) {
                if (!(s > OSA_R(0.0))) return 0;
                L[i][i] = osa_sqrt(s);
            } else {
                L[i][j] = s / L[j][j];
            }
        }
    return 1;
}

/* Solves L L' x = b. */
static void cholesky_solve(int n, const osa_real L[4][4], const osa_real b[4], osa_real x[4])
{
    osa_real y[4];
    int i, k;
    for (i = 0; i < n; i++) {
        osa_real s = b[i];
        for (k = 0; k < i; k++) s -= L[i][k] * y[k];
        y[i] = s / L[i][i];
    }
    for (i = n - 1; i >= 0; i--) {
        osa_real s = y[i];
        for (k = i + 1; k < n; k++) s -= L[k][i] * x[k];
        x[i] = s / L[i][i];
    }
}

static osa_real clamp(osa_real v, osa_real lo, osa_real hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

static int all_finite(const osa_real *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!osa_isfinite(v[i])) return 0;
    return 1;
}

/* ---------- parameters ---------- */

void osa_params_default(osa_params *p)
{
    int i, j;
    osa_vehicle_default(&p->model);
    p->h[OSA_Z] = OSA_R(0.5);
    p->h[OSA_PHI] = p->h[OSA_THETA] = p->h[OSA_PSI] = OSA_R(0.1);
    for (i = 0; i < 5; i++)
        for (j = 0; j < 5; j++) p->Qbar[i][j] = OSA_R(0.0);
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) p->R[i][j] = (i == j) ? OSA_R(1e-2) : OSA_R(0.0);
    p->Qbar[OSA_EBAR_ZI][OSA_EBAR_ZI] = OSA_R(1e2); /* law 2b: q_z on the integral */
    p->Qbar[OSA_EBAR_PHI][OSA_EBAR_PHI] = OSA_R(1e2);
    p->Qbar[OSA_EBAR_THETA][OSA_EBAR_THETA] = OSA_R(1e2);
    p->Qbar[OSA_EBAR_PSI][OSA_EBAR_PSI] = OSA_R(1e2);
    p->integral = 1;
    p->anti_windup = 1;
    p->integral_limit = OSA_R(1e3);

    p->h_pos = OSA_R(1.0);
    p->Q_pos[0][0] = p->Q_pos[1][1] = OSA_R(1e2);
    p->Q_pos[0][1] = p->Q_pos[1][0] = OSA_R(0.0);
    p->R_pos[0][0] = p->R_pos[1][1] = OSA_R(1e-2);
    p->R_pos[0][1] = p->R_pos[1][0] = OSA_R(0.0);
    p->max_tilt = OSA_R(0.6108652381980153); /* 35 deg: ours, the paper has none */

    for (i = 0; i < 4; i++) p->ref_zeta[i] = OSA_R(1.0);
    p->ref_omega[0] = p->ref_omega[1] = OSA_R(2.0); /* omega_p */
    p->ref_omega[2] = OSA_R(0.5);                   /* omega_z */
    p->ref_omega[3] = OSA_R(2.0);                   /* yaw: ours, as fast as x-y */

    /* model.md §2e: the paper's bounds, from a 3 N per-rotor limit. */
    p->constraints = OSA_CONSTRAINTS_BOX;
    p->U_min[0] = OSA_R(0.0);
    p->U_max[0] = OSA_R(12.0);
    p->U_min[1] = OSA_R(-3.0);
    p->U_max[1] = OSA_R(3.0);
    p->U_min[2] = OSA_R(-3.0);
    p->U_max[2] = OSA_R(3.0);
    p->U_min[3] = OSA_R(-0.15);
    p->U_max[3] = OSA_R(0.15);
    p->omega_min = OSA_R(0.0);
    p->omega_max = osa_sqrt(OSA_R(3.0) / p->model.thrust_factor);
    p->allocation = OSA_ALLOC_WEIGHTED;
    p->attitude_share = OSA_R(0.3); /* docs/decisions.md, "osa-flight shares the attitude" */
    p->offset_free = 0;
}

static int symmetric_psd_diag(const osa_real *m, int n, int pd)
{
    int i, j;
    for (i = 0; i < n; i++) {
        if (!all_finite(m + i * n, n)) return 0;
        if (pd ? !(m[i * n + i] > OSA_R(0.0)) : !(m[i * n + i] >= OSA_R(0.0))) return 0;
        for (j = 0; j < i; j++) {
            osa_real a = m[i * n + j], b = m[j * n + i];
            if (osa_fabs(a - b) > OSA_R(1e-6) * (osa_fabs(a) + osa_fabs(b))) return 0;
        }
    }
    return 1;
}

static void command_box_of(const osa_params *p, const osa_mixer *mx, osa_real lo[4],
                           osa_real hi[4]);

/* The rotor speeds w = A^-1 U of every command U in the box [lo, hi] are
 * finite: sum_j |A^-1_ij| max(|lo_j|, |hi_j|) < inf for every rotor i. An
 * alpha or beta near the underflow threshold, or bounds near the overflow
 * one, would otherwise give inf - inf = NaN rotor speeds (found by
 * fuzz/fuzz_osa_update.c). */
static int rotor_speeds_finite(const osa_mixer *mx, const osa_real lo[4], const osa_real hi[4])
{
    int i, j;
    if (!all_finite(lo, 4) || !all_finite(hi, 4)) return 0;
    for (i = 0; i < 4; i++) {
        osa_real s = OSA_R(0.0);
        for (j = 0; j < 4; j++) {
            osa_real b = osa_fabs(lo[j]) > osa_fabs(hi[j]) ? osa_fabs(lo[j]) : osa_fabs(hi[j]);
            s += osa_fabs(mx->A_inv[i][j]) * b;
        }
        if (!osa_isfinite(s)) return 0;
    }
    return 1;
}

/* The field groups are checked in the order of osa_params_fault (osa.h).
 * Besides each field's own range, the derived quantities the safe command
 * needs must be finite: the hover thrust M g and the mixer inverse (the
 * model), the rotor speeds of the command set (the U box in box mode, the
 * rotor limits in rotor mode, with the rotor command box). */
osa_params_fault osa_params_check(const osa_params *p)
{
    const osa_vehicle *v = &p->model;
    osa_mixer mx;
    osa_real L[4][4], lo[4], hi[4];
    int i;
    if (osa_vehicle_check(v) != OSA_VEHICLE_OK) return OSA_PARAMS_BAD_MODEL;
    osa_mixer_init(&mx, v);
    if (!osa_isfinite(v->mass * v->gravity) || !all_finite(&mx.A_inv[0][0], 16))
        return OSA_PARAMS_BAD_MODEL;
    for (i = 0; i < 4; i++)
        if (!(p->h[i] > 0) || !osa_isfinite(p->h[i])) return OSA_PARAMS_BAD_HORIZON;
    if (!symmetric_psd_diag((const osa_real *)(const void *)p->Qbar, 5, 0))
        return OSA_PARAMS_BAD_QBAR;
    if (!symmetric_psd_diag((const osa_real *)(const void *)p->R, 4, 1) || !cholesky(4, p->R, L))
        return OSA_PARAMS_BAD_R;
    if (!(p->integral_limit > 0) || !osa_isfinite(p->integral_limit))
        return OSA_PARAMS_BAD_INTEGRAL_LIMIT;
    if (!(p->h_pos > 0) || !osa_isfinite(p->h_pos) ||
        !symmetric_psd_diag((const osa_real *)(const void *)p->Q_pos, 2, 0) ||
        !symmetric_psd_diag((const osa_real *)(const void *)p->R_pos, 2, 1) ||
        !(p->R_pos[0][0] * p->R_pos[1][1] > p->R_pos[0][1] * p->R_pos[1][0]))
        return OSA_PARAMS_BAD_POSITION;
    if (!(p->max_tilt > 0 && p->max_tilt < OSA_PI / 2)) return OSA_PARAMS_BAD_MAX_TILT;
    for (i = 0; i < 4; i++)
        if (!(p->ref_zeta[i] > 0) || !osa_isfinite(p->ref_zeta[i]) ||
            !osa_isfinite(p->ref_omega[i]))
            return OSA_PARAMS_BAD_REF_FILTER;
    for (i = 0; i < 4; i++)
        if (!all_finite(&p->U_min[i], 1) || !all_finite(&p->U_max[i], 1) ||
            !(p->U_min[i] <= p->U_max[i]))
            return OSA_PARAMS_BAD_U_BOX;
    if (!(p->omega_min >= 0 && p->omega_min < p->omega_max) || !osa_isfinite(p->omega_max))
        return OSA_PARAMS_BAD_ROTOR_LIMITS;
    if (p->constraints != OSA_CONSTRAINTS_BOX && p->constraints != OSA_CONSTRAINTS_ROTOR)
        return OSA_PARAMS_BAD_CONSTRAINTS;
    if (p->allocation != OSA_ALLOC_WEIGHTED && p->allocation != OSA_ALLOC_PRIORITIZED &&
        p->allocation != OSA_ALLOC_ATTITUDE_FIRST && p->allocation != OSA_ALLOC_SHARED)
        return OSA_PARAMS_BAD_CONSTRAINTS;
    if (!(p->attitude_share >= OSA_R(0.0) && p->attitude_share <= OSA_R(1.0)))
        return OSA_PARAMS_BAD_CONSTRAINTS;
    command_box_of(p, &mx, lo, hi);
    if (!rotor_speeds_finite(&mx, lo, hi))
        return p->constraints == OSA_CONSTRAINTS_ROTOR ? OSA_PARAMS_BAD_ROTOR_LIMITS
                                                       : OSA_PARAMS_BAD_U_BOX;
    return OSA_PARAMS_OK;
}

/* The set the command lives in. Box mode: [U_min, U_max]. Rotor mode: the
 * rotor limits are the constraints and U = A w with w in its box, whose
 * per-component range is this (U_min/U_max are not used: clipping U after the
 * rotor QP would leave the rotor box again). The thrust row is alpha for
 * every rotor of every layout; the others are summed over the mixer's row. */
static void command_box_of(const osa_params *p, const osa_mixer *mx, osa_real lo[4], osa_real hi[4])
{
    int i, k;
    if (p->constraints == OSA_CONSTRAINTS_ROTOR) {
        osa_real wl = p->omega_min * p->omega_min, wh = p->omega_max * p->omega_max;
        osa_real a = p->model.thrust_factor;
        lo[0] = OSA_R(4.0) * a * wl;
        hi[0] = OSA_R(4.0) * a * wh;
        for (k = 1; k < 4; k++) {
            lo[k] = hi[k] = OSA_R(0.0);
            for (i = 0; i < OSA_N_ROTORS; i++) {
                osa_real A = mx->A[k][i];
                lo[k] += A * (A > OSA_R(0.0) ? wl : wh);
                hi[k] += A * (A > OSA_R(0.0) ? wh : wl);
            }
        }
    } else {
        for (i = 0; i < 4; i++) {
            lo[i] = p->U_min[i];
            hi[i] = p->U_max[i];
        }
    }
}

static void command_box(const osa_controller *c, osa_real lo[4], osa_real hi[4])
{
    command_box_of(&c->p, &c->mixer, lo, hi);
}

void osa_command_box(const osa_controller *c, osa_real lo[4], osa_real hi[4])
{
    command_box(c, lo, hi);
}

/* ---------- life cycle ---------- */

void osa_init(osa_controller *c, const osa_params *p)
{
    osa_real origin[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    c->p = *p;
    c->params_bad = (unsigned)osa_params_check(p);
    osa_mixer_init(&c->mixer, &p->model);
    osa_reset(c, origin, OSA_R(0.0));
}

void osa_reset(osa_controller *c, const osa_real pos[3], osa_real yaw)
{
    const osa_params *p = &c->p;
    osa_real w_sq[4];
    int i;
    for (i = 0; i < 3; i++)
        osa_ref_filter_init(&c->ref[i], p->ref_zeta[i], p->ref_omega[i],
                            osa_isfinite(pos[i]) ? pos[i] : OSA_R(0.0));
    osa_ref_filter_init(&c->ref[3], p->ref_zeta[3], p->ref_omega[3],
                        osa_isfinite(yaw) ? yaw : OSA_R(0.0));
    c->e_z0 = OSA_R(0.0);
    osa_real lo[4], hi[4];
    command_box(c, lo, hi);
    c->U_last[0] =
        c->params_bad ? OSA_R(0.0) : clamp(p->model.mass * p->model.gravity, lo[0], hi[0]);
    for (i = 1; i < 4; i++)
        c->U_last[i] = c->params_bad ? OSA_R(0.0) : clamp(OSA_R(0.0), lo[i], hi[i]);
    osa_mixer_inverse(&c->mixer, c->U_last, w_sq);
    for (i = 0; i < 4; i++)
        c->omega_last[i] = w_sq[i] > OSA_R(0.0) ? osa_sqrt(w_sq[i]) : OSA_R(0.0);
}

/* ---------- one tick ---------- */

/* Rotor speeds of U, clamped to the rotor limits; flags a command that needs
 * speeds the rotors do not have. */
static unsigned rotor_speeds(const osa_controller *c, const osa_real U[4], osa_real omega[4])
{
    const osa_params *p = &c->p;
    osa_real w_sq[4], lo = p->omega_min * p->omega_min, hi = p->omega_max * p->omega_max;
    osa_real tol = OSA_R(1e-6) * hi;
    unsigned status = 0;
    int i;
    osa_mixer_inverse(&c->mixer, U, w_sq);
    for (i = 0; i < 4; i++) {
        if (w_sq[i] < lo - tol || w_sq[i] > hi + tol) status = OSA_STATUS_ROTOR_LIMITED;
        /* clamped again after the root: omega_min^2 may round (or underflow) so
         * that its root lies below omega_min (fuzz_osa_update.c) */
        omega[i] = clamp(osa_sqrt(clamp(w_sq[i], lo, hi)), p->omega_min, p->omega_max);
    }
    return status;
}

/* Fills the reference part of out from the filters' current state. */
static void read_references(const osa_controller *c, const osa_real target[4], int sp_ok,
                            osa_output *out)
{
    int i;
    for (i = 0; i < 3; i++) {
        out->ref_pos[i] = c->ref[i].value;
        out->ref_vel[i] = c->ref[i].rate;
        out->ref_acc[i] = sp_ok ? osa_ref_filter_accel(&c->ref[i], target[i]) : OSA_R(0.0);
    }
    out->ref_euler[0] = out->ref_euler[1] = OSA_R(0.0);
    out->ref_euler[2] = c->ref[3].value;
}

/* Last valid thrust, zero torques (clamped to the box): what the vehicle
 * gets when this tick's inputs or arithmetic cannot be trusted. */
static unsigned safe_command(osa_controller *c, osa_output *out, unsigned status)
{
    osa_real lo[4], hi[4];
    int i;
    command_box(c, lo, hi);
    for (i = 0; i < 4; i++) {
        osa_real u = (i == 0) ? c->U_last[0] : OSA_R(0.0);
        if (c->params_bad)
            u = OSA_R(0.0);
        else
            u = clamp(u, lo[i], hi[i]);
        out->U[i] = u;
        out->U_free[i] = u;
        out->omega[i] = c->omega_last[i];
    }
    if (!c->params_bad) status |= rotor_speeds(c, out->U, out->omega);
    out->e_z0 = c->e_z0;
    out->status = status;
    return status;
}

/* The prediction of this tick, e_bar(t+h) = c + B U (rows OSA_EBAR_*). */
typedef struct {
    osa_real c[5];
    osa_real B[5][4];
} prediction;

/* The disturbance offset-free prediction uses this tick (model.md §2h), all
 * zero with offset_free = 0: the external force F [N] (world axes) and torque
 * tau [N m] (phi, theta, psi channels), and U_ss, the command that holds the
 * predicted hover against them, (M g - F_z, -tau_phi / l, -tau_theta / l, -tau_psi). */
typedef struct {
    osa_real F[3], tau[3], U_ss[4];
} disturbance;

/* Step 1b. The disturbance estimate of the measurement, if offset_free. Not
 * finite, or beyond OSA_DISTURBANCE_MAX_G: flagged and flown as zero (an
 * estimator that diverged must not command the vehicle). */
static unsigned disturbance_of(const osa_params *p, const osa_measurement *m, disturbance *d)
{
    const osa_vehicle *v = &p->model;
    osa_real fmax = OSA_DISTURBANCE_MAX_G * v->mass * v->gravity, tmax = fmax * v->arm_length;
    int i, ok = 1;
    for (i = 0; i < 3; i++) d->F[i] = d->tau[i] = OSA_R(0.0);
    for (i = 0; i < 4; i++) d->U_ss[i] = OSA_R(0.0);
    if (!p->offset_free) return 0u;
    for (i = 0; i < 3; i++)
        ok &= osa_fabs(m->force_ext[i]) <= fmax && osa_fabs(m->torque_ext[i]) <= tmax;
    if (ok) /* NaN fails every comparison */
        for (i = 0; i < 3; i++) {
            d->F[i] = m->force_ext[i];
            d->tau[i] = m->torque_ext[i];
        }
    d->U_ss[0] = v->mass * v->gravity - d->F[2];
    d->U_ss[1] = -d->tau[0] / v->arm_length;
    d->U_ss[2] = -d->tau[1] / v->arm_length;
    d->U_ss[3] = -d->tau[2];
    return ok ? 0u : OSA_STATUS_DISTURBANCE_IGNORED;
}

/* Step 1. A law fed NaN or inf would command NaN: such a tick gets the safe
 * command instead. dt must be positive for the integral and the filters. */
static int setpoint_finite(const osa_setpoint *sp)
{
    return all_finite(sp->pos, 3) && osa_isfinite(sp->yaw);
}

static int dt_valid(osa_real dt) { return osa_isfinite(dt) && dt > 0; }

static int measurement_and_dt_valid(const osa_measurement *m, osa_real dt)
{
    return all_finite(m->pos, 3) && all_finite(m->vel, 3) && all_finite(m->euler, 3) &&
           all_finite(m->euler_rate, 3) && dt_valid(dt);
}

/* Step 2. Altitude rows (eq. 7 and 19): the Taylor expansion in h up to the
 * first derivative in which U1 appears, with f_z = -g (+ F_z / M offset-free) and
 * G_z = cos(phi) cos(theta) / M:
 *     e_z0(t+h) = e_z0 + h e_z + h^2/2 de_z + h^3/6 (-g - ddz_ref + G_z U1)
 *     e_z(t+h)  = e_z + h de_z + h^2/2 (-g - ddz_ref + G_z U1).
 * cos(phi) cos(theta) <= 0 (upside down) leaves the thrust no authority over
 * z: flagged. */
static unsigned altitude_rows(const osa_controller *c, const osa_measurement *m,
                              const osa_output *out, const disturbance *d, prediction *pr)
{
    const osa_params *p = &c->p;
    const osa_vehicle *v = &p->model;
    osa_real cc = osa_cos(m->euler[0]) * osa_cos(m->euler[1]);
    osa_real hz = p->h[OSA_Z], Gz = cc / v->mass;
    osa_real e_z = m->pos[2] - out->ref_pos[2];
    osa_real de_z = m->vel[2] - out->ref_vel[2];
    osa_real ddz_ref = out->ref_acc[2];
    osa_real f_z = p->offset_free ? -v->gravity + d->F[2] / v->mass : -v->gravity;
    pr->c[OSA_EBAR_ZI] = c->e_z0 + hz * e_z + hz * hz / OSA_R(2.0) * de_z +
                         hz * hz * hz / OSA_R(6.0) * (f_z - ddz_ref);
    pr->c[OSA_EBAR_Z] = e_z + hz * de_z + hz * hz / OSA_R(2.0) * (f_z - ddz_ref);
    pr->B[OSA_EBAR_ZI][0] = hz * hz * hz / OSA_R(6.0) * Gz;
    pr->B[OSA_EBAR_Z][0] = hz * hz / OSA_R(2.0) * Gz;
    return cc <= OSA_R(0.0) ? OSA_STATUS_ATTITUDE_LIMIT : 0u;
}

/* Step 2. The thrust F of this tick for the position loop, which needs it
 * before the attitude rows exist: the altitude rows alone,
 *     F = -g_z / H_z,  H_z = R_11 + b' Qbar_zz b,  g_z = b' Qbar_zz c_z
 * (b, c_z the first column of B and the altitude rows of c), exact when Qbar
 * and R do not couple z with the angles, clamped to what the constraints
 * allow. */
static osa_real thrust_for_position_loop(const osa_controller *c, const prediction *pr,
                                         const disturbance *d)
{
    const osa_params *p = &c->p;
    osa_real Hz = p->R[0][0], gz = p->offset_free ? -p->R[0][0] * d->U_ss[0] : OSA_R(0.0);
    osa_real lo[4], hi[4];
    int i, j;
    command_box(c, lo, hi);
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) {
            Hz += pr->B[i][0] * p->Qbar[i][j] * pr->B[j][0];
            gz += pr->B[i][0] * p->Qbar[i][j] * pr->c[j];
        }
    return clamp(-gz / Hz, lo[0], hi[0]);
}

/* Step 3. Position law (eq. 15-17 with the h^2/2 on Z3_ref, model.md §2c): with
 * the thrust F fixed, the x-y error is linear in V = (sin theta, sin phi)
 * (small-angle form, yaw psi):
 *     e_p(t+h) = c_p + B_p V,  c_p = e_p + h de_p - h^2/2 ddp_ref,
 *     B_p = (h^2/2)(F/M) Upsilon(psi),  Upsilon = [cos psi, sin psi; sin psi, -cos psi],
 * and V = -H_p^-1 g_p with H_p = B_p' Q_pos B_p + R_pos, g_p = B_p' Q_pos c_p
 * (2x2, by the explicit inverse; V = 0 if H_p is not invertible). */
static void position_law(const osa_params *p, const osa_measurement *m, const osa_output *out,
                         const disturbance *d, osa_real F, osa_real V[2])
{
    osa_real hp = p->h_pos, b = hp * hp / OSA_R(2.0) * F / p->model.mass;
    osa_real sps = osa_sin(m->euler[2]), cps = osa_cos(m->euler[2]);
    osa_real Bp[2][2], Hp[2][2], gp[2], cp[2], det;
    int i, j, k, l;
    Bp[0][0] = b * cps;
    Bp[0][1] = b * sps;
    Bp[1][0] = b * sps;
    Bp[1][1] = -b * cps;
    for (i = 0; i < 2; i++)
        cp[i] = (m->pos[i] - out->ref_pos[i]) + hp * (m->vel[i] - out->ref_vel[i]) -
                hp * hp / OSA_R(2.0) *
                    (p->offset_free ? out->ref_acc[i] - d->F[i] / p->model.mass : out->ref_acc[i]);
    for (i = 0; i < 2; i++) {
        gp[i] = OSA_R(0.0);
        for (j = 0; j < 2; j++) {
            Hp[i][j] = p->R_pos[i][j];
            for (k = 0; k < 2; k++) {
                for (l = 0; l < 2; l++) Hp[i][j] += Bp[k][i] * p->Q_pos[k][l] * Bp[l][j];
                gp[i] += Bp[k][i] * p->Q_pos[k][j] * cp[j];
            }
        }
    }
    if (p->offset_free) {
        /* R_pos weighs V - V_ss, V_ss = -Upsilon F_xy / F the tilt that holds
         * the lateral force (Upsilon is its own inverse) */
        osa_real Vss[2];
        Vss[0] = -(cps * d->F[0] + sps * d->F[1]) / F;
        Vss[1] = -(sps * d->F[0] - cps * d->F[1]) / F;
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) gp[i] -= p->R_pos[i][j] * Vss[j];
    }
    V[0] = V[1] = OSA_R(0.0);
    det = Hp[0][0] * Hp[1][1] - Hp[0][1] * Hp[1][0];
    if (det > OSA_R(0.0) && osa_isfinite(det)) {
        V[0] = -(Hp[1][1] * gp[0] - Hp[0][1] * gp[1]) / det;
        V[1] = -(-Hp[1][0] * gp[0] + Hp[0][0] * gp[1]) / det;
    }
}

/* Step 3. arcsin needs |V| <= 1 and the vehicle a bounded tilt: |V| is
 * limited to sin(max_tilt), keeping the direction. */
static unsigned limit_tilt(osa_real max_tilt, osa_real V[2])
{
    osa_real smax = osa_sin(max_tilt);
    osa_real norm = osa_sqrt(V[0] * V[0] + V[1] * V[1]);
    if (!osa_isfinite(norm)) {
        V[0] = V[1] = OSA_R(0.0);
        return OSA_STATUS_NUMERIC;
    }
    if (norm > smax) {
        V[0] *= smax / norm;
        V[1] *= smax / norm;
        return OSA_STATUS_TILT_LIMITED;
    }
    return 0u;
}

/* Step 3. The attitude references phi_ref = arcsin V_2, theta_ref = arcsin V_1
 * into out->ref_euler (psi_ref is the yaw filter's, set by read_references).
 * F <= 0 has no authority over x-y: level attitude. */
static unsigned attitude_references(const osa_params *p, const osa_measurement *m,
                                    const disturbance *d, osa_real F, osa_output *out)
{
    osa_real V[2] = { OSA_R(0.0), OSA_R(0.0) };
    unsigned status = 0;
    if (!(F > OSA_R(0.0))) {
        status = OSA_STATUS_NO_THRUST;
    } else {
        position_law(p, m, out, d, F, V);
        status = limit_tilt(p->max_tilt, V);
    }
    out->ref_euler[1] = osa_asin(V[0]);
    out->ref_euler[0] = osa_asin(V[1]);
    return status;
}

/* Step 4. Attitude rows (eq. 7, with Z1_ref's acceleration), one per angle i:
 *     e_i(t+h) = e_i + h de_i + h^2/2 (f_i - ddref_i + G_i U_{i+1}),
 *     f_phi   = dtheta dpsi a1 - (J_r / I_x) dtheta Omega_r,   G_phi   = l / I_x,
 *     f_theta = dphi dpsi a2 + (J_r / I_y) dphi Omega_r,       G_theta = l / I_y,
 *     f_psi   = dphi dtheta a3,                                 G_psi   = 1 / I_z,
 * a1 = (I_y - I_z)/I_x, a2 = (I_z - I_x)/I_y, a3 = (I_x - I_y)/I_z (model.md §2a).
 * The references from the position loop are taken at rest (their rates are
 * not known); yaw's rate and acceleration come from its filter, and its error
 * is wrapped. Omega_r from the rotor speeds of the last command. */
static void attitude_rows(const osa_controller *c, const osa_measurement *m,
                          const osa_real target[4], int sp_ok, const osa_output *out,
                          const disturbance *d, prediction *pr)
{
    const osa_params *p = &c->p;
    const osa_vehicle *v = &p->model;
    osa_real Omega_r = osa_mixer_net_rotor_speed(v->rotor, c->omega_last);
    osa_real e[3], de[3], f[4], G[4], ddref[3];
    int i;
    /* f and G of the model (model.h), rows 1..3 for phi, theta, psi */
    osa_model_f_G(v, m->euler, m->euler_rate, Omega_r, f, G);
    if (p->offset_free)
        for (i = 0; i < 3; i++) f[1 + i] += d->tau[i] / v->inertia[i]; /* tau / I (§2h) */
    e[0] = m->euler[0] - out->ref_euler[0];
    de[0] = m->euler_rate[0];
    e[1] = m->euler[1] - out->ref_euler[1];
    de[1] = m->euler_rate[1];
    e[2] = osa_wrap_angle(m->euler[2] - out->ref_euler[2]);
    de[2] = m->euler_rate[2] - c->ref[3].rate;
    ddref[0] = ddref[1] = OSA_R(0.0);
    ddref[2] = sp_ok ? osa_ref_filter_accel(&c->ref[3], target[3]) : OSA_R(0.0);
    for (i = 0; i < 3; i++) {
        osa_real h = p->h[1 + i];
        pr->c[2 + i] = e[i] + h * de[i] + h * h / OSA_R(2.0) * (f[1 + i] - ddref[i]);
        pr->B[2 + i][1 + i] = h * h / OSA_R(2.0) * G[1 + i];
    }
}

/* Step 4. The cost 1/2 |c + B U|^2_Qbar + 1/2 |U|^2_R as 1/2 U'HU + g'U + const:
 *     H = B' Qbar B + R,  g = B' Qbar c.
 * B is sparse (one entry per row but the altitude's two): zero terms are
 * skipped, which changes no sum. */
static void quadratic_form(const osa_params *p, const prediction *pr, const disturbance *d,
                           osa_real H[4][4], osa_real g[4])
{
    int i, j, k, l;
    for (i = 0; i < 4; i++) {
        g[i] = OSA_R(0.0);
        for (j = 0; j < 4; j++) {
            H[i][j] = p->R[i][j];
            if (p->offset_free) g[i] -= p->R[i][j] * d->U_ss[j]; /* 1/2 |U - U_ss|^2_R */
        }
    }
    for (k = 0; k < 5; k++)
        for (j = 0; j < 5; j++) {
            osa_real q = p->Qbar[k][j];
            if (q == OSA_R(0.0)) continue;
            for (i = 0; i < 4; i++) {
                if (pr->B[k][i] == OSA_R(0.0)) continue;
                g[i] += pr->B[k][i] * q * pr->c[j];
                for (l = 0; l < 4; l++) H[i][l] += pr->B[k][i] * q * pr->B[j][l];
            }
        }
}

static int is_diagonal(const osa_real H[4][4])
{
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (i != j && H[i][j] != OSA_R(0.0)) return 0;
    return 1;
}

/* Step 5. The unconstrained optimum U_free = -H^-1 g: per channel,
 * U_i = -g_i / H_ii, when the weights do not couple the channels (the paper's
 * case), by Cholesky otherwise. Returns 0 if H is not positive definite or
 * the result is not finite. */
static int free_optimum(const osa_real H[4][4], const osa_real g[4], int diagonal,
                        osa_real Ufree[4])
{
    int i;
    if (diagonal) {
        for (i = 0; i < 4; i++) {
            if (!(H[i][i] > OSA_R(0.0))) return 0;
            Ufree[i] = -g[i] / H[i][i];
        }
    } else {
        osa_real L[4][4], mg[4];
        if (!cholesky(4, H, L)) return 0;
        for (i = 0; i < 4; i++) mg[i] = -g[i];
        cholesky_solve(4, L, mg, Ufree);
    }
    return all_finite(Ufree, 4);
}

/* Step 5, rotor mode (model.md §2e). The rotor limits as the constraints: over
 * w = omega^2 in [omega_min^2, omega_max^2]^4 with U = A w (the mixer),
 *     minimise 1/2 w' (A'HA) w + (A'g)' w,
 * then U = A w. Returns 0 if the QP fails. */
static int rotor_qp(const osa_controller *c, const osa_real H[4][4], const osa_real g[4],
                    osa_real U[4])
{
    const osa_params *p = &c->p;
    const osa_real(*A)[4] = c->mixer.A;
    osa_real HA[4][4], Hw[4][4], gw[4], lo[4], hi[4], w[4];
    osa_qp_info info;
    int i, j;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            HA[i][j] =
                H[i][0] * A[0][j] + H[i][1] * A[1][j] + H[i][2] * A[2][j] + H[i][3] * A[3][j];
    for (i = 0; i < 4; i++) {
        gw[i] = A[0][i] * g[0] + A[1][i] * g[1] + A[2][i] * g[2] + A[3][i] * g[3];
        for (j = 0; j < 4; j++)
            Hw[i][j] =
                A[0][i] * HA[0][j] + A[1][i] * HA[1][j] + A[2][i] * HA[2][j] + A[3][i] * HA[3][j];
        lo[i] = p->omega_min * p->omega_min;
        hi[i] = p->omega_max * p->omega_max;
    }
    if (osa_box_qp4_solve(4, Hw, gw, lo, hi, w, &info) != OSA_QP_OK) return 0;
    osa_mixer_forward(&c->mixer, w, U);
    return 1;
}

/* Step 5, rotor mode with prioritized allocation (rotor_alloc.h): the axes
 * in the order of p->allocation (thrust first, attitude first, or shared),
 * each as close to U_free as the rotor box allows without giving up anything
 * of the stages before it. */
static int rotor_prioritized(const osa_controller *c, const osa_real H[4][4],
                             const osa_real Ufree[4], osa_real U[4])
{
    const osa_params *p = &c->p;
    osa_real w[4];
    osa_alloc_info info;
    osa_real wl = p->omega_min * p->omega_min, wh = p->omega_max * p->omega_max;
    if (p->allocation == OSA_ALLOC_SHARED)
        return osa_rotor_alloc_shared(&c->mixer, wl, wh, H, Ufree, p->attitude_share, U, w, &info);
    return p->allocation == OSA_ALLOC_ATTITUDE_FIRST
               ? osa_rotor_alloc_attitude_first(&c->mixer, wl, wh, H, Ufree, U, w, &info)
               : osa_rotor_alloc_prioritized(&c->mixer, wl, wh, H, Ufree, U, w, &info);
}

/* Step 5, box mode (eq. 22): U in [U_min, U_max]. With diagonal H the QP is
 * separable and its exact solution is U_free clipped; coupled weights need
 * the box QP. Returns 0 if the QP fails. */
static int box_command(const osa_params *p, const osa_real H[4][4], const osa_real g[4],
                       int diagonal, const osa_real Ufree[4], osa_real U[4])
{
    int i;
    osa_qp_info info;
    if (diagonal) {
        for (i = 0; i < 4; i++) U[i] = clamp(Ufree[i], p->U_min[i], p->U_max[i]);
        return 1;
    }
    return osa_box_qp4_solve(4, H, g, p->U_min, p->U_max, U, &info) == OSA_QP_OK;
}

/* Step 5. The constrained command of the mode in use; 0 if it failed or is
 * not finite. */
static int constrained_command(const osa_controller *c, const osa_real H[4][4], const osa_real g[4],
                               int diagonal, const osa_real Ufree[4], osa_real U[4])
{
    int ok;
    if (c->p.constraints != OSA_CONSTRAINTS_ROTOR)
        ok = box_command(&c->p, H, g, diagonal, Ufree, U);
    else if (c->p.allocation != OSA_ALLOC_WEIGHTED)
        ok = rotor_prioritized(c, H, Ufree, U);
    else
        ok = rotor_qp(c, H, g, U);
    return ok && all_finite(U, 4);
}

/* Step 6. Saturation flags: the applied U differs from the free optimum,
 * |U_i - U_free,i| > tol (1 + |U_free,i|), because a bound holds it.
 * tol = max(1e-6, 1024 eps): in float the rotor QP's U = A w is only within
 * ~100 eps of U_free even when no bound is active (KKT_TOL of box_qp4.c), and
 * a flag set by rounding would hold the integral for ever (decisions.md). */
static unsigned saturation_flags(const osa_real U[4], const osa_real Ufree[4])
{
    const osa_real rel =
        OSA_R(1024.0) * OSA_REAL_EPS > OSA_R(1e-6) ? OSA_R(1024.0) * OSA_REAL_EPS : OSA_R(1e-6);
    unsigned status = 0;
    int i;
    for (i = 0; i < 4; i++) {
        osa_real tol = rel * (OSA_R(1.0) + osa_fabs(Ufree[i]));
        if (osa_fabs(U[i] - Ufree[i]) > tol) status |= (OSA_STATUS_SAT_U1 << i);
    }
    return status;
}

/* Step 6. Integral of e_z (law 2b): e_z0 += e_z dt, clamped to
 * +-integral_limit. Anti-windup by conditional integration: while U1 is held
 * below (above) its free value, an error that would raise (lower) the demand
 * further is not integrated. Needs no tuning and works whichever constraint
 * (box or rotor) holds U1. status: the flags so far (SAT_U1). */
static unsigned integrate_altitude_error(osa_controller *c, const osa_real U[4],
                                         const osa_real Ufree[4], osa_real e_z, osa_real dt,
                                         unsigned status)
{
    const osa_params *p = &c->p;
    if (!p->integral) return 0u;
    if (p->anti_windup && (status & OSA_STATUS_SAT_U1) &&
        ((U[0] < Ufree[0] && e_z < OSA_R(0.0)) || (U[0] > Ufree[0] && e_z > OSA_R(0.0))))
        return OSA_STATUS_INTEGRAL_HELD;
    c->e_z0 = clamp(c->e_z0 + e_z * dt, -p->integral_limit, p->integral_limit);
    return 0u;
}

/* Step 6. The command into out and into the controller's memory: U_last is
 * the basis of the next safe command, omega_last of the next Omega_r. */
static void store_command(osa_controller *c, const osa_real U[4], const osa_real Ufree[4],
                          unsigned status, osa_output *out)
{
    int i;
    for (i = 0; i < 4; i++) {
        out->U[i] = U[i];
        out->U_free[i] = Ufree[i];
        c->U_last[i] = U[i];
        c->omega_last[i] = out->omega[i];
    }
    out->e_z0 = c->e_z0;
    out->status = status;
}

/* Step 7. The references move to t + dt towards the set-point. A step
 * that overflows (a finite set-point near OSA_REAL_MAX) is not taken: the
 * reference holds, instead of turning NaN for every later tick
 * (fuzz/fuzz_osa_update.c). */
static void step_reference(osa_ref_filter *f, osa_real target, osa_real dt)
{
    osa_ref_filter next = *f;
    osa_ref_filter_step(&next, target, dt);
    if (osa_isfinite(next.value) && osa_isfinite(next.rate)) *f = next;
}

static void advance_references(osa_controller *c, const osa_real target[4], osa_real dt)
{
    int i;
    for (i = 0; i < 4; i++) step_reference(&c->ref[i], target[i], dt);
}

/* Steps 1 to 6: the command of this tick, or the safe command. */
static unsigned command_of_tick(osa_controller *c, const osa_measurement *m,
                                const osa_real target[4], int sp_ok, osa_real dt, osa_output *out)
{
    prediction pr = { { OSA_R(0.0) }, { { OSA_R(0.0) } } };
    disturbance d;
    osa_real H[4][4], g[4], Ufree[4], U[4], F;
    int diagonal;
    unsigned status = 0;

    read_references(c, target, sp_ok, out);
    if (c->params_bad) return safe_command(c, out, OSA_STATUS_BAD_PARAMS);
    if (!sp_ok || !measurement_and_dt_valid(m, dt))
        return safe_command(c, out, OSA_STATUS_NONFINITE_INPUT);

    status |= disturbance_of(&c->p, m, &d);
    status |= altitude_rows(c, m, out, &d, &pr);
    F = thrust_for_position_loop(c, &pr, &d);
    status |= attitude_references(&c->p, m, &d, F, out);
    attitude_rows(c, m, target, sp_ok, out, &d, &pr);

    quadratic_form(&c->p, &pr, &d, H, g);
    if (!all_finite(&H[0][0], 16) || !all_finite(g, 4))
        return safe_command(c, out, status | OSA_STATUS_NUMERIC);
    diagonal = is_diagonal(H);
    if (!free_optimum(H, g, diagonal, Ufree) || !constrained_command(c, H, g, diagonal, Ufree, U))
        return safe_command(c, out, status | OSA_STATUS_NUMERIC);

    status |= saturation_flags(U, Ufree);
    status |= integrate_altitude_error(c, U, Ufree, m->pos[2] - out->ref_pos[2], dt, status);
    status |= rotor_speeds(c, U, out->omega);
    store_command(c, U, Ufree, status, out);
    return status;
}

/* One tick, the steps of docs/design.md "Controller core": the references
 * at t, the altitude rows and from them the thrust, the position law and from
 * it the attitude references, the attitude rows, the QP and its constrained
 * solution, the integral, the outputs, the references advanced to t + dt.
 * The references follow the mission in time whatever the sensors do: they
 * advance on every tick with a finite set-point and a valid dt, also when the
 * measurement is not finite and the vehicle gets the safe command
 * (docs/decisions.md, "Faults"). */
unsigned osa_update(osa_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                    osa_real dt, osa_output *out)
{
    osa_real target[4];
    int sp_ok = setpoint_finite(sp);
    unsigned status;

    osa_ref_targets(c->ref, sp->pos, sp->yaw, target);
    status = command_of_tick(c, m, target, sp_ok, dt, out);
    if (sp_ok && dt_valid(dt) && !c->params_bad) advance_references(c, target, dt);
    return status;
}
