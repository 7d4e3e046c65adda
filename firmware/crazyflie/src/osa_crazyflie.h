/* OSA on the Crazyflie 2.1: the glue between the firmware's stabilizer types
 * (stabilizer_types.h: setpoint_t, state_t, sensorData_t, control_t) and the
 * float controller core (osampc/osa.h built with OSA_SINGLE).
 *
 * Plain C over the Crazyflie TYPES only (no FreeRTOS, no firmware module), so
 * the same source runs in the firmware (controller_osa.c) and on the host in
 * our simulator (tests/crazyflie/). The caller owns the osa_cf struct.
 *
 * Units and frames (docs/crazyflie.md has the table):
 *   state->attitude [deg], pitch in the firmware's legacy sign (nose up > 0):
 *       phi = roll, theta = -pitch, psi = yaw, in rad
 *   sensors->gyro [deg/s], body rates about body x fwd, y left, z up:
 *       Euler rates = W(phi, theta) * radians(gyro)
 *   state->position [m], state->velocity [m/s]: world frame, z up (ours)
 *   setpoint->position [m], setpoint->attitude.yaw [deg]: the OSA setpoint
 *   control: controlModeForceTorque: thrustSi [N], torque [N m] (box mode)
 *            controlModeForce: normalizedForces = f_i / OSA_CF_THRUST_MAX (rotor QP,
 *            and osa-flight)
 *
 * OSA_CF_FLIGHT flies osa-flight: the parameters `osampc tune --flight --header` generates
 * from scenarios/crazyflie-payload.toml (osa_flight_params.h, a test keeps it current), on
 * the estimate of its estimator (docs/model.md §5a) fed with the firmware's state; the
 * estimate's disturbance force is what the offset-free prediction reads. Land detector:
 * landed from the start of a flight until z first exceeds OSA_CF_AIRBORNE_Z, z measured
 * from the ground as the firmware's estimators give it.
 */
#ifndef OSA_CRAZYFLIE_H
#define OSA_CRAZYFLIE_H

#include <stdbool.h>
#include "stabilizer_types.h"
#include "osampc/osa.h"
#include "osampc/estimator.h"
#include "crazyflie21.h"

#ifndef OSA_SINGLE
#error "the Crazyflie adapter runs the float core: build with -DOSA_SINGLE"
#endif

typedef enum {
    OSA_CF_FORCE_TORQUE = 0, /* box constraints, controlModeForceTorque */
    OSA_CF_FORCE = 1,        /* rotor-space QP, controlModeForce */
    OSA_CF_FLIGHT = 2        /* osa-flight on its estimator, controlModeForce */
} osa_cf_output;

/* osa-flight's land detector: airborne once z exceeds this [m] (above the ground). */
#define OSA_CF_AIRBORNE_Z 0.03f

typedef struct {
    osa_controller ctrl;
    osa_cf_output output;
    float dt;            /* controller period [s] */
    float target[3];     /* position setpoint held while an axis is not modeAbs [m] */
    float target_yaw;    /* [rad] */
    bool running;        /* false: reset at the current state on the next flying tick */
    unsigned status;     /* osa_update's status of the last tick */
    osa_output last;     /* the core's output of the last tick (for logging) */
    osa_estimator est;   /* OSA_CF_FLIGHT: the state and disturbance estimator */
    unsigned est_status; /* its status of the last tick */
    bool airborne;       /* OSA_CF_FLIGHT: z has exceeded OSA_CF_AIRBORNE_Z this flight */
} osa_cf;

/* OSA parameters for the Crazyflie 2.1: the paper's gains, the vehicle above with the X
 * rotor layout, the U box (box mode) or rotor box (rotor mode) of the motors; for
 * OSA_CF_FLIGHT osa-flight's (osa_flight_params.h). */
void osa_cf_params(osa_params *p, osa_cf_output output);
/* 0 if the controller is usable; otherwise osa_params_check's group or -1 for a bad rate. */
int osa_cf_init(osa_cf *cf, osa_cf_output output, float rate_hz);
bool osa_cf_test(const osa_cf *cf);
/* One OSA tick. setpoint->mode.z == modeDisable means "not flying": zero command, and the
 * controller starts again from the then current state. Returns the core's status bits. */
unsigned osa_cf_update(osa_cf *cf, control_t *control, const setpoint_t *setpoint,
                       const sensorData_t *sensors, const state_t *state);

#endif
