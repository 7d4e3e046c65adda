/* libFuzzer harness: the simulator, osa_sim_init + osa_sim_run
 * (sim/include/osampc/sim.h), with OSA controllers.
 *
 * Input: a kind byte, then the configuration and 1 or 2 vehicles.
 *  - kind % 4 = 0, 1, 2  "valid": every field inside its documented domain
 *    (positive quantities scaled by 2^(-4..4) from the OS4 and a 1 kHz plant,
 *    signed ones shifted, sorted setpoint times), plants, winds, ground,
 *    payload kinds and rotor limits all reachable; then, for kind 1 and 2, ONE
 *    field replaced by a value outside its domain, from a table of
 *    (field, bad value, expected code) built from sim.h's error codes.
 *    Asserts: osa_sim_init returns 0 for the valid configuration and exactly
 *    the expected code for the corrupted one; a valid one then runs 1..4
 *    ticks: osa_sim_run returns 0, the tick count advances, every logged
 *    command U is finite (the core's contract); with the simulator's fault
 *    buffer (where sim.h has one) no vehicle is stopped for a non-finite
 *    command.
 *  - kind % 4 = 3  "raw": every real field straight from the bytes
 *    (fuzz_input.h: NaN, inf, huge, negative ...), enums and counts too.
 *    Asserts: osa_sim_init returns 0 or one of the documented codes; if 0,
 *    osa_sim_run returns 0 and every logged U is finite.
 * ASan/UBSan catch any memory error and undefined behaviour (float-to-int
 * overflow included) on the way. */
#include "fuzz_input.h"
#include "osampc/sim.h"

#define MAX_VEH   2
#define MAX_SP    4
#define MAX_TICKS 4

/* A value inside the domain of a field: nominal scaled by 2^(-4..4) (positive
 * fields) or shifted by (mag - 128) / 16 (signed fields), from one byte. */
static double pos_real(fuzz_input *in, double nominal)
{
    return nominal * exp2(((double)fuzz_byte(in) - 128.0) / 32.0);
}
static double any_real(fuzz_input *in, double nominal)
{
    return nominal + ((double)fuzz_byte(in) - 128.0) / 16.0;
}

typedef struct {
    osa_sim_config cfg;
    osa_sim_vehicle veh[MAX_VEH];
    double sp_time[MAX_SP], sp_value[MAX_SP * 4];
    size_t n;
} sim_input;

static void os4(osa_sim_vehicle *v)
{
    memset(v, 0, sizeof *v);
    v->mass = 0.65;
    v->inertia[0] = 7.5e-3;
    v->inertia[1] = 7.5e-3;
    v->inertia[2] = 13.3e-3;
    v->thrust_factor = 3.13e-5;
    v->drag_factor = 7.5e-7;
    v->rotor_inertia = 6e-5;
    v->arm_length = 0.23;
    osa_rotor_layout(OSA_LAYOUT_PLUS, v->arm_length, v->rotor);
    v->gravity = 9.81;
    v->wind_arm = 0.01;
    v->payload_arm = 0.05;
    v->motor_tau = 0.02;
    v->omega_min = 0.0;
    v->omega_max = 400.0;
    v->payload_kind = OSA_PAYLOAD_WEIGHT;
    v->payload = 0.5;
    v->payload_release_time = 0.002;
    v->wind_scale = 1.0;
    v->initial_pos[2] = 1.0;
}

