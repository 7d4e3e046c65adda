/* Rotor mixer: U = A w with w = (w1^2, ..., w4^2), SPEC §1.
 *
 * Every sign comes from one rotor table (mixer.c): rotor position in the
 * body frame and spin direction. U1 is total thrust [N], U2/U3 are the roll
 * and pitch "forces" [N] (torque = l * U), U4 is yaw torque [N m]. */
#ifndef OSAMPC_MIXER_H
#define OSAMPC_MIXER_H

#include "osampc/real.h"
#include "osampc/vehicle.h"

#define OSA_N_ROTORS 4

typedef struct {
    osa_real x, y;   /* position of the rotor hub in body frame, in arm lengths */
    int spin;        /* +1 counter-clockwise seen from above, -1 clockwise */
} osa_rotor;

/* The rotor table, in rotor order 1..4 (index 0..3). */
const osa_rotor *osa_rotor_table(void);

typedef struct {
    osa_real A[4][4];     /* U = A w */
    osa_real A_inv[4][4]; /* w = A_inv U */
} osa_mixer;

/* Builds A from the rotor table and the vehicle's alpha, beta, and inverts it. */
void osa_mixer_init(osa_mixer *mx, const osa_vehicle *v);
/* U = A w */
void osa_mixer_forward(const osa_mixer *mx, const osa_real w_sq[4], osa_real U[4]);
/* w = A^-1 U (may be negative: the caller decides what to do with it) */
void osa_mixer_inverse(const osa_mixer *mx, const osa_real U[4], osa_real w_sq[4]);
/* Net rotor speed of the gyroscopic term, Omega_r = sum spin_i * w_i. */
osa_real osa_mixer_net_rotor_speed(const osa_real omega[4]);

#endif
