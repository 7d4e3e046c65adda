/* The Crazyflie out-of-tree controller (firmware/crazyflie/src: the firmware
 * layer controller_osa.c over the adapter osa_crazyflie.c, the float core)
 * flying the simulator's rigid plant with the Crazyflie 2.1's parameters.
 *
 * The simulator calls this file's control function at 1 kHz, the stabilizer's
 * rate, with the true state; the function dresses it as the firmware does
 * (state_t with the attitude in degrees and the legacy pitch sign,
 * sensorData_t with the gyro's body rates in deg/s, setpoint_t in modeAbs),
 * calls controllerOutOfTree with the stabilizer step, and turns the control_t
 * back into U (normalizedForces through the rotor table, or thrust and
 * torques). Built three times: per output mode (FORCE_MODE 1: controlModeForce), and for
 * osa-flight (FLIGHT_LAW 1: its estimator and parameters, controlModeForce).
 *
 * The simulator is double by design and links the double core; the app runs
 * the float core. Both are osa_* symbols, so CMakeLists.txt links the app and
 * its float core into one object whose only global symbols are the three
 * controllerOutOfTree* functions: this file sees the firmware API and nothing else.
 * Asserts physics: hover thrust = m g from the rotor forces, steady state,
 * normalized forces inside [0, 1], and prints the delivery error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "controller.h"
#include "crazyflie21.h"
#include "osampc/sim.h"
#include "../c/check.h"

#define DT_PLANT   0.001 /* 1 kHz: the stabilizer loop's rate */
#define PAYLOAD_KG 0.005 /* 5 g, dropped */
#define MAX_TICKS  30000 /* 30 s at 1 kHz */

typedef struct {
    long step;                /* stabilizerStep_t of the next call */
    control_t control;        /* the stabilizer keeps it between calls */
    double f_min, f_max;      /* extremes of the normalized forces [0, 1] */
    double thrust[MAX_TICKS]; /* sum of the motor forces [N] per tick */
    int mode_ok;              /* every command had the mode of this build */
} flight;

static const osa_sim_vehicle *flown; /* the true vehicle of the current flight */

/* Body rates from Euler rates: omega = W^-1 eta_dot (docs/model.md §1b). */
static void body_rates(const osa_real e[3], const osa_real de[3], double w[3])
{
    double cphi = cos(e[0]), sphi = sin(e[0]), cth = cos(e[1]), sth = sin(e[1]);
    w[0] = de[0] - de[2] * sth;
    w[1] = de[1] * cphi + de[2] * sphi * cth;
    w[2] = -de[1] * sphi + de[2] * cphi * cth;
}

/* osa_sim_control_fn: the firmware's view of one stabilizer tick. */
static unsigned firmware_tick(void *ctx, size_t vehicle, const osa_measurement *m,
                              const osa_setpoint *sp, osa_real dt, osa_output *out)
{
    const double r2d = 180.0 / 3.14159265358979323846;
    flight *f = ctx;
    const osa_sim_vehicle *v = flown;
    state_t state;
    sensorData_t sensors;
    setpoint_t setpoint;
    double w[3], force[4], l = v->arm_length, c = v->drag_factor / v->thrust_factor;
    int k;
    (void)vehicle;
    (void)dt;

    memset(&state, 0, sizeof state);
    memset(&sensors, 0, sizeof sensors);
    memset(&setpoint, 0, sizeof setpoint);
    state.position.x = m->pos[0];
    state.position.y = m->pos[1];
    state.position.z = m->pos[2];
    state.velocity.x = m->vel[0];
    state.velocity.y = m->vel[1];
    state.velocity.z = m->vel[2];
    state.attitude.roll = (float)(m->euler[0] * r2d);
    state.attitude.pitch = (float)(-m->euler[1] * r2d); /* legacy: nose up positive */
    state.attitude.yaw = (float)(m->euler[2] * r2d);
    body_rates(m->euler, m->euler_rate, w);
    sensors.gyro.x = (float)(w[0] * r2d);
    sensors.gyro.y = (float)(w[1] * r2d);
    sensors.gyro.z = (float)(w[2] * r2d);
    setpoint.mode.x = setpoint.mode.y = setpoint.mode.z = modeAbs;
    setpoint.mode.yaw = modeAbs;
    setpoint.position.x = sp->pos[0];
    setpoint.position.y = sp->pos[1];
    setpoint.position.z = sp->pos[2];
    setpoint.attitude.yaw = (float)(sp->yaw * r2d);

    controllerOutOfTree(&f->control, &setpoint, &sensors, &state, (stabilizerStep_t)f->step);

    /* Back to U (mixer.h): rotor forces through the rotor table, or thrust and torques. */
    if (f->control.controlMode == controlModeForce) {
        for (k = 0; k < 4; k++) {
            double n = f->control.normalizedForces[k];
            if (n < f->f_min) f->f_min = n;
            if (n > f->f_max) f->f_max = n;
            force[k] = n * OSA_CF_THRUST_MAX;
        }
        for (k = 0; k < 4; k++) out->U[k] = 0.0f;
        for (k = 0; k < 4; k++) {
            out->U[0] += (osa_real)force[k];
            out->U[1] += (osa_real)(force[k] * v->rotor[k].y / l);
            out->U[2] += (osa_real)(-force[k] * v->rotor[k].x / l);
            out->U[3] += (osa_real)(-v->rotor[k].spin * c * force[k]);
        }
        f->mode_ok &= FORCE_MODE;
    } else {
        out->U[0] = f->control.thrustSi;
        out->U[1] = (osa_real)(f->control.torqueX / l);
        out->U[2] = (osa_real)(f->control.torqueY / l);
        out->U[3] = f->control.torqueZ;
        f->mode_ok &= !FORCE_MODE;
    }
    if (f->step < MAX_TICKS) f->thrust[f->step] = out->U[0];
    f->step++;
    return 0;
}

