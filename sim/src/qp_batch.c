/* Batch entry point of the exact box QP, see osampc/qp_batch.h. */
#include <limits.h>

#include "osampc/qp_batch.h"
#include "osampc/box_qp4.h"

int osa_box_qp4_solve_batch(size_t count, int n, const double *H, const double *g, const double *lo,
                            const double *hi, double *x, int *status, int *iterations)
{
    size_t k, nn;
    int i, j, bad = 0;
    if (n < 1 || n > OSA_QP_MAX_N || (count > 0 && (!H || !g || !lo || !hi || !x))) return -1;
    nn = (size_t)n;
    for (k = 0; k < count; k++) {
        osa_real Hr[OSA_QP_MAX_N][OSA_QP_MAX_N], gr[OSA_QP_MAX_N], lr[OSA_QP_MAX_N],
            hr[OSA_QP_MAX_N], xr[OSA_QP_MAX_N];
        const double *Hk = H + k * nn * nn;
        osa_qp_info info;
        osa_qp_status st;
        for (i = 0; i < n; i++) {
            for (j = 0; j < n; j++) Hr[i][j] = (osa_real)Hk[i * n + j];
            gr[i] = (osa_real)g[k * nn + (size_t)i];
            lr[i] = (osa_real)lo[k * nn + (size_t)i];
            hr[i] = (osa_real)hi[k * nn + (size_t)i];
        }
        st = osa_box_qp4_solve(n, (const osa_real(*)[OSA_QP_MAX_N])Hr, gr, lr, hr, xr, &info);
        for (i = 0; i < n; i++) x[k * nn + (size_t)i] = (double)xr[i];
        if (status) status[k] = (int)st;
        if (iterations) iterations[k] = info.iterations;
        if (st != OSA_QP_OK && bad < INT_MAX) bad++;
    }
    return bad;
}
