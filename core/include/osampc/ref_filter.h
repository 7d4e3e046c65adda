/* Second-order reference filter w^2 / (s^2 + 2 zeta w s + w^2), SPEC §2d.
 * Turns a step (or a waypoint sequence) into a smooth reference with its
 * velocity and acceleration, which the OSA laws use as Z_ref, dZ_ref, ddZ_ref. */
#ifndef OSAMPC_REF_FILTER_H
#define OSAMPC_REF_FILTER_H

#include "osampc/real.h"

typedef struct {
    osa_real zeta;  /* damping ratio [-] */
    osa_real omega; /* natural frequency [rad/s]; <= 0 passes the target through */
    osa_real value; /* filter output (the reference) */
    osa_real rate;  /* its first derivative */
} osa_ref_filter;

void osa_ref_filter_init(osa_ref_filter *f, osa_real zeta, osa_real omega, osa_real value);
/* Acceleration of the reference for the given target, at the current state. */
osa_real osa_ref_filter_accel(const osa_ref_filter *f, osa_real target);
/* Advances the filter by dt toward target (one RK4 step; the input is held). */
void osa_ref_filter_step(osa_ref_filter *f, osa_real target, osa_real dt);

#endif