/* The true Crazyflie: the adapter's constants (one place), X layout, rotor box 0..THRUST_MAX. */
static void crazyflie(osa_sim_vehicle *v, double payload_kg, double release)
{
    memset(v, 0, sizeof *v);
    v->mass = OSA_CF_MASS;
    v->inertia[0] = OSA_CF_IXX;
    v->inertia[1] = OSA_CF_IYY;
    v->inertia[2] = OSA_CF_IZZ;
    v->thrust_factor = OSA_CF_THRUST_FACTOR;
    v->drag_factor = (double)OSA_CF_THRUST2TORQUE * OSA_CF_THRUST_FACTOR;
    v->rotor_inertia = OSA_CF_ROTOR_INERTIA;
    v->arm_length = OSA_CF_ARM_LENGTH;
    v->gravity = OSA_CF_GRAVITY;
    v->omega_max = sqrt((double)OSA_CF_THRUST_MAX / OSA_CF_THRUST_FACTOR);
    v->payload_kind = OSA_PAYLOAD_MASS;
    v->payload = payload_kg;
    v->payload_release_time = release;
    v->wind_scale = 1.0;
    v->initial_pos[2] = 1.0;
    osa_rotor_layout(OSA_LAYOUT_X, v->arm_length, v->rotor);
}

/* Flies n_ticks from hover at (0, 0, 1); the log rows are OSA_L_NCOLS doubles per tick. */
static int fly(flight *f, const osa_sim_vehicle *v, int n_sp, const double *sp_t, const double *sp,
               long n_ticks, double *log)
{
    osa_sim_config cfg;
    osa_sim s;
    double state[OSA_SIM_NSTATE], u_hold[4];
    uint64_t rng[4];

    memset(&cfg, 0, sizeof cfg);
    cfg.plant = OSA_PLANT_RIGID;
    cfg.ground = 1;
    cfg.dt_plant = DT_PLANT;
    cfg.plant_steps_per_tick = 1;
    cfg.wind = OSA_WIND_NONE;
    cfg.n_setpoints = n_sp;
    cfg.setpoint_time = sp_t;
    cfg.setpoint_value = sp;
    memset(f, 0, sizeof *f);
    f->f_min = INFINITY;
    f->f_max = -INFINITY;
    f->mode_ok = 1;
    flown = v;
    controllerOutOfTreeInit();
    if (!controllerOutOfTreeTest()) return -100;
    if (osa_sim_init(&s, &cfg, 1, v, NULL, state, u_hold, rng, 1) != 0) return -101;
    osa_sim_set_controller(&s, firmware_tick, f);
    return osa_sim_run(&s, n_ticks, log);
}

