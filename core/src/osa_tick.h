/* The statements of one OSA tick (osa.c) for one vehicle, shared by osa_update and the
 * tick batched across vehicles (osa_batch.c). The arithmetic of a step is a function of
 * scalars and small arrays (*_terms); osa_update runs it for its vehicle through a wrapper
 * that takes the controller, measurement and output structs, and osa_update_batch runs it
 * in loops over the lanes of a structure of arrays. One source of the arithmetic: both
 * give the same bits (docs/decisions.md, "The simulator at the machine's speed"). Private
 * to the core (not installed). */
#ifndef OSAMPC_OSA_TICK_H
#define OSAMPC_OSA_TICK_H

#include "osampc/osa.h"
#include "osampc/angle.h"
#include "model_terms.h"
#include "mixer_terms.h"
#include "finite.h"
#include "trig.h"

/* Status bits and truth values inside a tick's statements: as wide as osa_real, so that
 * a lane loop over them and the reals is vector code of one width (osa_batch.c); the
 * statements combine truth values with & and |, not && and ||, so that every comparison
 * is made and a lane loop has no branches. osa_update returns the bits as unsigned. */
#ifdef OSA_SINGLE
typedef unsigned tick_flags;
#else
typedef unsigned long long tick_flags;
#endif

static inline tick_flags finite_flag(osa_real x) { return osa_isfinite(x) ? 1u : 0u; }

/* The set the command lives in. Box mode: [U_min, U_max]. Rotor mode: the
 * rotor limits are the constraints and U = A w with w in its box, whose
 * per-component range is this (U_min/U_max are not used: clipping U after the
 * rotor QP would leave the rotor box again). The thrust row is alpha for
 * every rotor of every layout; the others are summed over the mixer's row. */
static inline void command_box_of(const osa_params *p, const osa_mixer *mx, osa_real lo[4],
                                  osa_real hi[4])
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

static inline void command_box(const osa_controller *c, osa_real lo[4], osa_real hi[4])
{
    command_box_of(&c->p, &c->mixer, lo, hi);
}

/* Rotor speeds of U: w = A^-1 U clamped to [omega_min^2, omega_max^2] into w_box, with
 * the flag of a command that needs speeds the rotors do not have; then omega of w_box. */
static inline tick_flags rotor_square_terms(const osa_real A_inv[4][4], const osa_real U[4],
                                            osa_real omega_min, osa_real omega_max,
                                            osa_real w_box[4])
{
    osa_real w_sq[4], lo = omega_min * omega_min, hi = omega_max * omega_max;
    osa_real tol = OSA_R(1e-6) * hi;
    tick_flags status = 0;
    int i;
    osa_mixer_inverse_of(A_inv, U, w_sq);
    for (i = 0; i < 4; i++) {
        status |= ((w_sq[i] < lo - tol) | (w_sq[i] > hi + tol)) ? OSA_STATUS_ROTOR_LIMITED : 0u;
        w_box[i] = osa_clamp(w_sq[i], lo, hi);
    }
    return status;
}

/* clamped again after the root: omega_min^2 may round (or underflow) so that its root
 * lies below omega_min (fuzz_osa_update.c) */
static inline osa_real rotor_speed_of(osa_real w_box, osa_real omega_min, osa_real omega_max)
{
    return osa_clamp(osa_sqrt(w_box), omega_min, omega_max);
}

static inline tick_flags rotor_speed_terms(const osa_real A_inv[4][4], const osa_real U[4],
                                           osa_real omega_min, osa_real omega_max,
                                           osa_real omega[4])
{
    osa_real w_box[4];
    const tick_flags status = rotor_square_terms(A_inv, U, omega_min, omega_max, w_box);
    int i;
    for (i = 0; i < 4; i++) omega[i] = rotor_speed_of(w_box[i], omega_min, omega_max);
    return status;
}

static inline unsigned rotor_speeds(const osa_controller *c, const osa_real U[4], osa_real omega[4])
{
    return (unsigned)rotor_speed_terms(c->mixer.A_inv, U, c->p.omega_min, c->p.omega_max, omega);
}

