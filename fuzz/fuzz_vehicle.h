/* The nominal model read from the fuzz bytes, around the caller's defaults
 * (fuzz_input.h's reals: nominal, special values, huge, negative ...): the
 * harnesses of osa_update and the estimator share it. */
#ifndef OSAMPC_FUZZ_VEHICLE_H
#define OSAMPC_FUZZ_VEHICLE_H

#include "fuzz_input.h"
#include "osampc/vehicle.h"

static void fuzz_read_vehicle(fuzz_input *in, osa_vehicle *v)
{
    int k;
    v->mass = fuzz_real(in, v->mass);
    for (k = 0; k < 3; k++) v->inertia[k] = fuzz_real(in, v->inertia[k]);
    v->thrust_factor = fuzz_real(in, v->thrust_factor);
    v->drag_factor = fuzz_real(in, v->drag_factor);
    v->rotor_inertia = fuzz_real(in, v->rotor_inertia);
    v->arm_length = fuzz_real(in, v->arm_length);
    v->gravity = fuzz_real(in, v->gravity);
}

#endif
