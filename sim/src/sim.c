/* The N-vehicle loop (model.md §1-§1c): per controller tick, noisy measurement
 * -> controller (osa_update, or the installed osa_sim_control_fn) -> log row
 * (true state) -> zero-order hold of U over plant_steps_per_tick RK4 steps. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, pthreads, sysconf under -std=c99 */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "plant.h"
#include "osampc/estimation.h"
#include "osampc/osa_batch.h"

void osa_plant_step(osa_plant_kind kind, const osa_sim_vehicle *v, osa_wind_kind wind, int ground,
                    double t, double dt, const double U[4], double x[OSA_SIM_NSTATE])
{
    if (kind == OSA_PLANT_RIGID)
        osa_plant_rigid_step(v, wind, ground, t, dt, U, x);
    else
        osa_plant_paper_step(v, wind, ground, t, dt, U, x);
}

void osa_plant_euler(osa_plant_kind kind, const double x[OSA_SIM_NSTATE], double e[3], double er[3])
{
    if (kind == OSA_PLANT_RIGID) {
        /* ZYX angles of R = Rz(psi) Ry(theta) Rx(phi); rates from body rates. */
        double w = x[OSA_S_A0], qx = x[OSA_S_A1], qy = x[OSA_S_A2], qz = x[OSA_S_A3];
        double p = x[OSA_S_R0], q = x[OSA_S_R1], r = x[OSA_S_R2];
        double s = 2.0 * (w * qy - qz * qx), cf, sf, ct;
        if (s > 1.0) s = 1.0;
        if (s < -1.0) s = -1.0;
        e[0] = atan2(2.0 * (w * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy));
        e[1] = asin(s);
        e[2] = atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
        cf = cos(e[0]);
        sf = sin(e[0]);
        ct = cos(e[1]);
        if (fabs(ct) < 1e-12) ct = ct < 0.0 ? -1e-12 : 1e-12; /* gimbal lock: keep finite */
        er[1] = q * cf - r * sf;
        er[2] = (q * sf + r * cf) / ct;
        er[0] = p + er[2] * sin(e[1]);
    } else {
        e[0] = x[OSA_S_A0];
        e[1] = x[OSA_S_A1];
        e[2] = x[OSA_S_A2];
        er[0] = x[OSA_S_R0];
        er[1] = x[OSA_S_R1];
        er[2] = x[OSA_S_R2];
    }
}

void osa_plant_attitude(osa_plant_kind kind, const double x[OSA_SIM_NSTATE], double q[4],
                        double omega[3])
{
    int k;
    if (kind == OSA_PLANT_RIGID) {
        for (k = 0; k < 4; k++) q[k] = x[OSA_S_A0 + k];
        for (k = 0; k < 3; k++) omega[k] = x[OSA_S_R0 + k];
    } else {
        /* R = Rz(psi) Ry(theta) Rx(phi); body rates from the Euler rates. */
        const double f = x[OSA_S_A0], t = x[OSA_S_A1], p = x[OSA_S_A2];
        const double fd = x[OSA_S_R0], td = x[OSA_S_R1], pd = x[OSA_S_R2];
        const double cf = cos(0.5 * f), sf = sin(0.5 * f), ct = cos(0.5 * t), st = sin(0.5 * t),
                     cp = cos(0.5 * p), sp = sin(0.5 * p);
        q[0] = cp * ct * cf + sp * st * sf;
        q[1] = cp * ct * sf - sp * st * cf;
        q[2] = cp * st * cf + sp * ct * sf;
        q[3] = sp * ct * cf - cp * st * sf;
        omega[0] = fd - pd * sin(t);
        omega[1] = td * cos(f) + pd * sin(f) * cos(t);
        omega[2] = -td * sin(f) + pd * cos(f) * cos(t);
    }
}

/* At rest at initial_pos, level, yaw initial_yaw. On the ground (ground on
 * and z <= 0) the rotors are stopped and U_hold = 0; in the air they start at
 * the hover speed of the full weight (so a mid-air start does not drop
 * during the first tick's hold). */
void osa_plant_init_state(osa_plant_kind kind, const osa_sim_vehicle *v, int ground,
                          double x[OSA_SIM_NSTATE], double U_hold[4])
{
    int k;
    double psi = v->initial_yaw;
    for (k = 0; k < OSA_SIM_NSTATE; k++) x[k] = 0.0;
    for (k = 0; k < 3; k++) x[OSA_S_X + k] = v->initial_pos[k];
    for (k = 0; k < 4; k++) U_hold[k] = 0.0;
    if (kind == OSA_PLANT_RIGID) {
        x[OSA_S_A0] = cos(0.5 * psi);
        x[OSA_S_A3] = sin(0.5 * psi);
    } else {
        x[OSA_S_A2] = psi;
    }
    if (ground && !(v->initial_pos[2] > 0.0)) return;
    U_hold[0] = v->mass * v->gravity + osa_sim_payload_weight(v, 0.0);
    {
        double w[4];
        osa_sim_mixer_inverse(v, U_hold, w);
        for (k = 0; k < 4; k++) {
            double o = w[k] > 0.0 ? sqrt(w[k]) : 0.0;
            if (kind == OSA_PLANT_RIGID) {
                if (o > v->omega_max) o = v->omega_max;
                if (o < v->omega_min) o = v->omega_min;
            }
            x[OSA_S_W1 + k] = o;
        }
    }
}

static int is_fin(double a) { return isfinite(a) ? 1 : 0; }

/* The physical description of a simulator vehicle as the core's osa_vehicle,
 * for the one validator osa_vehicle_check. */
static void vehicle_body(const osa_sim_vehicle *v, osa_vehicle *b)
{
    int k;
    b->mass = v->mass;
    for (k = 0; k < 3; k++) b->inertia[k] = v->inertia[k];
    b->thrust_factor = v->thrust_factor;
    b->drag_factor = v->drag_factor;
    b->rotor_inertia = v->rotor_inertia;
    b->arm_length = v->arm_length;
    b->gravity = v->gravity;
    for (k = 0; k < OSA_N_ROTORS; k++) b->rotor[k] = v->rotor[k];
}

static int vehicle_ok(const osa_sim_vehicle *v, osa_plant_kind kind)
{
    osa_vehicle body;
    int k;
    vehicle_body(v, &body);
    if (osa_vehicle_check(&body) != OSA_VEHICLE_OK) return 0;
    if (!is_fin(v->wind_arm) || !is_fin(v->payload_arm)) return 0;
    if (!is_fin(v->wind_scale) || !is_fin(v->initial_yaw)) return 0;
    for (k = 0; k < 3; k++)
        if (!is_fin(v->initial_pos[k])) return 0;
    if (v->payload_kind != OSA_PAYLOAD_WEIGHT && v->payload_kind != OSA_PAYLOAD_MASS) return 0;
    if (!(v->payload >= 0.0) || !is_fin(v->payload)) return 0;
    if (isnan(v->payload_release_time)) return 0;
    if (kind == OSA_PLANT_RIGID) {
        if (!(v->motor_tau >= 0.0) || !is_fin(v->motor_tau)) return 0;
        if (!(v->omega_min >= 0.0) || !(v->omega_max > 0.0) || !is_fin(v->omega_max) ||
            !(v->omega_min <= v->omega_max))
            return 0;
    }
    return 1;
}

/* Plant steps per sample of a sensor at rate [Hz]: 1 / rate must be a whole multiple of
 * dt (within 1e-9); 0 if it is not. */
static long steps_per_sample(double rate, double dt)
{
    double r;
    if (!(rate > 0.0) || !is_fin(rate)) return 0;
    r = 1.0 / (rate * dt);
    if (!(r >= 1.0 - 1e-9) || !(r < 1e9) || fabs(r - floor(r + 0.5)) > 1e-9 * r) return 0;
    return (long)floor(r + 0.5);
}

static int sensing_ok(const osa_sim_config *cfg)
{
    const osa_sim_sensing_params *p = &cfg->sensing_params;
    const double *v = &p->gyro_noise_density;
    int k;
    if (cfg->sensing == OSA_SENSING_PAPER) return 1;
    if (cfg->sensing != OSA_SENSING_IMU_POSITION) return 0;
    if (!steps_per_sample(p->imu_rate, cfg->dt_plant) ||
        !steps_per_sample(p->position_rate, cfg->dt_plant))
        return 0;
    for (k = 0; k < 4; k++) /* the densities and walks */
        if (!(v[k] >= 0.0) || !is_fin(v[k])) return 0;
    if (!(p->position_sigma >= 0.0) || !is_fin(p->position_sigma) || !(p->yaw_sigma >= 0.0) ||
        !is_fin(p->yaw_sigma) || !(p->position_latency >= 0.0))
        return 0;
    /* every sample in flight fits the queue */
    return p->position_latency * p->position_rate + 1.0 <= (double)(OSA_SIM_POSITION_QUEUE - 1);
}

