/* What the box QP (core/include/osampc/box_qp4.h) promises, checked on one
 * answer; shared by the box-QP and rotor-QP harnesses.
 *
 *  - x is finite, whatever the input;
 *  - the status is NONFINITE_INPUT iff some entry of H, g, lo, hi is not
 *    finite (or the scaled data overflow: then only x feasible is asserted),
 *    else BAD_BOUNDS iff some lo_i > hi_i;
 *  - feasibility: lo <= x <= hi exactly, for OK and NOT_CONVEX, and for
 *    NONFINITE_INPUT wherever lo_i <= hi_i are both finite;
 *  - KKT when the status is OK: with r = H_sym x + g (H_sym = (H + H')/2),
 *      free lo < x_i < hi: |r_i| <= tol_i, at lo: r_i >= -tol_i, at hi: r_i <= tol_i,
 *      tol_i = e_i + sum_{j != i} |H_sym,ij| d_j,
 *      e_i = KKT_TOL_EPS eps (|g_i| + sum_j |H_sym,ij| (|c_j| + b_j)),
 *      d_j = min(e_j / H_jj, hi_j - lo_j),
 *    c, b the centre and half-width of the box, plus (sum_j |H_sym,ij| + n + 1) 2^-1074,
 *    the spacing of doubles below which neither x nor r resolves anything
 *    (subnormal boxes). e_i is the size of the terms
 *    row i is summed from (the solver's own acceptance test is 128 eps of the
 *    same terms in its scaled variables); d_j is how far x_j may be off when
 *    its own row holds it to e_j (never more than its box), which reaches row
 *    i through H_ij: first-order propagation, one level deep. A row of small
 *    terms next to a row of large ones is held to its own scale (the first
 *    finding of fuzz_box_qp.c was r = 2.7e35 against tol 1.2e23);
 *  - the work bound: 0 <= info.iterations <= OSA_QP_FAST_MAX_ITER + 3^n
 *    (<= OSA_QP_MAX_ITER), info.active consistent with x. */
#ifndef OSAMPC_FUZZ_QP_CHECK_H
#define OSAMPC_FUZZ_QP_CHECK_H

#include "fuzz_input.h"
#include "osampc/box_qp4.h"

/* 8 times the solver's 128 eps: margin for the scaling x = c + s z and for
 * clamping a free component by the solver's primal tolerance. */
#define KKT_TOL_EPS 1024.0
/* The smallest positive double, 2^-1074 (C11's DBL_TRUE_MIN). */
#define QP_TRUE_MIN 4.9406564584124654e-324

/* The problem being checked, for the dump of a violation. */
static struct {
    int n;
    double H[OSA_QP_MAX_N][OSA_QP_MAX_N], g[OSA_QP_MAX_N], lo[OSA_QP_MAX_N], hi[OSA_QP_MAX_N];
} qp_case;

static void qp_dump(void)
{
    int i, j;
    fprintf(stderr, "n = %d\n", qp_case.n);
    for (i = 0; i < qp_case.n; i++) {
        fprintf(stderr, "H[%d] =", i);
        for (j = 0; j < qp_case.n; j++) fprintf(stderr, " %.17g", qp_case.H[i][j]);
        fprintf(stderr, "   g = %.17g   [%.17g, %.17g]\n", qp_case.g[i], qp_case.lo[i],
                qp_case.hi[i]);
    }
}

static int qp_pow3(int n) { return n <= 0 ? 1 : 3 * qp_pow3(n - 1); }