static void read_valid(fuzz_input *in, sim_input *s)
{
    osa_sim_config *c = &s->cfg;
    unsigned sw = fuzz_byte(in);
    size_t i;
    int k;
    memset(c, 0, sizeof *c);
    c->plant = (sw & 1u) ? OSA_PLANT_RIGID : OSA_PLANT_PAPER;
    c->ground = (int)((sw >> 1) & 1u);
    c->wind = (osa_wind_kind)((sw >> 2) & 3u);
    s->n = 1 + ((sw >> 4) & 1u);
    c->dt_plant = pos_real(in, 1e-3);
    c->plant_steps_per_tick = 1 + (int)(fuzz_byte(in) % 20u);
    for (k = 0; k < 12; k++) c->noise_sigma[k] = (fuzz_byte(in) & 1u) ? pos_real(in, 1e-2) : 0.0;
    c->n_setpoints = 1 + (int)(fuzz_byte(in) % MAX_SP);
    for (k = 0; k < c->n_setpoints; k++) {
        int j;
        s->sp_time[k] =
            k == 0 ? 0.0 : s->sp_time[k - 1] + pos_real(in, 2e-3) * (fuzz_byte(in) & 1u);
        for (j = 0; j < 4; j++) s->sp_value[4 * k + j] = any_real(in, j == 2 ? 2.0 : 0.0);
    }
    c->setpoint_time = s->sp_time;
    c->setpoint_value = s->sp_value;
    for (k = 0; k < 3; k++) c->wind_params.gust_amplitude[k] = any_real(in, 0.0);
    c->wind_params.gust_start = any_real(in, 0.0);
    c->wind_params.gust_duration = pos_real(in, 2e-3);
    c->wind_params.turb_tau = pos_real(in, 0.5);
    for (k = 0; k < 3; k++)
        c->wind_params.turb_sigma[k] = (fuzz_byte(in) & 1u) ? pos_real(in, 0.1) : 0.0;
    for (i = 0; i < s->n; i++) {
        osa_sim_vehicle *v = &s->veh[i];
        unsigned vb = fuzz_byte(in);
        os4(v);
        v->mass = pos_real(in, v->mass);
        for (k = 0; k < 3; k++) v->inertia[k] = pos_real(in, v->inertia[k]);
        v->thrust_factor = pos_real(in, v->thrust_factor);
        v->drag_factor = pos_real(in, v->drag_factor);
        v->rotor_inertia = (vb & 1u) ? pos_real(in, v->rotor_inertia) : 0.0;
        v->arm_length = pos_real(in, v->arm_length);
        v->gravity = any_real(in, v->gravity);
        v->wind_arm = any_real(in, v->wind_arm);
        v->payload_arm = any_real(in, v->payload_arm);
        v->motor_tau = (vb & 2u) ? pos_real(in, v->motor_tau) : 0.0;
        v->omega_min = (vb & 4u) ? pos_real(in, 100.0) : 0.0;
        v->omega_max = v->omega_min + pos_real(in, 300.0);
        v->payload_kind = (vb & 8u) ? OSA_PAYLOAD_MASS : OSA_PAYLOAD_WEIGHT;
        v->payload = (vb & 16u) ? pos_real(in, v->payload) : 0.0;
        v->payload_release_time = (vb & 32u) ? INFINITY : pos_real(in, v->payload_release_time);
        v->wind_scale = any_real(in, v->wind_scale);
        for (k = 0; k < 3; k++) v->initial_pos[k] = any_real(in, v->initial_pos[k]);
        v->initial_yaw = any_real(in, 0.0);
    }
}

/* An integer field: nominal + the byte as a signed offset. */
static int int_field(fuzz_input *in, int nominal) { return nominal + (int)(int8_t)fuzz_byte(in); }

/* Everything from the bytes, no domain respected (all bytes 0: the nominal,
 * valid configuration). */
