/* Linear state feedback about hover, the LQR baseline (lqr.h). */
#include <string.h>
#include "osampc/lqr.h"
#include "common.h"
#include "lqr_gains.h"

/* baselines/gains/lqr.toml [gains] K, generated into lqr_gains.h by lqr.py --write. */
static const osa_real LQR_K_DEFAULT[OSA_LQR_NU][OSA_LQR_NX] = BL_LQR_K;

void osa_lqr_params_default(osa_lqr_params *p)
{
    int i, j;
    osa_params osa;
    memset(p, 0, sizeof *p);
    bl_common_defaults(&osa, &p->model, p->ref_zeta, p->ref_omega, p->U_min, p->U_max);
    for (i = 0; i < OSA_LQR_NU; i++)
        for (j = 0; j < OSA_LQR_NX; j++) p->K[i][j] = LQR_K_DEFAULT[i][j];
    p->U_hover[0] = p->model.mass * p->model.gravity;
    for (i = 1; i < 4; i++) p->U_hover[i] = OSA_R(0.0);
    p->anti_windup = 1;
    p->i_limit = osa.integral_limit;
    p->disturbance_ff = 0;
    p->max_tilt = osa.max_tilt;
}

int osa_lqr_params_check(const osa_lqr_params *p)
{
    int i, j;
    if (!bl_vehicle_ok(&p->model)) return 1;
    for (i = 0; i < OSA_LQR_NU; i++) {
        if (!bl_fin(p->U_hover[i])) return 2;
        for (j = 0; j < OSA_LQR_NX; j++)
            if (!bl_fin(p->K[i][j])) return 2;
    }
    if (!(p->i_limit >= OSA_R(0.0)) || !bl_fin(p->i_limit)) return 3;
    if (!bl_filters_ok(p->ref_zeta, p->ref_omega)) return 4;
    if (!bl_box_ok(p->U_min, p->U_max)) return 5;
    if (!(p->max_tilt > OSA_R(0.0)) || !(p->max_tilt < OSA_R(1.5707963))) return 6;
    return 0;
}

void osa_lqr_init(osa_lqr_controller *c, const osa_lqr_params *p)
{
    const osa_real zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    c->p = *p;
    c->params_bad = (unsigned)osa_lqr_params_check(p);
    osa_lqr_reset(c, zero, OSA_R(0.0));
}

void osa_lqr_reset(osa_lqr_controller *c, const osa_real pos[3], osa_real yaw)
{
    const osa_lqr_params *p = &c->p;
    int k;
    bl_reset_refs(c->ref, p->ref_zeta, p->ref_omega, pos, yaw);
    c->e_zi = OSA_R(0.0);
    for (k = 0; k < 4; k++) c->U_last[k] = p->U_hover[k];
    if (c->params_bad == 0)
        for (k = 0; k < 4; k++) c->U_last[k] = osa_clamp(c->U_last[k], p->U_min[k], p->U_max[k]);
}

/* The feed-forward of the disturbance estimate (lqr.h): F, tau zero unless
 * disturbance_ff and the estimate is finite and within OSA_DISTURBANCE_MAX_G. */
static unsigned disturbance_estimate(const osa_lqr_params *p, const osa_measurement *m,
                                     osa_real F[3], osa_real tau[3])
{
    const osa_vehicle *v = &p->model;
    osa_real fmax = OSA_DISTURBANCE_MAX_G * v->mass * v->gravity, tmax = fmax * v->arm_length;
    int i, ok = 1;
    for (i = 0; i < 3; i++) F[i] = tau[i] = OSA_R(0.0);
    if (!p->disturbance_ff) return 0u;
    for (i = 0; i < 3; i++)
        ok &= osa_fabs(m->force_ext[i]) <= fmax && osa_fabs(m->torque_ext[i]) <= tmax;
    if (!ok) return OSA_STATUS_DISTURBANCE_IGNORED; /* NaN fails every comparison */
    for (i = 0; i < 3; i++) {
        F[i] = m->force_ext[i];
        tau[i] = m->torque_ext[i];
    }
    return 0u;
}

