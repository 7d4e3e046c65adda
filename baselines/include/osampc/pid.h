/* Cascaded PID with anti-windup, the classic Bouabdallah structure (issue 5):
 *
 *   position PD(+I) -> acceleration demand a_xy -> attitude references
 *   (phi_ref, theta_ref) through the exact inversion of model.md §1a's
 *   translational equations with the applied thrust, tilt-limited;
 *   altitude PID -> U1 = M (g + a_z) / (cos phi cos theta);
 *   attitude PID per axis -> U2 = Ix a_phi / l, U3 = Iy a_theta / l, U4 = Iz a_psi.
 *
 * Every loop is written in the acceleration domain: a = a_ref - kp e - kd e' - ki int(e),
 * e = measured - reference, so the gains are the coefficients of the
 * closed-loop characteristic polynomial of a double integrator:
 *   PD:  s^2 + kd s + kp,        PID: s^3 + kd s^2 + kp s + ki.
 * The reference of x, y, z, psi comes from the same second-order reference
 * filters as OSA (ref_filter.h) so every controller tracks the same reference.
 *
 * Anti-windup: conditional integration (an integrator is not advanced on a
 * tick where its output is held by a bound and the error would push further
 * into it) plus a clamp |int e| <= limit.
 *
 * Flight-controller style: osa_pid_params_default(&p); osa_pid_init(&c, &p);
 * osa_pid_reset(&c, pos, yaw); each tick status = osa_pid_update(&c, &m, &sp, dt, &out).
 * Whatever it is fed, out.U is finite and inside [U_min, U_max]. */
#ifndef OSAMPC_PID_H
#define OSAMPC_PID_H

#include <stddef.h>
#include "osampc/osa.h"

typedef struct {
    osa_vehicle model; /* nominal model (mass, inertia, arm, gravity are used) */
    osa_real pos_kp[2], pos_kd[2], pos_ki[2]; /* x, y  [1/s^2], [1/s], [1/s^3] */
    osa_real alt_kp, alt_kd, alt_ki;          /* z */
    osa_real att_kp[3], att_kd[3], att_ki[3]; /* phi, theta, psi */
    osa_real pos_i_limit;                     /* |int e_x|, |int e_y| <= [m s] */
    osa_real alt_i_limit;                     /* |int e_z| <= [m s] */
    osa_real att_i_limit;                     /* |int e_angle| <= [rad s] */
    osa_real max_tilt; /* |(sin theta_ref cos phi_ref, sin phi_ref)| <= sin(max_tilt) */
    osa_real ref_zeta[4], ref_omega[4]; /* reference filters of x, y, z, psi (as OSA) */
    osa_real U_min[4], U_max[4];        /* output box (as OSA) */
} osa_pid_params;

typedef struct {
    osa_pid_params p;
    osa_ref_filter ref[4]; /* x, y, z, psi */
    osa_real i_pos[2];     /* int e_x, int e_y [m s] */
    osa_real i_z;          /* int e_z [m s] */
    osa_real i_att[3];     /* int e_phi, e_theta, e_psi [rad s] */
    osa_real U_last[4];    /* last valid command (basis of the safe command) */
    unsigned params_bad;
} osa_pid_controller;

/* OS4 model, paper U box and reference filters, and the gains of
 * baselines/gains/pid.toml (OSA's bandwidths; see src/osampc/baselines/tuning.py). */
void osa_pid_params_default(osa_pid_params *p);
/* 0 if usable, else the 1-based index of the first bad group (model, gains, limits, tilt, filters,
 * box). */
int osa_pid_params_check(const osa_pid_params *p);
void osa_pid_init(osa_pid_controller *c, const osa_pid_params *p);
void osa_pid_reset(osa_pid_controller *c, const osa_real pos[3], osa_real yaw);
/* One tick: fills out (U, U_free, omega = 0, ref_*, e_z0 = int e_z, status); OSA_STATUS_* bits. */
unsigned osa_pid_update(osa_pid_controller *c, const osa_measurement *m, const osa_setpoint *sp,
                        osa_real dt, osa_output *out);
/* osa_sim_control_fn: ctx is an osa_pid_controller[n]. */
unsigned osa_pid_sim_control(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out);

#endif