static double *log_buf;
#define LOG(k, col) log_buf[(long)(k) * OSA_L_NCOLS + (col)]

/* Largest |x - x_target| over the ticks [from, to) of log column col. */
static double max_abs_error(long from, long to, int col, double target)
{
    double e = 0.0;
    long k;
    for (k = from; k < to; k++) {
        double d = fabs(LOG(k, col) - target);
        if (d > e) e = d;
    }
    return e;
}

/* The reference of a step of size a at t0 through OSA's critically damped second-order
 * filter (docs/model.md §2d, zeta = 1): a (1 - (1 + w s) e^(-w s)), s = t - t0. */
static double step_reference(double a, double w, double t0, double t)
{
    double s = t - t0;
    return s <= 0.0 ? 0.0 : a * (1.0 - (1.0 + w * s) * exp(-w * s));
}

/* Hover: thrust = m g from the four rotor forces, the vehicle stays put. */
static void hover(void)
{
    static flight f;
    const double t_sp[1] = { 0.0 }, sp[4] = { 0.0, 0.0, 1.0, 0.0 };
    const long n = 10000; /* 10 s */
    osa_sim_vehicle v;
    double mg, thrust = 0.0;
    long k;

    crazyflie(&v, 0.0, INFINITY);
    CHECK(fly(&f, &v, 1, t_sp, sp, n, log_buf) == 0, "simulation failed");
    mg = v.mass * v.gravity;
    for (k = n - 1000; k < n; k++) thrust += f.thrust[k] / 1000.0;
    printf("hover: mean thrust over the last second %.6f N, m g = %.6f N\n", thrust, mg);
    CHECK(fabs(thrust - mg) <= 1e-3 * mg, "hover thrust %.6g N vs m g %.6g N", thrust, mg);
    CHECK(max_abs_error(n - 1000, n, OSA_L_Z, 1.0) < 1e-3, "z off hover");
    CHECK(fabs(LOG(n - 1, OSA_L_X)) < 1e-4 && fabs(LOG(n - 1, OSA_L_Y)) < 1e-4, "drifted in x-y");
    CHECK(fabs(LOG(n - 1, OSA_L_VZ)) < 1e-4, "not at rest: vz %.3g", LOG(n - 1, OSA_L_VZ));
    CHECK(f.mode_ok, "control mode is not the build's");
    if (FORCE_MODE) {
        double each = mg / 4.0 / OSA_CF_THRUST_MAX; /* every motor a quarter of m g */
        printf("hover: normalized forces in [%.4f, %.4f], m g / 4 / THRUST_MAX = %.4f\n", f.f_min,
               f.f_max, each);
        CHECK(f.f_min >= 0.0 && f.f_max <= 1.0, "normalized force outside [0, 1]");
        for (k = 0; k < 4; k++)
            CHECK_NEAR(f.control.normalizedForces[k], each, 2e-3 * each, "hover motor force");
    }
}

/* A 0.5 m step in x, y and z at 1 s: the vehicle follows the reference filters' step
 * response (the paper's omega_p = 2 rad/s, omega_z = 0.5 rad/s, osa_params_default) and
 * settles on the target; the motor forces stay inside [0, 1]. */
