/* Geometric tracking controller on SE(3), Lee, Leok & McClamroch, "Geometric
 * tracking control of a quadrotor UAV on SE(3)", CDC 2010 (the controller
 * RotorPy ships as se3_control), in this project's conventions (ENU, z up):
 *
 *   e_x = x - x_d, e_v = v - v_d
 *   A   = M (-k_x e_x - k_v e_v - k_i int(e_x) + g e3 + a_d)   (desired force, tilt-limited)
 *   f   = A . R e3                                              -> U1
 *   b3d = A / |A|, b1c = (cos psi_d, sin psi_d, 0), b2d = b3d x b1c / |.|, b1d = b2d x b3d
 *   e_R = 1/2 vee(R_d' R - R' R_d),  e_W = W - R' R_d W_d,  W_d = (0, 0, psi_d')
 *   tau = J (-k_R e_R - k_W e_W) + W x J W - J (hat(W) R' R_d W_d - R' R_d W_d')
 *   U2 = tau_x / l, U3 = tau_y / l, U4 = tau_z.
 *
 * Gains per axis in the acceleration domain (k_x = k_x,Lee / M, k_R = J^-1 k_R,Lee),
 * so the linearisation about hover is e'' = -k e - k' e' per channel and the
 * gains are pole placements (src/osampc/baselines/tuning.py). k_i = 0 is the
 * published law; k_i > 0 adds an integral of e_x (conditional integration,
 * clamp), an option that is not in the 2010 paper. R and W are built from
 * the measured Euler angles and Euler rates. Same reference filters and U box
 * as OSA. Whatever it is fed, out.U is finite and inside [U_min, U_max]. */
#ifndef OSAMPC_SE3_H
#define OSAMPC_SE3_H

#include <stddef.h>
#include "osampc/osa.h"

typedef struct {
    osa_vehicle model;
    osa_real kx[3], kv[3], ki[3]; /* world x, y, z: [1/s^2], [1/s], [1/s^3] */
    osa_real i_limit;             /* |int e_x,k| <= [m s] */
    osa_real kR[3], kW[3];        /* body x, y, z: [1/s^2], [1/s] */
    osa_real max_tilt;            /* angle of A from vertical <= max_tilt [rad] */
    osa_real ref_zeta[4], ref_omega[4];
    osa_real U_min[4], U_max[4];
} osa_se3_params;

typedef struct {
    osa_se3_params p;
    osa_ref_filter ref[4];
    osa_real i_pos[3];
    osa_real U_last[4];
    unsigned params_bad;
} osa_se3_controller;

/* OS4 model, paper box and filters, gains of baselines/gains/se3.toml ([se3], k_i = 0). */
void osa_se3_params_default(osa_se3_params *p);
int osa_se3_params_check(const osa_se3_params *p);
void osa_se3_init(osa_se3_controller *c, const osa_se3_params *p);
void osa_se3_reset(osa_se3_controller *c, const osa_real pos[3], osa_real yaw);
unsigned osa_se3_update(osa_se3_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_output *out);
/* osa_sim_control_fn: ctx is an osa_se3_controller[n]. */
unsigned osa_se3_sim_control(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out);

#endif
