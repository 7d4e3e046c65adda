/* Second-order reference filter w^2 / (s^2 + 2 zeta w s + w^2), model.md §2d.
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
    /* The tick's decay terms (ref_filter.c), kept while dt, zeta and omega stay
     * the same: the exponential and the trigonometry once, not every tick. */
    osa_real cached_dt, cached_zeta, cached_omega, cached_C, cached_S;
} osa_ref_filter;

void osa_ref_filter_init(osa_ref_filter *f, osa_real zeta, osa_real omega, osa_real value);
/* Acceleration of the reference for the given target, at the current state. */
osa_real osa_ref_filter_accel(const osa_ref_filter *f, osa_real target);
/* The decay terms of a tick of dt into the filter's cache, unless they are there (omega
 * > 0; osa_ref_filter_step calls it; a batch of filters reads cached_C and cached_S). */
void osa_ref_filter_prepare(osa_ref_filter *f, osa_real dt);
/* Advances the filter by dt toward target (exact for the held target: no limit on omega dt). */
void osa_ref_filter_step(osa_ref_filter *f, osa_real target, osa_real dt);

/* The targets of a controller's four filters (x, y, z, psi) for a set-point
 * (pos, yaw): the yaw target is the representative of yaw (mod 2 pi) nearest
 * the yaw filter's value, so the reference turns the short way across +-pi
 * and goes on turning past it (a mission may circle). */
void osa_ref_targets(const osa_ref_filter ref[4], const osa_real pos[3], osa_real yaw,
                     osa_real target[4]);

#endif
