/* The N-vehicle loop (model.md §1-§1c): per controller tick, noisy measurement
 * -> controller (osa_update, or the installed osa_sim_control_fn) -> log row
 * (true state) -> zero-order hold of U over plant_steps_per_tick RK4 steps. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime under -std=c99 */
#include <math.h>
#include <string.h>
#include <time.h>
#include "plant.h"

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

int osa_sim_seed_vehicle(osa_sim *s, size_t i, uint64_t seed)
{
    if (!s || !s->rng) return OSA_SIM_E_NULL;
    if (i >= s->n) return OSA_SIM_E_N;
    osa_sim_rng_seed(s->rng + 4 * i, seed, 0);
    if (s->wind_state && s->wind_rng) seed_wind(s, i, seed, 0);
    return 0;
}

int osa_sim_set_metrics(osa_sim *s, osa_run_metrics *m, const osa_run_metrics_settings *settings)
{
    size_t i;
    if (!s) return OSA_SIM_E_NULL;
    if (m && !settings) return OSA_SIM_E_NULL;
    s->metrics = m;
    for (i = 0; m && i < s->n; i++) {
        const osa_sim_vehicle *v = &s->veh[i];
        osa_run_metrics_init(&m[i], settings, s->cfg.n_setpoints, s->cfg.setpoint_time,
                             s->cfg.setpoint_value, v->payload, v->payload_release_time,
                             v->omega_max);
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

/* A stopped vehicle's log row: its frozen state, no command, no references. */
static void log_stopped(const osa_sim *s, size_t i, double t, const double x[OSA_SIM_NSTATE],
                        double *row)
{
    const osa_sim_vehicle *v = &s->veh[i];
    double e[3], er[3];
    int k;
    osa_plant_euler(s->cfg.plant, x, e, er);
    for (k = 0; k < OSA_L_NCOLS; k++) row[k] = 0.0;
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

/* max_i distance of the signed rotor speed sgn(w_i) sqrt|w_i| needed by U
 * (w = A^-1 U of the TRUE vehicle) from [omega_min, omega_max]; 0 inside.
 * A command needing w_i < 0 is sqrt|w_i| + omega_min below the range. */
double osa_sim_rotor_excess(const osa_sim_vehicle *v, const double U[4])
{
    osa_sim_mixer mx;
    osa_sim_mixer_init(&mx, v);
    return osa_sim_rotor_excess_m(v, &mx, U);
}

double osa_sim_rotor_excess_m(const osa_sim_vehicle *v, const osa_sim_mixer *mx, const double U[4])
{
    const double inside_lo = v->omega_min * v->omega_min * (1.0 + 1e-12);
    const double inside_hi = v->omega_max * v->omega_max * (1.0 - 1e-12);
    double w[4], worst = 0.0;
    int k;
    if (!(v->omega_max > 0.0) || !is_fin(v->omega_max)) return 0.0;
    for (k = 0; k < 4; k++)
        if (!is_fin(U[k])) return INFINITY;
    osa_sim_mixer_apply(mx, U, w);
    for (k = 0; k < 4; k++) {
        double o, e = 0.0;
        /* well inside [omega_min^2, omega_max^2] the excess is 0 without a root (the
         * margin keeps every value as the root would give it) */
        if (w[k] > inside_lo && w[k] < inside_hi) continue;
        o = w[k] >= 0.0 ? sqrt(w[k]) : -sqrt(-w[k]);
        if (o > v->omega_max)
            e = o - v->omega_max;
        else if (o < v->omega_min)
            e = v->omega_min - o;
        if (e > worst) worst = e;
    }
    return worst;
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

static int sim_run(osa_sim *s, long n_ticks, double *rows, double *control_ns)
{
    const size_t n = s ? s->n : 0;
    const double dtp = s ? s->cfg.dt_plant : 0.0;
    const int steps = s ? s->cfg.plant_steps_per_tick : 0;
    const double period = (double)steps * dtp;
    const int turbulence = s ? s->cfg.wind == OSA_WIND_TURBULENCE : 0;
    long tk;
    osa_sim_mixer mx;
    const osa_sim_vehicle *mx_of = NULL; /* the vehicle mx was derived from */
    if (!s || !s->state || !s->u_hold || !s->rng || !s->veh) return OSA_SIM_E_NULL;
    if (!s->ctrl && !s->control) return OSA_SIM_E_NULL;
    if (n_ticks < 0) return OSA_SIM_E_TICKS;
    if (turbulence && (!s->wind_state || !s->wind_rng)) return OSA_SIM_E_WIND;

    for (tk = 0; tk < n_ticks; tk++) {
        const double t = s->t;
        const double *sp = setpoint_at(&s->cfg, t);
        size_t i;
        for (i = 0; i < n; i++) {
            const osa_sim_vehicle *v = &s->veh[i];
            double x[OSA_SIM_NSTATE], e[3], er[3], z[12], U[4], t0 = 0.0, excess = 0.0;
            osa_measurement m;
            osa_setpoint spt;
            osa_output out;
            osa_sim_wind_ctx wind;
            osa_sim_fault_kind fault;
            unsigned status;
            int k, j;

            if (!mx_of || !same_mixer(mx_of, v)) {
                osa_sim_mixer_init(&mx, v);
                mx_of = v;
            }
            for (k = 0; k < OSA_SIM_NSTATE; k++) x[k] = s->state[(size_t)k * n + i];
            if (s->faults && s->faults[i].kind != OSA_SIM_FAULT_NONE) {
                if (rows) log_stopped(s, i, t, x, rows + ((size_t)tk * n + i) * OSA_L_NCOLS);
                continue;
            }
            osa_plant_euler(s->cfg.plant, x, e, er);
            for (k = 0; k < 12; k += 2)
                osa_sim_rng_normal2(s->rng + 4 * i, z + k); /* all 12, always */
            for (k = 0; k < 3; k++) {
                m.pos[k] = (osa_real)(x[OSA_S_X + k] + s->cfg.noise_sigma[k] * z[k]);
                m.vel[k] = (osa_real)(x[OSA_S_VX + k] + s->cfg.noise_sigma[3 + k] * z[3 + k]);
                m.euler[k] = (osa_real)(e[k] + s->cfg.noise_sigma[6 + k] * z[6 + k]);
                m.euler_rate[k] = (osa_real)(er[k] + s->cfg.noise_sigma[9 + k] * z[9 + k]);
                m.force_ext[k] = m.torque_ext[k] = (osa_real)0; /* no estimator yet */
                spt.pos[k] = (osa_real)sp[k];
            }
            spt.yaw = (osa_real)sp[3];
            if (control_ns) t0 = now_ns();
            if (s->control) {
                memset(&out, 0, sizeof out);
                status = s->control(s->control_ctx, i, &m, &spt, (osa_real)period, &out);
            } else {
                status = osa_update(&s->ctrl[i], &m, &spt, (osa_real)period, &out);
            }
            if (control_ns) control_ns[(size_t)tk * n + i] = now_ns() - t0;
            for (k = 0; k < 4; k++) U[k] = (double)out.U[k];
            if (!(is_fin(U[0]) && is_fin(U[1]) && is_fin(U[2]) && is_fin(U[3]))) {
                if (!s->faults) return OSA_SIM_E_FAULT;
                s->faults[i].kind = OSA_SIM_FAULT_COMMAND;
                s->faults[i].time = t;
                if (rows) log_stopped(s, i, t, x, rows + ((size_t)tk * n + i) * OSA_L_NCOLS);
                continue;
            }

            wind.kind = s->cfg.wind;
            wind.p = &s->cfg.wind_params;
            for (k = 0; k < 3; k++)
                wind.held[k] = turbulence ? s->wind_state[(size_t)k * n + i] : 0.0;

            if (rows || s->metrics) excess = osa_sim_rotor_excess_m(v, &mx, U);
            if (s->metrics)
                osa_run_metrics_tick(&s->metrics[i], t, period, x + OSA_S_X, e, &out, U, excess);
            if (rows) {
                double *row = rows + ((size_t)tk * n + i) * OSA_L_NCOLS;
                double F[3];
                osa_sim_wind_ctx_force(&wind, t, F);
                row[OSA_L_T] = t;
                for (k = 0; k < 3; k++) {
                    row[OSA_L_X + k] = x[OSA_S_X + k];
                    row[OSA_L_VX + k] = x[OSA_S_VX + k];
                    row[OSA_L_PHI + k] = e[k];
                    row[OSA_L_PHI_DOT + k] = er[k];
                    row[OSA_L_X_REF + k] = (double)out.ref_pos[k];
                    row[OSA_L_PHI_REF + k] = (double)out.ref_euler[k];
                    row[OSA_L_FX + k] = F[k] * v->wind_scale;
                }
                for (k = 0; k < 4; k++) {
                    row[OSA_L_U1 + k] = U[k];
                    row[OSA_L_W1 + k] = x[OSA_S_W1 + k];
                    row[OSA_L_U1_FREE + k] = (double)out.U_free[k];
                }
                row[OSA_L_PAYLOAD] = osa_sim_payload_weight(v, t);
                row[OSA_L_E_Z0] = (double)out.e_z0;
                row[OSA_L_STATUS] = (double)status;
                row[OSA_L_ROTOR_EXCESS] = excess;
            }

            for (k = 0; k < 4; k++) s->u_hold[(size_t)k * n + i] = U[k];
            for (j = 0; j < steps; j++) {
                /* from the integer step count: t + j dtp lands below k dtp (a release
                 * at 0.035 s acted one step late) */
                const double tj = (double)(s->tick * steps + j) * dtp;
                if (s->cfg.plant == OSA_PLANT_RIGID)
                    osa_plant_rigid_step_w(v, &mx, &wind, s->cfg.ground, tj, dtp, U, x);
                else
                    osa_plant_paper_step_w(v, &mx, &wind, s->cfg.ground, tj, dtp, U, x);
                if (turbulence)
                    osa_sim_turbulence_step(&s->cfg.wind_params, dtp, s->wind_rng + 4 * i,
                                            wind.held);
            }
            fault = envelope_check(x);
            if (fault != OSA_SIM_FAULT_NONE) {
                /* the state at the tick's start stays: the last one inside the envelope */
                if (!s->faults) return OSA_SIM_E_FAULT;
                s->faults[i].kind = fault;
                s->faults[i].time = t + period;
                continue;
            }
            if (turbulence)
                for (k = 0; k < 3; k++) s->wind_state[(size_t)k * n + i] = wind.held[k];
            for (k = 0; k < OSA_SIM_NSTATE; k++) s->state[(size_t)k * n + i] = x[k];
        }
        s->tick++;
        s->t = (double)s->tick * period; /* no drift from repeated addition */
    }
    return 0;
}

int osa_sim_run(osa_sim *s, long n_ticks, double *rows) { return sim_run(s, n_ticks, rows, 0); }

int osa_sim_run_timed(osa_sim *s, long n_ticks, double *rows, double *control_ns)
{
    return sim_run(s, n_ticks, rows, control_ns);
}
