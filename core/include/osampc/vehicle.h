/* Vehicle model parameters as the controller knows them (model.md §1).
 * All SI: kg, m, s, N, rad.
 *
 * The rotor table (rotor[]) is the one place where rotor positions and spin
 * directions are written: the mixer, its inverse, the yaw reaction and the
 * gyroscopic Omega_r of the controller and of both simulator plants are
 * derived from it (mixer.h). The rotors are identical: one thrust factor
 * alpha and one drag factor beta for all four. */
#ifndef OSAMPC_VEHICLE_H
#define OSAMPC_VEHICLE_H

#include "osampc/real.h"

#define OSA_N_ROTORS 4

typedef struct {
    osa_real x, y; /* rotor hub in the body frame (x forward, y left) [m] */
    int spin;      /* +1 counter-clockwise seen from above, -1 clockwise */
} osa_rotor;

/* The two layouts with a constructor (osa_rotor_layout); any other planar
 * layout is written into rotor[] directly. */
typedef enum {
    OSA_LAYOUT_PLUS = 0, /* the paper's OS4: 1 front, 2 right, 3 back, 4 left; 1 and 3 CCW */
    OSA_LAYOUT_X = 1     /* Crazyflie M1..M4: 1 front-right, 2 back-right, 3 back-left,
                            4 front-left, at 45 deg; 1 and 3 CCW (the plus turned 45 deg
                            clockwise seen from above) */
} osa_layout;

typedef struct {
    osa_real mass;                 /* M [kg] */
    osa_real inertia[3];           /* Ix, Iy, Iz [kg m^2] */
    osa_real thrust_factor;        /* alpha [N s^2]:   f_i = alpha w_i^2 */
    osa_real drag_factor;          /* beta  [N m s^2]: yaw reaction of one rotor */
    osa_real rotor_inertia;        /* J_r [kg m^2] */
    osa_real arm_length;           /* l [m]: roll/pitch torque = l U2, l U3 (mixer.h) */
    osa_real gravity;              /* g [m/s^2] */
    osa_rotor rotor[OSA_N_ROTORS]; /* the rotor table, rotor order 1..4 (index 0..3) */
} osa_vehicle;

/* Bouabdallah's OS4, the paper's values (model.md §1), plus layout. */
void osa_vehicle_default(osa_vehicle *v);

/* Rotor table of a layout with every hub at arm_length from the centre. */
void osa_rotor_layout(osa_layout layout, osa_real arm_length, osa_rotor rotor[OSA_N_ROTORS]);

/* Return codes of osa_vehicle_check: the first field found invalid. */
typedef enum {
    OSA_VEHICLE_OK = 0,
    OSA_VEHICLE_E_MASS,          /* mass not > 0 or not finite */
    OSA_VEHICLE_E_INERTIA,       /* an inertia not > 0 or not finite */
    OSA_VEHICLE_E_THRUST_FACTOR, /* alpha not > 0 or not finite */
    OSA_VEHICLE_E_DRAG_FACTOR,   /* beta not > 0 or not finite */
    OSA_VEHICLE_E_ROTOR_INERTIA, /* J_r not >= 0 or not finite */
    OSA_VEHICLE_E_ARM_LENGTH,    /* l not > 0 or not finite */
    OSA_VEHICLE_E_GRAVITY,       /* g not >= 0 or not finite */
    OSA_VEHICLE_E_ROTOR,         /* a rotor position not finite or a spin not +-1 */
    OSA_VEHICLE_E_MIXER          /* the rotor table gives a singular mixer (mixer.h) */
} osa_vehicle_status;

/* The one vehicle validator of core, simulator and baselines. */
osa_vehicle_status osa_vehicle_check(const osa_vehicle *v);

#endif
