/* The estimator step of the simulator loop (estimation.h). */
#include "osampc/estimation.h"

int osa_sim_set_estimation(osa_sim *s, osa_sim_estimation *est, const osa_estimator_params *p)
{
    size_t i;
    if (!s || (est && !p)) return OSA_SIM_E_NULL;
    if (est && osa_estimator_params_check(p) != 0) return OSA_SIM_E_CONFIG;
    s->est = est;
    for (i = 0; est && i < s->n; i++) {
        osa_estimator_init(&est[i].paper, p);
        est[i].started = 0;
    }
    return 0;
}

unsigned osa_sim_estimate_vehicle(osa_sim *s, size_t i, const osa_measurement *meas,
                                  osa_measurement *out)
{
    osa_sim_estimation *e;
    osa_estimate est;
    osa_real U[4];
    unsigned status;
    int k;
    if (!s->est) {
        *out = *meas;
        return 0;
    }
    e = &s->est[i];
    if (!e->started) {
        /* The first tick: the filter starts at the measurement, no disturbance known. */
        status = osa_estimator_reset(&e->paper, meas);
        osa_estimator_estimate(&e->paper, &est);
        e->started = 1;
    } else {
        /* The command held over the tick that ends now (u_hold is this vehicle's last). */
        for (k = 0; k < 4; k++) U[k] = (osa_real)s->u_hold[(size_t)k * s->n + i];
        status = osa_estimator_update(
            &e->paper, meas, U, (osa_real)((double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant),
            &est);
    }
    *out = est.state;
    return status;
}
