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
 *            controlModeForce: normalizedForces = f_i / OSA_CF_THRUST_MAX (rotor QP)
 */
#ifndef OSA_CRAZYFLIE_H
#define OSA_CRAZYFLIE_H

#include <stdbool.h>
#include "stabilizer_types.h"
#include "osampc/osa.h"

#ifndef OSA_SINGLE
#error "the Crazyflie adapter runs the float core: build with -DOSA_SINGLE"
#endif

/* The Crazyflie 2.1 (brushed motors, stock propellers). Sources:
 *  mass: Bitcraze, Crazyflie 2.1 datasheet, take-off weight 27 g (Forster 2015: 0.027 kg)
 *  inertia: J. Forster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter",
 *           ETH Zurich 2015 (research-collection.ethz.ch/handle/20.500.11850/214143),
 *           diagonal of the identified tensor (off-diagonal terms <= 11 % are neglected)
 *  arm length (hub to centre): firmware platform_defaults_cf2.h ARM_LENGTH = 0.046 m
 *  thrust factor: 14.5 g at 2500 rad/s (Bitcraze blog "measuring propeller rpm part 3",
 *           as RotorPy's crazyflie_params.py reads it): 2.3e-8 N s^2
 *  torque / thrust: Forster 2015 (the firmware's THRUST2TORQUE = 0.005964552 m)
 *  THRUST_MAX: firmware platform_defaults_cf2.h, 0.12 N per motor: the force that the
 *           power distribution maps to full PWM, i.e. normalizedForces = 1
 *  rotor inertia: not identified publicly; 0 (the gyroscopic term of 2 g props is negligible)
 * scenarios/crazyflie-payload.toml states the same numbers (tests/python/test_crazyflie_vehicle.py
 * checks that they are equal). */
#define OSA_CF_MASS          0.027f        /* [kg] */
#define OSA_CF_IXX           1.6571710e-5f /* [kg m^2] */
#define OSA_CF_IYY           1.6655602e-5f
#define OSA_CF_IZZ           2.9261652e-5f
#define OSA_CF_ARM_LENGTH    0.046f        /* [m] */
#define OSA_CF_THRUST_FACTOR 2.3e-8f       /* alpha [N s^2] */
#define OSA_CF_THRUST2TORQUE 0.005964552f  /* beta / alpha [m] */
#define OSA_CF_THRUST_MAX    0.12f         /* [N] per motor */
#define OSA_CF_ROTOR_INERTIA 0.0f          /* [kg m^2] */
#define OSA_CF_GRAVITY       9.81f         /* [m/s^2] */

typedef enum {
    OSA_CF_FORCE_TORQUE = 0, /* box constraints, controlModeForceTorque */
    OSA_CF_FORCE = 1         /* rotor-space QP, controlModeForce */
} osa_cf_output;

typedef struct {
    osa_controller ctrl;
    osa_cf_output output;
    float dt;                /* controller period [s] */
    float target[3];         /* position setpoint held while an axis is not modeAbs [m] */
    float target_yaw;        /* [rad] */
    bool running;            /* false: reset at the current state on the next flying tick */
    unsigned status;         /* osa_update's status of the last tick */
    osa_output last;         /* the core's output of the last tick (for logging) */
} osa_cf;

/* OSA parameters for the Crazyflie 2.1: the paper's gains, the vehicle above with the X
 * rotor layout, the U box (box mode) or rotor box (rotor mode) of the motors. */
void osa_cf_params(osa_params *p, osa_cf_output output);
/* 0 if the controller is usable; otherwise osa_params_check's group or -1 for a bad rate. */
int osa_cf_init(osa_cf *cf, osa_cf_output output, float rate_hz);
bool osa_cf_test(const osa_cf *cf);
/* One OSA tick. setpoint->mode.z == modeDisable means "not flying": zero command, and the
 * controller starts again from the then current state. Returns the core's status bits. */
unsigned osa_cf_update(osa_cf *cf, control_t *control, const setpoint_t *setpoint,
                       const sensorData_t *sensors, const state_t *state);

#endif
