/* Linear state feedback about hover (the LQR baseline of issue 5), the law of
 * src/osampc/baselines/lqr.py in the C loop:
 *
 *   references: the filters of model.md §2d (as OSA): r, r', r'' of x, y, z, psi;
 *   attitude feed-forward from the reference acceleration rotated into the
 *   measured yaw frame (x'' = g theta, y'' = -g phi about hover):
 *     ax_b =  cos(psi) x''_r + sin(psi) y''_r,  ay_b = -sin(psi) x''_r + cos(psi) y''_r
 *     theta_ff = ax_b / g,  phi_ff = -ay_b / g
 *   error e (13) = (R(psi)^T (x - x_r, y - y_r), z - z_r, phi - phi_ff, theta - theta_ff,
 *                  wrap(psi - psi_r), R(psi)^T (x' - x'_r, y' - y'_r), z' - z'_r,
 *                  phi', theta', psi' - psi'_r, e_zi),   e_zi = int (z - z_r) dt
 *   U_free = U_hover + (M z''_r, 0, 0, 0) - K e,  U = clamp(U_free, U_min, U_max)
 *   tilt limit (as OSA's and the other baselines'; docs/decisions.md, "A tilt limit for
 *   the LQR"): with Kt the roll and pitch rows' attitude block (their gains on phi, theta)
 *   and o their position and velocity terms, those rows read
 *     -Kt (att - ff) - o - rest = -Kt (att - des) - rest,  des = ff - Kt^-1 o,
 *   the tilt they fly to. If |des| > max_tilt, des is scaled to max_tilt (its direction
 *   kept) and the two rows use it (OSA_STATUS_TILT_LIMITED); otherwise the law is the
 *   one above, bit for bit. Kt not invertible (det <= 0): no limit.
 *   anti-windup (anti_windup = 1, as OSA's): e_zi is not advanced on a tick where
 *   U1 is clamped and the integral's push -K[0][12] e_z points further out of the
 *   box; otherwise e_zi <- clamp(e_zi + e_z dt, +-i_limit).
 *
 * Disturbance feed-forward (disturbance_ff = 1, lqr-flight; model.md §2h for OSA's): with
 * F = force_ext, tau = torque_ext of the measurement, F_b = R(psi)^T F_xy,
 *   U += (-F_z, -tau_phi / l, -tau_theta / l, -tau_psi),
 *   theta_ff = (ax_b - F_b,x / M) / g,  phi_ff = -(ay_b - F_b,y / M) / g;
 * an estimate not finite or beyond OSA_DISTURBANCE_MAX_G is flown as zero
 * (OSA_STATUS_DISTURBANCE_IGNORED).
 *
 * K is any 4 x 13 gain matrix over that state; the defaults are
 * baselines/gains/lqr.toml (python -m osampc.baselines.lqr --write: Bryson's rule,
 * per decoupled block weights fitted to OSA's poles, python-control's lqr).
 *
 * Flight-controller style: osa_lqr_params_default(&p); osa_lqr_init(&c, &p);
 * osa_lqr_reset(&c, pos, yaw); each tick status = osa_lqr_update(&c, &m, &sp, dt, &out).
 * Whatever it is fed, out.U is finite and inside [U_min, U_max] (non-finite input or
 * overflow: last thrust, zero torques, status bit). */
#ifndef OSAMPC_LQR_H
#define OSAMPC_LQR_H

#include <stddef.h>
#include "osampc/osa.h"

#define OSA_LQR_NX 13 /* x, y, z, phi, theta, psi, x', y', z', phi', theta', psi', e_zi */
#define OSA_LQR_NU 4

typedef struct {
    osa_vehicle model;                  /* nominal model: mass (z''_r feed-forward), gravity
                                           (attitude feed-forward); the rest is checked only */
    osa_real K[OSA_LQR_NU][OSA_LQR_NX]; /* U - U_hover = -K (s - s_ref) */
    osa_real U_hover[4];                /* the operating point: (M g, 0, 0, 0) */
    int anti_windup;                    /* 1: conditional integration of e_zi (see above) */
    osa_real i_limit;                   /* |e_zi| <= i_limit [m s] */
    osa_real ref_zeta[4], ref_omega[4]; /* reference filters of x, y, z, psi (as OSA) */
    osa_real U_min[4], U_max[4];        /* output box (as OSA) */
    int disturbance_ff;                 /* 1 (lqr-flight): the disturbance estimate of the
                                           measurement as feed-forward (below) */
    osa_real max_tilt;                  /* |des| <= max_tilt [rad], 0 < max_tilt < pi/2 */
} osa_lqr_params;

typedef struct {
    osa_lqr_params p;
    osa_ref_filter ref[4]; /* x, y, z, psi */
    osa_real e_zi;         /* int e_z [m s] */
    osa_real U_last[4];    /* last valid command (basis of the safe command) */
    unsigned params_bad;
} osa_lqr_controller;

/* OS4 model, paper U box and reference filters, K of baselines/gains/lqr.toml,
 * U_hover = (M g, 0, 0, 0), anti-windup on, i_limit = 1e3 and max_tilt (OSA's). */
void osa_lqr_params_default(osa_lqr_params *p);
/* 0 if usable, else the 1-based index of the first bad group
 * (1 model, 2 K or U_hover, 3 i_limit, 4 filters, 5 box, 6 max_tilt). */
int osa_lqr_params_check(const osa_lqr_params *p);
void osa_lqr_init(osa_lqr_controller *c, const osa_lqr_params *p);
void osa_lqr_reset(osa_lqr_controller *c, const osa_real pos[3], osa_real yaw);
/* One tick: fills out (U, U_free, omega = 0, ref_pos/vel/acc, ref_euler = (des, psi_r):
 * the tilt the roll and pitch rows fly to, limited, e_z0 = e_zi after the tick, status); returns
 * OSA_STATUS_* bits (SAT_U1..U4 at a bound, TILT_LIMITED, INTEGRAL_HELD, NONFINITE_INPUT, NUMERIC,
 * BAD_PARAMS). */
unsigned osa_lqr_update(osa_lqr_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_output *out);
/* osa_sim_control_fn: ctx is an osa_lqr_controller[n]. */
unsigned osa_lqr_sim_control(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out);

#endif