static void qp_check(const char *solver, int n, const double H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                     const double g[OSA_QP_MAX_N], const double lo[OSA_QP_MAX_N],
                     const double hi[OSA_QP_MAX_N], osa_qp_status st, const double x[OSA_QP_MAX_N],
                     const osa_qp_info *info)
{
    int i, j, k, finite = 1, bounds_ok = 1;
    double row_tol[OSA_QP_MAX_N], x_err[OSA_QP_MAX_N];
    for (i = 0; i < n; i++) {
        finite &= isfinite(g[i]) && isfinite(lo[i]) && isfinite(hi[i]);
        for (j = 0; j < n; j++) finite &= isfinite(H[i][j]) ? 1 : 0;
        if (isfinite(lo[i]) && isfinite(hi[i])) bounds_ok &= lo[i] <= hi[i];
    }
    for (i = 0; i < n; i++)
        FUZZ_ASSERT(isfinite(x[i]), "%s: x[%d] = %g, status %d", solver, i, x[i], (int)st);
    if (!finite)
        FUZZ_ASSERT(st == OSA_QP_NONFINITE_INPUT, "%s: non-finite input, status %d", solver,
                    (int)st);
    else if (!bounds_ok)
        FUZZ_ASSERT(st == OSA_QP_BAD_BOUNDS, "%s: lo > hi, status %d", solver, (int)st);
    else
        FUZZ_ASSERT(st == OSA_QP_OK || st == OSA_QP_NOT_CONVEX || st == OSA_QP_NONFINITE_INPUT,
                    "%s: finite input with lo <= hi, status %d", solver, (int)st);
    FUZZ_ASSERT(info->iterations >= 0 && info->iterations <= OSA_QP_FAST_MAX_ITER + qp_pow3(n) &&
                    info->iterations <= OSA_QP_MAX_ITER,
                "%s: n = %d, %d iterations", solver, n, info->iterations);
    if (st == OSA_QP_BAD_BOUNDS) return;
    for (i = 0; i < n; i++) {
        if (st == OSA_QP_NONFINITE_INPUT && !(isfinite(lo[i]) && isfinite(hi[i]) && lo[i] <= hi[i]))
            continue;
        FUZZ_ASSERT(lo[i] <= x[i] && x[i] <= hi[i],
                    "%s: x[%d] = %.17g outside [%.17g, %.17g], status %d", solver, i, x[i], lo[i],
                    hi[i], (int)st);
        FUZZ_ASSERT(info->active[i] == (x[i] <= lo[i]   ? -1
                                        : x[i] >= hi[i] ? 1
                                                        : 0),
                    "%s: active[%d] = %d for x = %.17g in [%.17g, %.17g]", solver, i,
                    info->active[i], x[i], lo[i], hi[i]);
    }
    if (st != OSA_QP_OK) return;
    /* e_j: the row tolerance; d_j: how far x_j may be off when row j holds it
     * to e_j, never more than its box: e_j / H_jj, at most hi_j - lo_j. */
    for (j = 0; j < n; j++) {
        double hjj = H[j][j];
        row_tol[j] = fabs(g[j]);
        for (k = 0; k < n; k++) {
            double hs = 0.5 * H[j][k] + 0.5 * H[k][j];
            if (hs != 0.0)
                row_tol[j] +=
                    fabs(hs) * (fabs(0.5 * lo[k] + 0.5 * hi[k]) + (0.5 * hi[k] - 0.5 * lo[k]));
        }
        row_tol[j] *= KKT_TOL_EPS * DBL_EPSILON;
        /* x and r are doubles: nothing is resolved below their spacing, at least 2^-1074
         * (a subnormal box [0, 1.4e-322] beside H_00 = 3.6e17: the optimum 4.6e-334 rounds
         * to 0, where r_0 = -1.7e-316, and the next double gives r_0 = +1.8e-306) */
        for (k = 0; k < n; k++) row_tol[j] += fabs(0.5 * H[j][k] + 0.5 * H[k][j]) * QP_TRUE_MIN;
        row_tol[j] += (double)(n + 1) * QP_TRUE_MIN;
        x_err[j] = 0.5 * hi[j] - 0.5 * lo[j] +
                   (0.5 * hi[j] - 0.5 * lo[j]); /* hi - lo, inf if it overflows */
        if (hjj > 0.0 && row_tol[j] / hjj < x_err[j]) x_err[j] = row_tol[j] / hjj;
    }
    for (i = 0; i < n; i++) {
        double r = g[i], tol = row_tol[i];
        for (j = 0; j < n; j++) {
            double hs = 0.5 * H[i][j] + 0.5 * H[j][i];
            r += hs * x[j];
            if (j != i && hs != 0.0)
                tol += fabs(hs) * x_err[j]; /* 0 * inf (a box of width inf) is no term */
        }
        if (x[i] > lo[i] && x[i] < hi[i])
            FUZZ_ASSERT(fabs(r) <= tol, "%s: free x[%d] = %.17g not stationary, r = %.6g, tol %.3g",
                        solver, i, x[i], r, tol);
        else if (x[i] <= lo[i] && x[i] < hi[i])
            FUZZ_ASSERT(r >= -tol, "%s: x[%d] at its lower bound with r = %.6g < -tol %.3g", solver,
                        i, r, tol);
        else if (x[i] >= hi[i] && x[i] > lo[i])
            FUZZ_ASSERT(r <= tol, "%s: x[%d] at its upper bound with r = %.6g > tol %.3g", solver,
                        i, r, tol);
    }
}

/* Both solvers on one problem, each checked. */
static void qp_check_both(int n, const double H[OSA_QP_MAX_N][OSA_QP_MAX_N],
                          const double g[OSA_QP_MAX_N], const double lo[OSA_QP_MAX_N],
                          const double hi[OSA_QP_MAX_N])
{
    double x[OSA_QP_MAX_N];
    osa_qp_info info;
    osa_qp_status st;
    qp_case.n = n;
    memcpy(qp_case.H, H, sizeof qp_case.H);
    memcpy(qp_case.g, g, sizeof qp_case.g);
    memcpy(qp_case.lo, lo, sizeof qp_case.lo);
    memcpy(qp_case.hi, hi, sizeof qp_case.hi);
    fuzz_dump = qp_dump;
    memset(x, 0xff, sizeof x);
    memset(&info, 0xff, sizeof info);
    st = osa_box_qp4_solve(n, H, g, lo, hi, x, &info);
    qp_check("fast", n, H, g, lo, hi, st, x, &info);
    memset(x, 0xff, sizeof x);
    memset(&info, 0xff, sizeof info);
    st = osa_box_qp4_solve_exhaustive(n, H, g, lo, hi, x, &info);
    qp_check("exhaustive", n, H, g, lo, hi, st, x, &info);
}

#endif
