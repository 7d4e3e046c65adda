/* The prediction model's f and G (model.h osa_model_f_G) from the cosines of phi and theta:
 * one source for model.c and the OSA tick (osa_tick.h), which has the cosines already.
 * Private to the core. */
#ifndef OSAMPC_MODEL_TERMS_H
#define OSAMPC_MODEL_TERMS_H

#include "osampc/model.h"

/* f and G from the cosines of phi and theta (the trig is computed once per call). */
static inline void osa_model_f_G_of(const osa_vehicle *v, osa_real cos_phi, osa_real cos_theta,
                                    const osa_real euler_rate[3], osa_real Omega_r, osa_real f[4],
                                    osa_real G[4])
{
    /* Written term for term as osa.c's prediction, so that osa.c can call
     * this and keep its results bit for bit. */
    const osa_real Ix = v->inertia[0], Iy = v->inertia[1], Iz = v->inertia[2];
    const osa_real a1 = (Iy - Iz) / Ix, a2 = (Iz - Ix) / Iy, a3 = (Ix - Iy) / Iz;
    const osa_real dphi = euler_rate[0], dtheta = euler_rate[1], dpsi = euler_rate[2];
    f[0] = -v->gravity;
    f[1] = dtheta * dpsi * a1 - v->rotor_inertia / Ix * dtheta * Omega_r;
    f[2] = dphi * dpsi * a2 + v->rotor_inertia / Iy * dphi * Omega_r;
    f[3] = dphi * dtheta * a3;
    G[0] = cos_phi * cos_theta / v->mass;
    G[1] = v->arm_length / Ix;
    G[2] = v->arm_length / Iy;
    G[3] = OSA_R(1.0) / Iz;
}

#endif
