/* Batch entry point of the exact box QP (core/include/osampc/box_qp4.h) for
 * bindings: many problems of the same size n in one call, double in and out
 * (converted to the core's osa_real), row-major contiguous arrays:
 *
 *   H           count x n x n   (problem k at H + k*n*n, row i at + i*n)
 *   g, lo, hi   count x n
 *   x           count x n       (output)
 *   status      count           (output, osa_qp_status per problem; may be NULL)
 *   iterations  count           (output, osa_qp_info.iterations; may be NULL)
 *
 * Returns the number of problems whose status is not OSA_QP_OK (capped at
 * INT_MAX), or -1 if n is not in 1..OSA_QP_MAX_N or a required pointer is
 * NULL (then nothing is written). No allocation. */
#ifndef OSAMPC_QP_BATCH_H
#define OSAMPC_QP_BATCH_H

#include <stddef.h>

int osa_box_qp4_solve_batch(size_t count, int n, const double *H, const double *g, const double *lo,
                            const double *hi, double *x, int *status, int *iterations);

#endif
