/* Exact solver for the small dense box-constrained QP of the constrained
 * OSA step (model.md §2e):
 *
 *     minimise  1/2 x' H x + g' x    subject to  lo <= x <= hi,   x in R^n, n <= 4
 *
 * H symmetric positive definite (R > 0 makes it so). No allocation, no
 * globals, bounded time. Used in U-space (box mode with coupled weights) and
 * in w-space (rotor mode, x = w = omega^2, H = A' H_U A, g = A' g_U). */
#ifndef OSAMPC_BOX_QP4_H
#define OSAMPC_BOX_QP4_H

#include "osampc/real.h"

#define OSA_QP_MAX_N 4
/* Work bound of the fast path (1 unconstrained solve + at most 12 dual
 * active-set steps + 1 direct re-evaluation); info.iterations above it means
 * the exhaustive enumeration decided, and adds at most 3^n sets. */
#define OSA_QP_FAST_MAX_ITER 14
#define OSA_QP_MAX_ITER      (OSA_QP_FAST_MAX_ITER + 81)

typedef enum {
    OSA_QP_OK = 0,
    OSA_QP_NONFINITE_INPUT = 1, /* H, g, lo or hi not finite: x is set to a safe point of the box */
    OSA_QP_NOT_CONVEX = 2,      /* H not positive definite: x is a feasible point, not optimal */
    OSA_QP_BAD_BOUNDS = 3       /* lo > hi for some component: x = midpoint-clamped, not optimal */
} osa_qp_status;

typedef struct {
    int iterations;           /* work done: sets evaluated + dual steps, <= OSA_QP_MAX_ITER */
    int active[OSA_QP_MAX_N]; /* -1 at lower bound, +1 at upper, 0 free */
} osa_qp_info;

osa_qp_status osa_box_qp4_solve(int n, const osa_real H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                                const osa_real g[OSA_QP_MAX_N], const osa_real lo[OSA_QP_MAX_N],
                                const osa_real hi[OSA_QP_MAX_N], osa_real x[OSA_QP_MAX_N],
                                osa_qp_info *info);

/* The same problem by the exhaustive enumeration of all 3^n active sets only
 * (no fast path): the reference the fast path is tested against. */
osa_qp_status osa_box_qp4_solve_exhaustive(int n, const osa_real H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                                           const osa_real g[OSA_QP_MAX_N],
                                           const osa_real lo[OSA_QP_MAX_N],
                                           const osa_real hi[OSA_QP_MAX_N],
                                           osa_real x[OSA_QP_MAX_N], osa_qp_info *info);

#endif
