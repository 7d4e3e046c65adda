/* Wind forces, world frame [N]: model.md §1c ("paper"), and the benchmark models
 * of issue 5: a 1 - cos gust and hover turbulence (white noise through a
 * first-order filter, discretised exactly). */
#include <math.h>
#include "plant.h"

/* Unit step with v(0) = 1. */
static double unit_step(double t) { return t >= 0.0 ? 1.0 : 0.0; }

void osa_sim_wind(osa_wind_kind kind, double t, double F[3])
{
    const double pi = 3.14159265358979323846;
    if (kind != OSA_WIND_PAPER) {
        F[0] = F[1] = F[2] = 0.0;
        return;
    }
    {
        double gust = 0.5 * (unit_step(t) - unit_step(t - 4.0));
        double s4 = 0.1 * sin(4.0 * pi * t);
        F[0] = gust + 0.01 * sin(pi * t / 10.0);
        F[1] = gust + s4;
        F[2] = s4 + 2.0 * cos(pi * t / 10.0);
    }
}

void osa_sim_wind_gust(const osa_sim_wind_params *p, double t, double F[3])
{
    const double two_pi = 6.283185307179586476925286766559;
    double s = t - p->gust_start, shape = 0.0;
    int k;
    if (s >= 0.0 && s <= p->gust_duration && p->gust_duration > 0.0)
        shape = 0.5 * (1.0 - cos(two_pi * s / p->gust_duration));
    for (k = 0; k < 3; k++) F[k] = p->gust_amplitude[k] * shape;
}

void osa_sim_turbulence_init(const osa_sim_wind_params *p, uint64_t rng[4], double F[3])
{
    double z[4];
    int k;
    osa_sim_rng_normal2(rng, z);
    osa_sim_rng_normal2(rng, z + 2); /* 4 normals drawn, 3 used: fixed draw count per step */
    for (k = 0; k < 3; k++) F[k] = p->turb_sigma[k] * z[k];
}

/* The exact discretisation over dt: F <- a F + sigma b z, a = exp(-dt / tau), with b that
 * keeps the variance stationary. */
static void turbulence_decay(const osa_sim_wind_params *p, double dt, double *a, double *b)
{
    *a = exp(-dt / p->turb_tau);
    *b = sqrt(1.0 - *a * *a);
}

void osa_sim_turbulence_step(const osa_sim_wind_params *p, double dt, uint64_t rng[4], double F[3])
{
    double a, b, z[4];
    int k;
    turbulence_decay(p, dt, &a, &b);
    osa_sim_rng_normal2(rng, z);
    osa_sim_rng_normal2(rng, z + 2);
    for (k = 0; k < 3; k++) F[k] = a * F[k] + p->turb_sigma[k] * b * z[k];
}

void osa_sim_turbulence_step_block(const osa_sim_wind_params *p, double dt,
                                   uint64_t (*st)[OSA_SIM_LANES], double (*F)[OSA_SIM_LANES],
                                   int lanes)
{
    double a, b, z[4][OSA_SIM_LANES];
    int k, l;
    turbulence_decay(p, dt, &a, &b);
    osa_sim_rng_normal_block(st, 2, z, lanes);
    for (k = 0; k < 3; k++)
        for (l = 0; l < lanes; l++) F[k][l] = a * F[k][l] + p->turb_sigma[k] * b * z[k][l];
}

osa_sim_wind_ctx osa_sim_wind_ctx_of(osa_wind_kind kind)
{
    osa_sim_wind_ctx w;
    w.kind = kind;
    w.p = 0;
    w.held[0] = w.held[1] = w.held[2] = 0.0;
    return w;
}

void osa_sim_wind_ctx_force(const osa_sim_wind_ctx *w, double t, double F[3])
{
    switch (w->kind) {
        case OSA_WIND_GUST:
            if (w->p) {
                osa_sim_wind_gust(w->p, t, F);
                return;
            }
            break;
        case OSA_WIND_TURBULENCE:
            F[0] = w->held[0];
            F[1] = w->held[1];
            F[2] = w->held[2];
            return;
        default:
            osa_sim_wind(w->kind, t, F);
            return;
    }
    F[0] = F[1] = F[2] = 0.0;
}
