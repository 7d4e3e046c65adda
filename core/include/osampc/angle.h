/* The one angle wrap of the project (core, simulator, baselines).
 *
 * An angle error such as psi - psi_ref must not see the 2 pi jump where an
 * angle wraps around: it is mapped to (-pi, pi] before a law uses it. */
#ifndef OSAMPC_ANGLE_H
#define OSAMPC_ANGLE_H

#include "osampc/real.h"

#define OSA_PI OSA_R(3.14159265358979323846)

/* a to (-pi, pi]: a itself when it is already there (so a wrapped angle is
 * not rounded again), otherwise (a + pi) mod 2 pi - pi with the remainder
 * taken in (0, 2 pi]. Non-finite a stays non-finite. */
static inline osa_real osa_wrap_angle(osa_real a)
{
    if (a > OSA_PI || a <= -OSA_PI) {
        a = osa_fmod(a + OSA_PI, OSA_R(2.0) * OSA_PI);
        if (a <= OSA_R(0.0)) a += OSA_R(2.0) * OSA_PI;
        a -= OSA_PI;
    }
    return a;
}

#endif