static void step(void)
{
    static flight f;
    const double t_sp[2] = { 0.0, 1.0 };
    const double sp[8] = { 0.0, 0.0, 1.0, 0.0, 0.5, 0.5, 1.5, 0.0 };
    const long n = 30000; /* 30 s */
    osa_sim_vehicle v;
    double peak_tilt = 0.0, track_xy = 0.0, track_z = 0.0;
    long k;

    crazyflie(&v, 0.0, INFINITY);
    CHECK(fly(&f, &v, 2, t_sp, sp, n, log_buf) == 0, "simulation failed");
    for (k = 0; k < n; k++) {
        double t = LOG(k, OSA_L_T);
        double tilt = fmax(fabs(LOG(k, OSA_L_PHI)), fabs(LOG(k, OSA_L_THETA)));
        double exy = fmax(fabs(LOG(k, OSA_L_X) - step_reference(0.5, 2.0, 1.0, t)),
                          fabs(LOG(k, OSA_L_Y) - step_reference(0.5, 2.0, 1.0, t)));
        double ez = fabs(LOG(k, OSA_L_Z) - 1.0 - step_reference(0.5, 0.5, 1.0, t));
        peak_tilt = fmax(peak_tilt, tilt);
        track_xy = fmax(track_xy, exy);
        track_z = fmax(track_z, ez);
    }
    printf(
        "step: final position (%.5f, %.5f, %.5f) m, target (0.5, 0.5, 1.5); largest distance from"
        " the filtered reference x-y %.4f m, z %.4f m; peak tilt %.2f deg\n",
        LOG(n - 1, OSA_L_X), LOG(n - 1, OSA_L_Y), LOG(n - 1, OSA_L_Z), track_xy, track_z,
        peak_tilt * 180.0 / 3.14159265358979);
    CHECK(fabs(LOG(n - 1, OSA_L_X) - 0.5) < 1e-3, "x not at the target");
    CHECK(fabs(LOG(n - 1, OSA_L_Y) - 0.5) < 1e-3, "y not at the target");
    CHECK(fabs(LOG(n - 1, OSA_L_Z) - 1.5) < 1e-3, "z not at the target");
    CHECK(max_abs_error(n - 1000, n, OSA_L_VX, 0.0) < 1e-3 &&
              max_abs_error(n - 1000, n, OSA_L_VZ, 0.0) < 1e-3,
          "not at rest");
    CHECK(track_xy < 0.1, "x-y left the filtered reference by %.3g m", track_xy);
    CHECK(track_z < 0.01, "z left the filtered reference by %.3g m", track_z);
    CHECK(peak_tilt < 0.6108652381980153 + 1e-3, "tilt beyond max_tilt (35 deg)");
    CHECK(f.mode_ok, "control mode is not the build's");
    if (FORCE_MODE)
        CHECK(f.f_min >= 0.0 && f.f_max <= 1.0, "normalized force outside [0, 1]: [%g, %g]",
              f.f_min, f.f_max);
}

/* 5 g carried at 1 m hover, dropped at 10 s: thrust (m + m_p) g before, m g after. */
static void payload_drop(void)
{
    static flight f;
    const double t_sp[1] = { 0.0 }, sp[4] = { 0.0, 0.0, 1.0, 0.0 }, release = 10.0;
    const long n = 25000, k_rel = (long)(release / DT_PLANT);
    osa_sim_vehicle v;
    double g, before = 0.0, after = 0.0, delivery, z_max = 0.0;
    long k;

    crazyflie(&v, PAYLOAD_KG, release);
    g = v.gravity;
    CHECK(fly(&f, &v, 1, t_sp, sp, n, log_buf) == 0, "simulation failed");
    for (k = k_rel - 1000; k < k_rel; k++) before += f.thrust[k] / 1000.0;
    for (k = n - 1000; k < n; k++) after += f.thrust[k] / 1000.0;
    delivery =
        sqrt(pow(LOG(k_rel - 1, OSA_L_X) - sp[0], 2) + pow(LOG(k_rel - 1, OSA_L_Y) - sp[1], 2) +
             pow(LOG(k_rel - 1, OSA_L_Z) - sp[2], 2));
    for (k = k_rel; k < n; k++) z_max = fmax(z_max, LOG(k, OSA_L_Z) - sp[2]);
    printf(
        "payload drop: delivery error at release %.3e m; thrust before %.6f N ((m + m_p) g = %.6f),"
        " after %.6f N (m g = %.6f); peak climb after release %.4f m; final z error %.2e m\n",
        delivery, before, (v.mass + PAYLOAD_KG) * g, after, v.mass * g, z_max,
        LOG(n - 1, OSA_L_Z) - sp[2]);
    CHECK(LOG(k_rel - 1, OSA_L_PAYLOAD) > 0.0 && LOG(k_rel + 1, OSA_L_PAYLOAD) == 0.0,
          "payload not released at 10 s");
    CHECK(delivery < 1e-3, "delivery error %.3g m", delivery);
    CHECK(fabs(before - (v.mass + PAYLOAD_KG) * g) <= 2e-3 * (v.mass + PAYLOAD_KG) * g,
          "thrust with payload");
    CHECK(fabs(after - v.mass * g) <= 2e-3 * v.mass * g, "thrust after the drop");
    CHECK(z_max > 0.0 && z_max < 0.1, "climb after the drop %.3g m", z_max);
    CHECK(fabs(LOG(n - 1, OSA_L_Z) - sp[2]) < 1e-3, "no steady state after the drop");
    CHECK(f.mode_ok, "control mode is not the build's");
    if (FORCE_MODE) CHECK(f.f_min >= 0.0 && f.f_max <= 1.0, "normalized force outside [0, 1]");
}