int osa_sim_init(osa_sim *s, const osa_sim_config *cfg, size_t n, const osa_sim_vehicle *veh,
                 osa_controller *ctrl, double *state, double *u_hold, uint64_t *rng, uint64_t seed)
{
    size_t i;
    int k;
    if (!s || !cfg || !veh || !state || !u_hold || !rng) return OSA_SIM_E_NULL;
    if (n < 1) return OSA_SIM_E_N;
    if (!(cfg->dt_plant > 0.0) || !is_fin(cfg->dt_plant)) return OSA_SIM_E_DT;
    if (cfg->plant_steps_per_tick < 1) return OSA_SIM_E_STEPS;
    if (cfg->plant != OSA_PLANT_PAPER && cfg->plant != OSA_PLANT_RIGID) return OSA_SIM_E_CONFIG;
    if (cfg->wind != OSA_WIND_NONE && cfg->wind != OSA_WIND_PAPER && cfg->wind != OSA_WIND_GUST &&
        cfg->wind != OSA_WIND_TURBULENCE)
        return OSA_SIM_E_CONFIG;
    if (cfg->wind == OSA_WIND_GUST) {
        const osa_sim_wind_params *w = &cfg->wind_params;
        if (!is_fin(w->gust_start) || !(w->gust_duration > 0.0) || !is_fin(w->gust_duration))
            return OSA_SIM_E_WIND;
        for (k = 0; k < 3; k++)
            if (!is_fin(w->gust_amplitude[k])) return OSA_SIM_E_WIND;
    }
    if (cfg->wind == OSA_WIND_TURBULENCE) {
        const osa_sim_wind_params *w = &cfg->wind_params;
        if (!(w->turb_tau > 0.0) || !is_fin(w->turb_tau)) return OSA_SIM_E_WIND;
        for (k = 0; k < 3; k++)
            if (!(w->turb_sigma[k] >= 0.0) || !is_fin(w->turb_sigma[k])) return OSA_SIM_E_WIND;
    }
    for (k = 0; k < 12; k++)
        if (!(cfg->noise_sigma[k] >= 0.0) || !is_fin(cfg->noise_sigma[k])) return OSA_SIM_E_CONFIG;
    if (!sensing_ok(cfg)) return OSA_SIM_E_CONFIG;
    if (cfg->threads < 0 || cfg->threads > OSA_SIM_MAX_THREADS) return OSA_SIM_E_CONFIG;
    if (cfg->path != OSA_SIM_PATH_VECTOR && cfg->path != OSA_SIM_PATH_SCALAR)
        return OSA_SIM_E_CONFIG;
    if (cfg->n_setpoints < 1 || !cfg->setpoint_time || !cfg->setpoint_value)
        return OSA_SIM_E_SETPOINTS;
    for (k = 0; k < cfg->n_setpoints; k++) {
        int j;
        if (!is_fin(cfg->setpoint_time[k])) return OSA_SIM_E_SETPOINTS;
        if (k > 0 && cfg->setpoint_time[k] < cfg->setpoint_time[k - 1]) return OSA_SIM_E_SETPOINTS;
        for (j = 0; j < 4; j++)
            if (!is_fin(cfg->setpoint_value[4 * k + j])) return OSA_SIM_E_SETPOINTS;
    }
    for (i = 0; i < n; i++)
        if (!vehicle_ok(&veh[i], cfg->plant)) return OSA_SIM_E_VEHICLE;

    s->cfg = *cfg;
    s->n = n;
    s->t = 0.0;
    s->tick = 0;
    s->veh = veh;
    s->ctrl = ctrl;
    s->state = state;
    s->u_hold = u_hold;
    s->rng = rng;
    s->control = 0;
    s->control_ctx = 0;
    s->seed = seed;
    s->wind_state = 0;
    s->wind_rng = 0;
    s->metrics = 0;
    s->faults = 0;
    s->est = 0;
    s->sensors = 0;
    s->imu_steps = steps_per_sample(cfg->sensing_params.imu_rate, cfg->dt_plant);
    s->position_steps = steps_per_sample(cfg->sensing_params.position_rate, cfg->dt_plant);
    for (i = 0; i < n; i++) {
        double x[OSA_SIM_NSTATE], U[4];
        osa_real pos[3];
        osa_plant_init_state(cfg->plant, &veh[i], cfg->ground, x, U);
        for (k = 0; k < OSA_SIM_NSTATE; k++) state[(size_t)k * n + i] = x[k];
        for (k = 0; k < 4; k++) u_hold[(size_t)k * n + i] = U[k];
        osa_sim_rng_seed(rng + 4 * i, seed, (uint64_t)i);
        for (k = 0; k < 3; k++) pos[k] = (osa_real)veh[i].initial_pos[k];
        if (ctrl) osa_reset(&ctrl[i], pos, (osa_real)veh[i].initial_yaw);
    }
    return 0;
}

void osa_sim_set_controller(osa_sim *s, osa_sim_control_fn fn, void *ctx)
{
    if (!s) return;
    s->control = fn;
    s->control_ctx = ctx;
}

unsigned osa_sim_control_osa(void *ctx, size_t vehicle, const osa_measurement *m,
                             const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    return osa_update((osa_controller *)ctx + vehicle, m, sp, dt, out);
}

void osa_sim_set_osa_controllers(osa_sim *s, osa_controller *ctrl)
{
    osa_sim_set_controller(s, osa_sim_control_osa, ctrl);
}

/* Turbulence streams use indices with the top bit set: never a vehicle's noise stream. */
#define WIND_STREAM_TAG 0x8000000000000000ull

/* Vehicle i's turbulence stream from (seed, index | tag), and its stationary start. */
static void seed_wind(osa_sim *s, size_t i, uint64_t seed, uint64_t index)
{
    double F[3] = { 0.0, 0.0, 0.0 };
    int k;
    osa_sim_rng_seed(s->wind_rng + 4 * i, seed, index | WIND_STREAM_TAG);
    if (s->cfg.wind == OSA_WIND_TURBULENCE)
        osa_sim_turbulence_init(&s->cfg.wind_params, s->wind_rng + 4 * i, F);
    for (k = 0; k < 3; k++) s->wind_state[(size_t)k * s->n + i] = F[k];
}

int osa_sim_set_wind_buffers(osa_sim *s, double *wind_state, uint64_t *wind_rng)
{
    size_t i;
    if (!s || !wind_state || !wind_rng) return OSA_SIM_E_NULL;
    s->wind_state = wind_state;
    s->wind_rng = wind_rng;
    for (i = 0; i < s->n; i++) seed_wind(s, i, s->seed, (uint64_t)i);
    return 0;
}

int osa_sim_set_sensor_buffers(osa_sim *s, osa_sim_sensors *sensors)
{
    static const double rest[3] = { 0.0, 0.0, 0.0 };
    size_t i;
    if (!s || !sensors) return OSA_SIM_E_NULL;
    s->sensors = sensors;
    for (i = 0; i < s->n; i++) osa_sim_sensors_reset(&sensors[i], s->seed, (uint64_t)i, rest);
    return 0;
}

int osa_sim_seed_vehicle(osa_sim *s, size_t i, uint64_t seed)
{
    static const double rest[3] = { 0.0, 0.0, 0.0 };
    if (!s || !s->rng) return OSA_SIM_E_NULL;
    if (i >= s->n) return OSA_SIM_E_N;
    osa_sim_rng_seed(s->rng + 4 * i, seed, 0);
    if (s->wind_state && s->wind_rng) seed_wind(s, i, seed, 0);
    if (s->sensors) osa_sim_sensors_reset(&s->sensors[i], seed, 0, rest);
    return 0;
}

int osa_sim_set_metrics(osa_sim *s, osa_run_metrics *m, const osa_run_metrics_settings *settings)
{
    size_t i;
    if (!s) return OSA_SIM_E_NULL;
    if (m && !settings) return OSA_SIM_E_NULL;
    s->metrics = m;
    /* every lane, the last block's spare ones too (as its last vehicle): a block's tick
     * reads them, and reads only finite numbers */
    for (i = 0; m && i < osa_run_metrics_blocks(s->n) * OSA_SIM_LANES; i++) {
        const osa_sim_vehicle *v = &s->veh[i < s->n ? i : s->n - 1];
        osa_run_metrics_init(&m[i / OSA_SIM_LANES], (int)(i % OSA_SIM_LANES), settings,
                             s->cfg.n_setpoints, s->cfg.setpoint_time, s->cfg.setpoint_value,
                             v->payload, v->payload_release_time, v->omega_max);
    }
    return 0;
}

int osa_sim_set_fault_buffer(osa_sim *s, osa_sim_fault *faults)
{
    size_t i;
    if (!s || !faults) return OSA_SIM_E_NULL;
    s->faults = faults;
    for (i = 0; i < s->n; i++) {
        faults[i].kind = OSA_SIM_FAULT_NONE;
        faults[i].time = 0.0;
    }
    return 0;
}

/* Where a plant state stands against the envelope of sim.h. */
static osa_sim_fault_kind envelope_check(const double x[OSA_SIM_NSTATE])
{
    int k;
    for (k = 0; k < OSA_SIM_NSTATE; k++)
        if (!is_fin(x[k])) return OSA_SIM_FAULT_NONFINITE;
    for (k = 0; k < 3; k++) {
        if (fabs(x[OSA_S_VX + k]) > OSA_SIM_ENVELOPE_SPEED) return OSA_SIM_FAULT_SPEED;
        if (fabs(x[OSA_S_X + k]) > OSA_SIM_ENVELOPE_POSITION) return OSA_SIM_FAULT_POSITION;
        if (fabs(x[OSA_S_R0 + k]) > OSA_SIM_ENVELOPE_RATE) return OSA_SIM_FAULT_RATE;
    }
    return OSA_SIM_FAULT_NONE;
}

/* Whether every lane of a block's state is inside envelope_check's envelope (one pass of
 * comparisons over the lanes: the common case; a lane outside goes to finish_vehicle). */
OSA_SIM_CLONES static int block_in_envelope(const double x[OSA_SIM_NSTATE][OSA_SIM_LANES])
{
    /* per lane: 0, or NaN if a value is not finite (times 0 it is NaN), plus 1 for each
     * |value| beyond its limit; NaN fails the final test too */
    double out[OSA_SIM_LANES];
    int k, l, inside = 1;
    for (l = 0; l < OSA_SIM_LANES; l++) out[l] = 0.0;
    for (k = 0; k < OSA_SIM_NSTATE; k++)
        for (l = 0; l < OSA_SIM_LANES; l++) out[l] = out[l] + x[k][l] * 0.0;
    for (k = 0; k < 3; k++)
        for (l = 0; l < OSA_SIM_LANES; l++)
            out[l] = out[l] + (fabs(x[OSA_S_VX + k][l]) > OSA_SIM_ENVELOPE_SPEED ? 1.0 : 0.0) +
                     (fabs(x[OSA_S_X + k][l]) > OSA_SIM_ENVELOPE_POSITION ? 1.0 : 0.0) +
                     (fabs(x[OSA_S_R0 + k][l]) > OSA_SIM_ENVELOPE_RATE ? 1.0 : 0.0);
    for (l = 0; l < OSA_SIM_LANES; l++) inside &= out[l] == 0.0;
    return inside;
}

