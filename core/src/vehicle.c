/* The vehicle: its default, its rotor layouts and its one validator. */
#include "osampc/vehicle.h"
#include "osampc/mixer.h"

/* model.md §1: Bouabdallah's OS4, the values of the paper's simulations. */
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
    osa_rotor_layout(OSA_LAYOUT_PLUS, v->arm_length, v->rotor);
}

/* Hub directions in rotor order, as (cos, sin) of the angle from body x
 * towards body y (left). Plus: 0, -90, 180, 90 deg. X: the plus turned by
 * -45 deg, i.e. -45, -135, 135, 45 deg, as the Crazyflie's M1..M4. Both
 * spin 1 and 3 counter-clockwise, 2 and 4 clockwise. */
void osa_rotor_layout(osa_layout layout, osa_real arm_length, osa_rotor rotor[OSA_N_ROTORS])
{
    static const osa_real c45 = OSA_R(0.70710678118654752440);
    static const int spin[OSA_N_ROTORS] = { +1, -1, +1, -1 };
    const osa_real plus[OSA_N_ROTORS][2] = {
        { OSA_R(1.0), OSA_R(0.0) },  /* 1 front */
        { OSA_R(0.0), OSA_R(-1.0) }, /* 2 right */
        { OSA_R(-1.0), OSA_R(0.0) }, /* 3 back */
        { OSA_R(0.0), OSA_R(1.0) },  /* 4 left */
    };
    const osa_real x[OSA_N_ROTORS][2] = {
        { c45, -c45 },  /* M1 front-right */
        { -c45, -c45 }, /* M2 back-right */
        { -c45, c45 },  /* M3 back-left */
        { c45, c45 },   /* M4 front-left */
    };
    const osa_real(*dir)[2] = layout == OSA_LAYOUT_X ? x : plus;
    int i;
    for (i = 0; i < OSA_N_ROTORS; i++) {
        rotor[i].x = arm_length * dir[i][0];
        rotor[i].y = arm_length * dir[i][1];
        rotor[i].spin = spin[i];
    }
}

static int positive(osa_real a) { return a > OSA_R(0.0) && osa_isfinite(a); }
static int non_negative(osa_real a) { return a >= OSA_R(0.0) && osa_isfinite(a); }

/* The smallest Gauss-Jordan pivot of the unit mixer N (mixer.h) that counts
 * as invertible. N's entries are O(1) (positions in arm lengths, spins +-1):
 * plus and X layouts have pivots >= 1, a table with all hubs on one line or
 * equal spins all round has 0. */
#define OSA_MIXER_MIN_PIVOT OSA_R(1e-3)

osa_vehicle_status osa_vehicle_check(const osa_vehicle *v)
{
    osa_real N[4][4], N_inv[4][4];
    int i;
    if (!positive(v->mass)) return OSA_VEHICLE_E_MASS;
    for (i = 0; i < 3; i++)
        if (!positive(v->inertia[i])) return OSA_VEHICLE_E_INERTIA;
    if (!positive(v->thrust_factor)) return OSA_VEHICLE_E_THRUST_FACTOR;
    if (!positive(v->drag_factor)) return OSA_VEHICLE_E_DRAG_FACTOR;
    if (!non_negative(v->rotor_inertia)) return OSA_VEHICLE_E_ROTOR_INERTIA;
    if (!positive(v->arm_length)) return OSA_VEHICLE_E_ARM_LENGTH;
    if (!non_negative(v->gravity)) return OSA_VEHICLE_E_GRAVITY;
    for (i = 0; i < OSA_N_ROTORS; i++)
        if (!osa_isfinite(v->rotor[i].x) || !osa_isfinite(v->rotor[i].y) ||
            (v->rotor[i].spin != 1 && v->rotor[i].spin != -1))
            return OSA_VEHICLE_E_ROTOR;
    osa_mixer_unit_rows(v->rotor, v->arm_length, N);
    if (!(osa_mixer_invert(N, N_inv) >= OSA_MIXER_MIN_PIVOT)) return OSA_VEHICLE_E_MIXER;
    return OSA_VEHICLE_OK;
}
