/* The estimator step of the simulator loop (estimation.h). */
#include "osampc/estimation.h"
#include "plant.h"

int osa_sim_set_estimation(osa_sim *s, osa_sim_estimation *est, const osa_estimator_params *p)
{
    size_t i;
    if (!s || (est && !p)) return OSA_SIM_E_NULL;
    if (est && osa_estimator_params_check(p) != 0) return OSA_SIM_E_CONFIG;
    /* the filters of "imu+position" (attitude_filter.h, position_filter.h) are not wired
     * in yet */
    if (est && s->cfg.sensing != OSA_SENSING_PAPER) return OSA_SIM_E_CONFIG;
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

void osa_sim_sense_vehicle(osa_sim *s, size_t i, long k, const double x[OSA_SIM_NSTATE])
{
    double q[4], omega[3];
    osa_sim_sensor_events ev;
    osa_plant_attitude(s->cfg.plant, x, q, omega);
    osa_sim_sensors_step(&s->sensors[i], &s->cfg.sensing_params, k, s->cfg.dt_plant, s->imu_steps,
                         s->position_steps, x + OSA_S_X, x + OSA_S_VX, q, omega, s->veh[i].gravity,
                         &ev);
}