/* |(a, b)| without overflow or underflow of the squares (des can be anything finite). */
static osa_real norm2(osa_real a, osa_real b)
{
    const osa_real m = osa_fabs(a) > osa_fabs(b) ? osa_fabs(a) : osa_fabs(b);
    if (!(m > OSA_R(0.0)) || !bl_fin(m)) return m;
    a /= m;
    b /= m;
    return m * osa_sqrt(a * a + b * b);
}

/* The tilt limit (lqr.h). e is the law's error, ff = (phi_ff, theta_ff); e_lat
 * becomes the roll and pitch rows' own error: e unless the limit binds, then
 * with its position and velocity terms 0 and its attitude terms att - des,
 * des limited. tilt: des (limited), the attitude the rows fly to (ff if Kt is
 * not invertible). Returns OSA_STATUS_TILT_LIMITED if it binds. */
static unsigned limit_tilt(const osa_lqr_params *p, const osa_real e[OSA_LQR_NX],
                           const osa_real ff[2], osa_real e_lat[OSA_LQR_NX], osa_real tilt[2])
{
    static const int outer[4] = { 0, 1, 6, 7 }; /* x, y, x', y' (yaw frame) */
    const osa_real k11 = p->K[1][3], k12 = p->K[1][4], k21 = p->K[2][3], k22 = p->K[2][4];
    const osa_real det = k11 * k22 - k12 * k21;
    osa_real o[2] = { OSA_R(0.0), OSA_R(0.0) }, des[2], norm;
    int j;
    for (j = 0; j < OSA_LQR_NX; j++) e_lat[j] = e[j];
    tilt[0] = ff[0];
    tilt[1] = ff[1];
    if (!(det > OSA_R(0.0))) return 0u;
    for (j = 0; j < 4; j++) {
        o[0] += p->K[1][outer[j]] * e[outer[j]];
        o[1] += p->K[2][outer[j]] * e[outer[j]];
    }
    des[0] = ff[0] - (k22 * o[0] - k12 * o[1]) / det; /* des = ff - Kt^-1 o */
    des[1] = ff[1] - (-k21 * o[0] + k11 * o[1]) / det;
    norm = norm2(des[0], des[1]);
    tilt[0] = des[0];
    tilt[1] = des[1];
    if (!(norm > p->max_tilt)) return 0u;  /* (a NaN is caught with U) */
    tilt[0] = des[0] / norm * p->max_tilt; /* the unit vector first: no underflow of a ratio */
    tilt[1] = des[1] / norm * p->max_tilt;
    for (j = 0; j < 4; j++) e_lat[outer[j]] = OSA_R(0.0);
    e_lat[3] = e[3] + ff[0] - tilt[0]; /* phi - des_phi: e[3] = phi - phi_ff */
    e_lat[4] = e[4] + ff[1] - tilt[1];
    return OSA_STATUS_TILT_LIMITED;
}