static int all_live(const int live[OSA_SIM_LANES])
{
    int l, all = 1;
    for (l = 0; l < OSA_SIM_LANES; l++) all &= live[l] != 0;
    return all;
}

/* The plant's part of a log row: time, true state (Euler angles e and rates er), rotor
 * speeds, payload weight. */
static void log_state(const osa_sim_vehicle *v, double t, const double x[OSA_SIM_NSTATE],
                      const double e[3], const double er[3], double *row)
{
    int k;
    row[OSA_L_T] = t;
    for (k = 0; k < 3; k++) {
        row[OSA_L_X + k] = x[OSA_S_X + k];
        row[OSA_L_VX + k] = x[OSA_S_VX + k];
        row[OSA_L_PHI + k] = e[k];
        row[OSA_L_PHI_DOT + k] = er[k];
    }
    for (k = 0; k < 4; k++) row[OSA_L_W1 + k] = x[OSA_S_W1 + k];
    row[OSA_L_PAYLOAD] = osa_sim_payload_weight(v, t);
}

/* A stopped vehicle's log row: its frozen state, no command, no references. */
static void log_stopped(const osa_sim *s, size_t i, double t, const double x[OSA_SIM_NSTATE],
                        double *row)
{
    double e[3], er[3];
    int k;
    osa_plant_euler(s->cfg.plant, x, e, er);
    for (k = 0; k < OSA_L_NCOLS; k++) row[k] = 0.0;
    log_state(&s->veh[i], t, x, e, er, row);
}

/* The sensors' measurement, what the controller flew on, the estimator's status. */
static void log_measurements(const osa_measurement *meas, const osa_measurement *m,
                             unsigned est_status, double *row)
{
    int k;
    for (k = 0; k < 3; k++) {
        row[OSA_L_X_MEAS + k] = (double)meas->pos[k];
        row[OSA_L_VX_MEAS + k] = (double)meas->vel[k];
        row[OSA_L_PHI_MEAS + k] = (double)meas->euler[k];
        row[OSA_L_PHI_DOT_MEAS + k] = (double)meas->euler_rate[k];
        row[OSA_L_X_HAT + k] = (double)m->pos[k];
        row[OSA_L_VX_HAT + k] = (double)m->vel[k];
        row[OSA_L_PHI_HAT + k] = (double)m->euler[k];
        row[OSA_L_PHI_DOT_HAT + k] = (double)m->euler_rate[k];
        row[OSA_L_FX_HAT + k] = (double)m->force_ext[k];
    }
    row[OSA_L_EST_STATUS] = (double)est_status;
}

/* max_i distance of the signed rotor speed sgn(w_i) sqrt|w_i| needed by U
 * (w = A^-1 U of the TRUE vehicle) from [omega_min, omega_max]; 0 inside.
 * A command needing w_i < 0 is sqrt|w_i| + omega_min below the range. */
double osa_sim_rotor_excess(const osa_sim_vehicle *v, const double U[4])
{
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    return osa_sim_rotor_excess_m(v, &mx, U);
}

/* The excess of lanes [0, lanes) of a block whose vehicles share the inverse mixer mx, with
 * finite commands U[k][l] and limits omega_min[l], omega_max[l]: the definition above, as
 * one vector loop (selects, the root exact in IEEE arithmetic, so every lane gets the bits
 * of a one-lane call). w_i is osa_sim_mixer_apply's, term by term. A vehicle without a
 * rotor limit (omega_max not finite and positive: the paper plant) has excess 0. */
OSA_SIM_CLONES static void rotor_excess_lanes(const osa_sim_mixer *restrict mx,
                                              const double (*restrict U)[OSA_SIM_LANES],
                                              const double *restrict omega_min,
                                              const double *restrict omega_max,
                                              double *restrict excess, int lanes)
{
    const double (*Ni)[4] = mx->N_inv;
    int l, i;
    for (l = 0; l < lanes; l++) {
        const double u0 = U[0][l] / mx->thrust_factor, u1 = U[1][l] / mx->thrust_factor;
        const double u2 = U[2][l] / mx->thrust_factor, u3 = U[3][l] / mx->drag_factor;
        const double limited = omega_max[l] > 0.0 && omega_max[l] <= DBL_MAX ? 1.0 : 0.0;
        double worst = 0.0;
        for (i = 0; i < 4; i++) {
            const double w = Ni[i][0] * u0 + Ni[i][3] * u3 + Ni[i][1] * u1 + Ni[i][2] * u2;
            const double root = sqrt(fabs(w)), o = w >= 0.0 ? root : -root;
            const double above = o - omega_max[l], below = omega_min[l] - o;
            const double e = above > below ? above : below;
            worst = e > worst ? e : worst;
        }
        excess[l] = limited != 0.0 ? worst : 0.0;
    }
}

