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
#include "osampc/box_qp4.h"
#include "osampc/rotor_alloc.h"
#include "osa_tick.h"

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
    p->altitude_priority = 0;
    p->lateral_margin = OSA_R(0.2); /* 11.5 deg of tilt left to x-y at full thrust */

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
    p->yaw_share = OSA_R(0.0);      /* docs/decisions.md, "Yaw where the rotors saturate" */
    p->offset_free = 0;
}

static int symmetric_psd_diag(const osa_real *m, int n, int pd)
{
    int i, j;
    for (i = 0; i < n; i++) {
        if (!osa_all_finite(m + i * n, n)) return 0;
        if (pd ? !(m[i * n + i] > OSA_R(0.0)) : !(m[i * n + i] >= OSA_R(0.0))) return 0;
        for (j = 0; j < i; j++) {
            osa_real a = m[i * n + j], b = m[j * n + i];
            if (osa_fabs(a - b) > OSA_R(1e-6) * (osa_fabs(a) + osa_fabs(b))) return 0;
        }
    }
    return 1;
}

/* The rotor speeds w = A^-1 U of every command U in the box [lo, hi] are
 * finite: sum_j |A^-1_ij| max(|lo_j|, |hi_j|) < inf for every rotor i. An
 * alpha or beta near the underflow threshold, or bounds near the overflow
 * one, would otherwise give inf - inf = NaN rotor speeds (found by
 * fuzz/fuzz_osa_update.c). */
static int rotor_speeds_finite(const osa_mixer *mx, const osa_real lo[4], const osa_real hi[4])
{
    int i, j;
    if (!osa_all_finite(lo, 4) || !osa_all_finite(hi, 4)) return 0;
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
    if (!osa_isfinite(v->mass * v->gravity) || !osa_all_finite(&mx.A_inv[0][0], 16))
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
    if ((p->altitude_priority != 0 && p->altitude_priority != 1) ||
        !(p->lateral_margin >= 0 && p->lateral_margin <= 1))
        return OSA_PARAMS_BAD_MAX_TILT;
    for (i = 0; i < 4; i++)
        if (!(p->ref_zeta[i] > 0) || !osa_isfinite(p->ref_zeta[i]) ||
            !osa_isfinite(p->ref_omega[i]))
            return OSA_PARAMS_BAD_REF_FILTER;
    for (i = 0; i < 4; i++)
        if (!osa_all_finite(&p->U_min[i], 1) || !osa_all_finite(&p->U_max[i], 1) ||
            !(p->U_min[i] <= p->U_max[i]))
            return OSA_PARAMS_BAD_U_BOX;
    if (!(p->omega_min >= 0 && p->omega_min < p->omega_max) || !osa_isfinite(p->omega_max))
        return OSA_PARAMS_BAD_ROTOR_LIMITS;
    if (p->constraints != OSA_CONSTRAINTS_BOX && p->constraints != OSA_CONSTRAINTS_ROTOR)
        return OSA_PARAMS_BAD_CONSTRAINTS;
    if (p->allocation != OSA_ALLOC_WEIGHTED && p->allocation != OSA_ALLOC_PRIORITIZED &&
        p->allocation != OSA_ALLOC_ATTITUDE_FIRST && p->allocation != OSA_ALLOC_SHARED)
        return OSA_PARAMS_BAD_CONSTRAINTS;
    if (!(p->attitude_share >= OSA_R(0.0) && p->attitude_share <= OSA_R(1.0)) ||
        !(p->yaw_share >= OSA_R(0.0) && p->yaw_share <= OSA_R(1.0)))
        return OSA_PARAMS_BAD_CONSTRAINTS;
    command_box_of(p, &mx, lo, hi);
    if (!rotor_speeds_finite(&mx, lo, hi))
        return p->constraints == OSA_CONSTRAINTS_ROTOR ? OSA_PARAMS_BAD_ROTOR_LIMITS
                                                       : OSA_PARAMS_BAD_U_BOX;
    return OSA_PARAMS_OK;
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
    c->separable = !c->params_bad && separable_weights(p);
    c->sin_max_tilt = osa_sin(p->max_tilt);
    osa_model_quotients_init(&p->model, &c->quotients);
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
        c->params_bad ? OSA_R(0.0) : osa_clamp(p->model.mass * p->model.gravity, lo[0], hi[0]);
    for (i = 1; i < 4; i++)
        c->U_last[i] = c->params_bad ? OSA_R(0.0) : osa_clamp(OSA_R(0.0), lo[i], hi[i]);
    osa_mixer_inverse(&c->mixer, c->U_last, w_sq);
    for (i = 0; i < 4; i++)
        c->omega_last[i] = w_sq[i] > OSA_R(0.0) ? osa_sqrt(w_sq[i]) : OSA_R(0.0);
}