/* Fills the reference part of out from the filters' current state. */
static inline void read_references(const osa_controller *c, const osa_real target[4], int sp_ok,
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

/* The trigonometry of a tick (trig.h), each value computed once: the cosines of phi and theta
 * (altitude rows and f_G), sin and cos of psi (position law), sin(max_tilt) (tilt limit). */
typedef struct {
    osa_real cos_phi, cos_theta, sin_psi, cos_psi, sin_max_tilt;
} tick_trig;

/* sin_max_tilt = osa_sin(max_tilt), from the caller (a batch reuses it across vehicles
 * with the same max_tilt). */
static inline void trig_of(const osa_measurement *m, osa_real sin_max_tilt, tick_trig *tr)
{
    tr->cos_phi = osa_trig_cos(m->euler[0]);
    tr->cos_theta = osa_trig_cos(m->euler[1]);
    osa_trig_sincos(m->euler[2], &tr->sin_psi, &tr->cos_psi);
    tr->sin_max_tilt = sin_max_tilt;
}

/* Step 1b. The disturbance estimate of the measurement, if offset_free. Not
 * finite, or beyond OSA_DISTURBANCE_MAX_G: flagged and flown as zero (an
 * estimator that diverged must not command the vehicle). */
static inline unsigned disturbance_of(const osa_params *p, const osa_measurement *m, disturbance *d)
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
static inline int setpoint_finite(const osa_setpoint *sp)
{
    return osa_all_finite(sp->pos, 3) && osa_isfinite(sp->yaw);
}

static inline int dt_valid(osa_real dt) { return osa_isfinite(dt) && dt > 0; }

static inline int measurement_and_dt_valid(const osa_measurement *m, osa_real dt)
{
    return osa_all_finite(m->pos, 3) && osa_all_finite(m->vel, 3) && osa_all_finite(m->euler, 3) &&
           osa_all_finite(m->euler_rate, 3) && dt_valid(dt);
}

/* Step 2. Altitude rows (eq. 7 and 19): the Taylor expansion in h up to the
 * first derivative in which U1 appears, with f_z = -g (+ F_z / M offset-free) and
 * G_z = cos(phi) cos(theta) / M:
 *     e_z0(t+h) = e_z0 + h e_z + h^2/2 de_z + h^3/6 (-g - ddz_ref + G_z U1)
 *     e_z(t+h)  = e_z + h de_z + h^2/2 (-g - ddz_ref + G_z U1).
 * cos(phi) cos(theta) <= 0 (upside down) leaves the thrust no authority over
 * z: flagged. */
static inline tick_flags altitude_terms(osa_real e_z0, osa_real hz, osa_real mass, osa_real gravity,
                                        int offset_free, osa_real F_z, osa_real cos_phi,
                                        osa_real cos_theta, osa_real z, osa_real z_ref, osa_real vz,
                                        osa_real vz_ref, osa_real ddz_ref, osa_real *c_zi,
                                        osa_real *c_z, osa_real *b_zi, osa_real *b_z)
{
    osa_real cc = cos_phi * cos_theta;
    osa_real Gz = cc / mass;
    osa_real e_z = z - z_ref;
    osa_real de_z = vz - vz_ref;
    osa_real f_z = offset_free ? -gravity + F_z / mass : -gravity;
    *c_zi =
        e_z0 + hz * e_z + hz * hz / OSA_R(2.0) * de_z + hz * hz * hz / OSA_R(6.0) * (f_z - ddz_ref);
    *c_z = e_z + hz * de_z + hz * hz / OSA_R(2.0) * (f_z - ddz_ref);
    *b_zi = hz * hz * hz / OSA_R(6.0) * Gz;
    *b_z = hz * hz / OSA_R(2.0) * Gz;
    return cc <= OSA_R(0.0) ? OSA_STATUS_ATTITUDE_LIMIT : 0u;
}

static inline unsigned altitude_rows(const osa_controller *c, const osa_measurement *m,
                                     const osa_output *out, const disturbance *d,
                                     const tick_trig *tr, prediction *pr)
{
    const osa_vehicle *v = &c->p.model;
    return altitude_terms(c->e_z0, c->p.h[OSA_Z], v->mass, v->gravity, c->p.offset_free, d->F[2],
                          tr->cos_phi, tr->cos_theta, m->pos[2], out->ref_pos[2], m->vel[2],
                          out->ref_vel[2], out->ref_acc[2], &pr->c[OSA_EBAR_ZI], &pr->c[OSA_EBAR_Z],
                          &pr->B[OSA_EBAR_ZI][0], &pr->B[OSA_EBAR_Z][0]);
}

/* Step 2. The thrust F of this tick for the position loop, which needs it
 * before the attitude rows exist: the altitude rows alone,
 *     F = -g_z / H_z,  H_z = R_11 + b' Qbar_zz b,  g_z = b' Qbar_zz c_z
 * (b, c_z the first column of B and the altitude rows of c), exact when Qbar
 * and R do not couple z with the angles, clamped to what the constraints
 * allow. */
static inline osa_real thrust_free_terms(osa_real R00, int offset_free, osa_real U_ss0,
                                         const osa_real Qz[2][2], const osa_real b[2],
                                         const osa_real cz[2])
{
    osa_real Hz = R00, gz = offset_free ? -R00 * U_ss0 : OSA_R(0.0);
    int i, j;
    for (i = 0; i < 2; i++)
        for (j = 0; j < 2; j++) {
            Hz += b[i] * Qz[i][j] * b[j];
            gz += b[i] * Qz[i][j] * cz[j];
        }
    return -gz / Hz;
}

static inline osa_real thrust_terms(osa_real R00, int offset_free, osa_real U_ss0,
                                    const osa_real Qz[2][2], const osa_real b[2],
                                    const osa_real cz[2], osa_real lo0, osa_real hi0)
{
    return osa_clamp(thrust_free_terms(R00, offset_free, U_ss0, Qz, b, cz), lo0, hi0);
}

/* F, and the thrust before the clamp (F_free) and the clamp's upper end (F_max) for the
 * altitude priority below. */
static inline osa_real thrust_for_position_loop(const osa_controller *c, const prediction *pr,
                                                const disturbance *d, osa_real *F_free,
                                                osa_real *F_max)
{
    const osa_params *p = &c->p;
    const osa_real Qz[2][2] = { { p->Qbar[0][0], p->Qbar[0][1] },
                                { p->Qbar[1][0], p->Qbar[1][1] } };
    const osa_real b[2] = { pr->B[0][0], pr->B[1][0] };
    osa_real lo[4], hi[4];
    command_box(c, lo, hi);
    *F_free = thrust_free_terms(p->R[0][0], p->offset_free, d->U_ss[0], Qz, b, pr->c);
    *F_max = hi[0];
    return osa_clamp(*F_free, lo[0], hi[0]);
}

/* Step 3's altitude priority (altitude_priority, model.md §2c "Altitude first", (2c.3a)):
 * the vertical force the altitude rows ask for, F_v = F_free cos(phi) cos(theta), still
 * fits under the thrust bound F_max when the tilt obeys F_max cos(tilt) >= F_v, that is
 *     sin(tilt) <= sqrt(1 - (F_v / F_max)^2),
 * but the x-y loop keeps at least lateral_margin (as PX4's MPC_THR_XY_MARG) and never
 * more than smax = sin(max_tilt). Returns the tilt limit's sine. */
static inline osa_real altitude_first_tilt(osa_real smax, osa_real margin, osa_real F_v,
                                           osa_real F_max)
{
    const osa_real r = F_v / F_max;
    osa_real s = r >= OSA_R(1.0)   ? OSA_R(0.0)
                 : r <= OSA_R(0.0) ? OSA_R(1.0)
                                   : osa_sqrt((OSA_R(1.0) - r) * (OSA_R(1.0) + r));
    s = s > margin ? s : margin; /* (a NaN s gives the margin) */
    return s < smax ? s : smax;
}

/* Step 3. Position law (eq. 15-17 with the h^2/2 on Z3_ref, model.md §2c): with
 * the thrust F fixed, the x-y error is linear in V = (sin theta, sin phi)
 * (small-angle form, yaw psi):
 *     e_p(t+h) = c_p + B_p V,  c_p = e_p + h de_p - h^2/2 ddp_ref,
 *     B_p = (h^2/2)(F/M) Upsilon(psi),  Upsilon = [cos psi, sin psi; sin psi, -cos psi],
 * and V = -H_p^-1 g_p with H_p = B_p' Q_pos B_p + R_pos, g_p = B_p' Q_pos c_p
 * (2x2, by the explicit inverse; V = 0 if H_p is not invertible). */
static inline void position_terms(osa_real hp, osa_real F, osa_real mass, osa_real sps,
                                  osa_real cps, const osa_real pos[2], const osa_real ref_pos[2],
                                  const osa_real vel[2], const osa_real ref_vel[2],
                                  const osa_real ref_acc[2], const osa_real Q[2][2],
                                  const osa_real R[2][2], int offset_free, const osa_real dF[2],
                                  osa_real V[2])
{
    osa_real b = hp * hp / OSA_R(2.0) * F / mass;
    osa_real Bp[2][2], Hp[2][2], gp[2], cp[2], det, V0, V1;
    tick_flags ok;
    int i, j, k, l;
    Bp[0][0] = b * cps;
    Bp[0][1] = b * sps;
    Bp[1][0] = b * sps;
    Bp[1][1] = -b * cps;
    for (i = 0; i < 2; i++)
        cp[i] = (pos[i] - ref_pos[i]) + hp * (vel[i] - ref_vel[i]) -
                hp * hp / OSA_R(2.0) * (offset_free ? ref_acc[i] - dF[i] / mass : ref_acc[i]);
    for (i = 0; i < 2; i++) {
        gp[i] = OSA_R(0.0);
        for (j = 0; j < 2; j++) {
            Hp[i][j] = R[i][j];
            for (k = 0; k < 2; k++) {
                for (l = 0; l < 2; l++) Hp[i][j] += Bp[k][i] * Q[k][l] * Bp[l][j];
                gp[i] += Bp[k][i] * Q[k][j] * cp[j];
            }
        }
    }
    if (offset_free) {
        /* R_pos weighs V - V_ss, V_ss = -Upsilon F_xy / F the tilt that holds
         * the lateral force (Upsilon is its own inverse) */
        osa_real Vss[2];
        Vss[0] = -(cps * dF[0] + sps * dF[1]) / F;
        Vss[1] = -(sps * dF[0] - cps * dF[1]) / F;
        for (i = 0; i < 2; i++)
            for (j = 0; j < 2; j++) gp[i] -= R[i][j] * Vss[j];
    }
    det = Hp[0][0] * Hp[1][1] - Hp[0][1] * Hp[1][0];
    V0 = -(Hp[1][1] * gp[0] - Hp[0][1] * gp[1]) / det;
    V1 = -(-Hp[1][0] * gp[0] + Hp[0][0] * gp[1]) / det;
    ok = (det > OSA_R(0.0)) & finite_flag(det);
    V[0] = ok ? V0 : OSA_R(0.0);
    V[1] = ok ? V1 : OSA_R(0.0);
}

static inline void position_law(const osa_params *p, const osa_measurement *m,
                                const osa_output *out, const disturbance *d, const tick_trig *tr,
                                osa_real F, osa_real V[2])
{
    position_terms(p->h_pos, F, p->model.mass, tr->sin_psi, tr->cos_psi, m->pos, out->ref_pos,
                   m->vel, out->ref_vel, out->ref_acc, p->Q_pos, p->R_pos, p->offset_free, d->F, V);
}

/* Step 3. arcsin needs |V| <= 1 and the vehicle a bounded tilt: |V| is limited to
 * smax = sin(max_tilt), keeping the direction. F <= 0 has no authority over x-y: level
 * attitude, V = 0. V: the position law's. */
static inline osa_real tilt_norm(const osa_real V[2])
{
    return osa_sqrt(V[0] * V[0] + V[1] * V[1]);
}

/* norm = tilt_norm(V) */
static inline tick_flags tilt_terms(osa_real F, osa_real smax, osa_real norm, osa_real V[2])
{
    const tick_flags thrust = F > OSA_R(0.0), finite = finite_flag(norm), limited = norm > smax;
    const osa_real V0 = V[0] * (smax / norm), V1 = V[1] * (smax / norm);
    V[0] = (thrust & finite) ? (limited ? V0 : V[0]) : OSA_R(0.0);
    V[1] = (thrust & finite) ? (limited ? V1 : V[1]) : OSA_R(0.0);
    return thrust ? (finite ? (limited ? OSA_STATUS_TILT_LIMITED : 0u) : OSA_STATUS_NUMERIC)
                  : OSA_STATUS_NO_THRUST;
}

/* Step 3. The attitude references phi_ref = arcsin V_2, theta_ref = arcsin V_1
 * into out->ref_euler (psi_ref is the yaw filter's, set by read_references). */
static inline unsigned attitude_references(const osa_params *p, const osa_measurement *m,
                                           const disturbance *d, const tick_trig *tr, osa_real F,
                                           osa_output *out)
{
    osa_real V[2];
    unsigned status;
    position_law(p, m, out, d, tr, F, V);
    status = (unsigned)tilt_terms(F, tr->sin_max_tilt, tilt_norm(V), V);
    out->ref_euler[1] = osa_trig_asin(V[0]);
    out->ref_euler[0] = osa_trig_asin(V[1]);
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
static inline void attitude_terms(const osa_real h[3], const osa_real f[4], const osa_real G[4],
                                  const osa_real e[3], const osa_real de[3],
                                  const osa_real ddref[3], osa_real c[3], osa_real b[3])
{
    int i;
    for (i = 0; i < 3; i++) {
        c[i] = e[i] + h[i] * de[i] + h[i] * h[i] / OSA_R(2.0) * (f[1 + i] - ddref[i]);
        b[i] = h[i] * h[i] / OSA_R(2.0) * G[1 + i];
    }
}

/* The attitude errors and rates of step 4: e_psi wrapped (osa_wrap_angle), its rate
 * against the yaw reference's. */
static inline void attitude_errors_unwrapped(const osa_real euler[3], const osa_real rate[3],
                                             osa_real phi_ref, osa_real theta_ref, osa_real psi_ref,
                                             osa_real psi_ref_rate, osa_real e[3], osa_real de[3])
{
    e[0] = euler[0] - phi_ref;
    de[0] = rate[0];
    e[1] = euler[1] - theta_ref;
    de[1] = rate[1];
    e[2] = euler[2] - psi_ref;
    de[2] = rate[2] - psi_ref_rate;
}

static inline void attitude_errors(const osa_real euler[3], const osa_real rate[3],
                                   osa_real phi_ref, osa_real theta_ref, osa_real psi_ref,
                                   osa_real psi_ref_rate, osa_real e[3], osa_real de[3])
{
    attitude_errors_unwrapped(euler, rate, phi_ref, theta_ref, psi_ref, psi_ref_rate, e, de);
    e[2] = osa_wrap_angle(e[2]);
}

static inline void attitude_rows(const osa_controller *c, const osa_measurement *m,
                                 const osa_real target[4], int sp_ok, const osa_output *out,
                                 const disturbance *d, const tick_trig *tr, prediction *pr)
{
    const osa_params *p = &c->p;
    const osa_vehicle *v = &p->model;
    osa_real Omega_r = osa_mixer_net_rotor_speed(v->rotor, c->omega_last);
    osa_real e[3], de[3], f[4], G[4], ddref[3], cr[3], b[3];
    int i;
    const osa_model_quotients *q = &c->quotients;
    /* f and G of the model (model.h), rows 1..3 for phi, theta, psi */
    osa_model_f_G_q(q, v, tr->cos_phi, tr->cos_theta, m->euler_rate, Omega_r, f, G);
    if (p->offset_free)
        for (i = 0; i < 3; i++) f[1 + i] += d->tau[i] / v->inertia[i]; /* tau / I (§2h) */
    attitude_errors(m->euler, m->euler_rate, out->ref_euler[0], out->ref_euler[1],
                    out->ref_euler[2], c->ref[3].rate, e, de);
    ddref[0] = ddref[1] = OSA_R(0.0);
    ddref[2] = sp_ok ? osa_ref_filter_accel(&c->ref[3], target[3]) : OSA_R(0.0);
    attitude_terms(&p->h[1], f, G, e, de, ddref, cr, b);
    for (i = 0; i < 3; i++) {
        pr->c[2 + i] = cr[i];
        pr->B[2 + i][1 + i] = b[i];
    }
}

/* The weights whose cost is separable in U, as the paper's: box mode, no offset-free
 * terms, no altitude priority (the batched tick has no such step), R diagonal, and Qbar coupling no
 * rows but the two altitude ones (e_z0 and e_z, which both weigh U1 only). H = B' Qbar B + R is
 * then diagonal whatever the measurement, the QP is clipping, and separable_command is the tick's
 * step 4-5 (quadratic_form, free_optimum, box_command of osa.c give the same bits). The batched
 * tick covers these (osa_batch.h); osa_init keeps the answer in osa_controller.separable. */
static inline int separable_weights(const osa_params *p)
{
    int i, j;
    if (p->constraints != OSA_CONSTRAINTS_BOX || p->offset_free || p->altitude_priority) return 0;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++)
            if (i != j && p->R[i][j] != OSA_R(0.0)) return 0;
    for (i = 0; i < 5; i++)
        for (j = 0; j < 5; j++)
            if (i != j && (i > OSA_EBAR_Z || j > OSA_EBAR_Z) && p->Qbar[i][j] != OSA_R(0.0))
                return 0;
    return 1;
}

/* Steps 4 and 5 with separable weights: the diagonal of H and g term for term as
 * quadratic_form (osa.c) sums them, in its order and with its skips (a zero weight or a
 * zero entry of B adds nothing, not even a -0), then U_free = -g_i / H_ii and U = U_free
 * clipped to the box. The off-diagonal entries of H are sums of (B_ki q) 0: finite exactly
 * when the diagonal is (a non-finite B_ki q also makes its diagonal term non-finite), so
 * checking the diagonal is quadratic_form's osa_all_finite(H) and H is diagonal whenever it is
 * finite. Returns 0 where osa.c's general path takes the safe command (NUMERIC). */
static inline tick_flags separable_terms(const osa_real R[4], const osa_real Qz[2][2],
                                         const osa_real Qa[3], const osa_real c[5],
                                         const osa_real bz[2], const osa_real ba[3],
                                         const osa_real U_min[4], const osa_real U_max[4],
                                         osa_real Ufree[4], osa_real U[4])
{
    osa_real H[4], g[4], probe = OSA_R(0.0);
    tick_flags positive = 1;
    int i, j, k;
    g[0] = OSA_R(0.0);
    H[0] = R[0];
    for (k = 0; k < 2; k++)
        for (j = 0; j < 2; j++) {
            const osa_real q = Qz[k][j];
            const tick_flags term = (q != OSA_R(0.0)) & (bz[k] != OSA_R(0.0));
            const osa_real gk = g[0] + bz[k] * q * c[j], Hk = H[0] + bz[k] * q * bz[j];
            g[0] = term ? gk : g[0];
            H[0] = term ? Hk : H[0];
        }
    for (i = 1; i < 4; i++) { /* angle i: row OSA_EBAR_PHI + i - 1, B's entry ba[i - 1] */
        const osa_real q = Qa[i - 1], b = ba[i - 1];
        const tick_flags term = (q != OSA_R(0.0)) & (b != OSA_R(0.0));
        const osa_real gi = OSA_R(0.0) + b * q * c[OSA_EBAR_PHI + i - 1], Hi = R[i] + b * q * b;
        g[i] = term ? gi : OSA_R(0.0);
        H[i] = term ? Hi : R[i];
    }
    /* all of H, g, U_free, U finite: each times 0 is a signed zero when it is finite and NaN
     * otherwise, so their sum is 0 exactly when all are (a real, not a chain of truth
     * values: the lane loop stays vector code) */
    for (i = 0; i < 4; i++) {
        Ufree[i] = -g[i] / H[i];
        U[i] = osa_clamp(Ufree[i], U_min[i], U_max[i]);
        positive = positive & (H[i] > OSA_R(0.0));
        probe = probe + H[i] * OSA_R(0.0) + g[i] * OSA_R(0.0) + Ufree[i] * OSA_R(0.0) +
                U[i] * OSA_R(0.0);
    }
    return positive & (probe == OSA_R(0.0));
}

static inline int separable_command(const osa_params *p, const prediction *pr, osa_real Ufree[4],
                                    osa_real U[4])
{
    const osa_real R[4] = { p->R[0][0], p->R[1][1], p->R[2][2], p->R[3][3] };
    const osa_real Qz[2][2] = { { p->Qbar[0][0], p->Qbar[0][1] },
                                { p->Qbar[1][0], p->Qbar[1][1] } };
    const osa_real Qa[3] = { p->Qbar[2][2], p->Qbar[3][3], p->Qbar[4][4] };
    const osa_real bz[2] = { pr->B[0][0], pr->B[1][0] };
    const osa_real ba[3] = { pr->B[2][1], pr->B[3][2], pr->B[4][3] };
    return separable_terms(R, Qz, Qa, pr->c, bz, ba, p->U_min, p->U_max, Ufree, U);
}

/* Step 6. Saturation flags: the applied U differs from the free optimum,
 * |U_i - U_free,i| > tol (1 + |U_free,i|), because a bound holds it.
 * tol = max(1e-6, 1024 eps): in float the rotor QP's U = A w is only within
 * ~100 eps of U_free even when no bound is active (KKT_TOL of box_qp4.c), and
 * a flag set by rounding would hold the integral for ever (decisions.md). */
static inline tick_flags saturation_flags(const osa_real U[4], const osa_real Ufree[4])
{
    const osa_real rel =
        OSA_R(1024.0) * OSA_REAL_EPS > OSA_R(1e-6) ? OSA_R(1024.0) * OSA_REAL_EPS : OSA_R(1e-6);
    tick_flags status = 0;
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
static inline tick_flags integral_terms(tick_flags integral, tick_flags anti_windup, osa_real limit,
                                        const osa_real U[4], const osa_real Ufree[4], osa_real e_z,
                                        osa_real dt, tick_flags status, osa_real *e_z0)
{
    const tick_flags held =
        (anti_windup != 0) & ((status & OSA_STATUS_SAT_U1) != 0) &
        (((U[0] < Ufree[0]) & (e_z < OSA_R(0.0))) | ((U[0] > Ufree[0]) & (e_z > OSA_R(0.0))));
    const osa_real next = osa_clamp(*e_z0 + e_z * dt, -limit, limit);
    *e_z0 = ((integral != 0) & !held) ? next : *e_z0;
    return ((integral != 0) & held) ? OSA_STATUS_INTEGRAL_HELD : 0u;
}

static inline unsigned integrate_altitude_error(osa_controller *c, const osa_real U[4],
                                                const osa_real Ufree[4], osa_real e_z, osa_real dt,
                                                unsigned status)
{
    return integral_terms(c->p.integral, c->p.anti_windup, c->p.integral_limit, U, Ufree, e_z, dt,
                          status, &c->e_z0);
}

/* Step 6. The command into out and into the controller's memory: U_last is
 * the basis of the next safe command, omega_last of the next Omega_r. */
static inline void store_command(osa_controller *c, const osa_real U[4], const osa_real Ufree[4],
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

/* Step 6 for a command U found by step 5 (U_free its free optimum): the saturation
 * flags, the integral, the rotor speeds, and the command into out and the controller.
 * status: the flags of steps 1-5. Returns the tick's status. */
static inline unsigned apply_command(osa_controller *c, const osa_measurement *m,
                                     const osa_real U[4], const osa_real Ufree[4], osa_real dt,
                                     unsigned status, osa_output *out)
{
    status |= saturation_flags(U, Ufree);
    status |= integrate_altitude_error(c, U, Ufree, m->pos[2] - out->ref_pos[2], dt, status);
    status |= rotor_speeds(c, U, out->omega);
    store_command(c, U, Ufree, status, out);
    return status;
}

/* Step 7. The references move to t + dt towards the set-point. A step
 * that overflows (a finite set-point near OSA_REAL_MAX) is not taken: the
 * reference holds, instead of turning NaN for every later tick
 * (fuzz/fuzz_osa_update.c). */
static inline void step_reference(osa_ref_filter *f, osa_real target, osa_real dt)
{
    /* stepped in place and its state put back if need be (the decay terms it may have
     * cached for dt are valid whatever the state: they depend on zeta, omega and dt only) */
    const osa_real value = f->value, rate = f->rate;
    osa_ref_filter_step(f, target, dt);
    if (!(osa_isfinite(f->value) && osa_isfinite(f->rate))) {
        f->value = value;
        f->rate = rate;
    }
}

static inline void advance_references(osa_controller *c, const osa_real target[4], osa_real dt)
{
    int i;
    for (i = 0; i < 4; i++) step_reference(&c->ref[i], target[i], dt);
}

#endif
