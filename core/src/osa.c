/* The OSA cascade of SPEC §2, one tick: altitude -> position -> attitude.
 *
 * Everything is written as one quadratic programme over U,
 *     e_bar(t+h) = c + B U,   minimise 1/2 |c + B U|^2_Qbar + 1/2 |U|^2_R,
 * with e_bar = (e_z0, e_z, e_phi, e_theta, e_psi) (SPEC §2e) and each row
 * predicted with its own channel's h by the Taylor expansion of eq. 7/19:
 *     e_z0(t+h) = e_z0 + h e_z + h^2/2 de_z + h^3/6 (f_z + G_z U1 - ddz_ref)
 *     e_i(t+h)  = e_i + h de_i + h^2/2 (f_i + G_i U_i - ddZ_ref,i)
 * With Qbar = diag(0, q_z, q...) this is law 2a (eq. 8) channel by channel,
 * with Qbar = diag(q_z, 0, q...) law 2b (eq. 19) for the altitude. The
 * unconstrained optimum is U = -H^-1 g, H = B'Qbar B + R, g = B'Qbar c. */
#include "osampc/osa.h"
#include "osampc/box_qp4.h"

#define OSA_PI OSA_R(3.14159265358979323846)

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

/* Angle to (-pi, pi]: the yaw error must not see a 2 pi jump. */
static osa_real wrap_angle(osa_real a)
{
    if (a > OSA_PI || a <= -OSA_PI) {
        a = osa_fmod(a + OSA_PI, OSA_R(2.0) * OSA_PI);
        if (a <= OSA_R(0.0)) a += OSA_R(2.0) * OSA_PI;
        a -= OSA_PI;
    }
    return a;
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

    /* SPEC §2e: the paper's bounds, from a 3 N per-rotor limit. */
    p->constraints = OSA_CONSTRAINTS_BOX;
    p->U_min[0] = OSA_R(0.0);  p->U_max[0] = OSA_R(12.0);
    p->U_min[1] = OSA_R(-3.0); p->U_max[1] = OSA_R(3.0);
    p->U_min[2] = OSA_R(-3.0); p->U_max[2] = OSA_R(3.0);
    p->U_min[3] = OSA_R(-0.15); p->U_max[3] = OSA_R(0.15);
    p->omega_min = OSA_R(0.0);
    p->omega_max = osa_sqrt(OSA_R(3.0) / p->model.thrust_factor);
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

/* Field groups, in order: 1 model, 2 h, 3 Qbar, 4 R, 5 integral_limit,
 * 6 h_pos/Q_pos/R_pos, 7 max_tilt, 8 reference filters, 9 U bounds,
 * 10 rotor limits, 11 constraints mode. */
int osa_params_check(const osa_params *p)
{
    const osa_vehicle *v = &p->model;
    osa_real L[4][4];
    int i;
    if (osa_vehicle_check(v) != OSA_VEHICLE_OK)
        return 1;
    for (i = 0; i < 4; i++)
        if (!(p->h[i] > 0) || !osa_isfinite(p->h[i])) return 2;
    if (!symmetric_psd_diag((const osa_real *)(const void *)p->Qbar, 5, 0)) return 3;
    if (!symmetric_psd_diag((const osa_real *)(const void *)p->R, 4, 1) || !cholesky(4, p->R, L)) return 4;
    if (!(p->integral_limit > 0) || !osa_isfinite(p->integral_limit)) return 5;
    if (!(p->h_pos > 0) || !osa_isfinite(p->h_pos) || !symmetric_psd_diag((const osa_real *)(const void *)p->Q_pos, 2, 0) ||
        !symmetric_psd_diag((const osa_real *)(const void *)p->R_pos, 2, 1) ||
        !(p->R_pos[0][0] * p->R_pos[1][1] > p->R_pos[0][1] * p->R_pos[1][0]))
        return 6;
    if (!(p->max_tilt > 0 && p->max_tilt < OSA_PI / 2)) return 7;
    for (i = 0; i < 4; i++)
        if (!(p->ref_zeta[i] > 0) || !osa_isfinite(p->ref_zeta[i]) || !osa_isfinite(p->ref_omega[i]))
            return 8;
    for (i = 0; i < 4; i++)
        if (!all_finite(&p->U_min[i], 1) || !all_finite(&p->U_max[i], 1) || !(p->U_min[i] <= p->U_max[i]))
            return 9;
    if (!(p->omega_min >= 0 && p->omega_min < p->omega_max) || !osa_isfinite(p->omega_max)) return 10;
    if (p->constraints != OSA_CONSTRAINTS_BOX && p->constraints != OSA_CONSTRAINTS_ROTOR) return 11;
    return 0;
}

/* The set the command lives in. Box mode: [U_min, U_max]. Rotor mode: the
 * rotor limits are the constraints and U = A w with w in its box, whose
 * per-component range is this (U_min/U_max are not used: clipping U after the
 * rotor QP would leave the rotor box again). The thrust row is alpha for
 * every rotor of every layout; the others are summed over the mixer's row. */
static void command_box(const osa_controller *c, osa_real lo[4], osa_real hi[4])
{
    const osa_params *p = &c->p;
    int i, k;
    if (p->constraints == OSA_CONSTRAINTS_ROTOR) {
        osa_real wl = p->omega_min * p->omega_min, wh = p->omega_max * p->omega_max;
        osa_real a = p->model.thrust_factor;
        lo[0] = OSA_R(4.0) * a * wl;
        hi[0] = OSA_R(4.0) * a * wh;
        for (k = 1; k < 4; k++) {
            lo[k] = hi[k] = OSA_R(0.0);
            for (i = 0; i < OSA_N_ROTORS; i++) {
                osa_real A = c->mixer.A[k][i];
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
    osa_ref_filter_init(&c->ref[3], p->ref_zeta[3], p->ref_omega[3], osa_isfinite(yaw) ? yaw : OSA_R(0.0));
    c->e_z0 = OSA_R(0.0);
    osa_real lo[4], hi[4];
    command_box(c, lo, hi);
    c->U_last[0] = c->params_bad ? OSA_R(0.0) : clamp(p->model.mass * p->model.gravity, lo[0], hi[0]);
    for (i = 1; i < 4; i++) c->U_last[i] = c->params_bad ? OSA_R(0.0) : clamp(OSA_R(0.0), lo[i], hi[i]);
    osa_mixer_inverse(&c->mixer, c->U_last, w_sq);
    for (i = 0; i < 4; i++) c->omega_last[i] = w_sq[i] > OSA_R(0.0) ? osa_sqrt(w_sq[i]) : OSA_R(0.0);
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
        omega[i] = osa_sqrt(clamp(w_sq[i], lo, hi));
    }
    return status;
}

/* Fills the reference part of out from the filters' current state. */
static void read_references(const osa_controller *c, const osa_setpoint *sp, int sp_ok, osa_output *out)
{
    int i;
    for (i = 0; i < 3; i++) {
        out->ref_pos[i] = c->ref[i].value;
        out->ref_vel[i] = c->ref[i].rate;
        out->ref_acc[i] = sp_ok ? osa_ref_filter_accel(&c->ref[i], sp->pos[i]) : OSA_R(0.0);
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
        if (c->params_bad) u = OSA_R(0.0);
        else u = clamp(u, lo[i], hi[i]);
        out->U[i] = u;
        out->U_free[i] = u;
        out->omega[i] = c->omega_last[i];
    }
    if (!c->params_bad) status |= rotor_speeds(c, out->U, out->omega);
    out->e_z0 = c->e_z0;
    out->status = status;
    return status;
}

unsigned osa_update(osa_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                    osa_real dt, osa_output *out)
{
    const osa_params *p = &c->p;
    const osa_vehicle *v = &p->model;
    osa_real cbar[5], B[5][4], H[4][4], g[4], L[4][4], U[4], Ufree[4];
    osa_real phi, theta, psi, dphi, dtheta, dpsi, cc, F, Omega_r, e_z, de_z, ddz_ref;
    osa_real phi_ref, theta_ref, psi_ref;
    int sp_ok, i, j, k, diagonal = 1;
    unsigned status = 0;

    sp_ok = all_finite(sp->pos, 3) && osa_isfinite(sp->yaw);
    read_references(c, sp, sp_ok, out);
    if (c->params_bad) return safe_command(c, out, OSA_STATUS_BAD_PARAMS);
    if (!sp_ok || !all_finite(m->pos, 3) || !all_finite(m->vel, 3) || !all_finite(m->euler, 3) ||
        !all_finite(m->euler_rate, 3) || !osa_isfinite(dt) || !(dt > 0))
        return safe_command(c, out, OSA_STATUS_NONFINITE_INPUT);

    phi = m->euler[0];  theta = m->euler[1];  psi = m->euler[2];
    dphi = m->euler_rate[0];  dtheta = m->euler_rate[1];  dpsi = m->euler_rate[2];
    cc = osa_cos(phi) * osa_cos(theta);
    if (cc <= OSA_R(0.0)) status |= OSA_STATUS_ATTITUDE_LIMIT;

    for (i = 0; i < 5; i++)
        for (j = 0; j < 4; j++) B[i][j] = OSA_R(0.0);

    /* Altitude rows (eq. 7 and 19): f_z = -g, G_z = cos(phi) cos(theta) / M. */
    {
        osa_real hz = p->h[OSA_Z], Gz = cc / v->mass;
        e_z = m->pos[2] - out->ref_pos[2];
        de_z = m->vel[2] - out->ref_vel[2];
        ddz_ref = out->ref_acc[2];
        cbar[OSA_EBAR_ZI] = c->e_z0 + hz * e_z + hz * hz / OSA_R(2.0) * de_z +
                            hz * hz * hz / OSA_R(6.0) * (-v->gravity - ddz_ref);
        cbar[OSA_EBAR_Z] = e_z + hz * de_z + hz * hz / OSA_R(2.0) * (-v->gravity - ddz_ref);
        B[OSA_EBAR_ZI][0] = hz * hz * hz / OSA_R(6.0) * Gz;
        B[OSA_EBAR_Z][0] = hz * hz / OSA_R(2.0) * Gz;
    }

    /* The thrust of this tick for the position loop: the altitude rows
     * alone (exact when Qbar and R do not couple z with the angles),
     * clamped to what the constraints allow. */
    {
        osa_real Hz = p->R[0][0], gz = OSA_R(0.0), lo[4], hi[4];
        command_box(c, lo, hi);
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) {
                Hz += B[i][0] * p->Qbar[i][j] * B[j][0];
                gz += B[i][0] * p->Qbar[i][j] * cbar[j];
            }
        F = clamp(-gz / Hz, lo[0], hi[0]);
    }

    /* Position loop (eq. 15-17 with the h^2/2 on Z3_ref, SPEC §2c):
     * e_p(t+h) = c_p + (h^2/2)(F/M) Upsilon(psi) V. F <= 0 has no authority
     * over x-y: level attitude. */
    {
        osa_real V[2] = { OSA_R(0.0), OSA_R(0.0) };
        if (!(F > OSA_R(0.0))) {
            status |= OSA_STATUS_NO_THRUST;
        } else {
            osa_real hp = p->h_pos, b = hp * hp / OSA_R(2.0) * F / v->mass;
            osa_real sps = osa_sin(psi), cps = osa_cos(psi);
            osa_real Bp[2][2], Hp[2][2], gp[2], cp[2], det, smax, norm;
            Bp[0][0] = b * cps;  Bp[0][1] = b * sps;
            Bp[1][0] = b * sps;  Bp[1][1] = -b * cps;
            for (i = 0; i < 2; i++)
                cp[i] = (m->pos[i] - out->ref_pos[i]) + hp * (m->vel[i] - out->ref_vel[i]) -
                        hp * hp / OSA_R(2.0) * out->ref_acc[i];
            for (i = 0; i < 2; i++) {
                gp[i] = OSA_R(0.0);
                for (j = 0; j < 2; j++) {
                    Hp[i][j] = p->R_pos[i][j];
                    for (k = 0; k < 2; k++) {
                        int l2;
                        for (l2 = 0; l2 < 2; l2++) Hp[i][j] += Bp[k][i] * p->Q_pos[k][l2] * Bp[l2][j];
                        gp[i] += Bp[k][i] * p->Q_pos[k][j] * cp[j];
                    }
                }
            }
            det = Hp[0][0] * Hp[1][1] - Hp[0][1] * Hp[1][0];
            if (det > OSA_R(0.0) && osa_isfinite(det)) {
                V[0] = -(Hp[1][1] * gp[0] - Hp[0][1] * gp[1]) / det;
                V[1] = -(-Hp[1][0] * gp[0] + Hp[0][0] * gp[1]) / det;
            }
            /* arcsin needs |V| <= 1: limit the tilt, keeping the direction. */
            smax = osa_sin(p->max_tilt);
            norm = osa_sqrt(V[0] * V[0] + V[1] * V[1]);
            if (!osa_isfinite(norm)) {
                V[0] = V[1] = OSA_R(0.0);
                status |= OSA_STATUS_NUMERIC;
            } else if (norm > smax) {
                V[0] *= smax / norm;
                V[1] *= smax / norm;
                status |= OSA_STATUS_TILT_LIMITED;
            }
        }
        theta_ref = osa_asin(V[0]);
        phi_ref = osa_asin(V[1]);
    }
    psi_ref = c->ref[3].value;
    out->ref_euler[0] = phi_ref;
    out->ref_euler[1] = theta_ref;
    out->ref_euler[2] = psi_ref;

    /* Attitude rows (eq. 7, with Z1_ref's acceleration): the attitude
     * references from the position loop are taken at rest (their rates are
     * not known); yaw's come from its filter. f from SPEC §2a, Omega_r from
     * the rotor speeds of the last command. */
    {
        osa_real a1 = (v->inertia[1] - v->inertia[2]) / v->inertia[0];
        osa_real a2 = (v->inertia[2] - v->inertia[0]) / v->inertia[1];
        osa_real a3 = (v->inertia[0] - v->inertia[1]) / v->inertia[2];
        osa_real e[3], de[3], f[3], ddref[3], G[3];
        Omega_r = osa_mixer_net_rotor_speed(v->rotor, c->omega_last);
        e[0] = phi - phi_ref;                    de[0] = dphi;
        e[1] = theta - theta_ref;                de[1] = dtheta;
        e[2] = wrap_angle(psi - psi_ref);        de[2] = dpsi - c->ref[3].rate;
        ddref[0] = ddref[1] = OSA_R(0.0);
        ddref[2] = sp_ok ? osa_ref_filter_accel(&c->ref[3], sp->yaw) : OSA_R(0.0);
        f[0] = dtheta * dpsi * a1 - v->rotor_inertia / v->inertia[0] * dtheta * Omega_r;
        f[1] = dphi * dpsi * a2 + v->rotor_inertia / v->inertia[1] * dphi * Omega_r;
        f[2] = dphi * dtheta * a3;
        G[0] = v->arm_length / v->inertia[0];
        G[1] = v->arm_length / v->inertia[1];
        G[2] = OSA_R(1.0) / v->inertia[2];
        for (i = 0; i < 3; i++) {
            osa_real h = p->h[1 + i];
            cbar[2 + i] = e[i] + h * de[i] + h * h / OSA_R(2.0) * (f[i] - ddref[i]);
            B[2 + i][1 + i] = h * h / OSA_R(2.0) * G[i];
        }
    }

    /* H = B' Qbar B + R, g = B' Qbar c. */
    for (i = 0; i < 4; i++) {
        g[i] = OSA_R(0.0);
        for (j = 0; j < 4; j++) H[i][j] = p->R[i][j];
    }
    for (k = 0; k < 5; k++)
        for (j = 0; j < 5; j++) {
            osa_real q = p->Qbar[k][j];
            if (q == OSA_R(0.0)) continue;
            for (i = 0; i < 4; i++) {
                int l2;
                if (B[k][i] == OSA_R(0.0)) continue;
                g[i] += B[k][i] * q * cbar[j];
                for (l2 = 0; l2 < 4; l2++) H[i][l2] += B[k][i] * q * B[j][l2];
            }
        }
    if (!all_finite(&H[0][0], 16) || !all_finite(g, 4))
        return safe_command(c, out, status | OSA_STATUS_NUMERIC);
    /* Unconstrained optimum -H^-1 g: per channel when the weights do not
     * couple the channels (the paper's case), by Cholesky otherwise. */
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (i != j && H[i][j] != OSA_R(0.0)) diagonal = 0;
    if (diagonal) {
        for (i = 0; i < 4; i++) {
            if (!(H[i][i] > OSA_R(0.0))) return safe_command(c, out, status | OSA_STATUS_NUMERIC);
            Ufree[i] = -g[i] / H[i][i];
        }
    } else {
        osa_real mg[4];
        if (!cholesky(4, H, L)) return safe_command(c, out, status | OSA_STATUS_NUMERIC);
        for (i = 0; i < 4; i++) mg[i] = -g[i];
        cholesky_solve(4, L, mg, Ufree);
    }
    if (!all_finite(Ufree, 4)) return safe_command(c, out, status | OSA_STATUS_NUMERIC);

    /* Constrained step, SPEC §2e. */
    if (p->constraints == OSA_CONSTRAINTS_ROTOR) {
        /* Over w = omega^2 in its box, U = A w: Hw = A'HA, gw = A'g. */
        osa_real HA[4][4], Hw[4][4], gw[4], lo[4], hi[4], w[4];
        osa_qp_info info;
        const osa_real (*A)[4] = c->mixer.A;
        for (k = 0; k < 4; k++)
            for (j = 0; j < 4; j++)
                HA[k][j] = H[k][0] * A[0][j] + H[k][1] * A[1][j] + H[k][2] * A[2][j] + H[k][3] * A[3][j];
        for (i = 0; i < 4; i++) {
            gw[i] = A[0][i] * g[0] + A[1][i] * g[1] + A[2][i] * g[2] + A[3][i] * g[3];
            for (j = 0; j < 4; j++)
                Hw[i][j] = A[0][i] * HA[0][j] + A[1][i] * HA[1][j] + A[2][i] * HA[2][j] + A[3][i] * HA[3][j];
            lo[i] = p->omega_min * p->omega_min;
            hi[i] = p->omega_max * p->omega_max;
        }
        if (osa_box_qp4_solve(4, Hw, gw, lo, hi, w, &info) != OSA_QP_OK)
            return safe_command(c, out, status | OSA_STATUS_NUMERIC);
        osa_mixer_forward(&c->mixer, w, U);
    } else {
        if (diagonal) {
            /* Separable QP: its exact solution is the free optimum clipped. */
            for (i = 0; i < 4; i++) U[i] = clamp(Ufree[i], p->U_min[i], p->U_max[i]);
        } else {
            osa_qp_info info;
            if (osa_box_qp4_solve(4, H, g, p->U_min, p->U_max, U, &info) != OSA_QP_OK)
                return safe_command(c, out, status | OSA_STATUS_NUMERIC);
        }
    }
    if (!all_finite(U, 4)) return safe_command(c, out, status | OSA_STATUS_NUMERIC);

    /* Saturation flags: the applied U differs from the free optimum at a bound. */
    for (i = 0; i < 4; i++) {
        osa_real tol = OSA_R(1e-6) * (OSA_R(1.0) + osa_fabs(Ufree[i]));
        if (osa_fabs(U[i] - Ufree[i]) > tol) status |= (OSA_STATUS_SAT_U1 << i);
    }

    /* Integral of e_z (law 2b). Anti-windup by conditional integration: while
     * U1 is held below (above) its free value, an error that would raise
     * (lower) the demand further is not integrated. Needs no tuning and
     * works whichever constraint (box or rotor) holds U1. */
    if (p->integral) {
        int held = 0;
        if (p->anti_windup && (status & OSA_STATUS_SAT_U1)) {
            if ((U[0] < Ufree[0] && e_z < OSA_R(0.0)) || (U[0] > Ufree[0] && e_z > OSA_R(0.0))) held = 1;
        }
        if (held) {
            status |= OSA_STATUS_INTEGRAL_HELD;
        } else {
            c->e_z0 = clamp(c->e_z0 + e_z * dt, -p->integral_limit, p->integral_limit);
        }
    }

    status |= rotor_speeds(c, U, out->omega);
    for (i = 0; i < 4; i++) {
        out->U[i] = U[i];
        out->U_free[i] = Ufree[i];
        c->U_last[i] = U[i];
        c->omega_last[i] = out->omega[i];
    }
    out->e_z0 = c->e_z0;
    out->status = status;

    /* Advance the references to t + dt. */
    for (i = 0; i < 3; i++) osa_ref_filter_step(&c->ref[i], sp->pos[i], dt);
    osa_ref_filter_step(&c->ref[3], sp->yaw, dt);
    return status;
}
