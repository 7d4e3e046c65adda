/* The prediction model's f and G (model.h osa_model_f_G) from the cosines of phi and theta:
 * one source for model.c and the OSA tick (osa_tick.h), which has the cosines already.
 * Private to the core. */
#ifndef OSAMPC_MODEL_TERMS_H
#define OSAMPC_MODEL_TERMS_H

#include "osampc/model.h"

static inline void osa_model_quotients_of(osa_real Ix, osa_real Iy, osa_real Iz, osa_real J_r,
                                          osa_real arm, osa_model_quotients *q)
{
    q->a1 = (Iy - Iz) / Ix;
    q->a2 = (Iz - Ix) / Iy;
    q->a3 = (Ix - Iy) / Iz;
    q->jr_ix = J_r / Ix;
    q->jr_iy = J_r / Iy;
    q->G1 = arm / Ix;
    q->G2 = arm / Iy;
    q->G3 = OSA_R(1.0) / Iz;
}

/* f and G from the quotients (model.h), the mass, gravity and the cosines of phi and theta, as
 * scalars (a batch runs this over its vehicles' arrays). */
static inline void osa_model_f_G_rows(osa_real a1, osa_real a2, osa_real a3, osa_real jr_ix,
                                      osa_real jr_iy, osa_real G1, osa_real G2, osa_real G3,
                                      osa_real mass, osa_real gravity, osa_real cos_phi,
                                      osa_real cos_theta, osa_real dphi, osa_real dtheta,
                                      osa_real dpsi, osa_real Omega_r, osa_real f[4], osa_real G[4])
{
    f[0] = -gravity;
    f[1] = dtheta * dpsi * a1 - jr_ix * dtheta * Omega_r;
    f[2] = dphi * dpsi * a2 + jr_iy * dphi * Omega_r;
    f[3] = dphi * dtheta * a3;
    G[0] = cos_phi * cos_theta / mass;
    G[1] = G1;
    G[2] = G2;
    G[3] = G3;
}

/* The same from a vehicle and its quotients (model.h), for one vehicle's tick. */
static inline void osa_model_f_G_q(const osa_model_quotients *q, const osa_vehicle *v,
                                   osa_real cos_phi, osa_real cos_theta,
                                   const osa_real euler_rate[3], osa_real Omega_r, osa_real f[4],
                                   osa_real G[4])
{
    osa_model_f_G_rows(q->a1, q->a2, q->a3, q->jr_ix, q->jr_iy, q->G1, q->G2, q->G3, v->mass,
                       v->gravity, cos_phi, cos_theta, euler_rate[0], euler_rate[1], euler_rate[2],
                       Omega_r, f, G);
}

#endif