/* ---------- one tick ---------- */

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
            u = osa_clamp(u, lo[i], hi[i]);
        out->U[i] = u;
        out->U_free[i] = u;
        out->omega[i] = c->omega_last[i];
    }
    if (!c->params_bad) status |= rotor_speeds(c, out->U, out->omega);
    out->e_z0 = c->e_z0;
    out->status = status;
    return status;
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
    return osa_all_finite(Ufree, 4);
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
        return osa_rotor_alloc_shared(&c->mixer, wl, wh, H, Ufree, p->attitude_share, p->yaw_share,
                                      U, w, &info);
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
        for (i = 0; i < 4; i++) U[i] = osa_clamp(Ufree[i], p->U_min[i], p->U_max[i]);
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
    return ok && osa_all_finite(U, 4);
}

/* Steps 1 to 6: the command of this tick, or the safe command. Separable weights (the
 * paper's) take separable_command for steps 4-5, the statements the batched tick runs
 * (osa_batch.c); others the general QP. */
static unsigned command_of_tick(osa_controller *c, const osa_measurement *m,
                                const osa_real target[4], int sp_ok, osa_real dt, osa_output *out)
{
    prediction pr = { { OSA_R(0.0) }, { { OSA_R(0.0) } } };
    disturbance d;
    tick_trig tr;
    osa_real H[4][4], g[4], Ufree[4], U[4], F, F_free, F_max;
    int diagonal;
    unsigned status = 0;

    read_references(c, target, sp_ok, out);
    if (c->params_bad) return safe_command(c, out, OSA_STATUS_BAD_PARAMS);
    if (!sp_ok || !measurement_and_dt_valid(m, dt))
        return safe_command(c, out, OSA_STATUS_NONFINITE_INPUT);

    status |= disturbance_of(&c->p, m, &d);
    trig_of(m, c->sin_max_tilt, &tr);
    status |= altitude_rows(c, m, out, &d, &tr, &pr);
    F = thrust_for_position_loop(c, &pr, &d, &F_free, &F_max);
    if (c->p.altitude_priority)
        tr.sin_max_tilt = altitude_first_tilt(tr.sin_max_tilt, c->p.lateral_margin,
                                              F_free * tr.cos_phi * tr.cos_theta, F_max);
    status |= attitude_references(&c->p, m, &d, &tr, F, out);
    attitude_rows(c, m, target, sp_ok, out, &d, &tr, &pr);

    if (c->separable) {
        if (!separable_command(&c->p, &pr, Ufree, U))
            return safe_command(c, out, status | OSA_STATUS_NUMERIC);
        return apply_command(c, m, U, Ufree, dt, status, out);
    }
    quadratic_form(&c->p, &pr, &d, H, g);
    if (!osa_all_finite(&H[0][0], 16) || !osa_all_finite(g, 4))
        return safe_command(c, out, status | OSA_STATUS_NUMERIC);
    diagonal = is_diagonal(H);
    if (!free_optimum(H, g, diagonal, Ufree) || !constrained_command(c, H, g, diagonal, Ufree, U))
        return safe_command(c, out, status | OSA_STATUS_NUMERIC);
    return apply_command(c, m, U, Ufree, dt, status, out);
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
