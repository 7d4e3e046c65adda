/* Vehicle model parameters as the controller knows them (SPEC.md §1).
 * All SI: kg, m, s, N, rad. */
#ifndef OSAMPC_VEHICLE_H
#define OSAMPC_VEHICLE_H

#include "osampc/real.h"

typedef struct {
    osa_real mass;          /* M [kg] */
    osa_real inertia[3];    /* Ix, Iy, Iz [kg m^2] */
    osa_real thrust_factor; /* alpha [N s^2]:   f_i = alpha w_i^2 */
    osa_real drag_factor;   /* beta  [N m s^2]: yaw reaction of one rotor */
    osa_real rotor_inertia; /* J_r [kg m^2] */
    osa_real arm_length;    /* l [m] */
    osa_real gravity;       /* g [m/s^2] */
} osa_vehicle;

/* Bouabdallah's OS4, the paper's values (SPEC §1). */
void osa_vehicle_default(osa_vehicle *v);

#endif
