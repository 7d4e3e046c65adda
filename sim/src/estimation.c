/* The estimator steps of the simulator loop (estimation.h). */
#include <math.h>
#include "osampc/estimation.h"
#include "plant.h"

int osa_sim_set_estimation(osa_sim *s, osa_sim_estimation *est, osa_posfilter *position,
                           const osa_sim_estimator_params *p)
{
    const int imu = s && s->cfg.sensing == OSA_SENSING_IMU_POSITION;
    size_t i;
    if (!s || (est && !p)) return OSA_SIM_E_NULL;
    if (est && imu && (!position || !s->sensors)) return OSA_SIM_E_NULL;
    if (est && !imu && osa_estimator_params_check(&p->paper) != 0) return OSA_SIM_E_CONFIG;
    if (est && imu) {
        const double T = 1.0 / s->cfg.sensing_params.imu_rate;
        if (osa_att_params_check(&p->att) != 0 || osa_posfilter_params_check(&p->position) != 0)
            return OSA_SIM_E_CONFIG;
        /* a sample waits for the next IMU sample: one interval older than its latency */
        if (s->cfg.sensing_params.position_latency + T > (double)OSA_PF_MAX_DELAY_STEPS * T)
            return OSA_SIM_E_CONFIG;
    }
    s->est = est;
    for (i = 0; est && i < s->n; i++) {
        osa_sim_estimation *e = &est[i];
        e->started = 0;
        e->status = 0;
        e->has_pending = 0;
        e->position = imu ? &position[i] : 0;
        if (!imu) {
            osa_estimator_init(&e->paper, &p->paper);
        } else {
            const osa_sim_vehicle *v = &s->veh[i];
            const osa_real q0[4] = { (osa_real)cos(0.5 * v->initial_yaw), (osa_real)0, (osa_real)0,
                                     (osa_real)sin(0.5 * v->initial_yaw) };
            osa_real pos0[3];
            int k;
            for (k = 0; k < 3; k++) pos0[k] = (osa_real)v->initial_pos[k];
            osa_att_init(&e->att, &p->att);
            e->sigma_accel = p->att.sigma_accel;
            osa_att_reset(&e->att, q0);
            osa_posfilter_init(e->position, &p->position);
            osa_posfilter_reset(e->position, pos0);
            for (k = 0; k < 3; k++) e->a_kin[k] = e->vel_last[k] = (osa_real)0;
        }
    }
    return 0;
}

int osa_sim_on_ground(const osa_sim *s, double z, double vz)
{
    return s->cfg.ground && z <= 0.0 && vz <= 0.0;
}

