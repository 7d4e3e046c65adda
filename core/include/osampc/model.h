/* The controller's prediction model, model.md §1a without payload and wind:
 * the acceleration of every channel from the command U, the attitude and its
 * rates. Written once here for the estimator (and for osa.c's f and G). */
#ifndef OSAMPC_MODEL_H
#define OSAMPC_MODEL_H

#include "osampc/real.h"
#include "osampc/vehicle.h"
#include "osampc/angle.h"

/* Channels of the model, in this order everywhere in the estimator. */
enum { OSA_CH_X = 0, OSA_CH_Y, OSA_CH_Z, OSA_CH_PHI, OSA_CH_THETA, OSA_CH_PSI, OSA_N_CHANNELS };

/* The quotients of f and G (osa_model_f_G below) that depend on the model alone: a1, a2,
 * a3, Jr/Ix, Jr/Iy and G's l/Ix, l/Iy, 1/Iz. A controller computes them at init
 * (osa_controller.quotients), not at every tick: the same bits, eight divisions fewer a
 * tick. */
typedef struct {
    osa_real a1, a2, a3, jr_ix, jr_iy, G1, G2, G3;
} osa_model_quotients;

void osa_model_quotients_init(const osa_vehicle *v, osa_model_quotients *q);

/* model.md §2a: Z1'' = f + G U for Z1 = (z, phi, theta, psi):
 *   f = (-g, th' ps' a1 - (Jr/Ix) th' Or, ph' ps' a2 + (Jr/Iy) ph' Or, ph' th' a3),
 *   G = (cos(phi) cos(theta) / M, l/Ix, l/Iy, 1/Iz),
 * a1 = (Iy - Iz)/Ix, a2 = (Iz - Ix)/Iy, a3 = (Ix - Iy)/Iz, Or = Omega_r. */
void osa_model_f_G(const osa_vehicle *v, const osa_real euler[3], const osa_real euler_rate[3],
                   osa_real Omega_r, osa_real f[4], osa_real G[4]);

/* Acceleration of the six channels (x, y, z, phi, theta, psi), world frame
 * and Euler angles: x'' = (cf st cp + sf sp) U1/M, y'' = (cf st sp - sf cp) U1/M,
 * and f + G U for z and the angles; q: v's quotients (osa_model_quotients_init). */
void osa_model_accel(const osa_vehicle *v, const osa_model_quotients *q, const osa_real U[4],
                     const osa_real euler[3], const osa_real euler_rate[3], osa_real Omega_r,
                     osa_real acc[OSA_N_CHANNELS]);

#endif
