/* OSA on the Crazyflie 2.1: mapping of the firmware's types into the float core
 * and back (osa_crazyflie.h has the units and frames). */
#include <math.h>
#include <string.h>
#include "osa_crazyflie.h"
#include "osa_flight_params.h"

#define OSA_CF_PI 3.14159265358979f
#define DEG2RAD   (OSA_CF_PI / 180.0f)

void osa_cf_params(osa_params *p, osa_cf_output output)
{
    osa_vehicle *v = &p->model;
    float w_max_sq, n[4][4];
    int i, k;

    if (output == OSA_CF_FLIGHT) { /* generated from the scenario that states this vehicle */
        osampc_flight_params(p);
        return;
    }
    osa_params_default(p); /* the paper's gains, law 2b with anti-windup */
    v->mass = OSA_CF_MASS;
    v->inertia[0] = OSA_CF_IXX;
    v->inertia[1] = OSA_CF_IYY;
    v->inertia[2] = OSA_CF_IZZ;
    v->thrust_factor = OSA_CF_THRUST_FACTOR;
    v->drag_factor = OSA_CF_THRUST2TORQUE * OSA_CF_THRUST_FACTOR;
    v->rotor_inertia = OSA_CF_ROTOR_INERTIA;
    v->arm_length = OSA_CF_ARM_LENGTH;
    v->gravity = OSA_CF_GRAVITY;
    osa_rotor_layout(OSA_LAYOUT_X, OSA_CF_ARM_LENGTH, v->rotor);

    /* Rotor box: 0 <= f_i <= THRUST_MAX, i.e. omega_max^2 = THRUST_MAX / alpha. */
    w_max_sq = OSA_CF_THRUST_MAX / OSA_CF_THRUST_FACTOR;
    p->omega_min = 0.0f;
    p->omega_max = sqrtf(w_max_sq);
    /* U box: the range of each row of U = A w over the rotor box (A = diag(a, a, a, b) N). */
    osa_mixer_unit_rows(v->rotor, v->arm_length, n);
    for (k = 0; k < 4; k++) {
        float c = k < 3 ? v->thrust_factor : v->drag_factor, lo = 0.0f, hi = 0.0f;
        for (i = 0; i < 4; i++) {
            if (n[k][i] > 0.0f)
                hi += c * n[k][i] * w_max_sq;
            else
                lo += c * n[k][i] * w_max_sq;
        }
        p->U_min[k] = lo;
        p->U_max[k] = hi;
    }
    p->constraints = output == OSA_CF_FORCE ? OSA_CONSTRAINTS_ROTOR : OSA_CONSTRAINTS_BOX;
}

int osa_cf_init(osa_cf *cf, osa_cf_output output, float rate_hz)
{
    osa_params p;
    int bad;

    memset(cf, 0, sizeof *cf);
    cf->output = output;
    osa_cf_params(&p, output);
    bad = osa_params_check(&p);
    osa_init(&cf->ctrl, &p);
    if (bad) return bad;
    if (output == OSA_CF_FLIGHT) {
        osa_estimator_params ep;
        osampc_flight_estimator_params(&ep);
        osa_estimator_init(&cf->est, &ep);
        if (cf->est.params_bad) return -2;
    }
    if (!(rate_hz > 0.0f && rate_hz <= 1000.0f)) return -1;
    cf->dt = 1.0f / rate_hz;
    return 0;
}

bool osa_cf_test(const osa_cf *cf)
{
    return cf->ctrl.params_bad == 0 && cf->dt > 0.0f &&
           (cf->output != OSA_CF_FLIGHT || cf->est.params_bad == 0);
}

/* Zero thrust and torque in the mode of this controller. */
static void command_zero(const osa_cf *cf, control_t *control)
{
    memset(control, 0, sizeof *control);
    control->controlMode =
        cf->output == OSA_CF_FORCE_TORQUE ? controlModeForceTorque : controlModeForce;
}

/* The core's measurement from the Crazyflie state: Euler angles from the legacy attitude
 * (pitch sign flipped), Euler rates from the body rates of the gyro,
 * eta_dot = W(phi, theta) omega (docs/model.md §1b, the inverse of its Omega -> eta_dot). */
