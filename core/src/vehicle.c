#include "osampc/vehicle.h"

/* SPEC §1: Bouabdallah's OS4, the values of the paper's simulations. */
void osa_vehicle_default(osa_vehicle *v)
{
    v->mass = OSA_R(0.65);
    v->inertia[0] = OSA_R(7.5e-3);
    v->inertia[1] = OSA_R(7.5e-3);
    v->inertia[2] = OSA_R(13.3e-3);
    v->thrust_factor = OSA_R(3.13e-5);
    v->drag_factor = OSA_R(7.5e-7);
    v->rotor_inertia = OSA_R(6e-5);
    v->arm_length = OSA_R(0.23);
    v->gravity = OSA_R(9.81);
}