double osa_sim_rotor_excess_m(const osa_sim_vehicle *v, const osa_sim_mixer *mx, const double U[4])
{
    double Ul[4][OSA_SIM_LANES], excess;
    int k;
    for (k = 0; k < 4; k++) {
        if (!is_fin(U[k])) return is_fin(v->omega_max) && v->omega_max > 0.0 ? INFINITY : 0.0;
        Ul[k][0] = U[k];
    }
    rotor_excess_lanes(mx, (const double (*)[OSA_SIM_LANES])Ul, &v->omega_min, &v->omega_max,
                       &excess, 1);
    return excess;
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* Setpoint k holds for t >= setpoint_time[k]; before the first time, k = 0. */
static const double *setpoint_at(const osa_sim_config *cfg, double t)
{
    int k = 0;
    while (k + 1 < cfg->n_setpoints && t >= cfg->setpoint_time[k + 1]) k++;
    return cfg->setpoint_value + 4 * k;
}

/* Whether a and b have the same inverse mixer (rotor table, l, alpha, beta):
 * the vehicles of a batch usually do, so it is derived once per run call. */
static int same_mixer(const osa_sim_vehicle *a, const osa_sim_vehicle *b)
{
    int k;
    if (a == b) return 1;
    if (a->arm_length != b->arm_length || a->thrust_factor != b->thrust_factor ||
        a->drag_factor != b->drag_factor)
        return 0;
    for (k = 0; k < OSA_N_ROTORS; k++)
        if (a->rotor[k].x != b->rotor[k].x || a->rotor[k].y != b->rotor[k].y ||
            a->rotor[k].spin != b->rotor[k].spin)
            return 0;
    return 1;
}

/* --- the run loop -------------------------------------------------------------------
 * Vehicles are independent, so the loop runs slice by slice: each thread takes a slice of
 * whole blocks of OSA_SIM_LANES vehicles and runs all n_ticks ticks on it, with no
 * synchronisation. Per tick and vehicle: measurement (measure_vehicle) -> controller ->
 * log row and metrics -> the plant steps of the tick -> envelope check. The vector path does
 * the noise draws and the paper plant's steps for a whole block at once; the rest (and the
 * rigid plant) runs lane by lane, the same code as the scalar path. */

/* Vehicles that fly all the ticks of a call together before the next ones: their
 * controllers (1.4 kB each), states and noise streams stay in the core's cache over the
 * ticks instead of streaming from memory at every tick (a multiple of OSA_SIM_LANES). */
#define GROUP_VEHICLES 64
#define GROUP_BLOCKS   (GROUP_VEHICLES / OSA_SIM_LANES)

/* What a thread works on: vehicles [begin, end) for n_ticks ticks from tick0. */
typedef struct {
    osa_sim *s;
    long n_ticks, tick0; /* ticks of this call, from tick0 (osa_sim.tick at the call) */
    double *rows, *control_ns;
    size_t begin, end;
    int rc;
    /* the inverse mixer of the vehicle mx_of, reused while the next ones share it */
    osa_sim_mixer mx;
    const osa_sim_vehicle *mx_of;
    int one_mixer;    /* every vehicle of the slice has mx_of's (run_slice checks once per call) */
    int one_body;     /* and the same body (same_body), likewise */
    int block_excess; /* the metrics' rotor excess comes from the block (vector_block_tick) */
    /* the paper plant's per-vehicle constants of body_of (paper_lane), likewise */
    double inv_mass, payload_acc, coupling[3], jr_ix, jr_iy, l_ix, l_iy, inv_iz, eps_ix, eps_iy;
    const osa_sim_vehicle *body_of;
    /* exp(-dt/2 tau), exp(-dt/tau) of the motor lag tau = decay_tau (rigid_lane) */
    double decay_tau, decay_half, decay;
    /* the OSA controllers of the group's full blocks, held as osa_blocks over the group's
     * ticks (run_slice); resident[k]: block k of the group holds its vehicles' controllers */
    osa_block *blocks;
    int resident[GROUP_BLOCKS];
    size_t group0; /* the first vehicle of the group being flown */
} slice;

static const osa_sim_mixer *mixer_of(slice *c, const osa_sim_vehicle *v)
{
    if (c->one_mixer) return &c->mx;
    if (!c->mx_of || !same_mixer(c->mx_of, v)) {
        osa_sim_mixer_init(&c->mx, v);
        c->mx_of = v;
    }
    return &c->mx;
}

/* Whether the measurement noise draws anything: at sigma = 0 everywhere the 12 normals
 * would be multiplied by 0, and the stream is the measurement noise's alone; the sensors
 * of "imu+position" draw from their own streams (sensing.c). */
static int noise_on(const osa_sim_config *cfg)
{
    int k;
    if (cfg->sensing != OSA_SENSING_PAPER) return 0;
    for (k = 0; k < 12; k++)
        if (cfg->noise_sigma[k] != 0.0) return 1;
    return 0;
}

/* Vehicle i's measurement at the tick (model.md §1c). "paper": the true position,
 * velocity, Euler angles and rates plus white noise sigma_k z_k (z: 12 standard normals,
 * or NULL at zero noise); "imu+position": the sensors' latest samples (sensing.c).
 * e, er: the true Euler angles and rates. */
static void measure_vehicle(const osa_sim *s, size_t i, const double x[OSA_SIM_NSTATE],
                            const double *z, osa_measurement *m, double e[3], double er[3])
{
    const double *sig = s->cfg.noise_sigma;
    int k;
    osa_plant_euler(s->cfg.plant, x, e, er);
    if (s->cfg.sensing == OSA_SENSING_IMU_POSITION) {
        osa_sim_sensors_measurement(&s->sensors[i], m);
        return;
    }
    for (k = 0; k < 3; k++) {
        m->pos[k] = (osa_real)(z ? x[OSA_S_X + k] + sig[k] * z[k] : x[OSA_S_X + k]);
        m->vel[k] = (osa_real)(z ? x[OSA_S_VX + k] + sig[3 + k] * z[3 + k] : x[OSA_S_VX + k]);
        m->euler[k] = (osa_real)(z ? e[k] + sig[6 + k] * z[6 + k] : e[k]);
        m->euler_rate[k] = (osa_real)(z ? er[k] + sig[9 + k] * z[9 + k] : er[k]);
        m->force_ext[k] = m->torque_ext[k] = (osa_real)0; /* sensors see no force */
    }
}

/* A vehicle's controller tick computed ahead of control_vehicle, by the batched OSA tick
 * of a block (batched_control): the sensors' measurement, the controller's input and its
 * output. */
typedef struct {
    osa_measurement meas, m;
    double e[3], er[3]; /* the true Euler angles and rates */
    unsigned est_status;
    osa_output out;
} vehicle_control;

/* One vehicle's controller tick at time t of tick tk (of this call): controller, log row,
 * metrics; U receives the command and u_hold keeps it. given: the tick's measurement and
 * command already computed (batched_control), or NULL to measure and run the controller
 * here. Returns 0, 1 if the vehicle is stopped (a non-finite command, recorded), or
 * OSA_SIM_E_FAULT. */
static int control_vehicle(slice *c, size_t i, long tk, double t, const double *sp,
                           const double x[OSA_SIM_NSTATE], const double *z,
                           const osa_sim_wind_ctx *wind, const vehicle_control *given, double U[4],
                           osa_run_metrics_sample *sample)
{
    osa_sim *s = c->s;
    const size_t n = s->n;
    const osa_sim_vehicle *v = &s->veh[i];
    const double period = (double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant;
    double e[3], er[3], t0 = 0.0, excess = 0.0;
    osa_measurement meas, m; /* the sensors', and what the controller gets */
    osa_setpoint spt;
    osa_output out;
    unsigned status, est_status;
    int k;

    if (given) {
        meas = given->meas;
        m = given->m;
        for (k = 0; k < 3; k++) {
            e[k] = given->e[k];
            er[k] = given->er[k];
        }
        est_status = given->est_status;
        out = given->out;
        status = out.status;
    } else {
        measure_vehicle(s, i, x, z, &meas, e, er);
        est_status = osa_sim_estimate_vehicle(s, i, &meas, &m);
        for (k = 0; k < 3; k++) spt.pos[k] = (osa_real)sp[k];
        spt.yaw = (osa_real)sp[3];
        if (c->control_ns) t0 = now_ns();
        if (s->control) {
            memset(&out, 0, sizeof out);
            status = s->control(s->control_ctx, i, &m, &spt, (osa_real)period, &out);
        } else {
            status = osa_update(&s->ctrl[i], &m, &spt, (osa_real)period, &out);
        }
        if (c->control_ns) c->control_ns[(size_t)tk * n + i] = now_ns() - t0;
    }
    for (k = 0; k < 4; k++) U[k] = (double)out.U[k];
    if (!(is_fin(U[0]) && is_fin(U[1]) && is_fin(U[2]) && is_fin(U[3]))) {
        if (!s->faults) return OSA_SIM_E_FAULT;
        s->faults[i].kind = OSA_SIM_FAULT_COMMAND;
        s->faults[i].time = t;
        if (c->rows) log_stopped(s, i, t, x, c->rows + ((size_t)tk * n + i) * OSA_L_NCOLS);
        return 1;
    }
    if (c->rows || (s->metrics && !c->block_excess))
        excess = osa_sim_rotor_excess_m(v, mixer_of(c, v), U);
    if (s->metrics) { /* the tick's samples; the block's metrics tick takes them */
        const int l = (int)(i % OSA_SIM_LANES);
        for (k = 0; k < 3; k++) {
            sample->pos[k][l] = x[OSA_S_X + k];
            sample->euler[k][l] = e[k];
            sample->ref_pos[k][l] = (double)out.ref_pos[k];
            sample->ref_euler[k][l] = (double)out.ref_euler[k];
        }
        for (k = 0; k < 4; k++) sample->U[k][l] = U[k];
        sample->rotor_excess[l] = excess;
    }
    if (c->rows) {
        double *row = c->rows + ((size_t)tk * n + i) * OSA_L_NCOLS;
        double F[3];
        osa_sim_wind_ctx_force(wind, t, F);
        log_state(v, t, x, e, er, row);
        for (k = 0; k < 3; k++) {
            row[OSA_L_X_REF + k] = (double)out.ref_pos[k];
            row[OSA_L_PHI_REF + k] = (double)out.ref_euler[k];
            row[OSA_L_FX + k] = F[k] * v->wind_scale;
        }
        for (k = 0; k < 4; k++) {
            row[OSA_L_U1 + k] = U[k];
            row[OSA_L_U1_FREE + k] = (double)out.U_free[k];
        }
        row[OSA_L_E_Z0] = (double)out.e_z0;
        row[OSA_L_STATUS] = (double)status;
        row[OSA_L_ROTOR_EXCESS] = excess;
        log_measurements(&meas, &m, est_status, row);
        for (k = 0; k < 3; k++) {
            row[OSA_L_GYRO_X + k] = s->sensors ? s->sensors[i].gyro[k] : 0.0;
            row[OSA_L_ACC_X + k] = s->sensors ? s->sensors[i].accel[k] : 0.0;
        }
    }
    for (k = 0; k < 4; k++) s->u_hold[(size_t)k * n + i] = U[k];
    return 0;
}

/* The wind a vehicle's plant steps see this tick (turbulence: its held force). */
static osa_sim_wind_ctx wind_of(const osa_sim *s, size_t i)
{
    osa_sim_wind_ctx w;
    int k;
    w.kind = s->cfg.wind;
    w.p = &s->cfg.wind_params;
    for (k = 0; k < 3; k++)
        w.held[k] = s->cfg.wind == OSA_WIND_TURBULENCE ? s->wind_state[(size_t)k * s->n + i] : 0.0;
    return w;
}

/* The end of a vehicle's tick: the state x after its plant steps goes back into the
 * batch, or, outside the envelope, the vehicle stops at its state of the tick's start.
 * Returns 0 or OSA_SIM_E_FAULT. */
static int finish_vehicle(osa_sim *s, size_t i, double t_end, const double x[OSA_SIM_NSTATE],
                          const osa_sim_wind_ctx *wind)
{
    const osa_sim_fault_kind fault = envelope_check(x);
    int k;
    if (fault != OSA_SIM_FAULT_NONE) {
        if (!s->faults) return OSA_SIM_E_FAULT;
        s->faults[i].kind = fault;
        s->faults[i].time = t_end;
        return 0;
    }
    if (s->cfg.wind == OSA_WIND_TURBULENCE)
        for (k = 0; k < 3; k++) s->wind_state[(size_t)k * s->n + i] = wind->held[k];
    for (k = 0; k < OSA_SIM_NSTATE; k++) s->state[(size_t)k * s->n + i] = x[k];
    return 0;
}

/* The plant steps of one tick for one vehicle, scalar (libm), from tick index tick. */
static void integrate_vehicle(slice *c, size_t i, long tick, const double U[4],
                              osa_sim_wind_ctx *wind, double x[OSA_SIM_NSTATE])
{
    const osa_sim *s = c->s;
    const osa_sim_vehicle *v = &s->veh[i];
    const osa_sim_mixer *mx = mixer_of(c, v);
    const int steps = s->cfg.plant_steps_per_tick;
    const double dtp = s->cfg.dt_plant;
    int j;
    for (j = 0; j < steps; j++) {
        /* from the integer step count: t + j dtp lands below k dtp (a release
         * at 0.035 s acted one step late) */
        const double tj = (double)(tick * steps + j) * dtp;
        if (s->cfg.plant == OSA_PLANT_RIGID)
            osa_plant_rigid_step_w(v, mx, wind, s->cfg.ground, tj, dtp, U, x);
        else
            osa_plant_paper_step_w(v, mx, wind, s->cfg.ground, tj, dtp, U, x);
        if (s->cfg.wind == OSA_WIND_TURBULENCE)
            osa_sim_turbulence_step(&s->cfg.wind_params, dtp, s->wind_rng + 4 * i, wind->held);
        if (s->sensors) /* the sensors' samples of this step, and the filters' */
            osa_sim_sense_vehicle(c->s, i, tick * steps + j + 1, x);
    }
}

/* The scalar path: one vehicle after the other, as the simulator always ran. */
static int scalar_tick(slice *c, size_t begin, size_t end, long tk, long tick, double t,
                       const double *sp, int noisy)
{
    osa_sim *s = c->s;
    const size_t n = s->n;
    const double period = (double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant;
    size_t i;
    for (i = begin; i < end; i++) {
        double x[OSA_SIM_NSTATE], z[12], U[4];
        osa_sim_wind_ctx wind;
        osa_run_metrics_sample sample;
        int k, rc;
        for (k = 0; k < OSA_SIM_NSTATE; k++) x[k] = s->state[(size_t)k * n + i];
        if (s->faults && s->faults[i].kind != OSA_SIM_FAULT_NONE) {
            if (c->rows) log_stopped(s, i, t, x, c->rows + ((size_t)tk * n + i) * OSA_L_NCOLS);
            continue;
        }
        if (noisy)
            for (k = 0; k < 12; k += 2) osa_sim_rng_normal2(s->rng + 4 * i, z + k);
        wind = wind_of(s, i);
        rc = control_vehicle(c, i, tk, t, sp, x, noisy ? z : NULL, &wind, NULL, U, &sample);
        if (rc < 0) return rc;
        if (rc > 0) continue;
        if (s->metrics) {
            const int l = (int)(i % OSA_SIM_LANES);
            osa_run_metrics_tick(&s->metrics[i / OSA_SIM_LANES], &sample, NULL, l, l + 1, t,
                                 period);
        }
        integrate_vehicle(c, i, tick, U, &wind, x);
        rc = finish_vehicle(s, i, t + period, x, &wind);
        if (rc < 0) return rc;
    }
    return 0;
}

/* Whether a and b have the same mass properties, payload and arms (what paper_lane derives). */
static int same_body(const osa_sim_vehicle *a, const osa_sim_vehicle *b)
{
    return a == b || (a->mass == b->mass && a->inertia[0] == b->inertia[0] &&
                      a->inertia[1] == b->inertia[1] && a->inertia[2] == b->inertia[2] &&
                      a->rotor_inertia == b->rotor_inertia && a->arm_length == b->arm_length &&
                      a->gravity == b->gravity && a->wind_arm == b->wind_arm &&
                      a->payload_kind == b->payload_kind && a->payload == b->payload);
}

/* The paper plant's quotients by M and I of v's body into c, once per run of vehicles
 * sharing them (c->body_of). */
static void paper_body_constants(slice *c, const osa_sim_vehicle *v)
{
    if (!c->body_of || !same_body(c->body_of, v)) {
        const double M = v->mass, Ix = v->inertia[0], Iy = v->inertia[1], Iz = v->inertia[2];
        c->inv_mass = 1.0 / M;
        c->payload_acc =
            (v->payload_kind == OSA_PAYLOAD_MASS ? v->payload * v->gravity : v->payload) / M;
        c->coupling[0] = (Iy - Iz) / Ix;
        c->coupling[1] = (Iz - Ix) / Iy;
        c->coupling[2] = (Ix - Iy) / Iz;
        c->jr_ix = v->rotor_inertia / Ix;
        c->jr_iy = v->rotor_inertia / Iy;
        c->l_ix = v->arm_length / Ix;
        c->l_iy = v->arm_length / Iy;
        c->inv_iz = 1.0 / Iz;
        c->eps_ix = v->wind_arm / Ix;
        c->eps_iy = v->wind_arm / Iy;
        c->body_of = v;
    }
}

/* The paper plant's constants and held command of lane l for the block step: the
 * quotients once per body (paper_body_constants), then products only. */
static void paper_lane(slice *c, osa_paper_block *b, int l, const osa_sim_vehicle *v,
                       const double U[4])
{
    double w[4], om = 0.0, Omega_r = 0.0;
    int k;
    paper_body_constants(c, v);
    osa_sim_mixer_apply(mixer_of(c, v), U, w); /* the rotors of osa_plant_paper_step_w */
    for (k = 0; k < 4; k++) {
        om = w[k] > 0.0 ? sqrt(w[k]) : 0.0;
        b->omega[k][l] = om;
        Omega_r += (double)v->rotor[k].spin * om; /* osa_mixer_net_rotor_speed, in double */
    }
    b->thrust_acc[l] = U[0] * c->inv_mass;
    b->inv_mass[l] = c->inv_mass;
    b->gravity[l] = v->gravity;
    b->payload_acc[l] = c->payload_acc;
    b->release_time[l] = v->payload_release_time;
    for (k = 0; k < 3; k++) b->coupling[k][l] = c->coupling[k];
    b->gyro[0][l] = c->jr_ix * Omega_r;
    b->gyro[1][l] = c->jr_iy * Omega_r;
    b->torque_acc[0][l] = c->l_ix * U[1];
    b->torque_acc[1][l] = c->l_iy * U[2];
    b->torque_acc[2][l] = c->inv_iz * U[3];
    b->wind_arm_inertia[0][l] = c->eps_ix;
    b->wind_arm_inertia[1][l] = c->eps_iy;
}

/* paper_lane for all the lanes of a block whose vehicles v[0..OSA_SIM_LANES) share a mixer
 * and a body (slice.one_mixer, one_body), the command U[k][l]: the same arithmetic as loops
 * over the lanes. */
OSA_SIM_CLONES static void paper_lanes(slice *c, osa_paper_block *restrict b,
                                       const osa_sim_vehicle *v, const double U[4][OSA_SIM_LANES])
{
    const osa_sim_mixer *mx = mixer_of(c, v);
    double Ni[4][4], spin[4], tf, df, inv_mass, payload_acc, coupling[3], jr_ix, jr_iy, l_ix, l_iy,
        inv_iz, eps_ix, eps_iy;
    int k, j, l;
    paper_body_constants(c, v);
    for (k = 0; k < 4; k++) {
        spin[k] = (double)v->rotor[k].spin;
        for (j = 0; j < 4; j++) Ni[k][j] = mx->N_inv[k][j];
    }
    tf = mx->thrust_factor; /* divisors, as osa_sim_mixer_apply divides */
    df = mx->drag_factor;
    inv_mass = c->inv_mass;
    payload_acc = c->payload_acc;
    for (k = 0; k < 3; k++) coupling[k] = c->coupling[k];
    jr_ix = c->jr_ix;
    jr_iy = c->jr_iy;
    l_ix = c->l_ix;
    l_iy = c->l_iy;
    inv_iz = c->inv_iz;
    eps_ix = c->eps_ix;
    eps_iy = c->eps_iy;
    for (l = 0; l < OSA_SIM_LANES; l++) {
        /* osa_sim_mixer_apply, the roots, Omega_r in paper_lane's order */
        const double u0 = U[0][l] / tf, u1 = U[1][l] / tf, u2 = U[2][l] / tf, u3 = U[3][l] / df;
        double Omega_r = 0.0;
        for (k = 0; k < 4; k++) {
            const double w = Ni[k][0] * u0 + Ni[k][3] * u3 + Ni[k][1] * u1 + Ni[k][2] * u2;
            const double om = w > 0.0 ? sqrt(w) : 0.0;
            b->omega[k][l] = om;
            Omega_r += spin[k] * om;
        }
        b->thrust_acc[l] = U[0][l] * inv_mass;
        b->inv_mass[l] = inv_mass;
        b->gravity[l] = v->gravity;
        b->payload_acc[l] = payload_acc;
        b->release_time[l] = v[l].payload_release_time; /* not part of same_body */
        for (k = 0; k < 3; k++) b->coupling[k][l] = coupling[k];
        b->gyro[0][l] = jr_ix * Omega_r;
        b->gyro[1][l] = jr_iy * Omega_r;
        b->torque_acc[0][l] = l_ix * U[1][l];
        b->torque_acc[1][l] = l_iy * U[2][l];
        b->torque_acc[2][l] = inv_iz * U[3][l];
        b->wind_arm_inertia[0][l] = eps_ix;
        b->wind_arm_inertia[1][l] = eps_iy;
    }
}

/* The rigid plant's constants and held command of lane l for the block step (the mass
 * properties of plant_rigid.c rigid_props_at, for both payload states). */
static void rigid_lane(slice *c, osa_rigid_block *b, int l, const osa_sim_vehicle *v,
                       const double U[4], double dt)
{
    double om[4];
    int k;
    osa_plant_rigid_rotor_command_m(v, mixer_of(c, v), U, om);
    for (k = 0; k < 4; k++) {
        b->omega_cmd[k][l] = om[k];
        b->rotor_x[k][l] = v->rotor[k].x;
        b->rotor_y[k][l] = v->rotor[k].y;
        b->spin[k][l] = (double)v->rotor[k].spin;
    }
    for (k = 0; k < 2; k++) {
        b->inv_mass[k][l] = 1.0 / v->mass;
        b->J[k][0][l] = v->inertia[0];
        b->J[k][1][l] = v->inertia[1];
        b->J[k][2][l] = v->inertia[2];
    }
    b->cz[l] = 0.0;
    b->weight[l] = 0.0;
    if (v->payload_kind == OSA_PAYLOAD_MASS && v->payload > 0.0) {
        const double mL = v->payload, mt = v->mass + mL, eps = v->payload_arm;
        b->inv_mass[0][l] = 1.0 / mt;
        b->cz[l] = -mL * eps / mt;
        b->J[0][0][l] += v->mass * mL / mt * eps * eps;
        b->J[0][1][l] += v->mass * mL / mt * eps * eps;
    } else if (v->payload_kind == OSA_PAYLOAD_WEIGHT) {
        b->weight[l] = v->payload;
    }
    b->release_time[l] = v->payload_release_time;
    b->gravity[l] = v->gravity;
    b->thrust_factor[l] = v->thrust_factor;
    b->drag_factor[l] = v->drag_factor;
    b->rotor_inertia[l] = v->rotor_inertia;
    b->wind_arm[l] = v->wind_arm;
    b->omega_min[l] = v->omega_min;
    b->omega_max[l] = v->omega_max;
    b->lagged[l] = v->motor_tau > 0.0 ? 1.0 : 0.0;
    if (v->motor_tau != c->decay_tau) { /* (plant_rigid.c rotor_lag_exact) */
        c->decay_tau = v->motor_tau;
        c->decay_half = v->motor_tau > 0.0 ? exp(-0.5 * dt / v->motor_tau) : 0.0;
        c->decay = v->motor_tau > 0.0 ? exp(-dt / v->motor_tau) : 0.0;
    }
    b->decay_half[l] = c->decay_half;
    b->decay[l] = c->decay;
}

/* A full block's row of OSA_SIM_LANES doubles, copied as a lane loop: full-width vector
 * moves (GCC expands a memcpy of 64 bytes as 16-byte moves). */
static inline void copy_row(double *restrict to, const double *restrict from)
{
    int l;
    for (l = 0; l < OSA_SIM_LANES; l++) to[l] = from[l];
}

/* Copies lane `from` of every row of a block into lane `to` (a stopped vehicle's lane
 * flies a copy, so that the block holds no garbage; its result is dropped). */
static void copy_lane(double *rows, int n_rows, int from, int to) /* rows[k][OSA_SIM_LANES] */
{
    int k;
    for (k = 0; k < n_rows; k++) rows[k * OSA_SIM_LANES + to] = rows[k * OSA_SIM_LANES + from];
}

static void clear_sample_lane(osa_run_metrics_sample *x, int l)
{
    int k;
    for (k = 0; k < 3; k++)
        x->pos[k][l] = x->euler[k][l] = x->ref_pos[k][l] = x->ref_euler[k][l] = 0.0;
    for (k = 0; k < 4; k++) x->U[k][l] = 0.0;
    x->rotor_excess[l] = 0.0;
}

/* One turbulence step of dt for the live lanes of the block at i0 (their held forces in
 * wind[l].held, their streams in s->wind_rng). */
static void turbulence_block_step(osa_sim *s, size_t i0, const int *live, int lanes, double dt,
                                  osa_sim_wind_ctx *wind)
{
    uint64_t st[4][OSA_SIM_LANES];
    double F[3][OSA_SIM_LANES];
    int l, k;
    for (l = 0; l < lanes; l++) {
        for (k = 0; k < 4; k++) st[k][l] = s->wind_rng[4 * (i0 + (size_t)l) + (size_t)k];
        for (k = 0; k < 3; k++) F[k][l] = wind[l].held[k];
    }
    osa_sim_turbulence_step_block(&s->cfg.wind_params, dt, st, F, lanes);
    for (l = 0; l < lanes; l++)
        if (live[l]) { /* a stopped vehicle's stream and force stay as they were */
            for (k = 0; k < 4; k++) s->wind_rng[4 * (i0 + (size_t)l) + (size_t)k] = st[k][l];
            for (k = 0; k < 3; k++) wind[l].held[k] = F[k][l];
        }
}

/* The controllers of the batch when they are OSA's (the default, or osa_sim_control_osa
 * installed over an array of them), or NULL for another controller. */
static osa_controller *osa_controllers(const osa_sim *s)
{
    if (!s->control) return s->ctrl;
    return s->control == osa_sim_control_osa ? (osa_controller *)s->control_ctx : NULL;
}

/* The measurements and OSA ticks of a block's flying vehicles (fly[l]) ahead of
 * control_vehicle: the group's resident osa_block, or one osa_update_batch; either gives
 * each vehicle the bits of its own osa_update (osa_batch.h). A timed run gives each vehicle
 * its share of the batch's time. */
static void batched_control(slice *c, size_t i0, int lanes, const int fly[], long tk,
                            const double *sp, const double x[][OSA_SIM_LANES],
                            const double z[][OSA_SIM_LANES], int noisy, osa_controller *ctrl,
                            osa_block *block, vehicle_control vc[])
{
    osa_sim *s = c->s;
    const double period = (double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant;
    osa_controller *lane_ctrl[OSA_SIM_LANES];
    const osa_measurement *m[OSA_SIM_LANES];
    const osa_setpoint *lane_sp[OSA_SIM_LANES];
    osa_output *out[OSA_SIM_LANES];
    osa_setpoint spt;
    double t0 = 0.0;
    int n_fly = 0, l, k;
    for (k = 0; k < 3; k++) spt.pos[k] = (osa_real)sp[k];
    spt.yaw = (osa_real)sp[3];
    for (l = 0; l < lanes; l++) {
        const size_t i = i0 + (size_t)l;
        double xl[OSA_SIM_NSTATE], zl[12];
        if (!fly[l]) continue;
        for (k = 0; k < OSA_SIM_NSTATE; k++) xl[k] = x[k][l];
        for (k = 0; k < 12; k++) zl[k] = z[k][l];
        measure_vehicle(s, i, xl, noisy ? zl : NULL, &vc[l].meas, vc[l].e, vc[l].er);
        vc[l].est_status = osa_sim_estimate_vehicle(s, i, &vc[l].meas, &vc[l].m);
        lane_ctrl[n_fly] = &ctrl[i];
        m[n_fly] = &vc[l].m;
        lane_sp[n_fly] = &spt;
        out[n_fly] = &vc[l].out;
        n_fly++;
    }
    if (c->control_ns) t0 = now_ns();
    if (block) /* every lane flies and is covered: lane l is vehicle i0 + l */
        osa_block_update_structs(block, m, lane_sp, (osa_real)period, out);
    else
        osa_update_batch(lane_ctrl, m, lane_sp, (osa_real)period, out, n_fly);
    if (c->control_ns) {
        const double share = (now_ns() - t0) / (double)(n_fly > 0 ? n_fly : 1);
        for (l = 0; l < lanes; l++)
            if (fly[l]) c->control_ns[(size_t)tk * s->n + i0 + (size_t)l] = share;
    }
}

/* A simulator block is one osa_block (lean_control reads the block's arrays lane for lane). */
typedef char osa_sim_lanes_are_osa_batch_lanes[OSA_SIM_LANES == OSA_BATCH_LANES ? 1 : -1];

/* The controller part of a block's tick without a log, sensors or estimator, when its
 * controllers are a resident osa_block and all its vehicles fly: what batched_control and
 * control_vehicle do lane by lane (measure_vehicle, the block tick, the command's checks,
 * the metrics' samples, the held command, the plant's lane), as loops over the lanes, with
 * the same arithmetic. Returns 0 if the block does not qualify (nothing done), else 1 with
 * *rc = 0 or OSA_SIM_E_FAULT, and live[l] = whether lane l flies on (a vehicle whose
 * command is not finite is recorded stopped).
 * Inlined into each instruction-set build of vector_block_tick (a call would run the
 * baseline build's loops). */
static inline __attribute__((always_inline)) int
lean_control(slice *c, size_t i0, long tk, double t, const double *sp,
             const double x[][OSA_SIM_LANES], const double z[][OSA_SIM_LANES], int noisy,
             osa_sim_wind_ctx wind[], osa_paper_block *b, osa_rigid_block *rb,
             osa_run_metrics_sample *sample, int live[], int *rc)
{
    osa_sim *s = c->s;
    const size_t n = s->n, b_of = (i0 - c->group0) / OSA_SIM_LANES;
    const double *sig = s->cfg.noise_sigma;
    const double period = (double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant;
    const int paper = s->cfg.plant == OSA_PLANT_PAPER;
    osa_block *block;
    osa_block_measurement bm;
    osa_block_output bo;
    const osa_setpoint *sps[OSA_SIM_LANES];
    osa_setpoint spt;
    double e_of[3][OSA_SIM_LANES], er_of[3][OSA_SIM_LANES];
    const double (*e)[OSA_SIM_LANES] = e_of, (*er)[OSA_SIM_LANES] = er_of;
    int l, k;
    (void)tk;
    if (c->rows || c->control_ns || s->sensors || s->est || !c->blocks || !c->resident[b_of] ||
        i0 + OSA_SIM_LANES > n)
        return 0;
    for (l = 0; l < OSA_SIM_LANES; l++)
        if (s->faults && s->faults[i0 + (size_t)l].kind != OSA_SIM_FAULT_NONE) return 0;
    block = &c->blocks[b_of];
    *rc = 0;
    for (k = 0; k < 3; k++) spt.pos[k] = (osa_real)sp[k];
    spt.yaw = (osa_real)sp[3];
    for (l = 0; l < OSA_SIM_LANES; l++) sps[l] = &spt;
    if (paper) { /* the paper plant's state holds the angles and their rates */
        e = &x[OSA_S_A0];
        er = &x[OSA_S_R0];
    } else {
        for (l = 0; l < OSA_SIM_LANES; l++) {
            double xl[OSA_SIM_NSTATE], el[3], erl[3];
            for (k = 0; k < OSA_SIM_NSTATE; k++) xl[k] = x[k][l];
            osa_plant_euler(s->cfg.plant, xl, el, erl);
            for (k = 0; k < 3; k++) {
                e_of[k][l] = el[k];
                er_of[k][l] = erl[k];
            }
        }
    }
    /* measure_vehicle's "paper" measurement */
    for (k = 0; k < 3; k++)
        for (l = 0; l < OSA_SIM_LANES; l++) {
            bm.pos[k][l] =
                (osa_real)(noisy ? x[OSA_S_X + k][l] + sig[k] * z[k][l] : x[OSA_S_X + k][l]);
            bm.vel[k][l] = (osa_real)(noisy ? x[OSA_S_VX + k][l] + sig[3 + k] * z[3 + k][l]
                                            : x[OSA_S_VX + k][l]);
            bm.euler[k][l] = (osa_real)(noisy ? e[k][l] + sig[6 + k] * z[6 + k][l] : e[k][l]);
            bm.euler_rate[k][l] =
                (osa_real)(noisy ? er[k][l] + sig[9 + k] * z[9 + k][l] : er[k][l]);
        }
    osa_block_update(block, &bm, sps, (osa_real)period, &bo);
    double Ul[4][OSA_SIM_LANES]; /* the commands in double (osa_real may be float) */
    int all_finite = 1;
    for (k = 0; k < 4; k++)
        for (l = 0; l < OSA_SIM_LANES; l++) Ul[k][l] = (double)bo.U[k][l];
    for (l = 0; l < OSA_SIM_LANES; l++) { /* U * 0 is 0 exactly when U is finite: vector code */
        live[l] = Ul[0][l] * 0.0 + Ul[1][l] * 0.0 + Ul[2][l] * 0.0 + Ul[3][l] * 0.0 == 0.0;
        all_finite &= live[l];
    }
    if (!all_finite) /* a lane whose U_k is not finite stops (control_vehicle) */
        for (l = 0; l < OSA_SIM_LANES; l++)
            if (!live[l]) {
                if (!s->faults) {
                    *rc = OSA_SIM_E_FAULT;
                    return 1;
                }
                s->faults[i0 + (size_t)l].kind = OSA_SIM_FAULT_COMMAND;
                s->faults[i0 + (size_t)l].time = t;
            }
    for (k = 0; k < 4; k++) /* the held commands */
        if (all_finite)
            copy_row(&s->u_hold[(size_t)k * n + i0], Ul[k]);
        else
            for (l = 0; l < OSA_SIM_LANES; l++)
                if (live[l]) s->u_hold[(size_t)k * n + i0 + (size_t)l] = Ul[k][l];
    if (s->cfg.wind != OSA_WIND_NONE) /* (with none, nothing reads a lane's wind) */
        for (l = 0; l < OSA_SIM_LANES; l++) wind[l] = wind_of(s, i0 + (size_t)l);
    const int lanes_as_one = paper && c->one_mixer && c->one_body && all_finite; /* paper_lanes */
    if (!lanes_as_one || (s->metrics && !c->block_excess))
        for (l = 0; l < OSA_SIM_LANES; l++) {
            const osa_sim_vehicle *v = &s->veh[i0 + (size_t)l];
            double U[4];
            if (!live[l]) continue;
            for (k = 0; k < 4; k++) U[k] = Ul[k][l];
            if (s->metrics && !c->block_excess)
                sample->rotor_excess[l] = osa_sim_rotor_excess_m(v, mixer_of(c, v), U);
            if (lanes_as_one) continue;
            if (paper)
                paper_lane(c, b, l, v, U);
            else
                rigid_lane(c, rb, l, v, U, s->cfg.dt_plant);
        }
    if (s->metrics) { /* control_vehicle's samples (a stopped lane's are cleared after) */
        for (k = 0; k < 3; k++)
            for (l = 0; l < OSA_SIM_LANES; l++) {
                sample->pos[k][l] = x[OSA_S_X + k][l];
                sample->euler[k][l] = e[k][l];
                sample->ref_pos[k][l] = (double)bo.ref_pos[k][l];
                sample->ref_euler[k][l] = (double)bo.ref_euler[k][l];
            }
        memcpy(sample->U, Ul, sizeof sample->U);
    }
    if (lanes_as_one) paper_lanes(c, b, &s->veh[i0], (const double (*)[OSA_SIM_LANES])Ul);
    return 1;
}

/* The vector path for the block of vehicles [i0, i0 + OSA_SIM_LANES) ∩ [0, n), built for
 * each instruction set (its row copies and lane loops are vector code too). */
OSA_SIM_CLONES static int vector_block_tick(slice *c, size_t i0, long tk, long tick, double t,
                                            const double *sp, int noisy)
{
    osa_sim *s = c->s;
    const size_t n = s->n;
    const int steps = s->cfg.plant_steps_per_tick, paper = s->cfg.plant == OSA_PLANT_PAPER;
    const double dtp = s->cfg.dt_plant, period = (double)steps * dtp;
    double x[OSA_SIM_NSTATE][OSA_SIM_LANES], z[12][OSA_SIM_LANES];
    osa_sim_wind_ctx wind[OSA_SIM_LANES];
    osa_paper_block b;
    osa_rigid_block rb;
    osa_run_metrics_sample sample;
    vehicle_control vc[OSA_SIM_LANES];
    osa_controller *const osa = osa_controllers(s);
    const vehicle_control *batch = osa ? vc : NULL; /* the block's batched ticks, if any */
    const int lanes = n - i0 < OSA_SIM_LANES ? (int)(n - i0) : OSA_SIM_LANES;
    int live[OSA_SIM_LANES], first_live = -1, every_lane_live, lanes_done = 0, l, k, j, rc = 0;

    if (lanes == OSA_SIM_LANES) /* a full block: row copies of a constant length */
        for (k = 0; k < OSA_SIM_NSTATE; k++) copy_row(x[k], &s->state[(size_t)k * n + i0]);
    else
        for (k = 0; k < OSA_SIM_NSTATE; k++)
            for (l = 0; l < lanes; l++) x[k][l] = s->state[(size_t)k * n + i0 + (size_t)l];
    if (noisy) {
        uint64_t st[4][OSA_SIM_LANES];
        for (l = 0; l < lanes; l++)
            for (k = 0; k < 4; k++) st[k][l] = s->rng[4 * (i0 + (size_t)l) + (size_t)k];
        osa_sim_rng_normal_block(st, 6, z, lanes);
        for (l = 0; l < lanes; l++)
            for (k = 0; k < 4; k++) s->rng[4 * (i0 + (size_t)l) + (size_t)k] = st[k][l];
    }

    if (osa && lean_control(c, i0, tk, t, sp, x, z, noisy, wind, &b, &rb, &sample, live, &rc)) {
        if (rc < 0) return rc;
        for (l = 0; l < lanes && first_live < 0; l++)
            if (live[l]) first_live = l;
        lanes_done = 1;
    }
    /* per vehicle: measurement, controller, log; OSA's controllers as one batch first, if
     * the block has enough flying vehicles for the batch (osa_batch.h) */
    if (osa && !lanes_done) {
        int fly[OSA_SIM_LANES], n_fly = 0;
        for (l = 0; l < lanes; l++) {
            fly[l] = !(s->faults && s->faults[i0 + (size_t)l].kind != OSA_SIM_FAULT_NONE);
            n_fly += fly[l];
        }
        const size_t b_of = (i0 - c->group0) / OSA_SIM_LANES; /* the block within the group */
        osa_block *block = c->blocks && c->resident[b_of] ? &c->blocks[b_of] : NULL;
        if (block && n_fly < lanes) { /* a vehicle stopped: its block lets go */
            osa_block_store(block);
            c->resident[b_of] = 0;
            block = NULL;
        }
        if (n_fly >= OSA_BATCH_MIN_LANES)
            batched_control(c, i0, lanes, fly, tk, sp, (const double (*)[OSA_SIM_LANES])x,
                            (const double (*)[OSA_SIM_LANES])z, noisy, osa, block, vc);
        else
            batch = NULL;
    }
    for (l = 0; l < lanes && !lanes_done; l++) {
        const size_t i = i0 + (size_t)l;
        double xl[OSA_SIM_NSTATE], zl[12], Ul[4];
        live[l] = 0;
        for (k = 0; k < OSA_SIM_NSTATE; k++) xl[k] = x[k][l];
        if (s->faults && s->faults[i].kind != OSA_SIM_FAULT_NONE) {
            if (c->rows) log_stopped(s, i, t, xl, c->rows + ((size_t)tk * n + i) * OSA_L_NCOLS);
            continue;
        }
        for (k = 0; k < 12; k++) zl[k] = z[k][l];
        wind[l] = wind_of(s, i);
        rc = control_vehicle(c, i, tk, t, sp, xl, noisy ? zl : NULL, &wind[l],
                             batch ? &batch[l] : NULL, Ul, &sample);
        if (rc < 0) return rc;
        if (rc > 0) continue;
        live[l] = 1;
        if (first_live < 0) first_live = l;
        if (paper)
            paper_lane(c, &b, l, &s->veh[i], Ul);
        else
            rigid_lane(c, &rb, l, &s->veh[i], Ul, dtp);
    }
    if (s->metrics) { /* the block's metrics tick, one vector loop (run_metrics.c) */
        for (l = 0; l < lanes; l++)
            if (!live[l]) clear_sample_lane(&sample, l); /* read, and left alone */
        if (c->block_excess) {
            double omega_min[OSA_SIM_LANES], omega_max[OSA_SIM_LANES];
            for (l = 0; l < lanes; l++) {
                omega_min[l] = s->veh[i0 + (size_t)l].omega_min;
                omega_max[l] = s->veh[i0 + (size_t)l].omega_max;
            }
            rotor_excess_lanes(&c->mx, (const double (*)[OSA_SIM_LANES])sample.U, omega_min,
                               omega_max, sample.rotor_excess, lanes);
        }
        osa_run_metrics_tick(&s->metrics[i0 / OSA_SIM_LANES], &sample, live, 0, lanes, t, period);
    }
    if (first_live < 0) return 0;
    every_lane_live = lanes == OSA_SIM_LANES && all_live(live);

    {
        const int windy = s->cfg.wind != OSA_WIND_NONE;
        double F[3][3][OSA_SIM_LANES];
        for (l = 0; l < lanes && !every_lane_live; l++)
            if (!live[l]) {
                copy_lane(&x[0][0], OSA_SIM_NSTATE, first_live, l);
                /* the block structs are arrays of doubles [..][OSA_SIM_LANES] only */
                if (paper)
                    copy_lane(&b.thrust_acc[0], (int)(sizeof b / sizeof(double) / OSA_SIM_LANES),
                              first_live, l);
                else
                    copy_lane(&rb.inv_mass[0][0], (int)(sizeof rb / sizeof(double) / OSA_SIM_LANES),
                              first_live, l);
                if (windy) wind[l] = wind[first_live];
            }
        for (j = 0; j < steps; j++) {
            const double tj = (double)(tick * steps + j) * dtp; /* as integrate_vehicle */
            const double (*Fp)[3][OSA_SIM_LANES] =
                windy ? (const double (*)[3][OSA_SIM_LANES])F : NULL;
            if (windy) {
                /* world force at the stage times t, t + dt/2, t + dt, times wind_scale */
                int g;
                for (g = 0; g < 3; g++) {
                    double Fg[3];
                    const double tg = g == 0 ? tj : g == 1 ? tj + 0.5 * dtp : tj + dtp;
                    if (s->cfg.wind != OSA_WIND_TURBULENCE)
                        osa_sim_wind_ctx_force(&wind[first_live], tg, Fg);
                    for (l = 0; l < lanes; l++) {
                        const size_t i = live[l] ? i0 + (size_t)l : i0 + (size_t)first_live;
                        if (s->cfg.wind == OSA_WIND_TURBULENCE)
                            for (k = 0; k < 3; k++) Fg[k] = wind[l].held[k];
                        for (k = 0; k < 3; k++) F[g][k][l] = Fg[k] * s->veh[i].wind_scale;
                    }
                }
            }
            if (paper)
                osa_plant_paper_block_step(&b, Fp, s->cfg.ground, tj, dtp, x, lanes);
            else
                osa_plant_rigid_block_step(&rb, Fp, s->cfg.ground, tj, dtp, x, lanes);
            if (s->cfg.wind == OSA_WIND_TURBULENCE) /* the lanes' filters, one vector step */
                turbulence_block_step(s, i0, live, lanes, dtp, wind);
            if (s->sensors) /* the sensors' samples of this step, and the filters' */
                for (l = 0; l < lanes; l++)
                    if (live[l]) {
                        double xl[OSA_SIM_NSTATE];
                        for (k = 0; k < OSA_SIM_NSTATE; k++) xl[k] = x[k][l];
                        osa_sim_sense_vehicle(s, i0 + (size_t)l, tick * steps + j + 1, xl);
                    }
        }
    }

    if (every_lane_live && block_in_envelope((const double (*)[OSA_SIM_LANES])x)) {
        /* finish_vehicle of every lane, as row copies */
        for (k = 0; k < OSA_SIM_NSTATE; k++) copy_row(&s->state[(size_t)k * n + i0], x[k]);
        if (s->cfg.wind == OSA_WIND_TURBULENCE)
            for (l = 0; l < lanes; l++)
                for (k = 0; k < 3; k++)
                    s->wind_state[(size_t)k * n + i0 + (size_t)l] = wind[l].held[k];
        return 0;
    }
    for (l = 0; l < lanes; l++) {
        const size_t i = i0 + (size_t)l;
        double xl[OSA_SIM_NSTATE];
        if (!live[l]) continue;
        for (k = 0; k < OSA_SIM_NSTATE; k++) xl[k] = x[k][l];
        rc = finish_vehicle(s, i, t + period, xl, &wind[l]);
        if (rc < 0) return rc;
    }
    return 0;
}

/* Whether an installed controller (a callback) drives the vehicles: it runs on one thread,
 * tick by tick over the whole batch, and may read s->t and s->tick as the tick's. */
static int callback_controlled(const osa_sim *s)
{
    return s->control && s->control != osa_sim_control_osa;
}

/* The vector path with OSA's controllers: each block of the group [g0, g1) (the last one
 * maybe short, if it has OSA_BATCH_MIN_LANES lanes) whose vehicles all fly and are covered
 * (osa_batch_covers) holds their controllers as an osa_block for the group's ticks. */
static void hold_blocks(slice *c, size_t g0, size_t g1)
{
    osa_sim *s = c->s;
    osa_controller *const osa = osa_controllers(s);
    size_t b;
    for (b = 0; b < GROUP_BLOCKS; b++) c->resident[b] = 0;
    if (!c->blocks || !osa || s->cfg.path == OSA_SIM_PATH_SCALAR) return;
    for (b = 0; g0 + b * OSA_SIM_LANES < g1; b++) {
        const size_t first = g0 + b * OSA_SIM_LANES;
        const int lanes = g1 - first < OSA_SIM_LANES ? (int)(g1 - first) : OSA_SIM_LANES;
        osa_controller *lane[OSA_SIM_LANES];
        int l, ok = 1;
        for (l = 0; l < lanes; l++) {
            const size_t i = g0 + b * OSA_SIM_LANES + (size_t)l;
            lane[l] = &osa[i];
            ok &= osa_batch_covers(&osa[i]) &&
                  !(s->faults && s->faults[i].kind != OSA_SIM_FAULT_NONE);
        }
        if (!ok || lanes < OSA_BATCH_MIN_LANES) continue; /* fewer: osa_update (osa_batch.h) */
        osa_block_load(&c->blocks[b], lane, lanes);
        c->resident[b] = 1;
    }
}

/* The group's blocks give their state back to the controllers. */
static void release_blocks(slice *c)
{
    int b;
    for (b = 0; b < GROUP_BLOCKS; b++)
        if (c->resident[b]) {
            osa_block_store(&c->blocks[b]);
            c->resident[b] = 0;
        }
}

static void *run_slice(void *arg)
{
    slice *c = (slice *)arg;
    osa_sim *s = c->s;
    const double period = (double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant;
    const int noisy = noise_on(&s->cfg), per_tick = callback_controlled(s);
    osa_block blocks[GROUP_BLOCKS]; /* 10 kB each, on the thread's stack */
    const size_t group = per_tick ? c->end - c->begin : GROUP_VEHICLES;
    size_t g0;
    c->rc = 0;
    c->blocks = per_tick ? NULL : blocks; /* a callback's group is the whole slice */
    /* the vehicles of a campaign's call differ in mass, not in their mixer: one check per
     * call instead of one comparison per vehicle and tick */
    c->one_mixer = 0;
    if (c->begin < c->end) {
        size_t i;
        mixer_of(c, &s->veh[c->begin]);
        for (i = c->begin + 1; i < c->end && same_mixer(c->mx_of, &s->veh[i]); i++);
        c->one_mixer = i == c->end;
        for (i = c->begin + 1; i < c->end && same_body(&s->veh[c->begin], &s->veh[i]); i++);
        c->one_body = i == c->end;
    }
    /* without a log, the metrics' rotor excess of a block is one vector loop */
    c->block_excess = s->cfg.path != OSA_SIM_PATH_SCALAR && s->metrics && c->one_mixer && !c->rows;
    for (g0 = c->begin; g0 < c->end && c->rc == 0; g0 += group) {
        const size_t g1 = g0 + group < c->end ? g0 + group : c->end;
        long tk;
        c->group0 = g0;
        hold_blocks(c, g0, g1);
        for (tk = 0; tk < c->n_ticks && c->rc == 0; tk++) {
            const long tick = c->tick0 + tk;
            const double t = (double)tick * period; /* no drift from repeated addition */
            const double *sp = setpoint_at(&s->cfg, t);
            if (s->cfg.path == OSA_SIM_PATH_SCALAR) {
                c->rc = scalar_tick(c, g0, g1, tk, tick, t, sp, noisy);
            } else {
                size_t i0;
                for (i0 = g0; i0 < g1 && c->rc == 0; i0 += OSA_SIM_LANES)
                    c->rc = vector_block_tick(c, i0, tk, tick, t, sp, noisy);
            }
            if (per_tick && c->rc == 0) { /* the batch is at the next tick */
                s->tick = tick + 1;
                s->t = (double)s->tick * period;
            }
        }
        release_blocks(c);
    }
    return NULL;
}

/* Online cores (the default thread count). */
static int online_cores(void)
{
    long k = sysconf(_SC_NPROCESSORS_ONLN);
    return k < 1 ? 1 : k > OSA_SIM_MAX_THREADS ? OSA_SIM_MAX_THREADS : (int)k;
}

/* Fewer vehicles than this per thread run on fewer threads (a thread costs ~50 us). */
#define MIN_VEHICLES_PER_THREAD 64

static int sim_run(osa_sim *s, long n_ticks, double *rows, double *control_ns)
{
    slice slices[OSA_SIM_MAX_THREADS];
    pthread_t tid[OSA_SIM_MAX_THREADS];
    int started[OSA_SIM_MAX_THREADS];
    size_t blocks, per;
    int threads, k, rc = 0;
    if (!s || !s->state || !s->u_hold || !s->rng || !s->veh) return OSA_SIM_E_NULL;
    if (!s->ctrl && !s->control) return OSA_SIM_E_NULL;
    if (n_ticks < 0) return OSA_SIM_E_TICKS;
    if (s->cfg.wind == OSA_WIND_TURBULENCE && (!s->wind_state || !s->wind_rng))
        return OSA_SIM_E_WIND;
    if (s->cfg.sensing == OSA_SENSING_IMU_POSITION && !s->sensors) return OSA_SIM_E_NULL;

    threads = s->cfg.threads > 0 ? s->cfg.threads : online_cores();
    if (callback_controlled(s)) threads = 1;
    if ((size_t)threads * MIN_VEHICLES_PER_THREAD > s->n)
        threads =
            (int)(s->n / MIN_VEHICLES_PER_THREAD) > 1 ? (int)(s->n / MIN_VEHICLES_PER_THREAD) : 1;
    /* slices of whole blocks */
    blocks = (s->n + OSA_SIM_LANES - 1) / OSA_SIM_LANES;
    per = (blocks + (size_t)threads - 1) / (size_t)threads;
    for (k = 0; k < threads; k++) {
        slice *c = &slices[k];
        memset(c, 0, sizeof *c);
        c->s = s;
        c->n_ticks = n_ticks;
        c->tick0 = s->tick;
        c->rows = rows;
        c->control_ns = control_ns;
        c->begin = (size_t)k * per * OSA_SIM_LANES;
        c->end = (size_t)(k + 1) * per * OSA_SIM_LANES;
        if (c->begin > s->n) c->begin = s->n;
        if (c->end > s->n) c->end = s->n;
        started[k] = k > 0 && pthread_create(&tid[k], NULL, run_slice, c) == 0;
    }
    run_slice(&slices[0]);
    for (k = 1; k < threads; k++) {
        if (started[k])
            pthread_join(tid[k], NULL);
        else
            run_slice(&slices[k]); /* no thread to be had: the same work here */
    }
    for (k = 0; k < threads; k++)
        if (slices[k].rc != 0) rc = slices[k].rc;
    if (rc != 0) return rc;
    s->tick = slices[0].tick0 + n_ticks;
    s->t = (double)s->tick * ((double)s->cfg.plant_steps_per_tick * s->cfg.dt_plant);
    return 0;
}

int osa_sim_run(osa_sim *s, long n_ticks, double *rows) { return sim_run(s, n_ticks, rows, 0); }

int osa_sim_run_timed(osa_sim *s, long n_ticks, double *rows, double *control_ns)
{
    return sim_run(s, n_ticks, rows, control_ns);
}
