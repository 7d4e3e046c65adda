/* Cascaded PID with anti-windup (pid.h). */
#include <string.h>
#include "osampc/pid.h"
#include "common.h"
#include "tuned_gains.h"

/* The gains are those of src/osampc/baselines/tuning.py (OSA's bandwidths), generated
 * into tuned_gains.h; the rest is OSA's defaults. */
void osa_pid_params_default(osa_pid_params *p)
{
    const osa_real pos_kp[2] = BL_PID_POSITION_KP, pos_kd[2] = BL_PID_POSITION_KD,
                   pos_ki[2] = BL_PID_POSITION_KI;
    const osa_real att_kp[3] = BL_PID_ATTITUDE_KP, att_kd[3] = BL_PID_ATTITUDE_KD,
                   att_ki[3] = BL_PID_ATTITUDE_KI;
    int k;
    osa_params osa;
    memset(p, 0, sizeof *p);
    bl_common_defaults(&osa, &p->model, p->ref_zeta, p->ref_omega, p->U_min, p->U_max);
    for (k = 0; k < 2; k++) {
        p->pos_kp[k] = pos_kp[k];
        p->pos_kd[k] = pos_kd[k];
        p->pos_ki[k] = pos_ki[k];
    }
    p->alt_kp = BL_PID_ALTITUDE_KP;
    p->alt_kd = BL_PID_ALTITUDE_KD;
    p->alt_ki = BL_PID_ALTITUDE_KI;
    for (k = 0; k < 3; k++) {
        p->att_kp[k] = att_kp[k];
        p->att_kd[k] = att_kd[k];
        p->att_ki[k] = att_ki[k];
    }
    p->pos_i_limit = BL_PID_POSITION_I_LIMIT;
    p->alt_i_limit = BL_PID_ALTITUDE_I_LIMIT;
    p->att_i_limit = BL_PID_ATTITUDE_I_LIMIT;
    p->max_tilt = osa.max_tilt;
}

int osa_pid_params_check(const osa_pid_params *p)
{
    int k;
    if (!bl_vehicle_ok(&p->model)) return 1;
    for (k = 0; k < 2; k++)
        if (!bl_fin(p->pos_kp[k]) || !bl_fin(p->pos_kd[k]) || !bl_fin(p->pos_ki[k]) ||
            p->pos_kp[k] < OSA_R(0.0) || p->pos_kd[k] < OSA_R(0.0) || p->pos_ki[k] < OSA_R(0.0))
            return 2;
    if (!bl_fin(p->alt_kp) || !bl_fin(p->alt_kd) || !bl_fin(p->alt_ki) || p->alt_kp < OSA_R(0.0) ||
        p->alt_kd < OSA_R(0.0) || p->alt_ki < OSA_R(0.0))
        return 2;
    for (k = 0; k < 3; k++)
        if (!bl_fin(p->att_kp[k]) || !bl_fin(p->att_kd[k]) || !bl_fin(p->att_ki[k]) ||
            p->att_kp[k] < OSA_R(0.0) || p->att_kd[k] < OSA_R(0.0) || p->att_ki[k] < OSA_R(0.0))
            return 2;
    if (!(p->pos_i_limit >= OSA_R(0.0)) || !(p->alt_i_limit >= OSA_R(0.0)) ||
        !(p->att_i_limit >= OSA_R(0.0)) || !bl_fin(p->pos_i_limit) || !bl_fin(p->alt_i_limit) ||
        !bl_fin(p->att_i_limit))
        return 3;
    return bl_check_limits(p->max_tilt, p->ref_zeta, p->ref_omega, p->U_min, p->U_max);
}

void osa_pid_init(osa_pid_controller *c, const osa_pid_params *p)
{
    const osa_real zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    c->p = *p;
    c->params_bad = (unsigned)osa_pid_params_check(p);
    osa_pid_reset(c, zero, OSA_R(0.0));
}

void osa_pid_reset(osa_pid_controller *c, const osa_real pos[3], osa_real yaw)
{
    const osa_pid_params *p = &c->p;
    int k;
    bl_reset_refs(c->ref, p->ref_zeta, p->ref_omega, pos, yaw);
    c->i_pos[0] = c->i_pos[1] = OSA_R(0.0);
    c->i_z = OSA_R(0.0);
    for (k = 0; k < 3; k++) c->i_att[k] = OSA_R(0.0);
    bl_reset_command(c->U_last, &p->model, c->params_bad, p->U_min, p->U_max);
}

/* Conditional integration: advance i by e dt unless the output u (increasing
 * in -i, i.e. u = ... - ki i) is held at a bound and e pushes further into it. */
static void integrate(osa_real *i, osa_real e, osa_real dt, int at_hi, int at_lo, osa_real limit,
                      unsigned *status)
{
    /* u decreases with i; e < 0 drives i down, u up: blocked at the upper bound. */
    if ((at_hi && e < OSA_R(0.0)) || (at_lo && e > OSA_R(0.0))) {
        *status |= OSA_STATUS_INTEGRAL_HELD;
        return;
    }
    *i = osa_clamp(*i + e * dt, -limit, limit);
}