/* "paper": one update per tick with the measurement. */
static unsigned estimate_paper(osa_sim *s, size_t i, const osa_measurement *meas,
                               osa_measurement *out)
{
    osa_sim_estimation *e = &s->est[i];
    osa_estimate est;
    osa_real U[4];
    unsigned status;
    int k;
    if (!e->started) {
        /* The first tick: the filter starts at the measurement, no disturbance known. */
        status = osa_estimator_reset(&e->paper, meas);
        osa_estimator_estimate(&e->paper, &est);
        e->started = 1;
    } else {
        /* The command held over the tick that ends now (u_hold is this vehicle's last). */
        for (k = 0; k < 4; k++) U[k] = (osa_real)s->u_hold[(size_t)k * s->n + i];
        osa_estimator_set_landed(&e->paper,
                                 osa_sim_on_ground(s, s->state[(size_t)OSA_S_Z * s->n + i],
                                                   s->state[(size_t)OSA_S_VZ * s->n + i]));
        status = osa_estimator_update(
            &e->paper, meas, U, (osa_real)((double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant),
            &est);
    }
    *out = est.state;
    return status;
}

unsigned osa_sim_estimate_vehicle(osa_sim *s, size_t i, const osa_measurement *meas,
                                  osa_measurement *out)
{
    osa_sim_estimation *e;
    unsigned status;
    int k;
    if (!s->est) {
        *out = *meas;
        return 0;
    }
    if (s->cfg.sensing == OSA_SENSING_PAPER) return estimate_paper(s, i, meas, out);
    /* "imu+position": the filters have run at every sample; read them. */
    e = &s->est[i];
    osa_posfilter_fill(e->position, out);
    osa_att_euler(e->att.q, e->att.omega, out->euler, out->euler_rate);
    for (k = 0; k < 3; k++) out->torque_ext[k] = (osa_real)0;
    status = e->status;
    e->status = 0;
    return status;
}

/* One IMU sample through both filters, then a waiting position sample. */
static void filter_imu(osa_sim *s, size_t i, double t, const osa_sim_sensors *sens, double dt)
{
    osa_sim_estimation *e = &s->est[i];
    osa_real gyro[3], accel[3], vel[3], U1 = (osa_real)s->u_hold[i]; /* component 0 */
    unsigned att = 0, pos = 0;
    int k;
    for (k = 0; k < 3; k++) {
        gyro[k] = (osa_real)sens->gyro[k];
        accel[k] = (osa_real)sens->accel[k];
    }
    /* the newest rate over the interval that ends now, then the specific force */
    att |= osa_att_predict(&e->att, gyro, (osa_real)dt);
    {
        /* The accelerometer's variance plus a_kin's: the velocity's variance differenced
         * over the low-pass, 2 P_vv / tau^2 (the worst axis). */
        osa_real x[3], P[3][3], pvv = (osa_real)0, sa = e->sigma_accel;
        for (k = 0; k < 3; k++) {
            osa_posfilter_axis(e->position, k, x, P);
            if (P[1][1] > pvv) pvv = P[1][1];
        }
        e->att.p.sigma_accel =
            (osa_real)sqrt((double)(sa * sa) +
                           2.0 * (double)pvv / (OSA_SIM_EST_ACCEL_TAU * OSA_SIM_EST_ACCEL_TAU));
    }
    att |= osa_att_correct_accel(&e->att, accel, e->a_kin);
    pos |= osa_posfilter_imu(e->position, e->att.q, accel, U1, (osa_real)dt);
    if (e->has_pending) {
        osa_real p[3];
        for (k = 0; k < 3; k++) p[k] = (osa_real)e->pending.pos[k];
        pos |= osa_posfilter_position(e->position, p, (osa_real)(t - e->pending.t));
        att |= osa_att_correct_yaw(&e->att, (osa_real)e->pending.yaw);
        e->has_pending = 0;
    }
    /* The kinematic acceleration for the next accelerometer correction: the translational
     * filter's velocity differenced and low-passed. Not its model acceleration R e3 U1 / M
     * + d / M: that is built from this attitude estimate, so against it the accelerometer
     * would only confirm the estimate and the tilt would drift (docs/decisions.md). */
    osa_posfilter_get(e->position, 0, vel, 0, 0);
    for (k = 0; k < 3; k++) {
        osa_real raw = (vel[k] - e->vel_last[k]) / (osa_real)dt;
        e->a_kin[k] += (osa_real)(dt / OSA_SIM_EST_ACCEL_TAU) * (raw - e->a_kin[k]);
        e->vel_last[k] = vel[k];
    }
    e->status |= att | (pos << OSA_SIM_EST_POSITION_SHIFT);
}

void osa_sim_sense_vehicle(osa_sim *s, size_t i, long k, const double x[OSA_SIM_NSTATE])
{
    double q[4], omega[3];
    osa_sim_sensor_events ev;
    osa_plant_attitude(s->cfg.plant, x, q, omega);
    osa_sim_sensors_step(&s->sensors[i], &s->cfg.sensing_params, k, s->cfg.dt_plant, s->imu_steps,
                         s->position_steps, x + OSA_S_X, x + OSA_S_VX, q, omega, s->veh[i].gravity,
                         &ev);
    if (!s->est) return;
    if (ev.position) { /* waits for the next IMU sample (the filters' clock) */
        s->est[i].pending = ev.sample;
        s->est[i].has_pending = 1;
    }
    if (ev.imu) {
        osa_posfilter_set_landed(s->est[i].position, osa_sim_on_ground(s, x[OSA_S_Z], x[OSA_S_VZ]));
        filter_imu(s, i, (double)k * s->cfg.dt_plant, &s->sensors[i], ev.imu_dt);
    }
}