static void read_raw(fuzz_input *in, sim_input *s)
{
    osa_sim_config *c = &s->cfg;
    size_t i;
    int k;
    memset(c, 0, sizeof *c);
    c->plant = (osa_plant_kind)int_field(in, OSA_PLANT_PAPER);
    c->ground = int_field(in, 0);
    c->wind = (osa_wind_kind)int_field(in, OSA_WIND_NONE);
    s->n = (size_t)((1u + fuzz_byte(in)) % (MAX_VEH + 1u)); /* 0 is invalid */
    c->dt_plant = fuzz_real(in, 1e-3);
    c->plant_steps_per_tick = int_field(in, 1) % 24;
    for (k = 0; k < 12; k++) c->noise_sigma[k] = fuzz_real(in, 1e-2);
    c->n_setpoints = int_field(in, 1);
    if (c->n_setpoints > MAX_SP) c->n_setpoints = MAX_SP; /* the arrays' length */
    for (k = 0; k < MAX_SP; k++) {
        int j;
        s->sp_time[k] = fuzz_real(in, 2e-3 * k);
        for (j = 0; j < 4; j++) s->sp_value[4 * k + j] = fuzz_real(in, j == 2 ? 2.0 : 0.0);
    }
    c->setpoint_time = s->sp_time;
    c->setpoint_value = s->sp_value;
    for (k = 0; k < 3; k++) c->wind_params.gust_amplitude[k] = fuzz_real(in, 1.0);
    c->wind_params.gust_start = fuzz_real(in, 0.0);
    c->wind_params.gust_duration = fuzz_real(in, 2e-3);
    c->wind_params.turb_tau = fuzz_real(in, 0.5);
    for (k = 0; k < 3; k++) c->wind_params.turb_sigma[k] = fuzz_real(in, 0.1);
    for (i = 0; i < MAX_VEH; i++) {
        osa_sim_vehicle *v = &s->veh[i];
        os4(v);
        v->mass = fuzz_real(in, v->mass);
        for (k = 0; k < 3; k++) v->inertia[k] = fuzz_real(in, v->inertia[k]);
        v->thrust_factor = fuzz_real(in, v->thrust_factor);
        v->drag_factor = fuzz_real(in, v->drag_factor);
        v->rotor_inertia = fuzz_real(in, v->rotor_inertia);
        v->arm_length = fuzz_real(in, v->arm_length);
        v->gravity = fuzz_real(in, v->gravity);
        v->wind_arm = fuzz_real(in, v->wind_arm);
        v->payload_arm = fuzz_real(in, v->payload_arm);
        v->motor_tau = fuzz_real(in, v->motor_tau);
        v->omega_min = fuzz_real(in, v->omega_min);
        v->omega_max = fuzz_real(in, v->omega_max);
        v->payload_kind = (osa_payload_kind)int_field(in, OSA_PAYLOAD_WEIGHT);
        v->payload = fuzz_real(in, v->payload);
        v->payload_release_time = fuzz_real(in, v->payload_release_time);
        v->wind_scale = fuzz_real(in, v->wind_scale);
        for (k = 0; k < 3; k++) v->initial_pos[k] = fuzz_real(in, v->initial_pos[k]);
        v->initial_yaw = fuzz_real(in, 0.0);
    }
}

/* One field of a valid configuration put outside its domain, chosen by the
 * bytes vi (vehicle), which (field) and b (value); returns the code
 * osa_sim_init must give. */
