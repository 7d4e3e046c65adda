/* Whether every element of a small array is finite: the tick checks its
 * inputs, its Hessian and its command, the allocation its demand, the
 * estimator its channels. Private to the core (not installed). */
#ifndef OSAMPC_FINITE_H
#define OSAMPC_FINITE_H

#include "osampc/real.h"

static inline int osa_all_finite(const osa_real *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (!osa_isfinite(v[i])) return 0;
    return 1;
}

#endif
