/* Rotor mixer: U = A w with w = (w1^2, ..., w4^2), model.md §1, derived from the
 * vehicle's rotor table (vehicle.h) for any planar layout.
 *
 * A rotor at r_i = (x_i, y_i, 0) with thrust f_i = alpha w_i along body +z
 * exerts r_i x F_i = f_i (y_i, -x_i, 0); spinning with spin_i (+1 CCW seen
 * from above) its drag torque on the airframe is -spin_i beta w_i about z.
 * U2 and U3 are the roll and pitch torques divided by l = arm_length, for
 * every layout (so the laws' G = l / I never change):
 *     U1 = sum alpha w_i               total thrust [N]
 *     U2 = sum alpha (y_i / l) w_i     roll "force" [N], torque l U2
 *     U3 = sum alpha (-x_i / l) w_i    pitch "force" [N], torque l U3
 *     U4 = sum -spin_i beta w_i        yaw torque [N m]
 * i.e. A = diag(alpha, alpha, alpha, beta) N with N the unit rows below. */
#ifndef OSAMPC_MIXER_H
#define OSAMPC_MIXER_H

#include "osampc/real.h"
#include "osampc/vehicle.h"

typedef struct {
    osa_real A[4][4];     /* U = A w */
    osa_real A_inv[4][4]; /* w = A_inv U */
} osa_mixer;

/* The mixer per unit coefficient: N[0][i] = 1, N[1][i] = y_i / l,
 * N[2][i] = -x_i / l, N[3][i] = -spin_i. */
void osa_mixer_unit_rows(const osa_rotor rotor[OSA_N_ROTORS], osa_real arm_length,
                         osa_real N[4][4]);
/* out = M^-1 by Gauss-Jordan with partial pivoting. Returns the smallest
 * |pivot| met; 0 if M is singular (out is then all zeros). */
osa_real osa_mixer_invert(const osa_real M[4][4], osa_real out[4][4]);

/* Builds A from the vehicle's rotor table, alpha and beta, and inverts it
 * (A_inv = 0 if singular: osa_vehicle_check rejects such a table). */
void osa_mixer_init(osa_mixer *mx, const osa_vehicle *v);
/* U = A w */
void osa_mixer_forward(const osa_mixer *mx, const osa_real w_sq[4], osa_real U[4]);
/* w = A^-1 U (may be negative: the caller decides what to do with it) */
void osa_mixer_inverse(const osa_mixer *mx, const osa_real U[4], osa_real w_sq[4]);
/* Net rotor speed of the gyroscopic term, Omega_r = sum spin_i * w_i. */
osa_real osa_mixer_net_rotor_speed(const osa_rotor rotor[OSA_N_ROTORS], const osa_real omega[4]);

#endif
