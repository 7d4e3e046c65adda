/* The firmware-facing layer: the Crazyflie's out-of-tree controller API
 * (controller.h, CONFIG_CONTROLLER_OOT) over the plain-C adapter osa_crazyflie.c.
 *
 * The API passes no context, so the controller lives in one static instance,
 * as in the firmware's own controllers (controller_pid.c, controller_lee.c).
 * The stabilizer calls at 1 kHz and keeps control_t between calls; OSA runs
 * every 1000 / OSA_CF_RATE_HZ ticks and leaves the command unchanged between. */
#include "controller.h"
#include "osa_crazyflie.h"

#ifndef OSA_CF_RATE_HZ
#define OSA_CF_RATE_HZ RATE_500_HZ /* the firmware's attitude rate */
#endif
#ifndef OSA_CF_OUTPUT
/* rotor-space QP, normalized motor forces; OSA_CF_FLIGHT: osa-flight on its estimator */
#define OSA_CF_OUTPUT OSA_CF_FORCE
#endif

static osa_cf osa_controller_instance;

void controllerOutOfTreeInit(void)
{
    (void)osa_cf_init(&osa_controller_instance, OSA_CF_OUTPUT, (float)OSA_CF_RATE_HZ);
}

bool controllerOutOfTreeTest(void) { return osa_cf_test(&osa_controller_instance); }

void controllerOutOfTree(control_t *control, const setpoint_t *setpoint,
                         const sensorData_t *sensors, const state_t *state,
                         const stabilizerStep_t stabilizerStep)
{
    if (!RATE_DO_EXECUTE(OSA_CF_RATE_HZ, stabilizerStep)) return;
    (void)osa_cf_update(&osa_controller_instance, control, setpoint, sensors, state);
}