static int corrupt(unsigned vi, unsigned which, unsigned b, sim_input *s)
{
    static const double bad_pos[] = { 0.0, -1.0, NAN,
                                      INFINITY }; /* for fields that must be > 0 and finite */
    static const double bad_fin[] = { NAN, INFINITY,
                                      -INFINITY }; /* for fields that must be finite */
    osa_sim_config *c = &s->cfg;
    osa_sim_vehicle *v = &s->veh[vi % s->n];
    double bp = bad_pos[b % 4u], bf = bad_fin[b % 3u];
    int k = (int)(b % 3u);
    switch (which % 24u) {
        case 0:
            c->dt_plant = bp;
            return OSA_SIM_E_DT;
        case 1:
            c->plant_steps_per_tick = -(int)(b % 3u);
            return OSA_SIM_E_STEPS;
        case 2:
            c->plant = (osa_plant_kind)(2 + (int)(b % 3u));
            return OSA_SIM_E_CONFIG;
        case 3:
            c->wind = (osa_wind_kind)(b & 1u ? -1 : 4 + (int)(b % 5u));
            return OSA_SIM_E_CONFIG;
        case 4:
            c->noise_sigma[b % 12u] = (b & 16u) ? -1e-3 : bf;
            return OSA_SIM_E_CONFIG;
        case 5:
            c->n_setpoints = -(int)(b % 2u);
            return OSA_SIM_E_SETPOINTS;
        case 6:
            if (b & 1u)
                c->setpoint_time = NULL;
            else
                c->setpoint_value = NULL;
            return OSA_SIM_E_SETPOINTS;
        case 7:
            s->sp_time[b % (unsigned)c->n_setpoints] = bf;
            return OSA_SIM_E_SETPOINTS;
        case 8:
            if (c->n_setpoints < 2) {
                s->sp_value[b % 4u] = bf;
                return OSA_SIM_E_SETPOINTS;
            }
            s->sp_time[1] = s->sp_time[0] - 1e-3; /* not sorted */
            return OSA_SIM_E_SETPOINTS;
        case 9:
            s->sp_value[b % (4u * (unsigned)c->n_setpoints)] = bf;
            return OSA_SIM_E_SETPOINTS;
        case 10:
            c->wind = OSA_WIND_GUST;
            if (b & 4u)
                c->wind_params.gust_duration = bp;
            else if (b & 8u)
                c->wind_params.gust_start = bf;
            else
                c->wind_params.gust_amplitude[k] = bf;
            return OSA_SIM_E_WIND;
        case 11:
            c->wind = OSA_WIND_TURBULENCE;
            if (b & 4u)
                c->wind_params.turb_tau = bp;
            else
                c->wind_params.turb_sigma[k] = (b & 8u) ? -0.1 : bf;
            return OSA_SIM_E_WIND;
        case 12:
            v->mass = bp;
            return OSA_SIM_E_VEHICLE;
        case 13:
            v->inertia[k] = bp;
            return OSA_SIM_E_VEHICLE;
        case 14:
            if (b & 4u)
                v->thrust_factor = bp;
            else
                v->drag_factor = bp;
            return OSA_SIM_E_VEHICLE;
        case 15:
            if (b & 4u)
                v->arm_length = bp;
            else
                v->rotor_inertia = (b & 8u) ? -1e-5 : bf;
            return OSA_SIM_E_VEHICLE;
        case 16:
            if (b & 4u)
                v->gravity = bf;
            else if (b & 8u)
                v->wind_arm = bf;
            else if (b & 16u)
                v->payload_arm = bf;
            else
                v->wind_scale = bf;
            return OSA_SIM_E_VEHICLE;
        case 17:
            if (b & 4u)
                v->initial_pos[k] = bf;
            else
                v->initial_yaw = bf;
            return OSA_SIM_E_VEHICLE;
        case 18:
            v->payload_kind = (osa_payload_kind)(b & 4u ? -1 : 2);
            return OSA_SIM_E_VEHICLE;
        case 19:
            if (b & 4u)
                v->payload = (b & 8u) ? -0.1 : bf;
            else
                v->payload_release_time = NAN;
            return OSA_SIM_E_VEHICLE;
        case 20:
            c->plant = OSA_PLANT_RIGID;
            if (b & 4u)
                v->motor_tau = (b & 8u) ? -0.01 : bf;
            else if (b & 8u)
                v->omega_max = bp;
            else if (b & 16u)
                v->omega_min = (b & 32u) ? -1.0 : NAN;
            else
                v->omega_min = v->omega_max * 2.0; /* min > max */
            return OSA_SIM_E_VEHICLE;
        case 21:
            s->n = 0;
            return OSA_SIM_E_N;
        default:
            return 1; /* 22, 23: the NULL pointers, handled by the caller */
    }
}

