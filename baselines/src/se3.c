/* Geometric SE(3) tracking controller, Lee, Leok & McClamroch 2010 (se3.h). */
#include <string.h>
#include "osampc/se3.h"
#include "common.h"
#include "tuned_gains.h"

void osa_se3_params_default(osa_se3_params *p)
{
    /* The published law's gains of src/osampc/baselines/tuning.py ([se3], k_i = 0). */
    const osa_real kx[3] = BL_SE3_SE3_KX, kv[3] = BL_SE3_SE3_KV, ki[3] = BL_SE3_SE3_KI;
    const osa_real kR[3] = BL_SE3_SE3_KR, kW[3] = BL_SE3_SE3_KW;
    int k;
    osa_params osa;
    memset(p, 0, sizeof *p);
    bl_common_defaults(&osa, &p->model, p->ref_zeta, p->ref_omega, p->U_min, p->U_max);
    for (k = 0; k < 3; k++) {
        p->kx[k] = kx[k];
        p->kv[k] = kv[k];
        p->ki[k] = ki[k];
        p->kR[k] = kR[k];
        p->kW[k] = kW[k];
    }
    p->i_limit = BL_SE3_SE3_I_LIMIT;
    p->max_tilt = osa.max_tilt;
}

int osa_se3_params_check(const osa_se3_params *p)
{
    int k;
    if (!bl_vehicle_ok(&p->model)) return 1;
    for (k = 0; k < 3; k++)
        if (!bl_fin(p->kx[k]) || !bl_fin(p->kv[k]) || !bl_fin(p->ki[k]) || !bl_fin(p->kR[k]) ||
            !bl_fin(p->kW[k]) || p->kx[k] < OSA_R(0.0) || p->kv[k] < OSA_R(0.0) ||
            p->ki[k] < OSA_R(0.0) || p->kR[k] < OSA_R(0.0) || p->kW[k] < OSA_R(0.0))
            return 2;
    if (!(p->i_limit >= OSA_R(0.0)) || !bl_fin(p->i_limit)) return 3;
    return bl_check_limits(p->max_tilt, p->ref_zeta, p->ref_omega, p->U_min, p->U_max);
}

void osa_se3_init(osa_se3_controller *c, const osa_se3_params *p)
{
    const osa_real zero[3] = { OSA_R(0.0), OSA_R(0.0), OSA_R(0.0) };
    c->p = *p;
    c->params_bad = (unsigned)osa_se3_params_check(p);
    osa_se3_reset(c, zero, OSA_R(0.0));
}

void osa_se3_reset(osa_se3_controller *c, const osa_real pos[3], osa_real yaw)
{
    const osa_se3_params *p = &c->p;
    int k;
    bl_reset_refs(c->ref, p->ref_zeta, p->ref_omega, pos, yaw);
    for (k = 0; k < 3; k++) c->i_pos[k] = OSA_R(0.0);
    bl_reset_command(c->U_last, &p->model, c->params_bad, p->U_min, p->U_max);
}