/* Held on the ground for 3 s by a target 10 cm below it (as a landing command may ask),
 * then up to 1 m: the vehicle lifts off as its reference does (the reference filter's step
 * from -0.1 m, docs/model.md §2d), within 0.5 s of the reference's passing 1 cm, and
 * settles on it without overshooting 1 m by more than 10 cm. */
static void takeoff(void)
{
    static flight f;
    const double t_sp[2] = { 0.0, 3.0 }, sp[8] = { 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, 1.0, 0.0 };
    const long n = 20000; /* 20 s */
    osa_sim_vehicle v;
    double z_max = 0.0, lift_off = -1.0, ref_at = -1.0, z_ref;
    long k;

    crazyflie(&v, 0.0, INFINITY);
    v.initial_pos[2] = 0.0;
    CHECK(fly(&f, &v, 2, t_sp, sp, n, log_buf) == 0, "simulation failed");
    for (k = 0; k < n; k++) {
        double t = LOG(k, OSA_L_T);
        z_max = fmax(z_max, LOG(k, OSA_L_Z));
        if (lift_off < 0.0 && LOG(k, OSA_L_Z) > 0.01) lift_off = t;
        if (ref_at < 0.0 && t > 3.0 && -0.1 + step_reference(1.1, 0.5, 3.0, t) > 0.01) ref_at = t;
    }
    z_ref = -0.1 + step_reference(1.1, 0.5, 3.0, LOG(n - 1, OSA_L_T));
    printf("take-off: lift-off (z > 1 cm) at %.3f s, the reference's at %.3f s; peak z %.4f m, "
           "final z %.6f m against the reference's %.6f m\n",
           lift_off, ref_at, z_max, LOG(n - 1, OSA_L_Z), z_ref);
    CHECK(lift_off >= ref_at && lift_off < ref_at + 0.5, "lift-off at %.3g s", lift_off);
    CHECK(z_max < 1.1, "overshoot to %.4g m", z_max);
    CHECK(fabs(LOG(n - 1, OSA_L_Z) - z_ref) < 1e-3, "final z %.6g m", LOG(n - 1, OSA_L_Z));
    if (FORCE_MODE) CHECK(f.f_min >= 0.0 && f.f_max <= 1.0, "normalized force outside [0, 1]");
}

/* Not flying (mode.z disabled): zero command, whatever the state. */
static void disabled_is_zero(void)
{
    control_t control;
    setpoint_t sp;
    state_t state;
    sensorData_t sensors;
    int k;
    memset(&sp, 0, sizeof sp);
    memset(&state, 0, sizeof state);
    memset(&sensors, 0, sizeof sensors);
    memset(&control, 0xff, sizeof control);
    controllerOutOfTreeInit();
    sp.mode.z = modeDisable;
    state.position.z = 0.3f;
    controllerOutOfTree(&control, &sp, &sensors, &state, 0);
    for (k = 0; k < 4; k++) CHECK(control.normalizedForces[k] == 0.0f, "command not zero");
}

int main(void)
{
    static const check_case cases[] = { CASE(hover), CASE(step), CASE(payload_drop), CASE(takeoff),
                                        CASE(disabled_is_zero) };
    int rc;
    log_buf = malloc(sizeof(double) * OSA_L_NCOLS * MAX_TICKS);
    if (!log_buf) return 2;
    printf("Crazyflie out-of-tree controller, %s\n",
           FLIGHT_LAW   ? "osa-flight on its estimator, controlModeForce"
           : FORCE_MODE ? "output controlModeForce (rotor QP)"
                        : "output controlModeForceTorque (box)");
    rc = check_run(FLIGHT_LAW   ? "test_crazyflie_flight"
                   : FORCE_MODE ? "test_crazyflie_force"
                                : "test_crazyflie_force_torque",
                   cases, CHECK_NCASES(cases));
    free(log_buf);
    return rc;
}