static int is_code(int rc)
{
    return rc == OSA_SIM_E_NULL || rc == OSA_SIM_E_N || rc == OSA_SIM_E_DT ||
           rc == OSA_SIM_E_STEPS || rc == OSA_SIM_E_SETPOINTS || rc == OSA_SIM_E_VEHICLE ||
           rc == OSA_SIM_E_CONFIG || rc == OSA_SIM_E_WIND;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    sim_input s;
    osa_sim sim;
    osa_controller ctrl[MAX_VEH];
    double state[OSA_SIM_NSTATE * MAX_VEH], u_hold[4 * MAX_VEH], wind_state[3 * MAX_VEH];
    double log[MAX_TICKS * MAX_VEH * OSA_L_NCOLS];
    uint64_t rng[4 * MAX_VEH], wind_rng[4 * MAX_VEH];
#ifdef OSA_SIM_E_FAULT
    osa_sim_fault faults[MAX_VEH];
#endif
    unsigned kind = fuzz_byte(&in) % 4u, vi = 0, which = 0, b = 0;
    int expected = 0, null_arg = 0, rc, ticks;
    size_t i, nv;

    if (kind == 1 || kind == 2) { /* the corruption first: seeds stay valid whatever follows */
        vi = fuzz_byte(&in);
        which = fuzz_byte(&in);
        b = fuzz_byte(&in);
    }
    if (kind == 3)
        read_raw(&in, &s);
    else
        read_valid(&in, &s);
    nv = s.n;
    if (kind == 1 || kind == 2) {
        expected = corrupt(vi, which, b, &s);
        if (expected == 1) {
            expected = OSA_SIM_E_NULL;
            null_arg = 1 + (int)(b % 5u);
        }
    }
    ticks = 1 + (int)(fuzz_byte(&in) % MAX_TICKS);
    for (i = 0; i < MAX_VEH; i++) {
        osa_params p;
        osa_params_default(&p);
        p.model.mass = s.veh[i].mass;
        p.model.gravity = s.veh[i].gravity;
        p.constraints = (fuzz_byte(&in) & 1u) ? OSA_CONSTRAINTS_ROTOR : OSA_CONSTRAINTS_BOX;
        osa_init(&ctrl[i], &p);
    }
    rc = osa_sim_init(null_arg == 1 ? NULL : &sim, &s.cfg, s.n, null_arg == 2 ? NULL : s.veh, ctrl,
                      null_arg == 3 ? NULL : state, null_arg == 4 ? NULL : u_hold,
                      null_arg == 5 ? NULL : rng, (uint64_t)fuzz_byte(&in));
    if (kind == 3) {
        FUZZ_ASSERT(rc == 0 || is_code(rc), "raw configuration: osa_sim_init returned %d", rc);
        if (rc != 0) return 0;
    } else {
        FUZZ_ASSERT(rc == expected, "osa_sim_init returned %d, expected %d (kind %u)", rc, expected,
                    kind);
        if (rc != 0) return 0;
    }
    if (s.cfg.wind == OSA_WIND_TURBULENCE)
        FUZZ_ASSERT(osa_sim_set_wind_buffers(&sim, wind_state, wind_rng) == 0,
                    "wind buffers refused");
#ifdef OSA_SIM_E_FAULT
    /* With the simulator's fault buffer (sim.h, numerics branch): a vehicle
     * leaving the envelope is stopped, not an error; OSA never gives it a
     * non-finite command. */
    FUZZ_ASSERT(osa_sim_set_fault_buffer(&sim, faults) == 0, "fault buffer refused");
#endif
    memset(log, 0xff, sizeof log);
    rc = osa_sim_run(&sim, ticks, log);
    FUZZ_ASSERT(rc == 0, "osa_sim_run returned %d", rc);
#ifdef OSA_SIM_E_FAULT
    for (i = 0; i < nv; i++)
        FUZZ_ASSERT(faults[i].kind >= OSA_SIM_FAULT_NONE && faults[i].kind <= OSA_SIM_FAULT_RATE,
                    "vehicle %zu: fault %d", i, (int)faults[i].kind);
#endif
    FUZZ_ASSERT(sim.tick == ticks, "%ld ticks done of %d", sim.tick, ticks);
    for (i = 0; i < (size_t)ticks * nv; i++) {
        int k;
        for (k = 0; k < 4; k++)
            FUZZ_ASSERT(isfinite(log[i * OSA_L_NCOLS + OSA_L_U1 + k]), "row %zu: U%d = %g", i,
                        k + 1, log[i * OSA_L_NCOLS + OSA_L_U1 + k]);
    }
    return 0;
}
