/* The controller's prediction model (model.md §1a, §2a), see model.h. */
#include "osampc/model.h"
#include "model_terms.h"
#include "trig.h" /* the tick's sin and cos (osa_tick.h) */

void osa_model_quotients_init(const osa_vehicle *v, osa_model_quotients *q)
{
    osa_model_quotients_of(v->inertia[0], v->inertia[1], v->inertia[2], v->rotor_inertia,
                           v->arm_length, q);
}

void osa_model_f_G(const osa_vehicle *v, const osa_real euler[3], const osa_real euler_rate[3],
                   osa_real Omega_r, osa_real f[4], osa_real G[4])
{
    osa_model_quotients q;
    osa_model_quotients_init(v, &q);
    osa_model_f_G_q(&q, v, osa_trig_cos(euler[0]), osa_trig_cos(euler[1]), euler_rate, Omega_r, f,
                    G);
}

void osa_model_accel(const osa_vehicle *v, const osa_model_quotients *q, const osa_real U[4],
                     const osa_real euler[3], const osa_real euler_rate[3], osa_real Omega_r,
                     osa_real acc[OSA_N_CHANNELS])
{
    const osa_real thrust_acc = U[0] / v->mass;
    osa_real cf, sf, ct, st, cp, sp, f[4], G[4];
    int i;
    osa_trig_sincos(euler[0], &sf, &cf);
    osa_trig_sincos(euler[1], &st, &ct);
    osa_trig_sincos(euler[2], &sp, &cp);
    osa_model_f_G_q(q, v, cf, ct, euler_rate, Omega_r, f, G);
    acc[OSA_CH_X] = (cf * st * cp + sf * sp) * thrust_acc;
    acc[OSA_CH_Y] = (cf * st * sp - sf * cp) * thrust_acc;
    for (i = 0; i < 4; i++) acc[OSA_CH_Z + i] = f[i] + G[i] * U[i];
}
