/* libFuzzer harness: the box QP, osa_box_qp4_solve and
 * osa_box_qp4_solve_exhaustive (core/include/osampc/box_qp4.h).
 *
 * Input: n (1..4; 1 in 32 inputs an invalid n: 0 or 5), the form of H, then
 * its entries, g, lo and hi as fuzz_input.h reals. Forms of H:
 *   0  M M' + mu I, M from the bytes (positive definite unless mu ~ 0),
 *      then D H D with D = 2^k per variable (units: scales 2^-32 .. 2^32);
 *   1  an arbitrary symmetric matrix (indefinite, singular);
 *   2  an arbitrary matrix (the solver uses its symmetric part);
 *   3  diagonal (the separable path).
 * Asserts, for both solvers, everything qp_check.h lists: x finite, the
 * status that the input calls for, feasibility, KKT when the status is OK,
 * the work bound. For an invalid n: status BAD_BOUNDS and no access beyond
 * the arrays (ASan). */
#include "qp_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = { data, size, 0 };
    unsigned nb = fuzz_byte(&in), form = fuzz_byte(&in) % 4u;
    int n = 1 + (int)(nb % 4u), i, j, k;
    double H[OSA_QP_MAX_N][OSA_QP_MAX_N], M[OSA_QP_MAX_N][OSA_QP_MAX_N], g[OSA_QP_MAX_N],
        lo[OSA_QP_MAX_N], hi[OSA_QP_MAX_N], x[OSA_QP_MAX_N];
    osa_qp_info info;

    if (nb % 32u == 31u) { /* invalid n: nothing may be read or written past x[3] */
        n = (nb & 32u) ? 5 : 0;
        memset(H, 0, sizeof H);
        memset(g, 0, sizeof g);
        for (i = 0; i < OSA_QP_MAX_N; i++) {
            lo[i] = -1.0;
            hi[i] = 1.0;
            H[i][i] = 1.0;
        }
        FUZZ_ASSERT(osa_box_qp4_solve(n, H, g, lo, hi, x, &info) == OSA_QP_BAD_BOUNDS,
                    "n = %d accepted", n);
        FUZZ_ASSERT(osa_box_qp4_solve_exhaustive(n, H, g, lo, hi, x, &info) == OSA_QP_BAD_BOUNDS,
                    "n = %d accepted", n);
        return 0;
    }
    memset(H, 0, sizeof H);
    switch (form) {
        case 0: {
            double mu = fuzz_real(&in, 1e-3), d[OSA_QP_MAX_N];
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) M[i][j] = fuzz_real(&in, i == j ? 1.0 : 0.5);
            for (i = 0; i < n; i++)
                d[i] = ldexp(1.0, (int)((fuzz_byte(&in) + 32u) % 65u) - 32); /* byte 0: 1 */
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) {
                    double s = i == j ? mu : 0.0;
                    for (k = 0; k < n; k++) s += M[i][k] * M[j][k];
                    H[i][j] = d[i] * s * d[j];
                }
            break;
        }
        case 1:
            for (i = 0; i < n; i++)
                for (j = i; j < n; j++) H[i][j] = H[j][i] = fuzz_real(&in, i == j ? 2.0 : 0.5);
            break;
        case 2:
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) H[i][j] = fuzz_real(&in, i == j ? 2.0 : 0.5);
            break;
        default:
            for (i = 0; i < n; i++) H[i][i] = fuzz_real(&in, 2.0);
            break;
    }
    for (i = 0; i < n; i++) g[i] = fuzz_real(&in, 1.0);
    for (i = 0; i < n; i++) {
        lo[i] = fuzz_real(&in, -1.0);
        hi[i] = fuzz_real(&in, 1.0);
    }
    qp_check_both(n, H, g, lo, hi);
    return 0;
}