unsigned osa_lqr_update(osa_lqr_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_output *out)
{
    const osa_lqr_params *p = &c->p;
    const osa_vehicle *mv = &p->model;
    unsigned status = 0;
    osa_real r[4], rv[4], ra[4], target[4], e[OSA_LQR_NX], e_lat[OSA_LQR_NX], U[4], Uf[4];
    osa_real tilt[2];
    osa_real cp, sp_, ax_b, ay_b, theta_ff, phi_ff, ex, ey, evx, evy, ez, F[3], tau[3], Uff[4];
    int i, j, held = 0;

    memset(out, 0, sizeof *out);
    if (c->params_bad) return bl_bad_params(out);
    if (!bl_inputs_finite(m, sp, dt)) {
        out->e_z0 = c->e_zi;
        return bl_nonfinite_input(c->ref, c->U_last, p->U_min, p->U_max, sp, dt, out);
    }
    bl_read_refs(c->ref, sp, target, r, rv, ra);
    status |= disturbance_estimate(p, m, F, tau);

    /* Attitude feed-forward from the reference acceleration, in the measured yaw frame. */
    cp = osa_cos(m->euler[2]);
    sp_ = osa_sin(m->euler[2]);
    ax_b = cp * (ra[0] - F[0] / mv->mass) + sp_ * (ra[1] - F[1] / mv->mass);
    ay_b = -sp_ * (ra[0] - F[0] / mv->mass) + cp * (ra[1] - F[1] / mv->mass);
    theta_ff = ax_b / mv->gravity;
    phi_ff = -ay_b / mv->gravity;

    /* The state error (lqr.h), x/y rotated into the yaw frame. */
    ex = m->pos[0] - r[0];
    ey = m->pos[1] - r[1];
    evx = m->vel[0] - rv[0];
    evy = m->vel[1] - rv[1];
    e[0] = cp * ex + sp_ * ey;
    e[1] = -sp_ * ex + cp * ey;
    e[2] = m->pos[2] - r[2];
    e[3] = m->euler[0] - phi_ff;
    e[4] = m->euler[1] - theta_ff;
    e[5] = osa_wrap_angle(m->euler[2] - r[3]);
    e[6] = cp * evx + sp_ * evy;
    e[7] = -sp_ * evx + cp * evy;
    e[8] = m->vel[2] - rv[2];
    e[9] = m->euler_rate[0];
    e[10] = m->euler_rate[1];
    e[11] = m->euler_rate[2] - rv[3];
    e[12] = c->e_zi;
    ez = e[2];
    {
        const osa_real ff[2] = { phi_ff, theta_ff };
        status |= limit_tilt(p, e, ff, e_lat, tilt);
    }

    /* U = U_hover + (M z''_r, 0, 0, 0) + U_ff - K e (roll, pitch: e_lat), clamped to the box. */
    Uff[0] = -F[2];
    Uff[1] = -tau[0] / mv->arm_length;
    Uff[2] = -tau[1] / mv->arm_length;
    Uff[3] = -tau[2];
    for (i = 0; i < OSA_LQR_NU; i++) {
        osa_real ke = OSA_R(0.0);
        const osa_real *ei = i == 1 || i == 2 ? e_lat : e;
        for (j = 0; j < OSA_LQR_NX; j++) ke += p->K[i][j] * ei[j];
        Uf[i] = (i == 0 ? p->U_hover[0] + mv->mass * ra[2] : p->U_hover[i]) - ke;
        if (p->disturbance_ff) Uf[i] += Uff[i];
        U[i] = osa_clamp(Uf[i], p->U_min[i], p->U_max[i]);
    }
    for (i = 0; i < 4; i++) {
        if (!bl_fin(Uf[i]) || !bl_fin(U[i])) {
            bl_safe_command(c->U_last, p->U_min, p->U_max, out);
            out->e_z0 = c->e_zi;
            out->status = OSA_STATUS_NUMERIC;
            return out->status;
        }
        if ((U[i] >= p->U_max[i] && Uf[i] >= p->U_max[i]) ||
            (U[i] <= p->U_min[i] && Uf[i] <= p->U_min[i]))
            status |= OSA_STATUS_SAT_U1 << i;
    }

    /* Altitude integral: conditional integration while U1 is clamped, then the clamp. */
    if (p->anti_windup && U[0] != Uf[0]) {
        osa_real push = -p->K[0][12] * ez;
        held = (Uf[0] > U[0] && push > OSA_R(0.0)) || (Uf[0] < U[0] && push < OSA_R(0.0));
    }
    if (held)
        status |= OSA_STATUS_INTEGRAL_HELD;
    else
        c->e_zi = osa_clamp(c->e_zi + ez * dt, -p->i_limit, p->i_limit);

    bl_write_output(U, Uf, r, rv, ra, out);
    out->ref_euler[0] = tilt[0];
    out->ref_euler[1] = tilt[1];
    out->ref_euler[2] = r[3];
    out->e_z0 = c->e_zi;
    out->status = status;
    for (i = 0; i < 4; i++) c->U_last[i] = U[i];
    bl_advance_refs(c->ref, sp, dt);
    return status;
}

unsigned osa_lqr_sim_control(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    return osa_lqr_update((osa_lqr_controller *)ctx + vehicle, m, sp, dt, out);
}
