/* The prediction model's f and G (model.h osa_model_f_G) from the cosines of phi and theta:
 * one source for model.c and the OSA tick (osa_tick.h), which has the cosines already.
 * Private to the core. */
#ifndef OSAMPC_MODEL_TERMS_H
#define OSAMPC_MODEL_TERMS_H

#include "osampc/model.h"

/* f and G from the model's constants and the cosines of phi and theta, as scalars (a
 * batch runs this over its vehicles' arrays). */
static inline void osa_model_f_G_terms(osa_real Ix, osa_real Iy, osa_real Iz, osa_real J_r,
                                       osa_real arm, osa_real mass, osa_real gravity,
                                       osa_real cos_phi, osa_real cos_theta, osa_real dphi,
                                       osa_real dtheta, osa_real dpsi, osa_real Omega_r,
                                       osa_real f[4], osa_real G[4])
{
    const osa_real a1 = (Iy - Iz) / Ix, a2 = (Iz - Ix) / Iy, a3 = (Ix - Iy) / Iz;
    f[0] = -gravity;
    f[1] = dtheta * dpsi * a1 - J_r / Ix * dtheta * Omega_r;
    f[2] = dphi * dpsi * a2 + J_r / Iy * dphi * Omega_r;
    f[3] = dphi * dtheta * a3;
    G[0] = cos_phi * cos_theta / mass;
    G[1] = arm / Ix;
    G[2] = arm / Iy;
    G[3] = OSA_R(1.0) / Iz;
}

/* f and G from the cosines of phi and theta (the trig is computed once per call). */
static inline void osa_model_f_G_of(const osa_vehicle *v, osa_real cos_phi, osa_real cos_theta,
                                    const osa_real euler_rate[3], osa_real Omega_r, osa_real f[4],
                                    osa_real G[4])
{
    osa_model_f_G_terms(v->inertia[0], v->inertia[1], v->inertia[2], v->rotor_inertia,
                        v->arm_length, v->mass, v->gravity, cos_phi, cos_theta, euler_rate[0],
                        euler_rate[1], euler_rate[2], Omega_r, f, G);
}

#endif