static void cross3(const osa_real a[3], const osa_real b[3], osa_real c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static osa_real norm3(const osa_real a[3])
{
    return osa_sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* R = Rz(psi) Ry(theta) Rx(phi), row-major (body -> world). */
static void euler_to_R(osa_real phi, osa_real th, osa_real psi, osa_real R[3][3])
{
    const osa_real cf = osa_cos(phi), sf = osa_sin(phi), ct = osa_cos(th), st = osa_sin(th);
    const osa_real cp = osa_cos(psi), sp = osa_sin(psi);
    R[0][0] = cp * ct;
    R[0][1] = cp * st * sf - sp * cf;
    R[0][2] = cp * st * cf + sp * sf;
    R[1][0] = sp * ct;
    R[1][1] = sp * st * sf + cp * cf;
    R[1][2] = sp * st * cf - cp * sf;
    R[2][0] = -st;
    R[2][1] = ct * sf;
    R[2][2] = ct * cf;
}

unsigned osa_se3_update(osa_se3_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_output *out)
{
    const osa_se3_params *p = &c->p;
    const osa_vehicle *mv = &p->model;
    const osa_real *J = mv->inertia;
    unsigned status = 0;
    osa_real r[4], rv[4], ra[4], target[4], ex[3], A[3], R[3][3], Rd[3][3], b1c[3], b2d[3], b1d[3],
        b3d[3], E[3][3], eR[3], W[3], Wd_b[3], Wdd_b[3], eW[3], JW[3], WxJW[3], tau[3], Uf[4], U[4],
        hxy, hmax, nA, f, t1[3];
    osa_real phi, th, psi;
    int i, j, k, sat_hi[4], sat_lo[4];

    memset(out, 0, sizeof *out);
    if (c->params_bad) return bl_bad_params(out);
    if (!bl_inputs_finite(m, sp, dt))
        return bl_nonfinite_input(c->ref, c->U_last, p->U_min, p->U_max, sp, dt, out);
    bl_read_refs(c->ref, sp, target, r, rv, ra);

    /* Desired force A = M (-kx ex - kv ev - ki int ex + g e3 + a_d). */
    for (k = 0; k < 3; k++) {
        ex[k] = m->pos[k] - r[k];
        A[k] = mv->mass *
               (ra[k] - p->kx[k] * ex[k] - p->kv[k] * (m->vel[k] - rv[k]) - p->ki[k] * c->i_pos[k]);
    }
    A[2] += mv->mass * mv->gravity;
    if (A[2] < OSA_R(0.05) * mv->mass * mv->gravity) { /* no upward demand: keep level */
        A[2] = OSA_R(0.05) * mv->mass * mv->gravity;
        status |= OSA_STATUS_NO_THRUST;
    }
    hxy = osa_sqrt(A[0] * A[0] + A[1] * A[1]);
    hmax = A[2] * osa_sin(p->max_tilt) / osa_cos(p->max_tilt);
    if (hxy > hmax) {
        A[0] *= hmax / hxy;
        A[1] *= hmax / hxy;
        status |= OSA_STATUS_TILT_LIMITED;
    }

    phi = m->euler[0];
    th = m->euler[1];
    psi = m->euler[2];
    euler_to_R(phi, th, psi, R);
    f = A[0] * R[0][2] + A[1] * R[1][2] + A[2] * R[2][2]; /* A . R e3 */

    /* Desired attitude. */
    nA = norm3(A);
    for (k = 0; k < 3; k++) b3d[k] = A[k] / nA;
    b1c[0] = osa_cos(r[3]);
    b1c[1] = osa_sin(r[3]);
    b1c[2] = OSA_R(0.0);
    cross3(b3d, b1c, b2d);
    {
        osa_real n2 = norm3(b2d);
        for (k = 0; k < 3; k++) b2d[k] /= n2; /* n2 > 0: b3d is within max_tilt < 90 deg of e3 */
    }
    cross3(b2d, b3d, b1d);
    for (k = 0; k < 3; k++) {
        Rd[k][0] = b1d[k];
        Rd[k][1] = b2d[k];
        Rd[k][2] = b3d[k];
    }

    /* e_R = 1/2 vee(Rd' R - R' Rd); E = Rd' R. */
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            E[i][j] = Rd[0][i] * R[0][j] + Rd[1][i] * R[1][j] + Rd[2][i] * R[2][j];
    eR[0] = OSA_R(0.5) * (E[2][1] - E[1][2]);
    eR[1] = OSA_R(0.5) * (E[0][2] - E[2][0]);
    eR[2] = OSA_R(0.5) * (E[1][0] - E[0][1]);

    /* Body rates from Euler rates (inverse of the ZYX kinematics). */
    {
        const osa_real cf = osa_cos(phi), sf = osa_sin(phi), ct = osa_cos(th), st = osa_sin(th);
        const osa_real dphi = m->euler_rate[0], dth = m->euler_rate[1], dpsi = m->euler_rate[2];
        W[0] = dphi - dpsi * st;
        W[1] = dth * cf + dpsi * ct * sf;
        W[2] = -dth * sf + dpsi * ct * cf;
    }
    /* W_d = (0, 0, psi_d') and its derivative in the desired frame, mapped by R' Rd = E'. */
    for (k = 0; k < 3; k++) {
        Wd_b[k] = E[2][k] * rv[3]; /* (E' (0,0,w))_k = E[2][k] w */
        Wdd_b[k] = E[2][k] * ra[3];
        eW[k] = W[k] - Wd_b[k];
        JW[k] = J[k] * W[k];
    }
    cross3(W, JW, WxJW);
    cross3(W, Wd_b, t1); /* hat(W) R' Rd W_d */
    for (k = 0; k < 3; k++)
        tau[k] =
            J[k] * (-p->kR[k] * eR[k] - p->kW[k] * eW[k]) + WxJW[k] - J[k] * (t1[k] - Wdd_b[k]);

    Uf[0] = f;
    Uf[1] = tau[0] / mv->arm_length;
    Uf[2] = tau[1] / mv->arm_length;
    Uf[3] = tau[2];
    for (k = 0; k < 4; k++) {
        U[k] = osa_clamp(Uf[k], p->U_min[k], p->U_max[k]);
        if (!bl_fin(Uf[k]) || !bl_fin(U[k])) {
            bl_safe_command(c->U_last, p->U_min, p->U_max, out);
            out->status = OSA_STATUS_NUMERIC;
            return out->status;
        }
        sat_hi[k] = Uf[k] >= p->U_max[k];
        sat_lo[k] = Uf[k] <= p->U_min[k];
        if (sat_hi[k] || sat_lo[k]) status |= OSA_STATUS_SAT_U1 << k;
    }

    /* Optional position integral (not in Lee 2010): conditional integration. */
    for (k = 0; k < 3; k++) {
        int held;
        if (!(p->ki[k] > OSA_R(0.0))) continue;
        held = k == 2 ? ((sat_hi[0] && ex[2] < OSA_R(0.0)) || (sat_lo[0] && ex[2] > OSA_R(0.0)))
                      : ((status & OSA_STATUS_TILT_LIMITED) != 0);
        if (held)
            status |= OSA_STATUS_INTEGRAL_HELD;
        else
            c->i_pos[k] = osa_clamp(c->i_pos[k] + ex[k] * dt, -p->i_limit, p->i_limit);
    }

    bl_write_output(U, Uf, r, rv, ra, out);
    for (k = 0; k < 4; k++) c->U_last[k] = U[k];
    /* ZYX angles of Rd, for the log. */
    out->ref_euler[0] = bl_atan2(Rd[2][1], Rd[2][2]);
    out->ref_euler[1] = osa_asin(osa_clamp(-Rd[2][0], -OSA_R(1.0), OSA_R(1.0)));
    out->ref_euler[2] = bl_atan2(Rd[1][0], Rd[0][0]);
    out->e_z0 = c->i_pos[2];
    out->status = status;
    bl_advance_refs(c->ref, sp, dt);
    return status;
}

unsigned osa_se3_sim_control(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    return osa_se3_update((osa_se3_controller *)ctx + vehicle, m, sp, dt, out);
}
