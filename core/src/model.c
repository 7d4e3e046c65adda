/* The controller's prediction model (model.md §1a, §2a), see model.h. */
#include "osampc/model.h"

/* f and G from the cosines of phi and theta (the trig is computed once per call). */
static void f_G_of(const osa_vehicle *v, osa_real cos_phi, osa_real cos_theta,
                   const osa_real euler_rate[3], osa_real Omega_r, osa_real f[4], osa_real G[4])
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

void osa_model_f_G(const osa_vehicle *v, const osa_real euler[3], const osa_real euler_rate[3],
                   osa_real Omega_r, osa_real f[4], osa_real G[4])
{
    f_G_of(v, osa_cos(euler[0]), osa_cos(euler[1]), euler_rate, Omega_r, f, G);
}

void osa_model_accel(const osa_vehicle *v, const osa_real U[4], const osa_real euler[3],
                     const osa_real euler_rate[3], osa_real Omega_r, osa_real acc[OSA_N_CHANNELS])
{
    const osa_real cf = osa_cos(euler[0]), sf = osa_sin(euler[0]);
    const osa_real ct = osa_cos(euler[1]), st = osa_sin(euler[1]);
    const osa_real cp = osa_cos(euler[2]), sp = osa_sin(euler[2]);
    const osa_real thrust_acc = U[0] / v->mass;
    osa_real f[4], G[4];
    int i;
    f_G_of(v, cf, ct, euler_rate, Omega_r, f, G);
    acc[OSA_CH_X] = (cf * st * cp + sf * sp) * thrust_acc;
    acc[OSA_CH_Y] = (cf * st * sp - sf * cp) * thrust_acc;
    for (i = 0; i < 4; i++) acc[OSA_CH_Z + i] = f[i] + G[i] * U[i];
}