static void measurement(const state_t *state, const sensorData_t *sensors, osa_measurement *m)
{
    const float cmin = 1.7453e-3f; /* cos(89.9 deg): W is singular at theta = +-90 deg */
    float phi = state->attitude.roll * DEG2RAD;
    float theta = -state->attitude.pitch * DEG2RAD;
    float p = sensors->gyro.x * DEG2RAD, q = sensors->gyro.y * DEG2RAD,
          r = sensors->gyro.z * DEG2RAD;
    float cphi = cosf(phi), sphi = sinf(phi), ctheta = cosf(theta), stheta = sinf(theta);
    float yaw_rate;

    if (fabsf(ctheta) < cmin) ctheta = ctheta < 0.0f ? -cmin : cmin;
    yaw_rate = (sphi * q + cphi * r) / ctheta;
    m->pos[0] = state->position.x;
    m->pos[1] = state->position.y;
    m->pos[2] = state->position.z;
    m->vel[0] = state->velocity.x;
    m->vel[1] = state->velocity.y;
    m->vel[2] = state->velocity.z;
    m->euler[0] = phi;
    m->euler[1] = theta;
    m->euler[2] = state->attitude.yaw * DEG2RAD;
    m->euler_rate[0] = p + yaw_rate * stheta;
    m->euler_rate[1] = cphi * q - sphi * r;
    m->euler_rate[2] = yaw_rate;
    for (int k = 0; k < 3; k++) m->force_ext[k] = m->torque_ext[k] = 0.0f; /* no estimate */
}

/* Position and yaw setpoint: an axis in modeAbs sets it, any other mode holds the last. */
static void take_setpoint(osa_cf *cf, const setpoint_t *sp)
{
    if (sp->mode.x == modeAbs) cf->target[0] = sp->position.x;
    if (sp->mode.y == modeAbs) cf->target[1] = sp->position.y;
    if (sp->mode.z == modeAbs) cf->target[2] = sp->position.z;
    if (sp->mode.yaw == modeAbs) cf->target_yaw = sp->attitude.yaw * DEG2RAD;
}

unsigned osa_cf_update(osa_cf *cf, control_t *control, const setpoint_t *setpoint,
                       const sensorData_t *sensors, const state_t *state)
{
    osa_measurement m;
    osa_setpoint sp;
    int k;

    measurement(state, sensors, &m);
    if (setpoint->mode.z == modeDisable) { /* on the ground or stopped */
        cf->running = false;
        cf->status = 0;
        command_zero(cf, control);
        return 0;
    }
    if (!cf->running) { /* start: reference filters at rest at the current pose */
        for (k = 0; k < 3; k++) cf->target[k] = m.pos[k];
        cf->target_yaw = m.euler[2];
        osa_reset(&cf->ctrl, m.pos, m.euler[2]);
        if (cf->output == OSA_CF_FLIGHT) {
            /* the estimate starts at this measurement, no disturbance known; the first
             * prediction waits for a command to predict with (the next tick) */
            cf->est_status = osa_estimator_reset(&cf->est, &m);
            cf->airborne = m.pos[2] > OSA_CF_AIRBORNE_Z;
        }
        cf->running = true;
    } else if (cf->output == OSA_CF_FLIGHT) {
        /* The estimator predicts with the command held since the last tick, and learns the
         * ground's reaction as no disturbance while landed (docs/model.md §5a). */
        osa_estimate est;
        if (m.pos[2] > OSA_CF_AIRBORNE_Z) cf->airborne = true;
        osa_estimator_set_landed(&cf->est, !cf->airborne);
        cf->est_status = osa_estimator_update(&cf->est, &m, cf->last.U, cf->dt, &est);
        m = est.state;
    }
    take_setpoint(cf, setpoint);
    for (k = 0; k < 3; k++) sp.pos[k] = cf->target[k];
    sp.yaw = cf->target_yaw;

    cf->status = osa_update(&cf->ctrl, &m, &sp, cf->dt, &cf->last);
    command_zero(cf, control);
    if (cf->output != OSA_CF_FORCE_TORQUE) {
        /* Per-motor force f_i = alpha w_i of U = A w, as a fraction of THRUST_MAX. */
        float w[4];
        osa_mixer_inverse(&cf->ctrl.mixer, cf->last.U, w);
        for (k = 0; k < 4; k++) {
            float f = OSA_CF_THRUST_FACTOR * w[k] / OSA_CF_THRUST_MAX;
            control->normalizedForces[k] = f < 0.0f ? 0.0f : (f > 1.0f ? 1.0f : f);
        }
    } else {
        /* U2, U3 are torque / l (mixer.h); the firmware's torques are about body x, y, z. */
        control->thrustSi = cf->last.U[0];
        control->torqueX = OSA_CF_ARM_LENGTH * cf->last.U[1];
        control->torqueY = OSA_CF_ARM_LENGTH * cf->last.U[2];
        control->torqueZ = cf->last.U[3];
    }
    return cf->status;
}
