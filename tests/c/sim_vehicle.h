/* The OS4 quadrotor as a simulator vehicle, shared by the sim and baseline
 * tests: the paper's mass, inertia, rotor and wind constants, the plus
 * rotor layout, a weight
 * payload of 0 that is never released, all other fields 0. The motor time
 * constant and the rotor speed limit are the test's; it sets anything else
 * (initial position, a different inertia) after the call. */
#ifndef OSAMPC_TEST_SIM_VEHICLE_H
#define OSAMPC_TEST_SIM_VEHICLE_H

#include <string.h>
#include <math.h>
#include "../../sim/src/plant.h"

static void os4_vehicle(osa_sim_vehicle *v, double motor_tau, double omega_max)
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
    v->gravity = 9.81;
    v->wind_arm = 0.01;
    v->motor_tau = motor_tau;
    v->omega_min = 0.0;
    v->omega_max = omega_max;
    v->payload_kind = OSA_PAYLOAD_WEIGHT;
    v->payload = 0.0;
    v->payload_release_time = INFINITY;
    v->wind_scale = 1.0;
    osa_rotor_layout(OSA_LAYOUT_PLUS, v->arm_length, v->rotor);
}

#endif
