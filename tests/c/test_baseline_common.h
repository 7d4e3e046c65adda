/* Shared by test_baseline_pid.c and test_baseline_se3.c: hover in the
 * simulator (both plants) and a NaN/overflow fuzz of update(). */
#include <string.h>
#include "check.h"
#include "../../sim/src/plant.h"

static void bt_os4(osa_sim_vehicle *v) {
    memset(v, 0, sizeof *v);
    v->mass = 0.65;
    v->inertia[0] = 7.5e-3; v->inertia[1] = 7.5e-3; v->inertia[2] = 13.3e-3;
    v->thrust_factor = 3.13e-5; v->drag_factor = 7.5e-7; v->rotor_inertia = 6e-5;
    v->arm_length = 0.23; v->gravity = 9.81; v->wind_arm = 0.01;
    v->motor_tau = 0.0; v->omega_min = 0.0; v->omega_max = 600.0;
    v->payload_kind = OSA_PAYLOAD_WEIGHT; v->payload_release_time = INFINITY; v->wind_scale = 1.0;
    v->initial_pos[0] = 0.5; v->initial_pos[1] = -0.3; v->initial_pos[2] = 1.5;
}

static unsigned long long bt_state = 0x243F6A8885A308D3ULL;
static double bt_uniform(void) {
    bt_state = bt_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(bt_state >> 11) / 9007199254740992.0;
}
static osa_real bt_value(void) {
    double u = bt_uniform();
    if (u < 0.05) return (osa_real)NAN;
    if (u < 0.08) return (osa_real)INFINITY;
    if (u < 0.11) return (osa_real)-INFINITY;
    if (u < 0.14) return (osa_real)1e30;
    if (u < 0.17) return (osa_real)-1e30;
    return (osa_real)(6.0 * (bt_uniform() - 0.5));
}