unsigned osa_pid_update(osa_pid_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_output *out)
{
    const osa_pid_params *p = &c->p;
    const osa_vehicle *mv = &p->model;
    unsigned status = 0;
    osa_real r[4], rv[4], ra[4], target[4], U[4], Uf[4], a[3], F, cc, ex, ey, ez;
    osa_real Vx, Vy, nV, smax, phi_ref, theta_ref, cf, cp, sp_, ux, uy, ang_ref[3], e_att[3];
    int k, sat_hi[4], sat_lo[4];

    memset(out, 0, sizeof *out);
    if (c->params_bad) return bl_bad_params(out);
    if (!bl_inputs_finite(m, sp, dt)) {
        out->e_z0 = c->i_z;
        return bl_nonfinite_input(c->ref, c->U_last, p->U_min, p->U_max, sp, dt, out);
    }
    bl_read_refs(c->ref, sp, target, r, rv, ra);

    /* Altitude PID -> U1. */
    ez = m->pos[2] - r[2];
    a[2] = ra[2] - p->alt_kp * ez - p->alt_kd * (m->vel[2] - rv[2]) - p->alt_ki * c->i_z;
    cc = osa_cos(m->euler[0]) * osa_cos(m->euler[1]);
    if (cc < OSA_R(0.2)) {
        status |= OSA_STATUS_ATTITUDE_LIMIT;
        cc = OSA_R(0.2);
    }
    Uf[0] = mv->mass * (mv->gravity + a[2]) / cc;
    U[0] = osa_clamp(Uf[0], p->U_min[0], p->U_max[0]);
    F = U[0];

    /* Position PD(+I) -> attitude references (exact inversion of model.md §1a with F). */
    ex = m->pos[0] - r[0];
    ey = m->pos[1] - r[1];
    a[0] =
        ra[0] - p->pos_kp[0] * ex - p->pos_kd[0] * (m->vel[0] - rv[0]) - p->pos_ki[0] * c->i_pos[0];
    a[1] =
        ra[1] - p->pos_kp[1] * ey - p->pos_kd[1] * (m->vel[1] - rv[1]) - p->pos_ki[1] * c->i_pos[1];
    cp = osa_cos(m->euler[2]);
    sp_ = osa_sin(m->euler[2]);
    if (F > OSA_R(1e-6) * mv->mass * mv->gravity) {
        ux = mv->mass * a[0] / F;
        uy = mv->mass * a[1] / F;
    } else {
        ux = uy = OSA_R(0.0);
        status |= OSA_STATUS_NO_THRUST;
    }
    Vx = ux * cp + uy * sp_; /* cos(phi) sin(theta) */
    Vy = ux * sp_ - uy * cp; /* sin(phi) */
    nV = osa_sqrt(Vx * Vx + Vy * Vy);
    smax = osa_sin(p->max_tilt);
    if (nV > smax) {
        Vx *= smax / nV;
        Vy *= smax / nV;
        status |= OSA_STATUS_TILT_LIMITED;
    }
    phi_ref = osa_asin(osa_clamp(Vy, -OSA_R(1.0), OSA_R(1.0)));
    cf = osa_cos(phi_ref);
    theta_ref = osa_asin(osa_clamp(Vx / cf, -OSA_R(1.0), OSA_R(1.0)));
    ang_ref[0] = phi_ref;
    ang_ref[1] = theta_ref;
    ang_ref[2] = r[3];

    /* Attitude PID -> U2, U3, U4 (references at rest for phi, theta; yaw filter rate/accel). */
    for (k = 0; k < 3; k++) {
        osa_real e = m->euler[k] - ang_ref[k], ed = m->euler_rate[k], ff = OSA_R(0.0);
        if (k == 2) {
            e = osa_wrap_angle(e);
            ed -= rv[3];
            ff = ra[3];
        }
        e_att[k] = e;
        {
            osa_real acc = ff - p->att_kp[k] * e - p->att_kd[k] * ed - p->att_ki[k] * c->i_att[k];
            if (k == 0)
                Uf[1] = mv->inertia[0] * acc / mv->arm_length;
            else if (k == 1)
                Uf[2] = mv->inertia[1] * acc / mv->arm_length;
            else
                Uf[3] = mv->inertia[2] * acc;
        }
    }
    for (k = 1; k < 4; k++) U[k] = osa_clamp(Uf[k], p->U_min[k], p->U_max[k]);
    for (k = 0; k < 4; k++) {
        if (!bl_fin(Uf[k]) || !bl_fin(U[k])) {
            bl_safe_command(c->U_last, p->U_min, p->U_max, out);
            out->status = OSA_STATUS_NUMERIC;
            return out->status;
        }
        sat_hi[k] = U[k] >= p->U_max[k] && Uf[k] >= p->U_max[k];
        sat_lo[k] = U[k] <= p->U_min[k] && Uf[k] <= p->U_min[k];
        if (sat_hi[k] || sat_lo[k]) status |= OSA_STATUS_SAT_U1 << k;
    }

    /* Integrators (anti-windup by conditional integration, then clamp). */
    if (p->alt_ki > OSA_R(0.0))
        integrate(&c->i_z, ez, dt, sat_hi[0], sat_lo[0], p->alt_i_limit, &status);
    for (k = 0; k < 2; k++)
        if (p->pos_ki[k] > OSA_R(0.0)) {
            int held = (status & OSA_STATUS_TILT_LIMITED) ? 1 : 0;
            integrate(&c->i_pos[k], k == 0 ? ex : ey, dt, held, held, p->pos_i_limit, &status);
        }
    for (k = 0; k < 3; k++)
        if (p->att_ki[k] > OSA_R(0.0))
            integrate(&c->i_att[k], e_att[k], dt, sat_hi[k + 1], sat_lo[k + 1], p->att_i_limit,
                      &status);

    bl_write_output(U, Uf, r, rv, ra, out);
    for (k = 0; k < 3; k++) out->ref_euler[k] = ang_ref[k];
    out->e_z0 = c->i_z;
    out->status = status;
    for (k = 0; k < 4; k++) c->U_last[k] = U[k];
    bl_advance_refs(c->ref, sp, dt);
    return status;
}

unsigned osa_pid_sim_control(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    return osa_pid_update((osa_pid_controller *)ctx + vehicle, m, sp, dt, out);
}
